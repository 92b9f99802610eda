"""What a joint would do for a turn if the policy used it more: fixed offsets added to its targets.

Drives a turn policy at a fixed command (v_x, ω_z) as ``eval turn`` does (its protocol's ramp and
hold, no randomisation) once per offset set, with each offset (rad) added to its joint's position
target at every control step (as an action offset / the joint's action scale, on top of what the
policy outputs, before the env's action clip). Reports, over the last ``window_s``, the mean yaw
rate, the mean forward speed of the base (the quantity the moving-turn protocol tests against its
1 m/s command), their product, the sideways acceleration the turn takes (per trial, then averaged),
and the mean angle of every joint an offset names. The policy keeps reacting to what it observes
(its own last action included, offset and all), so this is the closed loop with a nudge, not the
best a trained policy could do with that joint.

An offset set is ``0`` (the policy as it is) or ``joint=rad[,joint=rad...]``; several sets are
positional arguments, or ``--offsets`` with ``;`` between sets:

    scheetah analyse offsets policies/turn-spine --offsets "0;yaw_spine=-0.4;yaw_spine=-0.8"

The shipped turn-spine (``policies/turn-spine``) at (1 m/s, 5 rad/s), 4 trials, holds its yaw
spine at -0.34 rad and turns 5.63 rad/s at 0.62 m/s (v·ω 3.51 m/s²); with the yaw spine's target
0.6 rad further into the turn (``yaw_spine=-0.6``; the spine then sits at -0.98 rad) it turns
6.99 rad/s at 1.03 m/s (7.18 m/s²); 0.6 rad the other way (``yaw_spine=0.6``) all 4 fall:

    scheetah analyse offsets policies/turn-spine --vx 1 --wz 5 0 yaw_spine=-0.6 yaw_spine=0.6
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, dataclass, field

from scheetah import checks as C
from scheetah.robot import spec

JOINTS = tuple(dict.fromkeys(j for robot in spec.VARIANTS for j in spec.joint_names(robot)))
"""Every joint name of either robot, in the spine robot's order."""


def parse_set(text: str) -> dict[str, float]:
    """One offset set: ``0`` (none) or ``joint=rad[,joint=rad...]`` as {joint: rad}; a malformed
    one raises ValueError saying what is wrong."""
    text = text.strip()
    if text == "0":
        return {}
    found: dict[str, float] = {}
    for item in text.split(","):
        joint, eq, rad = (part.strip() for part in item.partition("="))
        if not eq or not joint:
            raise ValueError(f"{item.strip()!r} is not JOINT=RAD (or 0 for no offset)")
        if joint not in JOINTS:
            raise ValueError(f"unknown joint {joint!r}: choose from {', '.join(JOINTS)}")
        if joint in found:
            raise ValueError(f"{joint} is offset twice")
        try:
            value = float(rad)
        except ValueError:
            value = math.nan
        if not math.isfinite(value):
            raise ValueError(f"{joint}={rad}: the offset must be a finite number of radians")
        found[joint] = value
    return found


def parse_sets(text: str) -> list[tuple[str, dict[str, float]]]:
    """``--offsets``: sets separated by ``;``, each as :func:`parse_set` reads it, with its text."""
    items = [t.strip() for t in text.split(";")]
    if not all(items):
        raise ValueError("an empty offset set (write 0 for the policy as it is)")
    return [(t, parse_set(t)) for t in items]


def _offset_sets(text, _cfg) -> str | None:
    try:
        parse_sets(text)
    except ValueError as exc:
        return str(exc)
    return None


@dataclass(frozen=True)
class OffsetsConfig(C.Checked):
    """What ``scheetah analyse offsets`` measures."""

    RULES = {
        "offsets": _offset_sets,
        "vx": C.between(-10, 10),
        "wz": C.between(-20, 20),
        "trials": C.between(1, 1024),
        "accel": C.positive,
        "hold_s": C.between(0, 600, open_low=True),
        "window_s": C.all_of(C.positive, C.than_field("<=", "hold_s")),
        "seed": C.non_negative,
    }

    policy: str = field(default="", metadata={"positional": True, "required": True})
    """A turn policy folder (policies/turn-spine) or a run directory."""
    offsets: str = "0"
    """Offset sets separated by ';', each 0 or JOINT=RAD[,JOINT=RAD...] (rad added to the joint's
    target), e.g. "0;yaw_spine=-0.4"."""
    vx: float = 1.0
    """Forward command, m/s."""
    wz: float = 5.0
    """Yaw-rate command, rad/s."""
    trials: int = 4
    """Robots per offset set."""
    accel: float = 2.0
    """Ramp of the commands, m/s² and rad/s² (eval turn's)."""
    hold_s: float = 6.0
    """How long the command is held after the ramp."""
    window_s: float = 3.0
    """The measured window: the end of the hold."""
    seed: int = 0
    """Seed of the observation noise: every set starts from the same draws."""


class Nudged:
    """A policy whose actions get a fixed offset."""

    def __init__(self, policy, offset):
        self._policy, self._offset = policy, offset

    def __getattr__(self, name: str):
        return getattr(self._policy, name)

    def __call__(self, obs):
        return self._policy(obs) + self._offset


def action_offset(offsets: dict[str, float], policy):
    """{joint: rad} as an action offset per joint of ``policy`` (rad / the joint's action scale)."""
    import numpy as np

    from scheetah.errors import UserError

    off = np.zeros(len(policy.joint_order), dtype=np.float32)
    scales = policy.desc["action_scale"]
    for joint, rad in offsets.items():
        if joint not in policy.joint_order:
            raise UserError(f"{joint!r} is not a joint of the {policy.robot} robot")
        i = policy.joint_order.index(joint)
        off[i] = rad / float(scales[i])
    return off


