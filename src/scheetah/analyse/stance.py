"""Who carries the centre of mass over a planted foot at speed: the leg joints, the spine, the trunk.

Drives a gallop policy at a forward command as ``eval speed`` does (its ramp, no randomisation) and,
over the last ``window_s`` of the hold, at every control step where a foot's last physics substep
is in contact, splits that foot's world velocity J q̇ by joint: the leg's three joints, the spine's
joints, the free joint. A planted foot does not move, so the centre of mass's forward speed is

    CoM = legs + spine - trunk + slip

where ``legs`` and ``spine`` are how fast those joints sweep the foot backward, ``trunk`` is the
free joint's part less the CoM's speed (the trunk half turning, or moving relative to the CoM as the
spine bends), and ``slip`` the foot's own forward speed. The identity is exact for every sample (a
foot moves with its own leg's joints, the spine's and the free joint only); ``identity_residual``
is its largest error. A leg whose joints sit on their torque-speed line cannot sweep faster, so
where the legs already sweep at the CoM's speed only a spine or trunk term can add speed. The front
feet hang from the front trunk (the free-floating base), ahead of the spine: their spine term is 0.

The shipped gallop pair, 4 robots at an 8 m/s command, the last 3 s (means over stance samples,
m/s; ``scheetah analyse stance policies/gallop-spine`` and ``policies/gallop-rigid``):

    gallop-spine, CoM 7.88:  FL 7.90 = legs +6.61 + spine +0.00 - trunk -1.51 + slip -0.22
                             FR 7.88 = legs +6.51 + spine +0.00 - trunk -1.69 + slip -0.33
                             RL 7.89 = legs +6.63 + spine +3.75 - trunk +2.40 + slip -0.10
                             RR 7.86 = legs +7.81 + spine +0.96 - trunk +0.67 + slip -0.23
    gallop-rigid, CoM 7.79:  FL 7.79 = legs +8.30 + spine +0.00 - trunk -0.07 + slip -0.59
                             FR 7.80 = legs +7.44 + spine +0.00 - trunk -0.50 + slip -0.14
                             RL 7.79 = legs +8.43 + spine +0.00 - trunk +0.35 + slip -0.30
                             RR 7.80 = legs +8.61 + spine +0.00 - trunk +0.33 + slip -0.48

The rigid's legs sweep its feet at 7.4-8.6 m/s, at or over the centre of mass's speed, its trunk
term within ±0.5; the spine's sweep 6.5-7.8 m/s, the front trunk's motion adding 1.5-1.7 m/s to
the front feet and the spine 1.0-3.8 m/s to the rear feet (less 0.7-2.4 of rear-trunk motion).

On the gallop pair of stage 7 (spine) and stage 2 (rigid) of the provenance tables in
``policies/gallop-*/README.md``, at the same command: the rigid ran 6.62 m/s with its legs sweeping
6.2-6.9 m/s and the trunk ~0; the spine ran 6.33 m/s with its legs sweeping only 4.3-5.8 m/s, the
front trunk's motion adding 1.1-2.0 m/s to the front feet and the spine 1.7-4.1 m/s to the rear
feet (less 1.1-2.4 of rear-trunk motion).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING

from scheetah import checks as C

if TYPE_CHECKING:
    import argparse

    import numpy as np

    from scheetah.policy import Policy

TERMS = ("com", "legs", "spine", "trunk", "slip")
"""The columns of a stance sample, m/s (forward, world x: the robots start facing +x)."""


@dataclass(frozen=True)
class StanceConfig(C.Checked):
    """What ``scheetah analyse stance`` measures."""

    RULES = {
        "policy": C.that(bool, "must name a policy folder"),
        "vx": C.between(0, 12),
        "trials": C.between(1, 256),
        "accel": C.above(0),
        "hold_s": C.between(0.1, 600),
        "window_s": C.all_of(C.above(0), C.than_field("<=", "hold_s")),
        "seed": C.non_negative,
    }

    policy: str = field(default="", metadata={"positional": True, "required": True})
    """A gallop policy folder (policy.onnx + policy.json) or a run directory."""
    vx: float = 8.0
    """Forward command, m/s."""
    trials: int = 4
    """Robots driven side by side."""
    accel: float = 2.0
    """Ramp of the command, m/s²."""
    hold_s: float = 5.0
    """Seconds the command is held after its ramp."""
    window_s: float = 3.0
    """The measured window: the end of the hold, s."""
    seed: int = 0
    """Seed of the env's resets."""


