"""The Python binding: the same numbers as the CLI and the trainer, clear errors, no leaks.

Run by CTest (python.bindings) with PYTHONPATH at the build tree's python/ folder and
CASCADE_CLI, CASCADE_ROOT set; or by hand:
    PYTHONPATH=build/python CASCADE_CLI=build/apps/cascade/cascade python3 -m pytest tests/python
"""

import json
import os
import resource
import subprocess
import tempfile

import numpy as np
import pytest

import cascade

ROOT = os.environ.get("CASCADE_ROOT", os.path.join(os.path.dirname(__file__), "..", ".."))
CLI = os.environ.get("CASCADE_CLI", os.path.join(ROOT, "build", "apps", "cascade", "cascade"))
POLICIES = os.path.join(ROOT, "policies")


@pytest.fixture(scope="module")
def rabbit():
    return cascade.Robot("rabbit")


@pytest.fixture(scope="module")
def rabbit_policy(rabbit):
    return cascade.Policy.load(os.path.join(POLICIES, "rabbit.json"), rabbit)


@pytest.fixture(scope="module")
def rabbit_env(rabbit):
    # A short episode and a small pool keep the tests quick; the numbers are still the trainer's.
    return cascade.VectorEnv(rabbit, count=3, threads=2, episode_steps=2000, pool_count=4)


def test_robot_and_policy_describe_themselves(rabbit, rabbit_policy):
    assert rabbit.name == "rabbit" and rabbit.planar
    assert rabbit.feature_names == ["vx_cmd", "vx_avg", "vx_err"]
    assert rabbit_policy.input_count == 3
    assert rabbit_policy.output_count == 4 * len(rabbit.policy_joints)
    params = rabbit_policy.parameters
    assert params.shape == (rabbit_policy.parameter_count,)


def test_a_scenario_gives_the_clis_summary_bit_for_bit(rabbit, rabbit_policy):
    policy_path = os.path.join(POLICIES, "rabbit.json")
    run = cascade.run_scenario(rabbit, rabbit_policy, "forward", policy_path=policy_path)
    with tempfile.TemporaryDirectory() as out:
        subprocess.run([CLI, "eval", "--policy", policy_path, "--scenario", "forward", "--out", out],
                       check=True, capture_output=True)
        with open(os.path.join(out, "summary.json")) as f:
            cli = json.load(f)
        timeseries = np.genfromtxt(os.path.join(out, "timeseries.csv"), delimiter=",", names=True)
    assert run.summary == cli
    assert run.series["t"].shape == timeseries["t"].shape
    # The CSV rounds; the arrays are the run's own numbers.
    np.testing.assert_allclose(run.series["position"][:, 0], timeseries["x"], atol=1e-5)
    np.testing.assert_allclose(run.series["velocity"][:, 0], timeseries["vx"], atol=1e-5)
    assert run.series["q"].shape == (len(run.series["t"]), len(run.joints))


def test_a_scenario_dict_runs_like_its_toml(rabbit, rabbit_policy):
    scenario = {"name": "short", "duration": 2.0, "command": [{"t": 0, "vx": 0.4}]}
    assert cascade.scenario_toml(scenario) == 'name = "short"\nduration = 2.0\n[[command]]\nt = 0\nvx = 0.4\n'
    run = cascade.run_scenario(rabbit, rabbit_policy, scenario)
    assert run.summary["scenario"] == "short"
    assert run.summary["duration_s"] == 2.0
    assert not run.summary["fell"]


def test_inference_is_the_controllers(rabbit, rabbit_policy):
    run = cascade.run_scenario(rabbit, rabbit_policy, {"duration": 1.0})
    assert run.summary["policy_queries"] > 0
    out = rabbit_policy.infer([0.3, 0.25, -0.05])
    assert len(out) == rabbit_policy.output_count
    lows = [lo for _, lo, hi in rabbit.policy_joints for _ in range(4)]
    highs = [hi for _, lo, hi in rabbit.policy_joints for _ in range(4)]
    assert all(lo < x < hi for x, lo, hi in zip(out, lows, highs))


