"""Which motor limit holds a gallop back: the same policy with one motor limit raised at a time.

Drives a policy as ``eval speed`` does (its ramp, no randomisation) at a forward command with the
robot's motors as specified and then with, one at a time, the spine motors' stall torque, the leg
motors' no-load speed and the leg motors' stall torque raised, and reports the speed and stride
frequency over the end of the hold. A limit whose raising speeds the robot up is one the policy
runs into; one whose raising changes nothing is not what holds it. With ``power`` it also reports,
per joint group, the speed, the torque, the time spent on the torque-speed line (torque at 95 % of
what the line allows at that speed, pushing the way the joint moves) and the positive and negative
mechanical power. With ``mode`` it reports the frequency of the free-floating spine robot's
pitch-spine mode (no gravity, every motor holding its joint at the default pose, the pitch joint
let go from 0.15 rad, the policy's armature and physics step) and the undamped estimate
sqrt(Kp / I) / 2π from the pitch joint's effective inertia I with the trunk free and every other
joint held.

    scheetah analyse motors policies/gallop-spine --vx 8 --power --mode
    scheetah analyse motors policies/gallop-rigid --vx 9

The gallop pair in ``policies/`` (iteration 200 of the spine's 13th stage and of the rigid's 7th),
4 robots, ``--vx 8`` and ``--vx 9`` on each folder (speed m/s, stride Hz):

    limit raised               8 m/s: spine   rigid        | 9 m/s: spine   rigid
    none                       7.87, 7.14     7.89, 8.33   |        8.10, 7.13   8.00, 8.33
    spine torque 50 -> 75 N·m  8.02, 7.11     -            |        8.42, 7.14   -
    leg speed 21 -> 25 rad/s   7.93, 7.26     8.00, 8.33   |        8.21, 7.14   8.46, 8.33
    leg torque 33.5 -> 45 N·m  8.11, 7.34     8.04, 8.33   |        8.22, 7.31   8.72, 8.33

At the 9 m/s command the rigid runs into both leg limits (+0.46 and +0.72 m/s), the spine robot
mostly into its spine's (+0.32 m/s; faster or stronger legs +0.11 and +0.12). At 8 m/s
(``--power``) the spine's pitch joint is on its torque-speed line 49 % of the time and delivers
124 W of the 601 W of positive joint power (returning 28 W); its thighs are on theirs 28 % of the
time, the rigid's thighs and calves 35 %. ``--mode``: the free-floating pitch joint, at the
shipped policies' armature 0 and 2.5 ms step with the release's spine gains (Kp 150, Kd 3), rings
at 5.45 Hz by its zero crossings; its effective inertia is 0.064 kg·m², so its undamped estimate
is 7.7 Hz and its damping ratio 0.48 (7.2 Hz with 0.01 kg·m² of armature added).

Two other gallop pairs, stages of the shipped pair's lineage, at an 8 m/s command, 4 robots,
measured the same way (their policy folders are in git history): A, spine stage 7's 200 of
``policies/gallop-spine/README.md`` and the rigid's stage 2 (3,054); B, the pair trained on with
every action's noise floored at 0.2 (spine stage 9's 300, rigid stage 4's 300, commit bb25aa7):

    limit raised               A: spine     rigid        | B: spine     rigid
    none                       6.28, 6.27   6.65, 8.29   |    7.04, 7.02   7.45, 8.33
    spine torque 50 -> 75 N·m  6.44, 6.43   -            |    7.31, 7.14   -
    leg speed 21 -> 25 rad/s   6.60, 6.49   7.24, 8.31   |    7.36, 7.14   7.81, 8.33
    leg torque 33.5 -> 45 N·m  6.21, 6.18   7.40, 8.42   |    7.42, 7.10   7.95, 8.36

Pair A's rigid twin runs into both leg limits (its legs are the whole engine); its spine gallop does
not use stronger legs at all, gains a little from a stronger spine (whose pitch joint is on its
torque-speed line 29 % of the time, delivering 93 W of the 347 W of positive power) and strides at
6.3-6.5 Hz, just above the pitch joint's 5.45 Hz ringing; the rigid strides at 8.3 Hz. A
transplant of the rigid's 8.3 Hz gait onto the spine robot fell to 6.2 Hz as soon as the spine was
let go. Pair B changed that: its spine gallop gains from all three limits, like the rigid, its
pitch joint giving +125 / -16 W where pair A's gave +93 / -38.
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
from collections.abc import Iterator
from dataclasses import asdict, dataclass, field
from pathlib import Path

from scheetah import checks as C

ON_LINE = 0.95
"""A sample is on the torque-speed line when its torque is at least this share of what the line
allows at its speed."""


@dataclass(frozen=True)
class MotorsConfig(C.Checked):
    """What ``scheetah analyse motors`` measures."""

    RULES = {
        "vx": C.between(-12, 12),
        "trials": C.between(1, 1024),
        "accel": C.positive,
        "hold_s": C.between(0, 600, open_low=True),
        "window_s": C.all_of(C.positive, C.than_field("<=", "hold_s")),
        "spine_torque": C.between(0, 1000, open_low=True),
        "leg_speed": C.between(0, 1000, open_low=True),
        "leg_torque": C.between(0, 1000, open_low=True),
    }

    policy: str = field(default="", metadata={"positional": True, "required": True})
    """A policy folder (policies/gallop-spine) or a run directory."""
    vx: float = 8.0
    """Forward command, m/s."""
    trials: int = 4
    """Robots driven together, each its own trial."""
    accel: float = 2.0
    """Ramp of the forward command, m/s²."""
    hold_s: float = 5.0
    """How long the command is held after the ramp, s."""
    window_s: float = 3.0
    """The measured window: the end of the hold, s."""
    spine_torque: float = 75.0
    """Raised stall torque of the spine motors, N·m (spine robot only)."""
    leg_speed: float = 25.0
    """Raised no-load speed of the leg motors, rad/s."""
    leg_torque: float = 45.0
    """Raised stall torque of the leg motors, N·m."""
    power: bool = False
    """Also the speed, torque, time on the torque-speed line and power of each joint group, motors
    as specified."""
    mode: bool = False
    """Also the free-floating spine robot's pitch-spine mode, at the policy's armature and physics step."""


def _forget_models() -> None:
    # Models, bump scenes and the joint -> motor table are built from spec's motors on first use
    # and cached: without this a swap would not reach the next env, nor its undoing the one after.
    from scheetah.eval import motors
    from scheetah.robot import build
    from scheetah.sim import terrain

    build._model_xml.cache_clear()
    terrain.scene_with_bumps.cache_clear()
    motors._motors.cache_clear()


@contextlib.contextmanager
def motor_limits(
    spine_torque: float | None = None, leg_speed: float | None = None, leg_torque: float | None = None
) -> Iterator[None]:
    """Every model built inside has the spine motors' stall torque and the leg motors' no-load speed
    and stall torque given (None: as specified); the specified motors are back on leaving,
    whatever happens inside."""
    from scheetah.robot import spec

    spine, leg = spec.SPINE_MOTOR, spec.LEG_MOTOR
    spec.SPINE_MOTOR = dataclasses.replace(spine, stall_torque=_given(spine_torque, spine.stall_torque))
    spec.LEG_MOTOR = dataclasses.replace(
        leg,
        no_load_speed=_given(leg_speed, leg.no_load_speed),
        stall_torque=_given(leg_torque, leg.stall_torque),
    )
    _forget_models()
    try:
        yield
    finally:
        spec.SPINE_MOTOR, spec.LEG_MOTOR = spine, leg
        _forget_models()


def _given(value: float | None, default: float) -> float:
    return default if value is None else value


def _cases(cfg: MotorsConfig, robot: str) -> list[tuple[str, dict[str, float]]]:
    """Each case's label and the limit it raises (the spine's only on a robot that has one)."""
    from scheetah.robot import spec

    cases = [("none", {})]
    if robot == "spine":
        label = f"spine torque {spec.SPINE_MOTOR.stall_torque:g} -> {cfg.spine_torque:g} N·m"
        cases.append((label, {"spine_torque": cfg.spine_torque}))
    leg = spec.LEG_MOTOR
    cases.append(
        (f"leg speed {leg.no_load_speed:g} -> {cfg.leg_speed:g} rad/s", {"leg_speed": cfg.leg_speed})
    )
    cases.append(
        (f"leg torque {leg.stall_torque:g} -> {cfg.leg_torque:g} N·m", {"leg_torque": cfg.leg_torque})
    )
    return cases


def _number(x: float) -> float | None:
    """A float for JSON: None where it is not a number (no stride found)."""
    return None if x is None or not math.isfinite(x) else float(x)


def _drive(policy, cfg: MotorsConfig) -> tuple[dict, tuple]:
    """One case under the motors in force: its speed, stride, falls and peak torques (over the whole
    run, the ramp too), and the window's joint names, speeds and torques."""
    import numpy as np

    from scheetah.eval import gait
    from scheetah.eval.rollout import eval_env, run
    from scheetah.robot import spec

    seconds = abs(cfg.vx) / cfg.accel + cfg.hold_s
    env = eval_env(policy, cfg.trials, seconds, cfg.vx, 0.0, 0.0, cfg.accel)
    trace = run(policy, env, seconds)
    keep = int(round(cfg.window_s / env.dt))
    sub = trace.contact.shape[0] // len(trace.t)
    last = trace.contact[-keep * sub :]
    hz = [gait.analyse(last[:, i], trace.physics_dt).get("stride_hz", np.nan) for i in range(cfg.trials)]
    tau = np.abs(trace.joint_torque)
    spine = np.array([n in spec.SPINE_JOINTS for n in env.joint_names])
    peak = {"legs": float(tau[..., ~spine].max())}
    if spine.any():
        peak["spine"] = float(tau[..., spine].max())
    found = [h for h in hz if math.isfinite(h)]
    return {
        "speed": float(trace.vx[-keep:].mean()),
        "stride_hz": _number(float(np.mean(found)) if found else math.nan),
        "fell": int(trace.fell.sum()),
        "peak_torque": peak,
    }, (env.joint_names, trace.joint_vel[-keep:], trace.joint_torque[-keep:])


