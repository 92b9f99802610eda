"""What holds a steady turn back: grip, load or balance, from the ground forces and the centre of mass.

Drives robots of a policy at a fixed command (v_x, ω_z) as ``eval turn`` does (its ramp, no
randomisation, the model's floor) and, over the last ``window_s`` of the hold, reads two things of
the same rollout:

- **Ground forces** (grip): the horizontal force of the floor toward the turn's centre per
  kilogram of robot, its mean over every physics step from the centre of mass's momentum change
  over each control step (by Newton: gravity, the only other outside force, is vertical), and the
  centre of mass's height. Then each control step's contacts recomputed in MuJoCo (``mj_forward``
  on the robot's state and motor targets, ``mj_contactForce``) and per foot: the share of time in
  stance (a normal load over ``stance_n``), the mean normal load in stance, the median friction use
  |F_t| / (μ F_n), the share of stance samples at the friction cone (use over 0.95) and the median
  slip speed. A grip-limited turn has its feet at the cone; a tipping-limited one has its inner
  feet unloaded with friction to spare. The recomputed contacts sample one instant of each control
  step, where the gait's contacts lock to the control rate: their mean upward force runs 1-6 %
  off m·g in a turn, and their push toward the centre 10-15 % over the momentum's (both
  are printed); standing still they carry m·g.
- **Balance**: the whole-body centre of mass (not the front trunk, whose velocity the command
  uses) from the states alone: its speed and inward acceleration (finite differences, ``smooth_s``
  averages), its height h, how far outside it the outermost stance foot is (d), the static tipping
  limit g·d/h that gives, the feet on the floor and the front trunk's tilt. The averages take out
  the sway within each stride, so this speed and acceleration are the centre of mass's mean path's
  (each about its speed times the yaw rate, as the ground-force part's are for the instantaneous
  path). Robots that fall in the window are left out of this part.

Right turns (ω_z < 0) are measured toward their own centre, so inward numbers stay positive.

``scheetah analyse turn policies/turn-spine --vx 1 --wz 5`` and ``policies/turn-rigid`` (4 robots,
the last 3 s):

    |                                         | turn-spine        | turn-rigid        |
    | yaw rate; front trunk forward           | 5.63 rad/s; 0.62  | 5.03 rad/s; 0.46  |
    | centre of mass speed (instantaneous)    | 0.69 m/s          | 0.81 m/s          |
    | ground force toward the centre, per kg  | 3.90 m/s²         | 4.11 m/s²         |
    | the same, contacts at control instants  | 4.41 (up 9.92)    | 4.51 (up 10.39)   |
    | stance FL / FR / RL / RR                | .19 .53 .18 .26   | .20 .47 .22 .20   |
    | load in stance, N                       | 90 195 166 168    | 172 170 229 208   |
    | median friction use                     | .19 .45 .71 .59   | .39 .48 .67 .47   |
    | at the cone                             | .02 .01 .04 .00   | .02 .00 .02 .01   |
    | mean path: speed, inward acceleration   | 0.48 m/s, 2.66    | 0.60 m/s, 3.06    |
    | h, d, static tipping limit g·d/h        | 0.355, 0.169, 4.66| 0.362, 0.146, 3.95|
    | feet on the floor, trunk tilt           | 1.09, 5.0°        | 1.05, 8.4°        |

Neither turn is grip-limited: the feet use a median 19-71 % of their friction and reach the cone
in 0-4 % of stance samples, while the outer front foot (FR) carries the most load in the spine's
turn and the inner front foot (FL) is down a fifth of the time.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING

from scheetah import checks as C

if TYPE_CHECKING:
    import argparse

    import mujoco
    import numpy as np

G = 9.81
"""m/s²."""


def _under_half_window(value: float, cfg: TurnAnalysisConfig) -> str | None:
    return None if 2 * value < cfg.window_s else f"must be under half of window_s ({cfg.window_s})"


@dataclass(frozen=True)
class TurnAnalysisConfig(C.Checked):
    """What ``scheetah analyse turn`` measures."""

    RULES = {
        "policy": C.that(bool, "must name a policy folder"),
        "vx": C.between(-5, 5),
        "wz": C.between(-15, 15),
        "robots": C.between(1, 256),
        "accel": C.above(0),
        "hold_s": C.between(0.1, 600),
        "window_s": C.all_of(C.above(0), C.than_field("<=", "hold_s")),
        "smooth_s": C.all_of(C.non_negative, _under_half_window),
        "stance_n": C.non_negative,
        "seed": C.non_negative,
    }

    policy: str = field(default="", metadata={"positional": True, "required": True})
    """A policy folder (policy.onnx + policy.json) or a run directory."""
    vx: float = 1.0
    """Forward command, m/s."""
    wz: float = 5.0
    """Yaw-rate command, rad/s (positive: left)."""
    robots: int = 4
    """Robots driven side by side."""
    accel: float = 2.0
    """Ramp of the commands, m/s² and rad/s²."""
    hold_s: float = 6.0
    """Seconds the command is held after its ramp."""
    window_s: float = 3.0
    """The measured window: the end of the hold, s."""
    smooth_s: float = 0.5
    """The balance part averages the centre of mass's velocity and acceleration over this long, s."""
    stance_n: float = 5.0
    """A foot with at least this normal load (N) is in stance, for the ground-force part."""
    seed: int = 0
    """Seed of the env's resets."""