def test_the_env_matches_the_trainers_episode_and_is_deterministic(rabbit_env, rabbit_policy):
    seeds = [11, 12, 13]
    returns = []
    for repeat in range(2):
        obs = rabbit_env.reset(seeds)
        done = np.zeros(3, dtype=bool)
        total = np.zeros(3)
        while not done.all():
            actions = np.array([rabbit_policy.infer(list(o)) for o in obs])
            obs, reward, terminated, truncated = rabbit_env.step(actions)
            total += np.where(done, 0, reward)
            done |= terminated | truncated
        returns.append([rabbit_env.episode_info(i)["episode_return"] for i in range(3)])
        np.testing.assert_allclose(total, returns[-1], rtol=1e-12)
    assert returns[0] == returns[1]
    # The policy's own actions through the step-level MDP are the trainer's episode.
    for i, seed in enumerate(seeds):
        assert rabbit_env.trainer_episode(rabbit_policy, seed)["episode_return"] == returns[0][i]


def test_other_actions_change_the_return(rabbit_env, rabbit_policy):
    obs = rabbit_env.reset([5, 5, 5])
    low, high = np.asarray(rabbit_env.action_low), np.asarray(rabbit_env.action_high)
    total = np.zeros(3)
    done = np.zeros(3, dtype=bool)
    while not done.all():
        own = np.array([rabbit_policy.infer(list(o)) for o in obs])
        # Environment 0 follows the policy, 1 plans mid-range, 2 the policy's plan shifted.
        actions = np.stack([own[0], 0.5 * (low + high), np.clip(own[2] + 0.05 * (high - low), low, high)])
        obs, reward, terminated, truncated = rabbit_env.step(actions)
        total += np.where(done, 0, reward)
        done |= terminated | truncated
    assert total[0] != total[1] and total[0] != total[2]


def test_the_gymnasium_style_env(rabbit):
    env = cascade.StepEnv(rabbit, episode_steps=600, pool_count=2)
    assert env.action_space.shape == (16,)
    assert env.observation_space.shape == (3,)
    obs, info = env.reset(seed=2)
    assert env.observation_space.contains(obs)
    obs2, info2 = env.reset(seed=2)
    np.testing.assert_array_equal(obs, obs2)
    action = env.action_space.sample(np.random.default_rng(0))
    obs, reward, terminated, truncated, info = env.step(action)
    assert isinstance(reward, float) and isinstance(terminated, bool) and isinstance(truncated, bool)
    assert info["walking_steps"] >= 1 and info["sim_steps"] > 0


def test_bad_arguments_raise_clear_exceptions(rabbit, rabbit_policy, rabbit_env):
    with pytest.raises(cascade.Error, match="unknown robot 'nope'"):
        cascade.Robot("nope")
    with pytest.raises(cascade.Error, match="no_such.json"):
        cascade.Policy.load("/tmp/no_such.json", rabbit)
    with pytest.raises(cascade.Error, match="no_such_scenario"):
        cascade.run_scenario(rabbit, rabbit_policy, "no_such_scenario")
    with pytest.raises(cascade.Error, match="<scenario dict>: duration"):
        cascade.run_scenario(rabbit, rabbit_policy, {"duration": -1.0})
    with pytest.raises(ValueError, match=r"expected actions of shape \(3, 16\)"):
        rabbit_env.step(np.zeros((3, 5)))
    with pytest.raises(ValueError, match="finite"):
        rabbit_env.step(np.full((3, 16), np.nan))
    with pytest.raises(ValueError, match="expected 3 seeds"):
        rabbit_env.reset([1])
    with pytest.raises(ValueError, match="expected 3 features"):
        rabbit_policy.infer([0.0])
    with pytest.raises(ValueError, match="Policy.parameters"):
        p = cascade.Policy.zeros(rabbit)
        p.parameters = np.zeros(3)
    with pytest.raises(cascade.Error, match="call reset"):
        cascade.StepEnv(rabbit, episode_steps=100, pool_count=1).step(np.zeros(16))


