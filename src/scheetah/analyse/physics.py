"""``scheetah analyse physics``: what the joints' armature and the physics step do to a policy's gait.

The armature (reflected rotor inertia) is torque a motor spends on its own rotor: a joint
accelerating at q̈ needs armature·q̈ of it before any reaches the leg. This drives a policy at a
forward command on its own physics and on the same robot with each armature given (and a physics
step, if one is given), and reports for each: the mean forward speed of the robots that stayed up
over the second half of the run (as ``eval track``), falls, robots whose simulation diverged, and
per leg joint the 90th percentile of |q̈| (from the joint-velocity sensors of every physics step)
with the torque that armature would take at it, as a share of the motor's stall torque.

    scheetah analyse physics policies/gallop-spine --vx 8
    scheetah analyse physics policies/gallop-spine --vx 3 --friction 0.2 --physics-dt 0.005
"""

from __future__ import annotations

import copy
from dataclasses import asdict, dataclass, field
from pathlib import Path

from scheetah import checks as C

LEG_GROUPS = ("hip", "thigh", "calf")


def armatures(text: str) -> tuple[float, ...]:
    """``0,0.002,0.01`` as numbers (``PhysicsConfig`` has checked the text)."""
    return tuple(float(x) for x in text.split(",") if x.strip())


@dataclass(frozen=True)
class PhysicsConfig(C.Checked):
    """What ``scheetah analyse physics`` measures."""

    RULES = {
        "vx": C.between(-12, 12),
        "armature": C.listed(float, C.between(0, 1)),
        "physics_dt": C.between(0, 0.02),
        "trials": C.between(1, 1024),
        "seconds": C.between(0, 600, open_low=True),
        "accel": C.positive,
        "friction": C.between(0, 5, open_low=True),
    }

    policy: str = field(default="", metadata={"positional": True, "required": True})
    """A policy folder (policies/gallop-spine) or a run directory."""
    vx: float = 8.0
    """Forward command, m/s."""
    armature: str = "0,0.002,0.005,0.01"
    """Armatures to run the policy's robot with, kg·m², comma-separated."""
    physics_dt: float = 0.0
    """Physics step for those runs, s (the control step stays the policy's); 0: the policy's own."""
    trials: int = 8
    """Robots driven together in each run, each its own trial."""
    seconds: float = 10.0
    """Length of each run; its second half is measured."""
    accel: float = 2.0
    """Ramp of the forward command, m/s²."""
    friction: float = 1.0
    """Foot-floor friction coefficient of the floor."""
    seed: int = 0
    """Seed of the observation noise."""


def _physics(policy, cfg: PhysicsConfig, armature: float | None) -> dict:
    """The policy's physics with ``armature`` (None: its own) and ``cfg.physics_dt`` (0: its own)."""
    physics = dict(policy.physics)
    if armature is not None:
        physics["armature"] = armature
    if cfg.physics_dt:
        control = physics["physics_dt"] * physics["decimation"]
        decimation = round(control / cfg.physics_dt)
        if decimation < 1 or abs(decimation * cfg.physics_dt - control) > 1e-9:
            raise C.ConfigError("--physics-dt", cfg.physics_dt, f"must divide the control step {control:g} s")
        physics.update(physics_dt=cfg.physics_dt, decimation=decimation)
    return physics