def floor_forces(
    model: mujoco.MjModel, data: mujoco.MjData, feet: list[int]
) -> tuple[np.ndarray, np.ndarray]:
    """The floor's force on each foot geom of ``feet`` (world frame, N) with that contact's μ and its
    geom's slip speed (m/s), ``(4, 5)``: fx fy fz μ slip; and its force on every other geom, ``(3,)``."""
    import mujoco
    import numpy as np

    out, other = np.zeros((len(feet), 5)), np.zeros(3)
    f6, v6 = np.zeros(6), np.zeros(6)
    for i in range(data.ncon):
        c = data.contact[i]
        if model.geom_bodyid[c.geom1] != 0 and model.geom_bodyid[c.geom2] != 0:
            continue  # not a contact with the floor (body 0, the world)
        geom = c.geom2 if model.geom_bodyid[c.geom1] == 0 else c.geom1
        mujoco.mj_contactForce(model, data, i, f6)
        force = c.frame.reshape(3, 3).T @ f6[:3]  # on geom2, in the world frame
        force = force if c.geom2 == geom else -force
        if geom not in feet:
            other += force
            continue
        f = feet.index(geom)
        mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_GEOM, geom, v6, 0)
        out[f, :3] += force
        out[f, 3], out[f, 4] = c.friction[0], np.linalg.norm(v6[3:5])
    return out, other


def _rollout(cfg: TurnAnalysisConfig):
    """The policy, the model, the control step and the arrays of the window's control steps and the
    one before it, each ``(steps + 1, robots, ...)``."""
    import mujoco
    import numpy as np
    import torch

    from scheetah.eval.rollout import eval_env
    from scheetah.policy import resolve
    from scheetah.robot import spec

    policy = resolve(cfg.policy, "", "turn")
    seconds = max(abs(cfg.vx), abs(cfg.wz)) / cfg.accel + cfg.hold_s
    env = eval_env(policy, cfg.robots, seconds, cfg.vx, 0.0, cfg.wz, cfg.accel, cfg.seed)
    model = env.sim.model
    data = mujoco.MjData(model)
    feet = [model.geom(f"{leg}_foot").id for leg in spec.LEGS]
    sites = [model.site(f"{leg}_foot").id for leg in spec.LEGS]
    steps = int(round(seconds / env.dt))
    first = steps - int(round(cfg.window_s / env.dt)) - 1  # one more: the momentum's change into the window
    keys = "feet other com_vel com foot_xy contact yaw fwd upright fell".split()
    rows: dict[str, list] = {k: [] for k in keys}
    obs = env.get_observations()
    for k in range(steps):
        obs, _, done, extras = env.step(torch.from_numpy(policy(obs["policy"].numpy())))
        if k < first:
            continue
        s = env.state
        rows["fell"].append((done & ~extras["time_outs"]).numpy().copy())
        rows["contact"].append(np.asarray(env._last_rec)[:, -1][:, env.sim.foot_found] > 0)
        rows["yaw"].append(s.ang_vel_b[:, 2].numpy().copy())
        rows["fwd"].append(s.lin_vel_b[:, 0].numpy().copy())
        rows["upright"].append((-s.gravity_b[:, 2]).numpy().copy())
        per_robot: dict[str, list] = {k: [] for k in ("feet", "other", "com_vel", "com", "foot_xy")}
        for r in range(cfg.robots):
            data.qpos[:], data.qvel[:], data.ctrl[:] = env.sim.qpos[r], env.sim.qvel[r], env.sim.ctrl[r]
            mujoco.mj_forward(model, data)
            mujoco.mj_subtreeVel(model, data)
            on_feet, other = floor_forces(model, data, feet)
            per_robot["feet"].append(on_feet)
            per_robot["other"].append(other)
            per_robot["com_vel"].append(data.subtree_linvel[1][:2].copy())
            per_robot["com"].append(data.subtree_com[1].copy())  # body 1: the free base's whole tree
            per_robot["foot_xy"].append(data.site_xpos[sites, :2].copy())
        for key, value in per_robot.items():
            rows[key].append(np.array(value))
    arrays = {k: np.array(v) for k, v in rows.items()}
    return policy, model, env.dt, arrays


