"""``scheetah render``, ``bench``, ``play`` and ``model``: the robot and the engine, no training."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from scheetah.config import add_config_args, config_from_args
from scheetah.errors import UserError


def cmd_render(args: argparse.Namespace) -> int:
    from scheetah.checks import writable_dir
    from scheetah.eval.progress import Bar
    from scheetah.render import RenderConfig, render

    cfg = config_from_args(RenderConfig, args)
    writable_dir(cfg.out)  # before filming, which writes last
    paths = render(cfg, progress=Bar())
    for kind, path in paths.items():
        print(f"{kind:>6}: {path}")
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    from scheetah import bench
    from scheetah.checks import writable_file

    cfg = config_from_args(bench.BenchConfig, args)
    if cfg.json:
        writable_file(cfg.json, "--json")  # before a benchmark of minutes, which writes last
    progress = lambda msg: print(msg, file=sys.stderr, flush=True)  # noqa: E731
    if cfg.backend == "warp":
        from scheetah.bench_warp import run_warp

        result = run_warp(cfg, progress)
    else:
        if cfg.device != "cpu":
            raise UserError(f"--device {cfg.device}: the mujoco backend runs on the CPU; use --backend warp")
        result = bench.run(cfg, progress)
    print(bench.table(result))
    if cfg.json:
        bench.write_json(result, cfg.json)
        print(f"json: {cfg.json}")
    return 0


def cmd_play(args: argparse.Namespace) -> int:
    from scheetah.checks import writable_dir
    from scheetah.play import PlayConfig, has_display, interactive, record
    from scheetah.policy import PolicyError

    cfg = config_from_args(PlayConfig, args)
    if cfg.record or not has_display():
        writable_dir(cfg.out)  # before the run the video is made of
    try:
        if has_display() and not cfg.record:
            print(f"viewer closed after {interactive(cfg)} control steps", flush=True)
            sys.stderr.flush()
            # GLFW, Mesa and the physics thread pool can crash while the interpreter tears them down
            # (seen under Xvfb: a segfault or a mutex assertion after the viewer closed): nothing is
            # left to save, so leave without the teardown
            os._exit(0)
        else:
            print(f"video: {record(cfg)}")
    except PolicyError as exc:
        raise UserError(str(exc)) from None
    return 0


def cmd_model_export(args: argparse.Namespace) -> int:
    from scheetah.checks import writable_file
    from scheetah.commands.args import ModelExportArgs
    from scheetah.robot import robot_urdf, scene_mjcf
    from scheetah.train.folders import write_atomic

    cfg = config_from_args(ModelExportArgs, args)
    out = writable_file(cfg.out, "--out")
    text = scene_mjcf(cfg.robot) if cfg.format == "mjcf" else robot_urdf(cfg.robot)
    write_atomic(out, text)
    print(out)
    return 0


def cmd_model_write(args: argparse.Namespace) -> int:
    from scheetah.robot.files import write_model_files

    for path in write_model_files(Path(args.dir)):
        print(path)
    return 0


def cmd_model_info(args: argparse.Namespace) -> int:
    import mujoco

    from scheetah.robot import load_model

    model = load_model(args.robot)
    info = {
        "robot": args.robot,
        "total_mass": round(float(sum(model.body_mass)), 4),
        "actuated_joints": [model.actuator(i).name for i in range(model.nu)],
        "bodies": [model.body(i).name for i in range(1, model.nbody)],
        "collision_geoms": [
            model.geom(i).name for i in range(model.ngeom) if model.geom_contype[i] and model.geom(i).name
        ],
        "timestep": float(model.opt.timestep),
        "mujoco": mujoco.__version__,
    }
    print(json.dumps(info, indent=2))
    return 0


def add_tool_parsers(sub, parser_class) -> None:
    """``render``, ``bench``, ``play`` and ``model``."""
    add_render_parser(sub)
    add_bench_parser(sub)
    add_play_parser(sub)
    add_model_parser(sub, parser_class)


def add_render_parser(sub) -> None:
    from scheetah.render import RenderConfig
    from scheetah.robot.spec import VARIANTS

    render = sub.add_parser(
        "render",
        help="film the robot standing, then dropped from 2 m with no policy (lands as it falls), offscreen",
        description="Film the robot standing at home, then dropped from --drop-height, offscreen "
        "with MuJoCo's renderer: writes an MP4, a PNG strip and a still picture into --out. No policy "
        "runs: the motors only hold the home pose, so the dropped robot does not right itself (from "
        "2 m it lands on its back); `scheetah eval righting` drops it with the righting policy.",
    )
    add_config_args(render, RenderConfig, choices={"robot": VARIANTS})
    render.set_defaults(func=cmd_render)


def add_bench_parser(sub) -> None:
    from scheetah.bench import BenchConfig
    from scheetah.robot.spec import VARIANTS

    bench = sub.add_parser(
        "bench",
        help="physics steps/s of the bare engine, the env, a naive loop and PPO training, in one run",
        description="Measure, on one model, num_envs and thread count: ceiling (bare mujoco.rollout / "
        "mujoco.batch), env (the full environment step), naive (a Python loop of mj_step), train (whole "
        "PPO iterations), and their ratios. Prints a table; --json writes the numbers.",
    )
    add_config_args(bench, BenchConfig, choices={"robot": VARIANTS})
    bench.set_defaults(func=cmd_bench)


def add_play_parser(sub) -> None:
    from scheetah.play import PlayConfig

    play = sub.add_parser(
        "play",
        help="drive a policy: the viewer and the keyboard with a display, a video without one",
        description="Drive a policy. With a display: MuJoCo's viewer, arrow keys change speed and turn, "
        "space stops. Without a display (or with --record): a video of the commanded run in --out.",
    )
    add_config_args(play, PlayConfig)
    play.set_defaults(func=cmd_play)


def add_model_parser(sub, parser_class) -> None:
    from scheetah.commands.args import ModelExportArgs, ModelInfoArgs, ModelWriteArgs

    model = sub.add_parser("model", help="the robot model: export it, write its files, describe it")
    msub = model.add_subparsers(dest="model_command", required=True, parser_class=parser_class)
    export = msub.add_parser(
        "export",
        help="write one standalone MJCF or URDF file of a robot variant",
        description="Write one standalone file: MJCF (robot on a floor, loads with "
        "mujoco.MjModel.from_xml_path) or URDF (loads with pybullet.loadURDF).",
    )
    add_config_args(export, ModelExportArgs)
    export.set_defaults(func=cmd_model_export)

    write = msub.add_parser(
        "write",
        help="regenerate the committed model folders (MJCF, scene, URDF and README per variant)",
    )
    add_config_args(write, ModelWriteArgs)
    write.set_defaults(func=cmd_model_write)

    info = msub.add_parser("info", help="print the compiled model's mass, joints and bodies as JSON")
    add_config_args(info, ModelInfoArgs)
    info.set_defaults(func=cmd_model_info)
