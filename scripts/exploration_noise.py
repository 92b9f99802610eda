"""How much the training's action noise costs a policy's yaw tracking.

The velocity curriculum is scored on training rollouts, which carry PPO's Gaussian action noise. This
drives a shipped policy at a fixed command twice, deterministic and with that noise (the checkpoint's
own std), and prints the yaw-tracking reward (exp(-(w* - w)^2 / 0.8^2), the turn task's term) and the
base yaw-rate jitter, after the command ramp.

    .venv/bin/python scripts/exploration_noise.py policies/turn-spine policies/turn-rigid --wz 0.8
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import torch

from scheetah import checkpoint
from scheetah.eval.rollout import eval_env
from scheetah.policy import Policy


def action_std(folder: Path) -> np.ndarray:
    """The Gaussian std of the folder's checkpoint (the policy's exploration noise)."""
    ckpt = checkpoint.newest(folder)
    if ckpt is None:
        raise SystemExit(f"{folder}: no checkpoint (model_*.pt)")
    saved = checkpoint.load(ckpt)
    actor = saved.get("actor_state_dict") or saved["model_state_dict"]
    return next(v for k, v in actor.items() if k.endswith("std_param")).numpy()


def measure(
    folder: Path, noisy: bool, vx: float, wz: float, robots: int, seconds: float
) -> tuple[float, float]:
    """(mean yaw-tracking reward, mean over robots of the yaw rate's std over time) after 3 s."""
    policy = Policy(folder)
    std = action_std(folder) if noisy else None
    env = eval_env(policy, robots, seconds, vx, 0.0, wz, 3.0, threads=1)
    obs = env.get_observations()
    rng = np.random.default_rng(0)
    reward, rate = [], []
    for i in range(int(seconds / env.dt)):
        actions = policy(obs["policy"].numpy())
        if std is not None:
            actions = actions + rng.normal(size=actions.shape).astype(np.float32) * std
        obs, *_ = env.step(torch.from_numpy(actions))
        if i * env.dt > 3.0:
            s = env.state
            reward.append(torch.exp(-(s.command[:, 2] - s.ang_vel_b[:, 2]).square() / 0.64).numpy())
            rate.append(s.ang_vel_b[:, 2].numpy())
    return float(np.mean(reward)), float(np.array(rate).std(0).mean())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("policies", nargs="+", type=Path, help="policy folders (with a model_*.pt)")
    parser.add_argument("--vx", type=float, default=0.3, help="forward command, m/s")
    parser.add_argument("--wz", type=float, default=0.8, help="yaw-rate command, rad/s")
    parser.add_argument("--robots", type=int, default=128)
    parser.add_argument("--seconds", type=float, default=8.0)
    args = parser.parse_args()
    for folder in args.policies:
        for noisy in (False, True):
            reward, jitter = measure(folder, noisy, args.vx, args.wz, args.robots, args.seconds)
            label = "with training noise" if noisy else "deterministic"
            print(f"{folder}: {label:20s} yaw tracking {reward:.2f}, yaw-rate jitter {jitter:.2f} rad/s")


if __name__ == "__main__":
    main()
