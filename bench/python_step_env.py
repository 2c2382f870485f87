"""The Python binding's overhead on the step-level MDP: the same episodes run (a) in C++ by
the trainer's episode runner (the policy queried inside the controller) and (b) from
Python, one StepEnv.step per walking step with the action from Policy.infer. Prints the
medians of each and their ratio, and the overhead per step call.

    PYTHONPATH=build/python python3 bench/python_step_env.py [--robot cassie] [--episodes 7]
"""
import argparse
import os
import statistics
import time

import cascade

root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--robot", default="cassie")
parser.add_argument("--episodes", type=int, default=7)
args = parser.parse_args()

robot = cascade.Robot(args.robot)
policy = cascade.Policy.load(os.path.join(root, "policies", f"{args.robot}.json"), robot)
env = cascade.StepEnv(robot, randomize=True)
cxx, py, steps_per_episode = [], [], []
for k in range(args.episodes):
    seed = 100 + k
    t0 = time.perf_counter()
    reference = env.trainer_episode(policy, seed)
    cxx.append(time.perf_counter() - t0)
    t0 = time.perf_counter()
    obs, info = env.reset(seed=seed)
    steps = 0
    while True:
        obs, reward, terminated, truncated, info = env.step(policy.infer(obs.tolist()))
        steps += 1
        if terminated or truncated:
            break
    py.append(time.perf_counter() - t0)
    assert info["episode_return"] == reference["episode_return"], "the two paths disagree"
    steps_per_episode.append(steps)
c, p = statistics.median(cxx), statistics.median(py)
n = statistics.median(steps_per_episode)
print(f"{args.robot}: {args.episodes} episodes of {reference['sim_steps']} simulation steps, median {n:.0f} walking steps")
print(f"  C++ episode (trainer's runner):      median {1e3 * c:8.1f} ms")
print(f"  Python loop (StepEnv.step + infer):  median {1e3 * p:8.1f} ms")
print(f"  ratio {p / c:.3f}; overhead {1e6 * (p - c) / n:.1f} us per walking step "
      f"({1e6 * c / n:.0f} us of C++ work per step)")