def power(names: list[str], qd, tau) -> dict[str, dict[str, float]]:
    """Per joint group (each spine joint on its own, the legs' hips, thighs and calves) of
    ``(..., joints)`` joint speeds and torques, motors as specified: mean and 95th percentile of
    the speed (rad/s), mean torque (N·m), the share of samples on the torque-speed line, and the
    positive and negative mechanical power summed over the group (W, per robot)."""
    import numpy as np

    from scheetah.eval.motors import available_torque
    from scheetah.robot import spec

    groups: dict[str, list[int]] = {}
    for i, name in enumerate(names):
        groups.setdefault(name if name in spec.SPINE_JOINTS else spec.joint_kind(name), []).append(i)
    out = {}
    for group, idx in groups.items():
        motor = spec.SPINE_MOTOR if group in spec.SPINE_JOINTS else spec.LEG_MOTOR
        w, t = qd[..., idx], tau[..., idx]
        # driving samples only: braking, the line allows the stall torque at any speed
        on_line = (np.abs(t) >= ON_LINE * available_torque(t, w, motor)) & (np.sign(t) == np.sign(w))
        p = t * w
        out[group] = {
            "speed_mean": float(np.abs(w).mean()),
            "speed_p95": float(np.percentile(np.abs(w), 95)),
            "torque_mean": float(np.abs(t).mean()),
            "on_line": float(on_line.mean()),
            "power_positive": float(np.clip(p, 0, None).sum(-1).mean()),
            "power_negative": float(np.clip(p, None, 0).sum(-1).mean()),
        }
    return out