def _row(label: str, offsets: dict[str, float], trace, n: int, joints: dict[str, int]) -> dict:
    wz, vx = trace.wz[-n:].mean(0), trace.vx[-n:].mean(0)
    return {
        "label": label,
        "offsets": offsets,
        "yaw_rate": float(wz.mean()),
        "forward_speed": float(vx.mean()),
        "v_omega": float((wz * vx).mean()),
        "fell": int(trace.fell.sum()),
        "joint_angle": {j: float(trace.joint_pos[-n:, :, i].mean()) for j, i in joints.items()},
        "yaw_rate_per_trial": [float(x) for x in wz],
        "forward_speed_per_trial": [float(x) for x in vx],
    }


def measure(cfg: OffsetsConfig, report: Callable[[dict], None] | None = None) -> dict:
    """One row per offset set (``report(row)`` as each is done): yaw rate, forward speed, v·ω and
    falls over the window, and the mean angle of every joint an offset names."""
    from scheetah.errors import UserError
    from scheetah.eval.speed import rollout
    from scheetah.eval.turn import TurnConfig
    from scheetah.policy import PolicyError, resolve

    try:
        policy = resolve(cfg.policy, "", "turn")
    except PolicyError as exc:
        raise UserError(str(exc)) from None
    sets = parse_sets(cfg.offsets)
    nudges = [action_offset(offsets, policy) for _, offsets in sets]  # every name checked first
    named = {j for _, offsets in sets for j in offsets}
    joints = {j: i for i, j in enumerate(policy.joint_order) if j in named}
    turn = TurnConfig(
        trials=cfg.trials,
        seed=cfg.seed,
        accel=cfg.accel,
        hold_s=cfg.hold_s,
        window_s=cfg.window_s,
        video=False,
    )
    seconds = max(abs(cfg.wz), abs(cfg.vx)) / cfg.accel + cfg.hold_s
    n = max(1, int(round(cfg.window_s / float(policy.desc["control_dt"]))))
    rows = []
    for (label, offsets), nudge in zip(sets, nudges, strict=True):
        trace = rollout(Nudged(policy, nudge), turn, seconds, cfg.vx, cfg.wz)
        rows.append(_row(label, offsets, trace, n, joints))
        if report is not None:
            report(rows[-1])
    return {"policy": str(policy.folder), "robot": policy.robot, "sets": rows, "config": asdict(cfg)}


def line(row: dict, trials: int) -> str:
    """One offset set's result as the command prints it."""
    angles = "".join(f"  {j} {a:+.2f} rad" for j, a in row["joint_angle"].items())
    return (
        f"{row['label']:24s} yaw {row['yaw_rate']:.2f} rad/s  forward {row['forward_speed']:.2f} m/s  "
        f"v·ω {row['v_omega']:.2f} m/s²  fell {row['fell']} of {trials}{angles}"
    )


@dataclass(frozen=True)
class OffsetSets:
    """The offset sets given as arguments after the policy, instead of ``--offsets``."""

    sets: tuple[str, ...] = field(default=(), metadata={"positional": True})
    """offset sets, each JOINT=RAD[,JOINT=RAD...] or 0 (none)"""


def cmd_offsets(args) -> int:
    from scheetah.analyse import write_json
    from scheetah.config import config_from_args
    from scheetah.errors import UserError

    overrides = {"policy": args.policy}
    if args.sets and args.offsets is not None:
        raise UserError("give the offset sets as arguments or as --offsets, not both")
    if args.offsets is None:
        args.offsets = OffsetsConfig.offsets
    if args.sets:
        for text in args.sets:
            try:
                parse_set(text)
            except ValueError as exc:
                raise UserError(f"offset set {text!r}: {exc}") from None
        overrides["offsets"] = ";".join(args.sets)
    cfg = config_from_args(OffsetsConfig, args, **overrides)
    result = measure(cfg, report=lambda row: print(line(row, cfg.trials), flush=True))
    write_json(result, args.json)
    return 0


def add_parser(asub, parser_class) -> None:
    """``scheetah analyse offsets``."""
    from scheetah.analyse import add_analysis

    offsets = add_analysis(
        asub, "offsets", OffsetsConfig, cmd_offsets, extra=(OffsetSets,),
        help="a turn with fixed offsets added to joints' targets: yaw rate, forward speed and v·ω",
        description="Drives a turn policy at one command (eval turn's ramp and hold) once per offset "
        "set, each offset (rad) added to its joint's target at every control step, and prints the mean "
        "yaw rate, forward speed and their product over the last window_s: what a joint would do for "
        "the turn if the policy used it more. A set is 0 (the policy as it is) or JOINT=RAD[,JOINT=RAD].",
    )  # fmt: skip
    offsets.set_defaults(offsets=None)  # None: not given, so sets may be arguments
    _gather_sets(offsets)


def _gather_sets(parser) -> None:
    """Let offset sets follow options (``POLICY --vx 1 0 yaw_spine=-0.4``): argparse before Python
    3.12 fills a ``*`` positional, empty, from the words before the first option and leaves any
    later ones unrecognised; those are the sets (no joint name starts with ``-``)."""
    plain = parser.parse_known_args

    def parse_known_args(args=None, namespace=None):
        namespace, extras = plain(args, namespace)
        namespace.sets = [*namespace.sets, *(a for a in extras if not a.startswith("-"))]
        return namespace, [a for a in extras if a.startswith("-")]

    parser.parse_known_args = parse_known_args
