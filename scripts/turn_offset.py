"""What a joint would do for a turn if the policy used it more: fixed offsets added to its targets.

Drives a turn policy at a fixed command (v_x, ω_z) as ``eval turn`` does (its protocol's ramp and
hold, no randomisation) once per offset set, with each offset (rad) added to its joint's position
target at every control step (as an action offset / the joint's action scale, on top of what the
policy outputs). Prints, over the last 3 s, the mean yaw rate, the mean forward speed of the base
(the quantity the moving-turn protocol tests against its 1 m/s command) and their product, the
sideways acceleration the turn takes. The policy keeps reacting to what it observes, so this is
the closed loop with a nudge, not the best a trained policy could do with that joint.

    .venv/bin/python scripts/turn_offset.py policies/turn-spine --vx 1 --wz 5 0 yaw_spine=-0.4

The turn-spine of stage 8 (``policies/turn-spine/README.md``, commit 20c2455) at (1, 5) turns
4.43 rad/s at 0.79 m/s;
with the yaw spine bent 0.6 rad further into the turn, 6.17 rad/s at 0.93 m/s.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from scheetah.eval.speed import rollout
from scheetah.eval.turn import TurnConfig
from scheetah.policy import Policy


def parse_offsets(text: str, policy: Policy) -> np.ndarray:
    """``"yaw_spine=-0.4,FR_hip=-0.1"`` (or ``0`` for none) as an action offset per joint."""
    off = np.zeros(len(policy.joint_order), dtype=np.float32)
    if text == "0":
        return off
    scales = policy.desc["action_scale"]
    for item in text.split(","):
        joint, _, rad = item.partition("=")
        if joint not in policy.joint_order:
            raise SystemExit(f"turn_offset: {joint!r} is not a joint of the {policy.robot} robot")
        i = policy.joint_order.index(joint)
        off[i] = float(rad) / float(scales[i])
    return off


class Nudged:
    """A policy whose actions get a fixed offset."""

    def __init__(self, policy: Policy, offset: np.ndarray):
        self._policy, self._offset = policy, offset

    def __getattr__(self, name: str):
        return getattr(self._policy, name)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        return self._policy(obs) + self._offset


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("policy", type=Path)
    ap.add_argument("offsets", nargs="+", help="joint=rad[,joint=rad...], or 0 for the policy as it is")
    ap.add_argument("--vx", type=float, default=1.0)
    ap.add_argument("--wz", type=float, default=5.0)
    ap.add_argument("--trials", type=int, default=4)
    args = ap.parse_args()
    policy = Policy(args.policy)
    cfg = TurnConfig(trials=args.trials)
    n = int(round(3.0 / float(policy.desc["control_dt"])))
    for text in args.offsets:
        nudged = Nudged(policy, parse_offsets(text, policy))
        tr = rollout(nudged, cfg, max(args.wz, args.vx) / cfg.accel + cfg.hold_s, args.vx, args.wz)
        wz, vx = tr.wz[-n:].mean(0), tr.vx[-n:].mean(0)
        print(
            f"{text:32s} yaw {wz.mean():.2f} rad/s  forward {vx.mean():.2f} m/s  "
            f"v·ω {(wz * vx).mean():.2f} m/s²  fell {int(tr.fell.sum())} of {args.trials}",
            flush=True,
        )


if __name__ == "__main__":
    main()