def pitch_mode(armature: float | None = 0.0, dt: float = 0.0025, seconds: float = 2.0) -> dict[str, float]:
    """The free-floating spine robot's pitch-spine oscillation (no gravity, every motor holding the
    default pose, the pitch joint let go from 0.15 rad): its frequency from the zero crossings, and
    the undamped estimate sqrt(Kp / I) / 2π from the pitch joint's effective inertia I with the
    trunk free and every other joint held (the legs' own modes are much faster: on the pitch's
    time scale their motors hold them). ``armature``: every joint's (None: the spec's)."""
    import mujoco
    import numpy as np

    from scheetah.robot import build, spec

    m = build.load_model("spine")
    m.opt.timestep, m.opt.gravity[:] = dt, (0.0, 0.0, 0.0)
    if armature is not None:
        m.dof_armature[6:] = armature
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("home").id)  # the legs' posture sets the halves' inertia
    d.ctrl[:] = [d.qpos[m.jnt_qposadr[m.actuator_trnid[i, 0]]] for i in range(m.nu)]
    joint = m.joint("pitch_spine")
    qa, dof = int(joint.qposadr[0]), int(joint.dofadr[0])
    d.ctrl[m.actuator("pitch_spine").id] = 0.0
    inertia = _effective_inertia(m, d, [*range(6), dof])
    d.qpos[qa] = 0.15
    theta = []
    for _ in range(int(round(seconds / dt))):
        mujoco.mj_step(m, d)
        theta.append(d.qpos[qa])
    # The mode is heavily damped: past the first few half-periods the swing is numerical noise.
    crossings = np.flatnonzero(np.diff(np.sign(theta)) != 0)[:4]
    hz = 1.0 / (2.0 * dt * float(np.mean(np.diff(crossings)))) if len(crossings) >= 3 else math.nan
    kp, kd = spec.SPINE_MOTOR.kp, spec.SPINE_MOTOR.kd
    return {
        "hz": _number(hz),
        "undamped_hz": math.sqrt(kp / inertia) / (2.0 * math.pi),
        "effective_inertia": inertia,
        "damping_ratio": kd / (2.0 * math.sqrt(kp * inertia)),
    }