def _run(policy, cfg: PhysicsConfig, physics: dict) -> dict:
    """One run on ``physics``: speed, falls, divergences and the leg joints' accelerations."""
    import numpy as np
    import torch

    from scheetah.eval.rollout import eval_env
    from scheetah.robot import spec

    driven = copy.copy(policy)
    driven.physics = physics
    env = eval_env(driven, cfg.trials, cfg.seconds, cfg.vx, 0.0, 0.0, cfg.accel, seed=cfg.seed,
                   friction=cfg.friction)  # fmt: skip
    model = env.sim.model
    legs = [n for n in env.joint_names if n not in spec.SPINE_JOINTS]
    adr = np.array([int(model.sensor(f"{n}_vel").adr[0]) for n in legs])
    steps = round(cfg.seconds / env.dt)
    vx, qd = np.zeros((steps, cfg.trials)), []
    fell, diverged = np.zeros(cfg.trials, bool), np.zeros(cfg.trials, bool)
    obs = env.get_observations()
    for k in range(steps):
        obs, _, done, extras = env.step(torch.from_numpy(driven(obs["policy"].numpy())))
        fell |= (done & ~extras["time_outs"]).numpy()
        diverged |= (done & extras["time_outs"]).numpy()
        vx[k] = env.state.lin_vel_b[:, 0].numpy()
        if k >= steps // 2:
            qd.append(np.asarray(env._last_rec)[:, :, adr].transpose(1, 0, 2))  # (substeps, n, legs)
    up = ~fell & ~diverged  # a reset robot's speed and accelerations are no measurement
    result = {"physics": physics, "falls": int(fell.sum()), "diverged": int(diverged.sum()),
              "mean_vx": float(vx[steps // 2 :, up].mean()) if up.any() else None, "joints": {}}  # fmt: skip
    if up.any():
        qacc = np.abs(np.diff(np.concatenate(qd)[:, up], axis=0)) / physics["physics_dt"]
        for group in LEG_GROUPS:
            cols = [i for i, n in enumerate(legs) if n.endswith(group)]
            p90 = float(np.percentile(qacc[..., cols], 90))
            share = (physics["armature"] or 0.0) * p90 / spec.LEG_MOTOR.stall_torque
            result["joints"][group] = {"qacc_p90": p90, "armature_torque_share": share}
    return result


def measure(cfg: PhysicsConfig) -> dict:
    """The policy on its own physics, then with each armature of ``cfg.armature``."""
    from scheetah.policy import Policy

    policy = Policy(Path(cfg.policy))
    variants = [_physics(policy, cfg, a) for a in armatures(cfg.armature)]  # refused before any run
    variants = [p for i, p in enumerate(variants) if p != policy.physics and p not in variants[:i]]
    own = _run(policy, cfg, dict(policy.physics))
    runs = [_run(policy, cfg, physics) for physics in variants]
    return {"policy": cfg.policy, "robot": policy.robot, "own": own, "runs": runs, "config": asdict(cfg)}


def _line(label: str, run: dict) -> str:
    p = run["physics"]
    speed = "all fell" if run["mean_vx"] is None else f"{run['mean_vx']:.2f} m/s"
    head = (f"{label:5s} armature {p['armature'] or 0:<6g} step {1000 * p['physics_dt']:g} ms: {speed}, "
            f"{run['falls']} fell, {run['diverged']} diverged")  # fmt: skip
    joints = "; ".join(
        f"{g} |q̈| p90 {j['qacc_p90']:.0f} rad/s² ({100 * j['armature_torque_share']:.0f} % of stall)"
        for g, j in run["joints"].items()
    )
    return f"{head}  {joints}" if joints else head


def cmd_physics(args) -> int:
    from scheetah.analyse import measured, write_json

    _, result = measured(PhysicsConfig, measure, args)
    print(f"{result['policy']} at {result['config']['vx']:g} m/s, friction {result['config']['friction']:g}")
    print(_line("own", result["own"]))
    for run in result["runs"]:
        print(_line("", run))
    write_json(result, args.json)
    return 0


def add_parser(asub, parser_class) -> None:
    """``scheetah analyse physics``."""
    from scheetah.analyse import add_analysis

    add_analysis(
        asub, "physics", PhysicsConfig, cmd_physics,
        help="what the joints' armature and the physics step do to a policy's gait",
        description="Drives a policy at a forward command on its own physics, then on its robot with "
        "each --armature (and --physics-dt, if given), and prints each run's speed over its second half, "
        "falls, diverged simulations, and each leg joint's 90th-percentile acceleration with the share "
        "of the motor's stall torque that the armature would take at it.",
    )  # fmt: skip