def _inward(v: np.ndarray, side: float) -> np.ndarray:
    """Unit vectors toward the turn's centre, square to the horizontal velocities ``v`` (..., 2)."""
    import numpy as np

    left = np.stack([-v[..., 1], v[..., 0]], -1)
    return side * left / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-9)


def grip(cfg: TurnAnalysisConfig, mass: float, dt: float, a: dict) -> dict:
    """The ground-force part (the module docstring), from ``_rollout``'s arrays (their first row is
    the control step before the window)."""
    import numpy as np

    from scheetah.robot import spec

    side = 1.0 if cfg.wz >= 0 else -1.0
    # The floor's mean push over every physics step of a control step is the CoM's momentum change
    # over it (gravity is vertical); a fall resets the robot, so that step's change is left out.
    vel, kept = a["com_vel"], ~a["fell"][1:]
    pushed = (np.diff(vel, axis=0) / dt * _inward(0.5 * (vel[1:] + vel[:-1]), side)).sum(-1)
    w = {k: v[1:] for k, v in a.items()}
    total = w["feet"][..., :3].sum(2) + w["other"]  # (steps, robots, 3), at the control instants
    feet = {}
    for f, leg in enumerate(spec.LEGS):
        x = w["feet"][:, :, f].reshape(-1, 5)
        stance = x[:, 2] > cfg.stance_n
        use = np.linalg.norm(x[stance, :2], axis=1) / (x[stance, 3] * x[stance, 2])
        some = bool(stance.any())
        feet[leg] = {
            "stance": float(stance.mean()),
            "load": float(x[stance, 2].mean()) if some else 0.0,
            "friction_use": float(np.median(use)) if some else 0.0,
            "friction_use_max": float(use.max()) if some else 0.0,
            "at_cone": float(np.mean(use > 0.95)) if some else 0.0,
            "slip": float(np.median(x[stance, 4])) if some else 0.0,
        }
    mu = w["feet"][..., 3][w["feet"][..., 2] > 0]
    return {
        "com_speed": float(np.linalg.norm(w["com_vel"], axis=-1).mean()),
        "inward_force_per_kg": float(pushed[kept].mean()) if kept.any() else None,
        "contacts_inward_per_kg": float((total[..., :2] * _inward(w["com_vel"], side)).sum(-1).mean() / mass),
        "contacts_up_per_kg": float(total[..., 2].mean() / mass),
        "other_floor_force_per_kg": float(np.linalg.norm(w["other"], axis=-1).mean() / mass),
        "com_height": float(w["com"][..., 2].mean()),
        "floor_friction": float(mu.mean()) if len(mu) else None,
        "feet": feet,
    }


def balance(cfg: TurnAnalysisConfig, dt: float, a: dict) -> dict:
    """The balance part (the module docstring), from ``_rollout``'s arrays."""
    import numpy as np

    side = 1.0 if cfg.wz >= 0 else -1.0
    k = max(int(round(cfg.smooth_s / dt)), 1)
    kernel = np.ones(k) / k
    a = {k: v[1:] for k, v in a.items()}  # the window's own control steps
    rows = []
    for r in np.flatnonzero(~a["fell"].any(0)):  # a fall resets the robot: its path jumps
        com = a["com"][:, r]
        vel = np.gradient(com[:, :2], dt, axis=0)
        acc = np.gradient(vel, dt, axis=0)
        vel = np.stack([np.convolve(vel[:, i], kernel, "same") for i in range(2)], 1)
        acc = np.stack([np.convolve(acc[:, i], kernel, "same") for i in range(2)], 1)
        inward = _inward(vel, side)
        for i in range(k, len(com) - k):  # the averages are cut short at the window's ends
            offsets = (a["foot_xy"][i, r] - com[i, :2]) @ inward[i]
            down = offsets[a["contact"][i, r]]
            outermost = float(down.min()) if len(down) else np.nan
            rows.append((np.linalg.norm(vel[i]), acc[i] @ inward[i], com[i, 2], outermost, len(down)))
    if not rows:
        return {}
    r = np.array(rows)
    outside = -float(np.nanmean(r[:, 3]))
    height = float(r[:, 2].mean())
    return {
        "com_speed": float(r[:, 0].mean()),
        "com_inward_accel": float(r[:, 1].mean()),
        "com_height": height,
        "outermost_stance_foot_outside": outside,
        "static_tipping_limit": G * outside / height,
        "feet_on_floor": float(r[:, 4].mean()),
        "tilt_deg": float(np.degrees(np.arccos(np.clip(a["upright"].mean(), -1, 1)))),
    }


