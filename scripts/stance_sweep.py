"""Who carries the centre of mass over a planted foot at speed: the leg joints, the spine, the trunk.

Drives a gallop policy at a forward command as ``eval speed`` does (its ramp, no randomisation) and,
over the last 3 s, at every control step where a foot's last physics substep is in contact, splits
that foot's world velocity J q̇ by joint: the leg's three joints, the spine's joints, the free joint.
A planted foot does not move, so the centre of mass's forward speed is

    CoM = legs + spine - trunk + slip

where ``legs`` and ``spine`` are how fast those joints sweep the foot backward, ``trunk`` is the
free joint's part less the CoM's speed (the trunk half turning, or moving relative to the CoM as the
spine bends), and ``slip`` the foot's own forward speed. A leg whose joints sit on their torque-speed
line cannot sweep faster, so where the legs already sweep at the CoM's speed only a spine or trunk
term can add speed.

    .venv/bin/python scripts/stance_sweep.py policies/gallop-spine --vx 8

The gallop pair of spine stage 7 and rigid stage 2 (``policies/gallop-*/README.md``), 4 robots at
an 8 m/s command: the gallop-rigid runs 6.62 m/s with its legs sweeping 6.2-6.9 m/s and the trunk
~0; the gallop-spine runs 6.33 m/s with its legs sweeping
only 4.3-5.8 m/s, the front trunk's motion adding 1.1-2.0 m/s to the front feet and the spine 1.7-4.1
m/s to the rear feet (less 1.1-2.4 of rear-trunk motion).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import mujoco
import numpy as np
import torch

from scheetah.eval.rollout import eval_env
from scheetah.policy import Policy
from scheetah.robot import build, spec


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("policy", type=Path)
    ap.add_argument("--vx", type=float, default=8.0, help="forward command, m/s")
    ap.add_argument("--trials", type=int, default=4, help="robots")
    ap.add_argument("--accel", type=float, default=2.0, help="command ramp, m/s²")
    args = ap.parse_args()
    policy = Policy(args.policy)
    seconds = args.vx / args.accel + 5.0
    env = eval_env(policy, args.trials, seconds, args.vx, 0.0, 0.0, args.accel)
    model = build.load_model(policy.robot)
    data = mujoco.MjData(model)

    def dof(joint: str) -> int:
        return int(model.jnt_dofadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, joint)])

    spine_dofs = [dof(j) for j in spec.joint_names(policy.robot) if j in spec.SPINE_JOINTS]
    leg_dofs = {leg: [dof(f"{leg}_{j}") for j in spec.LEG_JOINTS] for leg in spec.LEGS}
    site = {leg: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f"{leg}_foot") for leg in spec.LEGS}
    steps, keep = int(round(seconds / env.dt)), int(round(3.0 / env.dt))
    rows: dict[str, list] = {leg: [] for leg in spec.LEGS}
    jac = np.zeros((3, model.nv))
    obs = env.get_observations()
    for k in range(steps):
        obs, *_ = env.step(torch.from_numpy(policy(obs["policy"].numpy())))
        if k < steps - keep:
            continue
        down = np.asarray(env._last_rec)[:, -1][:, env.sim.foot_found] > 0  # (robots, 4)
        for r in range(args.trials):
            data.qpos[:], data.qvel[:] = env.sim.qpos[r], env.sim.qvel[r]
            mujoco.mj_forward(model, data)
            mujoco.mj_subtreeVel(model, data)
            com = data.subtree_linvel[1, 0]
            for f, leg in enumerate(spec.LEGS):
                if not down[r, f]:
                    continue
                mujoco.mj_jacSite(model, data, jac, None, site[leg])
                v = jac[0] * data.qvel  # each dof's share of the foot's forward velocity
                legs, spine = -v[leg_dofs[leg]].sum(), -v[spine_dofs].sum()
                rows[leg].append((com, legs, spine, v[:6].sum() - com, v.sum()))
    print(f"{args.policy} at {args.vx} m/s, {args.trials} robots, last 3 s; means over stance samples (m/s)")
    for leg in spec.LEGS:
        a = np.array(rows[leg])
        if not len(a):
            print(f"  {leg}: never down")
            continue
        com, legs, spine, trunk, slip = a.mean(0)
        print(f"  {leg}: n {len(a):3d}  CoM {com:.2f} = legs {legs:+.2f} + spine {spine:+.2f} "
              f"- trunk {trunk:+.2f} + slip {slip:+.2f}")  # fmt: skip


if __name__ == "__main__":
    main()
