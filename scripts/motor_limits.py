"""Which motor limit holds a gallop back: the same policy with one motor limit raised at a time.

Drives a policy as ``eval speed`` does (4 robots, its ramp, no randomisation) at a forward command
with the robot's motors as specified and then with, one at a time, the spine motors' stall torque,
the leg motors' no-load speed and the leg motors' stall torque raised, and prints the speed and
stride frequency over the last 3 s. A limit whose raising speeds the robot up is one the policy
runs into; one whose raising changes nothing is not what holds it. With ``--power`` it also prints,
per joint group, the speed, the torque, the time spent on the torque-speed line (torque at 95 % of
what the line allows at that speed, pushing the way the joint moves) and the positive and negative
mechanical power. With ``--mode`` it prints the frequency of the free-floating robot's pitch-spine
mode (no gravity, every motor holding its joint at the default pose, the pitch joint let go from 0.15 rad).

    .venv/bin/python scripts/motor_limits.py policies/gallop-spine --vx 8 --power --mode

Two gallop pairs at an 8 m/s command (speed m/s, stride Hz): A, stage 7's 200 of
``policies/gallop-spine/README.md`` and the rigid's stage 2 (3,054; git history); B, the pair after
the noise floor of 0.2 (spine stage 9's 300, rigid stage 4's 300, commit bb25aa7):

    limit raised               A: spine     rigid        | B: spine         rigid
    none                       6.28, 6.27   6.65, 8.29   |                  7.04, 7.02   7.45, 8.33
    spine torque 50 -> 75 N·m  6.44, 6.43   -            |                  7.31, 7.14   -
    leg speed 21 -> 25 rad/s   6.60, 6.49   7.24, 8.31   |                  7.36, 7.14   7.81, 8.33
    leg torque 33.5 -> 45 N·m  6.21, 6.18   7.40, 8.42   |                  7.42, 7.10   7.95, 8.36

The rigid twin runs into both leg limits (its legs are the whole engine); the spine gallop does not
use stronger legs at all, gains a little from a stronger spine (whose pitch joint is on its
torque-speed line 29 % of the time, delivering 93 W of the 347 W of positive power) and strides at
6.3-6.5 Hz, just above the free-floating pitch joint's damped ringing, 5.45 Hz by ``--mode``'s
zero crossings with the release's spine gains (Kp 150, Kd 3; the undamped estimate from the
joint's effective inertia: 7.2 Hz); the rigid strides at 8.3 Hz. A transplant of the rigid's
8.3 Hz gait onto the spine robot fell to 6.2 Hz as soon as the spine was let go. Pair B (a noise
floor of 0.2 for 300 iterations) changed that: its spine gallop gains from all three limits, like
the rigid, its pitch joint giving +125 / -16 W where pair A's gave +93 / -38.
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import mujoco
import numpy as np

from scheetah.eval.motors import available_torque
from scheetah.robot import build, spec


def _set_motors(spine_torque: float, leg_speed: float, leg_torque: float) -> None:
    # The model is built from spec's motors on first use and cached: swap them and drop the cache.
    spec.SPINE_MOTOR = dataclasses.replace(BASE_SPINE, stall_torque=spine_torque)
    spec.LEG_MOTOR = dataclasses.replace(BASE_LEG, no_load_speed=leg_speed, stall_torque=leg_torque)
    build._model_xml.cache_clear()


BASE_SPINE, BASE_LEG = spec.SPINE_MOTOR, spec.LEG_MOTOR


def pitch_mode_hz(armature: float = 0.0, dt: float = 0.0025) -> float:
    """Frequency of the free-floating spine robot's pitch-spine oscillation, from its zero crossings."""
    m = build.load_model("spine")
    m.opt.timestep, m.opt.gravity[:] = dt, (0.0, 0.0, 0.0)
    m.dof_armature[6:] = armature
    d = mujoco.MjData(m)
    if m.nkey:  # the default standing pose: the legs' posture sets the halves' inertia
        mujoco.mj_resetDataKeyframe(m, d, 0)
    for i in range(m.nu):
        d.ctrl[i] = d.qpos[m.jnt_qposadr[m.actuator_trnid[i, 0]]]
    qa = m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "pitch_spine")]
    d.ctrl[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, "pitch_spine")] = 0.0
    d.qpos[qa] = 0.15
    theta = []
    for _ in range(int(2.0 / dt)):
        mujoco.mj_step(m, d)
        theta.append(d.qpos[qa])
    # The mode is heavily damped: past the first few half-periods the swing is numerical noise.
    crossings = np.flatnonzero(np.diff(np.sign(theta)) != 0)[:4]
    if len(crossings) < 3:
        return float("nan")
    return 1.0 / (2.0 * dt * float(np.mean(np.diff(crossings))))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("policy", type=Path, help="a policy folder (policies/gallop-spine)")
    ap.add_argument("--vx", type=float, default=8.0, help="forward command, m/s")
    ap.add_argument("--spine-torque", type=float, default=75.0, help="raised spine stall torque, N·m")
    ap.add_argument("--leg-speed", type=float, default=25.0, help="raised leg no-load speed, rad/s")
    ap.add_argument("--leg-torque", type=float, default=45.0, help="raised leg stall torque, N·m")
    ap.add_argument("--power", action="store_true", help="power per joint group, motors as specified")
    ap.add_argument("--mode", action="store_true", help="print the free-floating pitch-spine mode")
    args = ap.parse_args()

    from scheetah.eval import gait
    from scheetah.eval.rollout import eval_env, run
    from scheetah.policy import Policy

    policy = Policy(args.policy)
    cases = [("none", BASE_SPINE.stall_torque, BASE_LEG.no_load_speed, BASE_LEG.stall_torque)]
    if policy.robot == "spine":
        cases.append((f"spine torque -> {args.spine_torque:g} N·m", args.spine_torque, *cases[0][2:]))
    cases.append((f"leg speed -> {args.leg_speed:g} rad/s", cases[0][1], args.leg_speed, cases[0][3]))
    cases.append((f"leg torque -> {args.leg_torque:g} N·m", *cases[0][1:3], args.leg_torque))
    seconds = args.vx / 2.0 + 5.0
    for label, spine_torque, leg_speed, leg_torque in cases:
        _set_motors(spine_torque, leg_speed, leg_torque)
        env = eval_env(policy, 4, seconds, args.vx, 0.0, 0.0, 2.0)
        trace = run(policy, env, seconds)
        keep = int(round(3.0 / env.dt))
        sub = trace.contact.shape[0] // len(trace.t)
        last = trace.contact[-keep * sub :]
        hz = [gait.analyse(last[:, i], trace.physics_dt).get("stride_hz", np.nan) for i in range(4)]
        v = trace.vx[-keep:].mean()
        print(f"{args.policy} at {args.vx:g} m/s, limit raised {label:26s}: {v:.2f} m/s, "
              f"{np.nanmean(hz):.2f} Hz, {int(trace.fell.sum())} fell")  # fmt: skip
        if args.power and label == "none":
            _power(env.joint_names, trace.joint_vel[-keep:], trace.joint_torque[-keep:])
    _set_motors(BASE_SPINE.stall_torque, BASE_LEG.no_load_speed, BASE_LEG.stall_torque)
    if args.mode:
        print(f"free-floating pitch-spine mode (armature 0, 2.5 ms): {pitch_mode_hz():.2f} Hz")


def _power(names: list[str], qd: np.ndarray, tau: np.ndarray) -> None:
    groups: dict[str, list[int]] = {}
    for i, name in enumerate(names):
        groups.setdefault(name if name in spec.SPINE_JOINTS else spec.joint_kind(name), []).append(i)
    for group, idx in groups.items():
        motor = BASE_SPINE if group in spec.SPINE_JOINTS else BASE_LEG
        w, t = qd[..., idx], tau[..., idx]
        # driving samples only: braking, the line allows the stall torque at any speed
        on_line = (np.abs(t) >= 0.95 * available_torque(t, w, motor)) & (np.sign(t) == np.sign(w))
        p = t * w
        pos, neg = np.clip(p, 0, None).sum(-1).mean(), np.clip(p, None, 0).sum(-1).mean()
        speed, p95, torque = np.abs(w).mean(), np.percentile(np.abs(w), 95), np.abs(t).mean()
        print(f"  {group:12s} |qd| mean {speed:5.1f} p95 {p95:5.1f} rad/s, |tau| mean {torque:5.1f} N·m, "
              f"on the line {100 * on_line.mean():4.1f} %, power +{pos:.0f} / {neg:.0f} W")  # fmt: skip


if __name__ == "__main__":
    main()