def measure(cfg: TurnAnalysisConfig) -> dict:
    """Both parts of one rollout, with the front trunk's mean yaw rate and forward speed."""
    policy, model, dt, a = _rollout(cfg)
    return {
        "robot": policy.robot,
        "yaw_rate": float(a["yaw"][1:].mean()),
        "forward_speed": float(a["fwd"][1:].mean()),
        "falls": int(a["fell"][1:].sum()),
        "grip": grip(cfg, float(model.body_subtreemass[1]), dt, a),
        "balance": balance(cfg, dt, a),
        "config": asdict(cfg),
    }


def _print(cfg: TurnAnalysisConfig, result: dict) -> None:
    g, b = result["grip"], result["balance"]
    inward = "-" if g["inward_force_per_kg"] is None else f"{g['inward_force_per_kg']:.2f}"
    lines = [
        f"({cfg.vx:g}, {cfg.wz:g}), {cfg.robots} robots, last {cfg.window_s:g} s: yaw rate "
        f"{result['yaw_rate']:.2f} rad/s, front trunk {result['forward_speed']:.2f} m/s forward, "
        f"{result['falls']} falls",
        f"ground forces: centre of mass {g['com_speed']:.2f} m/s, ground force toward the centre {inward} "
        f"m/s² per kg, its height {g['com_height']:.3f} m (floor μ {g['floor_friction']:g})",
        f"  contacts recomputed at the control instants: {g['contacts_inward_per_kg']:.2f} m/s² per kg "
        f"toward the centre, {g['contacts_up_per_kg']:.2f} up (g {G})",
    ]
    for leg, f in g["feet"].items():
        lines.append(
            f"  {leg}: stance {f['stance']:.2f}, load {f['load']:5.1f} N, friction use "
            f"{f['friction_use']:.2f} (at the cone {f['at_cone']:.2f}), slip {f['slip']:.2f} m/s"
        )
    if not b:
        lines.append("balance: every robot fell in the window")
    else:
        d = b["outermost_stance_foot_outside"]
        lines += [
            f"balance: centre of mass {b['com_speed']:.2f} m/s, inward acceleration "
            f"{b['com_inward_accel']:.2f} m/s² ({cfg.smooth_s:g} s averages)",
            f"  height h {b['com_height']:.3f} m, outermost stance foot d {d:.3f} m outside it: static "
            f"tipping limit g·d/h {b['static_tipping_limit']:.2f} m/s²",
            f"  feet on the floor {b['feet_on_floor']:.2f}, trunk tilt {b['tilt_deg']:.1f}°",
        ]
    print("\n".join(lines))


def cmd_turn(args: argparse.Namespace) -> int:
    from scheetah.analyse import measured, write_json

    cfg, result = measured(TurnAnalysisConfig, measure, args, policy=args.policy)
    _print(cfg, result)
    write_json(result, args.json)
    return 0


def add_parser(asub, parser_class) -> None:
    """``scheetah analyse turn``."""
    from scheetah.analyse import add_analysis

    add_analysis(
        asub, "turn", TurnAnalysisConfig, cmd_turn,
        help="what holds a steady turn back: ground forces and friction use, centre-of-mass balance",
        description="Drives a policy at a fixed (v_x, ω_z) command (the eval turn ramp, no "
        "randomisation) and, over the window: the floor's push toward the turn's centre per kg (from "
        "the centre of mass's momentum) and, from each control step's contacts recomputed in MuJoCo, "
        "each foot's stance, load, friction use and slip (a grip-limited turn has its feet at the "
        "friction cone); and from the states the centre of mass's inward acceleration against the "
        "static tipping limit g·d/h of its outermost stance foot (a load-limited one reaches that "
        "limit with friction to spare).",
    )  # fmt: skip