def _effective_inertia(m, d, dofs: list[int]) -> float:
    """The last of ``dofs``' inertia with those degrees of freedom free and every other one held:
    one over its diagonal entry of the inverse of their block of the mass matrix."""
    import mujoco
    import numpy as np

    mujoco.mj_forward(m, d)
    full = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, full)
    return float(1.0 / np.linalg.inv(full[np.ix_(dofs, dofs)])[-1, -1])


def measure(cfg: MotorsConfig) -> dict:
    """Each case's speed, stride frequency, falls and peak torques; with ``power`` the joint groups'
    load with the motors as specified, with ``mode`` the pitch-spine mode."""
    from scheetah.policy import Policy
    from scheetah.robot import spec

    policy = Policy(Path(cfg.policy))
    result: dict = {"policy": cfg.policy, "robot": policy.robot, "vx": cfg.vx, "cases": []}
    for label, raised in _cases(cfg, policy.robot):
        with motor_limits(**raised):
            row, window = _drive(policy, cfg)
            limits = {
                "spine_torque": spec.SPINE_MOTOR.stall_torque,
                "leg_speed": spec.LEG_MOTOR.no_load_speed,
                "leg_torque": spec.LEG_MOTOR.stall_torque,
            }
        result["cases"].append({"raised": label, "limits": limits, **row})
        if cfg.power and not raised:
            result["power"] = power(*window)
    if cfg.mode:
        result["pitch_mode"] = pitch_mode(policy.physics["armature"], policy.physics["physics_dt"])
    result["config"] = asdict(cfg)
    return result


def _lines(result: dict) -> list[str]:
    cfg = result["config"]
    lines = []
    for case in result["cases"]:
        hz = "no stride" if case["stride_hz"] is None else f"{case['stride_hz']:.2f} Hz"
        lines.append(f"{cfg['policy']} at {cfg['vx']:g} m/s, limit raised {case['raised']:28s}: "
                     f"{case['speed']:.2f} m/s, {hz}, {case['fell']} fell")  # fmt: skip
    for group, g in result.get("power", {}).items():
        lines.append(f"  {group:12s} |qd| mean {g['speed_mean']:5.1f} p95 {g['speed_p95']:5.1f} rad/s, "
                     f"|tau| mean {g['torque_mean']:5.1f} N·m, on the line {100 * g['on_line']:4.1f} %, "
                     f"power +{g['power_positive']:.0f} / {g['power_negative']:.0f} W")  # fmt: skip
    if (mode := result.get("pitch_mode")) is not None:
        hz = "no oscillation" if mode["hz"] is None else f"{mode['hz']:.2f} Hz"
        lines.append(f"free-floating pitch-spine mode: {hz} (undamped estimate {mode['undamped_hz']:.2f} Hz, "
                     f"effective inertia {mode['effective_inertia']:.3f} kg·m², "
                     f"damping ratio {mode['damping_ratio']:.2f})")  # fmt: skip
    return lines


def cmd_motors(args) -> int:
    from scheetah.analyse import measured, write_json

    _, result = measured(MotorsConfig, measure, args)
    print("\n".join(_lines(result)))
    write_json(result, args.json)
    return 0


def add_parser(asub, parser_class) -> None:
    """``scheetah analyse motors``."""
    from scheetah.analyse import add_analysis

    add_analysis(
        asub, "motors", MotorsConfig, cmd_motors,
        help="which motor limit holds a policy back: its speed with one motor limit raised at a time",
        description="Drives a policy at a forward command as eval speed does with the motors as "
        "specified, then with the spine motors' stall torque, the leg motors' no-load speed and the leg "
        "motors' stall torque raised one at a time, and prints the speed and stride frequency at the end "
        "of the hold. A limit whose raising speeds the robot up is one the policy runs into. --power adds "
        "each joint group's load, --mode the free-floating pitch-spine mode.",
    )  # fmt: skip