def test_policies_round_trip_through_files(rabbit, rabbit_policy):
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "p.json")
        rabbit_policy.save(path, {"note": "from python"})
        again = cascade.Policy.load(path, rabbit)
    np.testing.assert_array_equal(again.parameters, rabbit_policy.parameters)
    p = cascade.Policy.random(rabbit, seed=3)
    q = cascade.Policy.zeros(rabbit)
    q.parameters = p.parameters
    assert q.infer([0.1, 0.2, 0.3]) == p.infer([0.1, 0.2, 0.3])
    fixed = cascade.Policy.fixed(rabbit, [0.5 * (lo + hi) for _, lo, hi in rabbit.policy_joints for _ in range(4)])
    assert fixed.infer([1, 2, 3]) == pytest.approx([0.5 * (lo + hi) for _, lo, hi in rabbit.policy_joints for _ in range(4)])


def test_no_leak_over_a_thousand_resets(rabbit):
    env = cascade.VectorEnv(rabbit, count=1, threads=1, episode_steps=20, pool_count=1)
    actions = np.array([0.5 * (np.asarray(env.action_low) + np.asarray(env.action_high))])
    for i in range(100):  # Warm up the allocator.
        env.reset([i])
        env.step(actions)
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    for i in range(1000):
        env.reset([i])
        env.step(actions)
    grown_kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before
    assert grown_kb < 2048, f"resident memory grew by {grown_kb} kB over 1000 resets"


def test_the_report_runs_from_python(rabbit, rabbit_policy):
    with tempfile.TemporaryDirectory() as out:
        report = cascade.run_report(rabbit, rabbit_policy, out, quick=True, threads=2)
        assert os.path.isfile(os.path.join(out, "report.html"))
        with open(os.path.join(out, "report.json")) as f:
            assert json.load(f) == report
    assert report["robot"] == "rabbit" and report["quick"]


def test_the_env_walks_on_the_terrain_it_is_given(rabbit, rabbit_policy):
    flat = cascade.VectorEnv(rabbit, count=1, episode_steps=3000, pool_count=2, randomize=False)
    slope = cascade.VectorEnv(rabbit, count=1, episode_steps=3000, pool_count=2, randomize=False, terrain="slope:8")
    totals = []
    for env in (flat, slope):
        obs = env.reset([4])
        done = False
        while not done:
            obs, reward, terminated, truncated = env.step(np.array([rabbit_policy.infer(list(obs[0]))]))
            done = bool(terminated[0] or truncated[0])
        totals.append(env.episode_info(0)["episode_return"])
    assert totals[0] != totals[1]
    with pytest.raises(cascade.Error, match="terrain"):
        cascade.VectorEnv(rabbit, count=1, pool_count=1, terrain="hills")


def test_pushes_reach_the_env(rabbit, rabbit_policy):
    def episode(pushes):
        env = cascade.VectorEnv(rabbit, count=1, episode_steps=4000, pool_count=2, randomize=False, pushes=pushes)
        obs = env.reset([6])
        done = False
        while not done:
            obs, reward, terminated, truncated = env.step(np.array([rabbit_policy.infer(list(obs[0]))]))
            done = bool(terminated[0] or truncated[0])
        return env.episode_info(0)["episode_return"]

    calm = episode([])
    assert episode([(0.5, 0.2, 0.0, 0.0, 0.0, False)]) == calm  # A zero force changes nothing.
    assert episode([(0.5, 0.2, 60.0, 0.0, 0.0, True)]) != calm
    with pytest.raises(cascade.Error, match="push 0"):
        cascade.VectorEnv(rabbit, count=1, pool_count=1, pushes=[(0.5, -1.0, 1.0, 0.0, 0.0, False)])
