"""What holds a steady turn back: the centre of mass's inward acceleration against the tipping limit.

Drives one robot of a policy at a fixed command (v_x, ω_z) the way ``eval turn`` does, replays the
last 3 s of the first robot in MuJoCo and prints, for the whole-body centre of mass (not the front
trunk whose velocity the command uses): its speed and inward acceleration (0.5 s averages), its
height, how far outside it the outermost stance foot is, the static tipping limit g·d/h that
gives, the feet on the floor and the trunk's tilt.

    .venv/bin/python scripts/turn_balance.py policies/turn-spine --vx 1.0 --wz 8.0
"""

from __future__ import annotations

import argparse

import mujoco
import numpy as np

from scheetah.eval.speed import rollout
from scheetah.eval.turn import TurnConfig
from scheetah.policy import resolve
from scheetah.robot import build

G = 9.81
FEET = ("FL", "FR", "RL", "RR")


def balance(policy_dir: str, vx: float, wz: float, window_s: float = 3.0, smooth_s: float = 0.5) -> dict:
    """The numbers the module docstring lists, for a left turn (``wz`` > 0)."""
    policy = resolve(policy_dir, "", "turn")
    dt = float(policy.desc["control_dt"])
    trace = rollout(policy, TurnConfig(trials=1), max(vx, wz) / 2.0 + 6.0, vx, wz)
    model = build.load_model(policy.robot)
    data = mujoco.MjData(model)
    feet = [model.site(f"{p}_foot").id for p in FEET]
    n = int(round(window_s / dt))
    steps = range(len(trace.t) - n, len(trace.t))
    substeps = len(trace.contact) // len(trace.t)
    com, foot_xy, contact = [], [], []
    for k in steps:
        data.qpos[:] = trace.qpos[k]
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        com.append(data.subtree_com[1].copy())  # body 1: the free-floating base's whole tree
        foot_xy.append(data.site_xpos[feet, :2].copy())
        contact.append(trace.contact[(k + 1) * substeps - 1, 0])
    com = np.array(com)
    k = max(int(round(smooth_s / dt)), 1)
    kernel = np.ones(k) / k
    vel = np.gradient(com, dt, axis=0)
    acc = np.gradient(vel, dt, axis=0)
    vel = np.stack([np.convolve(vel[:, i], kernel, "same") for i in range(2)], 1)
    acc = np.stack([np.convolve(acc[:, i], kernel, "same") for i in range(2)], 1)
    rows = []
    for i in range(k, len(com) - k):  # the averages are cut short at the window's ends
        speed = float(np.linalg.norm(vel[i]))
        inward = np.array([-vel[i, 1], vel[i, 0]]) / max(speed, 1e-9)  # left of the travel
        offsets = [(foot_xy[i][f] - com[i, :2]) @ inward for f in range(4) if contact[i][f]]
        rows.append((speed, acc[i] @ inward, com[i, 2], min(offsets) if offsets else np.nan, len(offsets)))
    r = np.array(rows)
    outside = -float(np.nanmean(r[:, 3]))
    return {
        "yaw_rate": float(trace.wz[-n:, 0].mean()),
        "forward_speed": float(trace.vx[-n:, 0].mean()),
        "com_speed": float(r[:, 0].mean()),
        "com_inward_accel": float(r[:, 1].mean()),
        "com_height": float(r[:, 2].mean()),
        "outermost_stance_foot_outside": outside,
        "static_tipping_limit": G * outside / float(r[:, 2].mean()),
        "feet_on_floor": float(r[:, 4].mean()),
        "tilt_deg": float(np.degrees(np.arccos(np.clip(trace.upright[-n:, 0].mean(), -1, 1)))),
    }


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("policy", help="policy folder or run directory")
    p.add_argument("--vx", type=float, default=1.0, help="forward command, m/s")
    p.add_argument("--wz", type=float, default=8.0, help="yaw-rate command, rad/s (left turns: positive)")
    a = p.parse_args()
    for key, value in balance(a.policy, a.vx, a.wz).items():
        print(f"{key:32s} {value:8.3f}")


if __name__ == "__main__":
    main()
