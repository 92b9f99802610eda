"""How often a checkpoint falls in its own training env, with the mean action and with its noise.

The forward-command curriculum scores the noisy training rollouts, not the mean action that
``eval`` measures, so a policy that tracks a command well when evaluated can still hold its
curriculum back by falling under its own exploration noise. This builds the run's training env
(its randomisation included) with every robot commanded one fixed forward speed, drives it for
10 s with the checkpoint's mean action and then with actions drawn from its Gaussian, and prints
the falls (illegal-contact or diverged terminations) per robot-minute. ``--spine-noise S`` scales
the spine joints' noise std by S, to tell the spine's own noise from the legs'. (Its sibling
``exploration_noise.py`` measures what the noise costs yaw tracking, in the evaluation env.)

    .venv/bin/python scripts/noise_falls.py training/gallop-spine-20261217-093540 \
        training/gallop-spine-20261217-093540/model_415.pt --vx 2.4

The spine gallop of the example (trained from scratch on armature 0 at 2.5 ms) and its rigid
partner (gallop-rigid-20261217-093543; 256 robots, 2.4 m/s, falls per robot-minute, mean / noisy):
the spine's 415 0.12 / 1.08 (its spine noise at a quarter: 0.12 / 0.91, and 0.84 with the same std
rounded one ulp apart: the noisy figures carry about ±0.05 of sampling spread); the rigid's 430
0.00 / 0.31.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import math
from pathlib import Path

import torch

from scheetah.envs.locomotion import LocomotionEnv
from scheetah.train.run import Runner, load_run_config


def falls_per_minute(env: LocomotionEnv, policy, stochastic: bool, steps: int) -> float:
    """Falls per robot-minute over ``steps`` control steps from a reset."""
    env.reset()
    obs = env.get_observations()
    falls = 0
    with torch.no_grad():
        for _ in range(steps):
            obs, _, done, extras = env.step(policy(obs, stochastic_output=stochastic))
            falls += int((done & ~extras["time_outs"]).sum())
    return falls / (env.num_envs * steps * env.dt / 60.0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run", type=Path, help="run directory (its config.json builds the env)")
    ap.add_argument("checkpoint", type=Path, help="model_N.pt of that run")
    ap.add_argument("--vx", type=float, default=2.4, help="forward command of every robot, m/s")
    ap.add_argument("--robots", type=int, default=256)
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--spine-noise", type=float, default=1.0, help="scale of the spine joints' noise std")
    args = ap.parse_args()

    cfg = load_run_config(args.run)
    cfg.env.num_envs, cfg.env.threads, cfg.init_from = args.robots, 1, ""
    cfg.env.commands.lin_vel_x = (args.vx, args.vx)
    cfg.env.commands.curriculum_start = 1.0
    torch.manual_seed(0)
    with contextlib.redirect_stdout(io.StringIO()):  # rsl-rl prints the networks
        env = LocomotionEnv(cfg.env)
        runner = Runner(env, cfg, log_dir=None)
    runner.restore(args.checkpoint)
    policy = runner.alg.get_policy()
    with torch.no_grad():
        for name, p in policy.named_parameters():
            if "std" not in name:
                continue
            is_log = "log" in name  # rsl-rl's noise_std_type "log" stores log(std)
            if env.num_actions == 15:  # spine robot: the last three actions are the spine joints
                if is_log:
                    p[12:] += math.log(args.spine_noise)
                else:
                    p[12:] *= args.spine_noise
            print("noise std", [round(float(x), 2) for x in (p.exp() if is_log else p)])
    steps = int(round(args.seconds / env.dt))
    for stochastic in (False, True):
        rate = falls_per_minute(env, policy, stochastic, steps)
        print(f"{'noisy' if stochastic else 'mean '} actions: {rate:.3f} falls per robot-minute", flush=True)


if __name__ == "__main__":
    main()
