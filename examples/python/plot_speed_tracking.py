"""Plots the speed-tracking run (Fig. 7's command profile) of a shipped policy.

    PYTHONPATH=build/python python3 examples/python/plot_speed_tracking.py [--robot cassie] [--out speed.png]

Needs python3-matplotlib (Debian). The numbers come straight from the run, as numpy arrays.
"""
import argparse
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import cascade  # noqa: E402

root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--robot", default="cassie")
parser.add_argument("--policy", help="policy file (default: policies/ROBOT.json)")
parser.add_argument("--out", default="speed_tracking.png")
args = parser.parse_args()

robot = cascade.Robot(args.robot)
policy_path = args.policy or os.path.join(root, "policies", f"{args.robot}.json")
policy = cascade.Policy.load(policy_path, robot)
run = cascade.run_scenario(robot, policy, "speed_profile", policy_path=policy_path)

t, steps = run.series["t"], run.steps
axes_count = 1 if robot.planar else 2
fig, axes = plt.subplots(axes_count, 1, figsize=(9, 3.2 * axes_count), sharex=True, squeeze=False)
for k, name in enumerate(["v_x", "v_y"][:axes_count]):
    ax = axes[k][0]
    ax.plot(t, run.series["command"][:, k], "k--", label="command")
    ax.plot(t, run.series["velocity"][:, k], color="0.75", lw=0.8, label="measured")
    ax.plot(steps["t"], steps["velocity"][:, k], "o-", ms=2.5, label="per-step average")
    ax.set_ylabel(f"{name} (m/s)")
    ax.grid(alpha=0.3)
axes[0][0].legend(loc="upper right")
axes[-1][0].set_xlabel("t (s)")
s = run.summary
fig.suptitle(f"{robot.name}, speed profile: v_x RMS {s['vx_rmse']:.3f} m/s"
             + ("" if robot.planar else f", v_y RMS {s['vy_rmse']:.3f} m/s")
             + (", FELL" if s["fell"] else ""))
fig.tight_layout()
fig.savefig(args.out, dpi=110)
print(f"wrote {args.out}: {len(t)} samples, {len(steps['t'])} steps, v_x RMS {s['vx_rmse']:.3f} m/s")
