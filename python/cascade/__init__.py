"""cascade: velocity-commanded bipedal walking with the cascade motion policy, in MuJoCo.

The same C++ library as the `cascade` command line, from Python:

    import cascade
    robot = cascade.Robot("cassie")
    policy = cascade.Policy.load("policies/cassie.json", robot)
    run = cascade.run_scenario(robot, policy, "speed_profile")
    run.summary["vx_rmse"], run.series["velocity"][:, 0]     # a dict, numpy arrays

    env = cascade.StepEnv(robot)                  # the paper's step-level MDP
    obs, info = env.reset(seed=1)
    obs, reward, terminated, truncated, info = env.step(policy.infer(obs))

Every error the library reports (a bad file, config, scenario or policy) is raised as
cascade.Error with the library's one-line message; wrong shapes and sizes as ValueError.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from ._cascade import Error, Policy, Robot, VectorEnv, scenario_names
from ._cascade import _run_report, _run_scenario

__all__ = [
    "Error", "Robot", "Policy", "VectorEnv", "StepEnv", "RunResult", "Box",
    "run_scenario", "run_report", "scenario_names", "scenario_toml",
]


def _toml_value(value: Any, key: str) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"scenario: {key}: {value} is not a finite number")
        return repr(value)
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, (list, tuple)) and all(not isinstance(v, Mapping) for v in value):
        return "[" + ", ".join(_toml_value(v, key) for v in value) + "]"
    raise ValueError(f"scenario: {key}: cannot write a {type(value).__name__} as TOML")


def scenario_toml(scenario: Mapping[str, Any]) -> str:
    """A scenario dict as scenario TOML: top-level keys, [tables] for dicts and
    [[arrays]] for lists of dicts (`command`, `push`), as scenarios/README.md lists them."""
    lines: List[str] = []
    tables: List[Tuple[str, Mapping[str, Any]]] = []
    arrays: List[Tuple[str, Sequence[Mapping[str, Any]]]] = []
    for key, value in scenario.items():
        if isinstance(value, Mapping):
            tables.append((key, value))
        elif isinstance(value, (list, tuple)) and value and all(isinstance(v, Mapping) for v in value):
            arrays.append((key, value))
        else:
            lines.append(f"{key} = {_toml_value(value, key)}")
    for key, table in tables:
        lines.append(f"[{key}]")
        lines += [f"{k} = {_toml_value(v, key + '.' + k)}" for k, v in table.items()]
    for key, items in arrays:
        for i, item in enumerate(items):
            lines.append(f"[[{key}]]")
            lines += [f"{k} = {_toml_value(v, f'{key}[{i}].{k}')}" for k, v in item.items()]
    return "\n".join(lines) + "\n"


@dataclass
class RunResult:
    """One scenario run: `summary` (summary.json's content as a dict), `series` (the
    time series: name -> numpy array, one row per sample; per-joint arrays have a column
    per actuator in `joints` order), `steps` (one row per stance switch) and `joints`."""
    summary: Dict[str, Any]
    series: Dict[str, np.ndarray]
    steps: Dict[str, np.ndarray]
    joints: List[str]


def run_scenario(robot: Robot, policy: Policy, scenario: Union[str, Mapping[str, Any]] = "forward", *,
                 sample_period: float = 0.01, tracking_start: float = 2.0, policy_path: str = "") -> RunResult:
    """Runs a scenario (a built-in name, a TOML file, or a dict of its keys) with the
    cascade controller, as `cascade eval` does, and returns its numbers as Python data."""
    if isinstance(scenario, Mapping):
        name_or_file, text = "", scenario_toml(scenario)
    elif isinstance(scenario, str):
        name_or_file, text = scenario, ""
    else:
        raise TypeError("run_scenario: scenario must be a name, a file or a dict")
    if not (sample_period > 0 and math.isfinite(sample_period)):
        raise ValueError(f"run_scenario: sample_period must be positive (got {sample_period})")
    summary, series, steps, joints = _run_scenario(robot, policy, name_or_file, text, float(sample_period),
                                                   float(tracking_start), policy_path)
    return RunResult(summary, series, steps, joints)


def run_report(robot: Robot, policy: Policy, out: str, *, quick: bool = True, vx: float = 0.3, threads: int = 0,
               policy_path: str = "", progress_csv: str = "") -> Dict[str, Any]:
    """Runs the report (every Section VI experiment) into folder `out` (report.html,
    report.json, a folder per suite; no video: `cascade report` records it) and returns
    report.json's content."""
    return _run_report(robot, policy, out, quick, float(vx), int(threads), policy_path, progress_csv)


