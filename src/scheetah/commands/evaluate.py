"""``scheetah eval``: the paper's experiments on policy folders, one subcommand each."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from scheetah.config import add_config_args, config_from_args
from scheetah.errors import UserError

EXPERIMENTS: dict[str, tuple[str, str, tuple[str, ...] | None]] = {
    "track": ("scheetah.eval.track", "TrackConfig", None),
    "speed": ("scheetah.eval.speed", "SpeedConfig", ("top_speed", "pitch_range", "yaw_range", "roll_range",
                                                      "gait", "at_target")),
    "turn": ("scheetah.eval.turn", "TurnConfig", ("in_place", "moving")),
    "figure8": ("scheetah.eval.figure8", "Figure8Config", ("1.0", "1.5", "2.0", "2.5")),
    "righting": ("scheetah.eval.righting", "RightingConfig", ("pitch90", "roll135_pitch45", "roll180")),
    "robust": ("scheetah.eval.robust", "RobustConfig", ("summary",)),
}  # fmt: skip
"""Each experiment: its module, its config class, the result keys printed (None: all)."""


def _experiment(name: str):
    import importlib

    module_name, cls_name, keys = EXPERIMENTS[name]
    module = importlib.import_module(module_name)
    return module, getattr(module, cls_name), keys


def cmd_eval(args: argparse.Namespace) -> int:
    from scheetah.eval import out_folder
    from scheetah.policy import PolicyError

    module, cls, keys = _experiment(args.experiment)
    cfg = config_from_args(cls, args)
    out_folder(cfg.out, module.OUTPUTS)  # before the experiment, which writes its results last
    if (problem := cfg.problem()) is not None:
        raise UserError(problem)
    from scheetah.eval.progress import Bar

    try:
        result = module.evaluate(cfg, progress=Bar(log=lambda msg: print(msg, file=sys.stderr, flush=True)))
    except PolicyError as exc:
        raise UserError(str(exc)) from None
    print(json.dumps(result if keys is None else {k: result.get(k) for k in keys}, indent=2))
    print(f"results: {Path(cfg.out) / 'results.json'}")
    return 0


def cmd_eval_all(args: argparse.Namespace) -> int:
    from scheetah.eval import out_folder
    from scheetah.eval.report import OUTPUTS, AllConfig, run_all
    from scheetah.policy import PolicyError

    cfg = config_from_args(AllConfig, args)
    out_folder(cfg.out, OUTPUTS)  # run_all checks each experiment's folder too, once it has planned them
    try:
        path = run_all(cfg, progress=lambda msg: print(msg, file=sys.stderr, flush=True), bar=True)
    except PolicyError as exc:
        raise UserError(str(exc)) from None
    print(f"report: {path}")
    return 0


def add_eval_parser(sub, parser_class) -> None:
    from scheetah.eval.track import TrackConfig

    evaluate = sub.add_parser("eval", help="measure policies (experiments write results.json and plots)")
    esub = evaluate.add_subparsers(dest="experiment", required=True, parser_class=parser_class)
    track = esub.add_parser(
        "track",
        help="does a policy hold a commanded velocity without falling? (mean v_x, falls)",
        description="Robots start standing; the command ramps to (vx, vy, wz); the second half of the run "
        "is measured: mean and spread of v_x, yaw rate, falls. Writes results.json and track.png.",
    )
    add_config_args(track, TrackConfig)
    track.set_defaults(func=cmd_eval)

    from scheetah.eval.speed import SpeedConfig

    speed = esub.add_parser(
        "speed",
        help="the top speed a policy holds, its spine ranges and gait there (paper IV-A)",
        description="From a stand the forward command ramps at --accel to a target and holds --hold-s; "
        "targets rise by --step until every trial falls or the speed saturates (two targets in a row add "
        "under 0.1 m/s). Held: no fall and the std of the speed's --steady-s moving average under 15 % of "
        "its mean over the last --window-s. Top speed: median over trials. Writes results.json, speed.png, "
        "gait.png.",
    )
    add_config_args(speed, SpeedConfig, choices={"engine": ("mujoco", "bullet")})
    speed.set_defaults(func=cmd_eval)

    from scheetah.eval.figure8 import Figure8Config
    from scheetah.eval.report import AllConfig

    every = esub.add_parser(
        "all",
        help="every experiment on the shipped policies/<task>-<robot>/ folders, and report.md",
        description="Runs speed (gallop policies), turn and figure8 (turn policies) and righting (righting "
        "policies) for spine and rigid, writes OUT/<experiment>-<robot>/results.json with plots, and "
        "OUT/report.md comparing them with the paper's MuJoCo and Isaac numbers.",
    )
    add_config_args(every, AllConfig)
    every.set_defaults(func=cmd_eval_all)
    from scheetah.eval.righting import RightingConfig
    from scheetah.eval.turn import TurnConfig

    fig8 = esub.add_parser(
        "figure8",
        help="lap time, path error and speed error on the paper's figure-8 (paper IV-B.2)",
        description="The figure-8 of two R = 1 m arcs joined by two crossing 4 m straights; constant "
        "v_x, a proportional controller (--gain; default pure pursuit's 2 v_x / lookahead) on the "
        "heading error to a --lookahead point gives the yaw-rate command. One lap from the crossing "
        "per speed. Writes results.json and figure8.png.",
    )
    add_config_args(fig8, Figure8Config)
    fig8.set_defaults(func=cmd_eval)

    turn = esub.add_parser(
        "turn",
        help="the highest yaw rate a policy holds, in place and at 1 m/s (paper IV-B.1)",
        description="The speed protocol with the yaw-rate command, for v_x = 0 and v_x = --moving-vx: the "
        "median over trials of the highest held yaw rate. Writes results.json and turn.png.",
    )
    add_config_args(turn, TurnConfig, choices={"engine": ("mujoco", "bullet")})
    turn.set_defaults(func=cmd_eval)

    righting = esub.add_parser(
        "righting",
        help="aerial self-righting from 2 m: success rate per initial orientation (paper IV-C)",
        description="Drops from --height with (roll, pitch) = (0, 90), (135, 45), (180, 0) degrees, random "
        "yaw, noise on roll and pitch, joints at default +- 0.1 rad. Success: upright within 25 degrees on "
        "three feet after --seconds, no trunk or spine-link contact. Writes results.json and righting.png.",
    )
    add_config_args(righting, RightingConfig, choices={"engine": ("mujoco", "bullet")})
    righting.set_defaults(func=cmd_eval)

    from scheetah.eval.robust import RobustConfig

    robust = esub.add_parser(
        "robust",
        help="falls and speed under latency, slippery floors, a command step, bumps (gallop or turn policy)",
        description="Gallop policies at 3 and 6 m/s, turn policies at (1 m/s, 4 rad/s), each under: "
        "nominal, 20 and 40 ms of action latency, floor friction 0.4 and 0.2, a command given at once "
        "(0 -> the fastest command) and ground bumps 0-4 cm high. The command ramps at --accel and holds "
        "--hold-s; the last --window-s is measured: falls out of --trials, mean speed of the robots that "
        "stayed up, diverged robots. Writes results.json and robust.md.",
    )
    add_config_args(robust, RobustConfig)
    robust.set_defaults(func=cmd_eval)