def stance_samples(cfg: StanceConfig) -> tuple[Policy, dict[str, np.ndarray]]:
    """The policy, and per leg an ``(n, 5)`` array of its stance samples, columns ``TERMS``."""
    import mujoco
    import numpy as np
    import torch

    from scheetah.eval.rollout import eval_env
    from scheetah.policy import resolve
    from scheetah.robot import spec

    policy = resolve(cfg.policy, "", "gallop")
    seconds = cfg.vx / cfg.accel + cfg.hold_s
    env = eval_env(policy, cfg.trials, seconds, cfg.vx, 0.0, 0.0, cfg.accel, cfg.seed)
    model = env.sim.model
    data = mujoco.MjData(model)

    def dof(joint: str) -> int:
        return int(model.jnt_dofadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, joint)])

    spine_dofs = [dof(j) for j in spec.joint_names(policy.robot) if j in spec.SPINE_JOINTS]
    leg_dofs = {leg: [dof(f"{leg}_{j}") for j in spec.LEG_JOINTS] for leg in spec.LEGS}
    site = {leg: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f"{leg}_foot") for leg in spec.LEGS}
    steps, keep = int(round(seconds / env.dt)), int(round(cfg.window_s / env.dt))
    rows: dict[str, list] = {leg: [] for leg in spec.LEGS}
    jac = np.zeros((3, model.nv))
    obs = env.get_observations()
    for k in range(steps):
        obs, *_ = env.step(torch.from_numpy(policy(obs["policy"].numpy())))
        if k < steps - keep:
            continue
        down = np.asarray(env._last_rec)[:, -1][:, env.sim.foot_found] > 0  # (robots, 4)
        for r in range(cfg.trials):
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
    return policy, {leg: np.array(rows[leg]).reshape(-1, len(TERMS)) for leg in spec.LEGS}


def measure(cfg: StanceConfig) -> dict:
    """Per leg: its stance samples' count and mean terms (m/s); the window's mean CoM speed over
    every stance sample; the identity's largest error over all of them."""
    import numpy as np

    policy, samples = stance_samples(cfg)
    legs = {}
    for leg, a in samples.items():
        legs[leg] = {"samples": len(a), **{t: float(a[:, i].mean()) if len(a) else None
                                         for i, t in enumerate(TERMS)}}  # fmt: skip
    every = np.concatenate(list(samples.values()))
    com, rebuilt = every[:, 0], every[:, 1] + every[:, 2] - every[:, 3] + every[:, 4]
    return {
        "robot": policy.robot,
        "com_speed": float(com.mean()) if len(every) else None,
        "identity_residual": float(np.abs(com - rebuilt).max()) if len(every) else 0.0,
        "legs": legs,
        "config": asdict(cfg),
    }


def cmd_stance(args: argparse.Namespace) -> int:
    from scheetah.analyse import measured, write_json

    cfg, result = measured(StanceConfig, measure, args, policy=args.policy)
    print(f"{cfg.policy} at {cfg.vx:g} m/s, {cfg.trials} robots, last {cfg.window_s:g} s; "
          "means over stance samples (m/s)")  # fmt: skip
    for leg, row in result["legs"].items():
        if not row["samples"]:
            print(f"  {leg}: never down")
            continue
        print(f"  {leg}: n {row['samples']:3d}  CoM {row['com']:.2f} = legs {row['legs']:+.2f} + spine "
              f"{row['spine']:+.2f} - trunk {row['trunk']:+.2f} + slip {row['slip']:+.2f}")  # fmt: skip
    if result["com_speed"] is not None:
        print(f"  CoM {result['com_speed']:.2f} m/s over all stance samples; the identity holds "
              f"to {result['identity_residual']:.1e} m/s")  # fmt: skip
    write_json(result, args.json)
    return 0


def add_parser(asub, parser_class) -> None:
    """``scheetah analyse stance``."""
    from scheetah.analyse import add_analysis

    add_analysis(
        asub, "stance", StanceConfig, cmd_stance,
        help="who carries a gallop's centre of mass over a planted foot: leg joints, spine, trunk",
        description="Drives a gallop policy at a forward command (the eval speed ramp, no "
        "randomisation) and, at every control step of the window where a foot is down, splits that "
        "foot's forward velocity J q̇ by joint: CoM = legs + spine - trunk + slip, where legs and spine "
        "are how fast those joints sweep the foot backward, trunk the free joint's part less the CoM's "
        "speed, slip the foot's own speed. Prints each leg's means over its stance samples.",
    )  # fmt: skip