@dataclass
class Box:
    """Bounds and shape of a space, as Gymnasium's Box describes them (no gymnasium needed)."""
    low: np.ndarray
    high: np.ndarray

    @property
    def shape(self) -> Tuple[int, ...]:
        return self.low.shape

    def contains(self, x: Any) -> bool:
        x = np.asarray(x, dtype=float)
        return x.shape == self.shape and bool(np.all(x >= self.low) and np.all(x <= self.high))

    def sample(self, rng: np.random.Generator) -> np.ndarray:
        low = np.where(np.isfinite(self.low), self.low, -1.0)
        high = np.where(np.isfinite(self.high), self.high, 1.0)
        return rng.uniform(low, high)


class StepEnv:
    """The paper's step-level MDP with the Gymnasium conventions: one action = one walking
    step's Bezier coefficients (the motion policy's outputs: `action_space`, each inside its
    joint's coefficient range), observation = the features G the policy sees, reward = the
    reward (13) summed over the step, termination = (27); truncation when the episode's
    length runs out. Each episode is the trainer's training episode of its seed (start state,
    command, Table 5 randomization), so a policy's own actions give its training return.

    reset(seed=...) -> (obs, info); step(action) -> (obs, reward, terminated, truncated, info).
    For N environments at once on C++ threads, use VectorEnv."""

    metadata: Dict[str, Any] = {"render_modes": []}

    def __init__(self, robot: Union[Robot, str], **options: Any):
        self.robot = robot if isinstance(robot, Robot) else Robot(robot)
        self._env = VectorEnv(self.robot, count=1, threads=1, **options)
        self.observation_space = Box(np.full(self._env.observation_size, -np.inf),
                                     np.full(self._env.observation_size, np.inf))
        self.action_space = Box(np.asarray(self._env.action_low), np.asarray(self._env.action_high))
        self._seed: Optional[int] = None
        self._started = False
        self._done = False

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None) -> Tuple[np.ndarray, dict]:
        if seed is None:
            seed = 0 if self._seed is None else self._seed + 1
        if not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f"StepEnv.reset: seed must be an integer >= 0 (got {seed!r})")
        self._seed = int(seed)
        obs = self._env.reset([self._seed])[0]
        self._started = True
        self._done = False
        return obs, self._env.episode_info(0)

    def step(self, action: Any) -> Tuple[np.ndarray, float, bool, bool, dict]:
        if not self._started:
            raise Error("StepEnv.step: call reset() first")
        if self._done:
            raise Error("StepEnv.step: the episode has ended; call reset()")
        a = np.asarray(action, dtype=float).reshape(1, -1)
        obs, reward, terminated, truncated = self._env.step(a)
        self._done = bool(terminated[0] or truncated[0])
        return obs[0], float(reward[0]), bool(terminated[0]), bool(truncated[0]), self._env.episode_info(0)

    def trainer_episode(self, policy: Policy, seed: int) -> dict:
        """The trainer's own episode of `policy` for `seed` (for comparison; needs a reset after)."""
        self._started = False
        return self._env.trainer_episode(policy, seed)

    def close(self) -> None:
        pass


def _register_with_gymnasium() -> None:
    try:
        import gymnasium  # noqa: F401  (optional: not a dependency)
    except ImportError:
        return
    from gymnasium.envs.registration import register, registry
    if "cascade/StepEnv-v0" not in registry:
        register(id="cascade/StepEnv-v0", entry_point="cascade:StepEnv")


_register_with_gymnasium()
