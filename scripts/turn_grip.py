"""What holds a steady turn back, from the ground forces: grip or load.

Drives robots of a policy at a fixed command (v_x, ω_z) as ``eval turn`` does (no randomisation,
the model's floor), and over the last 3 s recomputes each control step's contacts in MuJoCo
(``mj_forward`` on the robot's state and motor targets, ``mj_contactForce``). It prints the
horizontal ground force toward the turn's centre per kilogram of robot (the centre of mass's
instantaneous inward acceleration) and the centre of mass's height, and per foot: the share of
time in stance, the mean normal load in stance, the median friction use |F_t| / (μ F_n), the
share of stance samples at the friction cone and the median slip speed. A grip-limited turn has
its feet at the cone; a tipping-limited one has its inner feet unloaded with friction to spare.

    .venv/bin/python scripts/turn_grip.py policies/turn-spine --vx 1.0 --wz 5.0
"""

from __future__ import annotations

import argparse
from pathlib import Path

import mujoco
import numpy as np
import torch

from scheetah.eval.rollout import eval_env
from scheetah.policy import Policy

FEET = ("FL", "FR", "RL", "RR")
STANCE_N = 5.0
"""N: a foot with at least this normal load is in stance."""


def foot_forces(model: mujoco.MjModel, data: mujoco.MjData, geoms: dict[int, str]) -> dict[str, np.ndarray]:
    """Per foot: world-frame force of the floor on it (N) and its contact point's slip speed (m/s)."""
    out = {name: np.zeros(4) for name in geoms.values()}
    f6, v6 = np.zeros(6), np.zeros(6)
    for i in range(data.ncon):
        c = data.contact[i]
        geom = c.geom1 if c.geom1 in geoms else c.geom2 if c.geom2 in geoms else None
        if geom is None:
            continue
        mujoco.mj_contactForce(model, data, i, f6)
        force = c.frame.reshape(3, 3).T @ f6[:3]  # on geom2, in the world frame
        out[geoms[geom]][:3] += force if c.geom2 == geom else -force
        mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_GEOM, geom, v6, 0)
        out[geoms[geom]][3] = np.linalg.norm(v6[3:5])
    return out


def grip(policy_dir: str, vx: float, wz: float, robots: int = 4, window_s: float = 3.0) -> None:
    policy = Policy(Path(policy_dir))
    seconds = max(vx, abs(wz)) / 2.0 + 6.0
    env = eval_env(policy, robots, seconds, vx, 0.0, wz, accel=2.0)
    model = env.sim.model
    data = mujoco.MjData(model)
    geoms = {mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"{f}_foot"): f for f in FEET}
    mu = float(model.geom_friction[next(iter(geoms)), 0])
    mass = float(model.body_subtreemass[1])
    obs = env.get_observations()
    steps = int(round(seconds / env.dt))
    first = steps - int(round(window_s / env.dt))
    inward, speed, yaw_rate, height = [], [], [], []
    feet: dict[str, list[np.ndarray]] = {f: [] for f in FEET}
    for k in range(steps):
        obs, *_ = env.step(torch.from_numpy(policy(obs["policy"].numpy())))
        if k < first:
            continue
        for r in range(robots):
            data.qpos[:], data.qvel[:], data.ctrl[:] = env.sim.qpos[r], env.sim.qvel[r], env.sim.ctrl[r]
            mujoco.mj_forward(model, data)
            mujoco.mj_subtreeVel(model, data)
            v = data.subtree_linvel[1][:2]
            centre = np.sign(wz) * np.array([-v[1], v[0]]) / max(float(np.linalg.norm(v)), 1e-6)
            forces = foot_forces(model, data, geoms)
            inward.append(sum(f[:2] for f in forces.values()) @ centre / mass)
            speed.append(float(np.linalg.norm(v)))
            yaw_rate.append(float(data.qvel[5]))
            height.append(float(data.subtree_com[1][2]))
            for f in FEET:
                feet[f].append(forces[f])
    print(
        f"({vx:g}, {wz:g}), {robots} robots, last {window_s:g} s: yaw rate {np.mean(yaw_rate):.2f} rad/s, "
        f"centre of mass {np.mean(speed):.2f} m/s, ground force toward the centre {np.mean(inward):.2f} "
        f"m/s² per kg, its height {np.mean(height):.3f} m (floor μ {mu:g})"
    )
    for f in FEET:
        a = np.array(feet[f])
        stance = a[:, 2] > STANCE_N
        use = np.linalg.norm(a[stance, :2], axis=1) / (mu * a[stance, 2])
        print(
            f"  {f}: stance {stance.mean():.2f}, load {a[stance, 2].mean():5.1f} N, friction use "
            f"{np.median(use):.2f} (at the cone {np.mean(use > 0.95):.2f}), "
            f"slip {np.median(a[stance, 3]):.2f} m/s"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("policy", help="policy folder (policy.onnx + policy.json)")
    parser.add_argument("--vx", type=float, default=1.0, help="forward command, m/s")
    parser.add_argument("--wz", type=float, default=5.0, help="yaw-rate command, rad/s (positive: left)")
    parser.add_argument("--robots", type=int, default=4, help="robots driven side by side")
    args = parser.parse_args()
    grip(args.policy, args.vx, args.wz, args.robots)


if __name__ == "__main__":
    main()
