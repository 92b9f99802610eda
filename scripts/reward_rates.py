"""What a policy is paid for, term by term, at fixed forward commands: each reward term per second.

Drives a policy at each forward command as ``eval speed`` does (its ramp, no randomisation) with
the reward terms and weights of the run that trained it (the policy folder's ``config.json``) and,
over the last 3 s, prints each term's mean reward per second of simulated time, weight and the
policy step included (the unit of ``Episode_Reward/<term>`` in TensorBoard). It shows where the
tracking kernel has stopped paying (at an 8 m/s command and 6.2 m/s achieved, 5·exp(-1.8²/0.8²) ≈
0.03 per second) and which terms a gait earns instead.

    .venv/bin/python scripts/reward_rates.py policies/gallop-spine --vx 4,6.5,8

The gallop pair of spine stage 7 and rigid stage 2 (``policies/gallop-*/README.md``) at an 8 m/s
command (4 robots): spine 6.28 m/s, tracking 0.04/s,
undulation 2.30/s, feet_air_time 0.04/s, 5.52/s in all; rigid 6.65 m/s, tracking 0.30/s, 4.07/s in all.
The release's air-time term (weight 1.2) is an event reward multiplied by the policy step, so it is
worth about a hundredth of what its weight suggests.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import torch

from scheetah.eval.rollout import eval_env
from scheetah.policy import Policy
from scheetah.train.run import config_from_dict


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("policy", type=Path, help="a policy folder with its run's config.json")
    ap.add_argument("--vx", default="8.0", help="forward commands, m/s, comma-separated")
    ap.add_argument("--trials", type=int, default=4, help="robots")
    ap.add_argument("--accel", type=float, default=2.0, help="command ramp, m/s²")
    args = ap.parse_args()
    policy = Policy(args.policy)
    cfg_file = args.policy / "config.json"
    if not cfg_file.is_file():
        raise SystemExit(f"{cfg_file}: missing (export the policy from its run to get the run's config)")
    terms = config_from_dict(json.loads(cfg_file.read_text())).env.rewards
    for vx in (float(v) for v in args.vx.split(",")):
        seconds = vx / args.accel + 5.0
        env = eval_env(policy, args.trials, seconds, vx, 0.0, 0.0, args.accel)
        # The eval env scores the default terms; score the training run's instead.
        env.reward_terms = terms
        env.episode_sums = {name: torch.zeros(env.num_envs) for name in terms}
        steps, keep = int(round(seconds / env.dt)), int(round(3.0 / env.dt))
        obs = env.get_observations()
        speed = []
        for k in range(steps):
            if k == steps - keep:
                start = {name: s.clone() for name, s in env.episode_sums.items()}
            obs, *_ = env.step(torch.from_numpy(policy(obs["policy"].numpy())))
            if k >= steps - keep:
                speed.append(env.state.lin_vel_b[:, 0].numpy().copy())
        rates = {name: float((env.episode_sums[name] - start[name]).mean()) / 3.0 for name in terms}
        total = sum(rates.values())
        print(f"{args.policy} at {vx} m/s ({args.trials} robots, last 3 s): {np.mean(speed):.2f} m/s, "
              f"reward {total:.2f}/s")  # fmt: skip
        for name, rate in sorted(rates.items(), key=lambda kv: -abs(kv[1])):
            if abs(rate) >= 0.005:
                print(f"  {name:28s} {rate:+.3f}/s (weight {terms[name].weight:g})")


if __name__ == "__main__":
    main()
