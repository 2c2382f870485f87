"""Improves a Rabbit policy by a plain random search through the step-level MDP.

Each walking step the policy (cascade's own network, via Policy.infer) plans the Bezier
coefficients; cascade's regulators, joint PD and reward (13) do the rest. The search
perturbs the network's output biases (the gait it plans, in logit units) along random
directions, scores each +/- pair on the same episodes (environments stepped together in
C++), and moves along the better ones (augmented random search).

    PYTHONPATH=build/python python3 examples/python/random_search_rabbit.py [--iterations 15]
"""
import argparse

import numpy as np

import cascade

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--iterations", type=int, default=20)
parser.add_argument("--directions", type=int, default=8, help="perturbation pairs per iteration")
parser.add_argument("--sigma", type=float, default=0.3)
parser.add_argument("--step", type=float, default=0.15)
parser.add_argument("--seed", type=int, default=1)
args = parser.parse_args()

robot = cascade.Robot("rabbit")
policy = cascade.Policy.random(robot, seed=args.seed)
episodes = 4
envs = cascade.VectorEnv(robot, count=2 * episodes, episode_steps=4000)
rng = np.random.default_rng(args.seed)
params = policy.parameters
biases = slice(params.size - policy.output_count, params.size)  # The last layer's biases come last.
theta = params[biases].copy()


def returns(params_list, seeds):
    """The return of each parameter vector (one per pair of environments) on `seeds`."""
    policies = []
    for b in params_list:
        q = cascade.Policy.zeros(robot)
        full = params.copy()
        full[biases] = b
        q.parameters = full
        policies.append(q)
    per_env = [policies[i // episodes] for i in range(envs.count)]
    obs = envs.reset([seeds[i % episodes] for i in range(envs.count)])
    done = np.zeros(envs.count, dtype=bool)
    total = np.zeros(envs.count)
    while not done.all():
        actions = np.array([per_env[i].infer(list(obs[i])) for i in range(envs.count)])
        obs, reward, terminated, truncated = envs.step(actions)
        total += np.where(done, 0.0, reward)
        done |= terminated | truncated
    return total.reshape(len(params_list), episodes).mean(axis=1)


eval_seeds = [1000 + k for k in range(episodes)]
print(f"iteration  0: mean return {returns([theta, theta], eval_seeds)[0]:9.1f}")
for it in range(1, args.iterations + 1):
    seeds = [int(s) for s in rng.integers(0, 2**31, size=episodes)]
    deltas = rng.standard_normal((args.directions,) + theta.shape)
    scores = np.array([returns([theta + args.sigma * d, theta - args.sigma * d], seeds) for d in deltas])
    # Augmented random search: each direction weighted by its return difference, scaled by
    # the spread of the returns so that the step size does not depend on the reward's scale.
    spread = max(scores.std(), 1e-9)
    theta = theta + args.step / (args.directions * spread) * ((scores[:, 0] - scores[:, 1]) @ deltas)
    print(f"iteration {it:2d}: mean return {returns([theta, theta], eval_seeds)[0]:9.1f}")
