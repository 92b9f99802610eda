"""``scheetah``: the one command. Thin: parse, call, report."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from scheetah import __version__
from scheetah.config import add_config_args, config_from_args


class UserError(Exception):
    """Bad input from the user: reported as one line, exit code 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, no usage dump
        self.exit(2, f"{self.prog}: error: {message}\n")


def _write_atomic(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    tmp.write_text(text)
    tmp.replace(path)


def _cmd_render(args: argparse.Namespace) -> int:
    from scheetah.render import RenderConfig, render

    cfg = config_from_args(RenderConfig, args)
    if cfg.width <= 0 or cfg.height <= 0 or cfg.fps <= 0 or cfg.strip_frames <= 0:
        raise UserError("--width, --height, --fps and --strip-frames must be positive")
    if cfg.stand_seconds <= 0 or cfg.drop_seconds <= 0:
        raise UserError("--stand-seconds and --drop-seconds must be positive")
    paths = render(cfg)
    for kind, path in paths.items():
        print(f"{kind:>6}: {path}")
    return 0


def _cmd_bench(args: argparse.Namespace) -> int:
    from scheetah import bench

    cfg = config_from_args(bench.BenchConfig, args)
    if cfg.num_envs < 1 or cfg.seconds <= 0 or cfg.naive_envs < 1 or cfg.train_iterations < 0:
        raise UserError("--num-envs, --seconds and --naive-envs must be positive, --train-iterations >= 0")
    try:
        hidden = [int(h) for h in cfg.hidden_dims.split(",")]
    except ValueError:
        raise UserError(f"--hidden-dims must be comma-separated integers, got {cfg.hidden_dims!r}") from None
    if not hidden or min(hidden) < 1:
        raise UserError("--hidden-dims must be positive integers")
    result = bench.run(cfg, progress=lambda msg: print(msg, file=sys.stderr, flush=True))
    print(bench.table(result))
    if args.json:
        bench.write_json(result, args.json)
        print(f"json: {args.json}")
    return 0


def _cmd_train(args: argparse.Namespace) -> int:
    import datetime
    import shlex

    from scheetah.tasks import make_task
    from scheetah.train import overrides
    from scheetah.train.run import TrainError, config_to_dict, load_run_config, newest_checkpoint, train

    if args.resume:
        run_dir = Path(args.resume)
        try:
            cfg = load_run_config(run_dir)
        except TrainError as exc:
            raise UserError(f"--resume {exc}") from None
        if args.task != cfg.task or (args.robot and args.robot != cfg.env.robot):
            raise UserError(
                f"--resume {run_dir} is a {cfg.task} run of --robot {cfg.env.robot}, "
                f"not {args.task} / {args.robot}"
            )
        if newest_checkpoint(run_dir) is None:
            raise UserError(f"--resume {run_dir}: no checkpoint (model_*.pt) in it")
    else:
        cfg = make_task(args.task, args.robot or "spine")
    if args.iterations is not None:
        cfg.iterations = args.iterations
    if args.threads is not None:
        # Threads only split the same batch across cores, so a resumed run may change them.
        cfg.env.threads = args.threads
    if args.compile is not None:  # the same computation, compiled: a resume may change it too
        cfg.ppo.compile = args.compile
    if not args.resume:
        for name, value in (("num_envs", args.num_envs), ("seed", args.seed)):
            if value is not None:
                setattr(cfg.env, name, value)
        if args.save_interval is not None:
            cfg.ppo.save_interval = args.save_interval
        for assignment in args.set or []:
            overrides.apply(cfg, assignment)
    else:
        fixed = [
            flag
            for flag, value in (
                ("--set", args.set),
                ("--init-from", args.init_from),
                ("--init-from-rigid", args.init_from_rigid),
                ("--num-envs", args.num_envs),
                ("--seed", args.seed),
                ("--save-interval", args.save_interval),
            )
            if value not in (None, "")  # not falsiness: --seed 0 is a value too
        ]
        if fixed:
            raise UserError(
                f"{', '.join(fixed)} cannot change a run being resumed (its config.json is the run's truth)"
            )
    if args.init_from and args.init_from_rigid:
        raise UserError("give one of --init-from and --init-from-rigid")
    if cfg.init_optimizer and not args.resume and not args.init_from:
        raise UserError("init_optimizer=true takes --init-from's optimizer: give --init-from")
    if cfg.init_optimizer and args.init_from_rigid:
        raise UserError("init_optimizer=true needs --init-from (same robot), not --init-from-rigid")
    if args.init_from_rigid:
        if cfg.env.robot != "spine":
            raise UserError("--init-from-rigid starts a --robot spine run; a rigid run takes --init-from")
        args.init_from, cfg.init_from_rigid = args.init_from_rigid, True
    if args.init_from:
        from scheetah.train.run import load_init

        flag = "--init-from-rigid" if cfg.init_from_rigid else "--init-from"
        if not Path(args.init_from).exists():
            raise UserError(f"{flag} {args.init_from}: no such checkpoint or run directory")
        try:
            robot = "rigid" if cfg.init_from_rigid else cfg.env.robot
            cfg.init_from = str(load_init(Path(args.init_from), robot, flag)[0])
        except TrainError as exc:
            raise UserError(str(exc)) from None
    if cfg.iterations < 1 or cfg.env.num_envs < 1 or cfg.ppo.save_interval < 1 or cfg.env.threads < 0:
        raise UserError("--iterations, --num-envs and --save-interval must be positive")
    if args.print_config:
        print(json.dumps(config_to_dict(cfg), indent=2))
        return 0
    rank = int(os.environ.get("RANK", "0"))  # under torchrun only rank 0 writes the run directory
    if not args.resume:
        stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
        run_dir = Path(args.log_dir) / f"{cfg.task}-{cfg.env.robot}-{stamp}"
        if rank == 0:
            if run_dir.exists():
                raise UserError(f"{run_dir} exists; not overwriting it")
            run_dir.mkdir(parents=True)
    if rank == 0:
        _write_atomic(run_dir / "config.json", json.dumps(config_to_dict(cfg), indent=2))
        with open(run_dir / "commands.txt", "a") as log:  # the exact commands that made this run
            stamp = datetime.datetime.now().isoformat(timespec="seconds")
            log.write(f"{stamp}  scheetah {' '.join(shlex.quote(a) for a in sys.argv[1:])}\n")
        print(f"run: {run_dir}", flush=True)
    try:
        out = train(cfg, run_dir, resume=bool(args.resume), show_progress=not args.no_progress)
    except TrainError as exc:
        raise UserError(str(exc)) from None
    except KeyboardInterrupt as exc:
        print(
            f"scheetah train: {exc or 'interrupted'}; "
            f"resume with: scheetah train {cfg.task} --resume {run_dir}"
        )
        return 130
    if rank == 0:
        print(f"policy: {out / 'policy.onnx'}\nlayout: {out / 'policy.json'}")
    return 0


def _cmd_export(args: argparse.Namespace) -> int:
    import shutil

    from scheetah.train.run import TrainError, export_checkpoint, newest_checkpoint

    run_dir = Path(args.run_dir)
    if not run_dir.is_dir():
        raise UserError(f"{run_dir} is not a run directory")
    checkpoint = Path(args.checkpoint) if args.checkpoint else newest_checkpoint(run_dir)
    if checkpoint is None or not checkpoint.is_file():
        raise UserError(f"{args.checkpoint or run_dir}: no checkpoint (model_*.pt) to export")
    out = Path(args.out)
    if out.exists() and any(out.glob("model_*.pt")) and not (out / checkpoint.name).exists():
        raise UserError(f"--out {out} already holds another checkpoint; remove it or choose another folder")
    out.mkdir(parents=True, exist_ok=True)
    try:
        export_checkpoint(run_dir, checkpoint, out)
    except TrainError as exc:
        raise UserError(str(exc)) from None
    if checkpoint.resolve() != (out / checkpoint.name).resolve():
        shutil.copy2(checkpoint, out / checkpoint.name)
    for name in ("config.json", "commands.txt"):
        if (run_dir / name).is_file() and (run_dir / name).resolve() != (out / name).resolve():
            shutil.copy2(run_dir / name, out / name)
    if any(run_dir.glob("events.out.tfevents.*")):
        from scheetah.train.curves import plot

        plot(run_dir, out / "curves.png")
    for name in sorted(p.name for p in out.iterdir()):
        print(out / name)
    return 0


def _cmd_curves(args: argparse.Namespace) -> int:
    from scheetah.train.curves import milestone_lines, milestones, plot, read_scalars

    run_dir = Path(args.run_dir)
    if not (run_dir / "config.json").is_file():
        raise UserError(f"{run_dir} is not a run directory (no config.json)")
    scalars = read_scalars(run_dir)
    print(plot(run_dir, Path(args.out) if args.out else run_dir / "curves.png", scalars))
    for line in milestone_lines(milestones(run_dir, scalars)):
        print(line)
    return 0


def _cmd_play(args: argparse.Namespace) -> int:
    from scheetah.play import PlayConfig, has_display, interactive, record
    from scheetah.policy import PolicyError

    cfg = config_from_args(PlayConfig, args)
    if cfg.seconds <= 0:
        raise UserError("--seconds must be positive")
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


EXPERIMENTS: dict[str, tuple[str, str, tuple[str, ...] | None]] = {
    "track": ("scheetah.eval.track", "TrackConfig", None),
    "speed": ("scheetah.eval.speed", "SpeedConfig", ("top_speed", "pitch_range", "yaw_range", "roll_range",
                                                      "gait", "at_target")),
    "turn": ("scheetah.eval.turn", "TurnConfig", ("in_place", "moving")),
    "figure8": ("scheetah.eval.figure8", "Figure8Config", ("1.0", "1.5", "2.0", "2.5")),
    "righting": ("scheetah.eval.righting", "RightingConfig", ("pitch90", "roll135_pitch45", "roll180")),
}  # fmt: skip
"""Each experiment: its module, its config class, the result keys printed (None: all)."""


def _experiment(name: str):
    import importlib

    module_name, cls_name, keys = EXPERIMENTS[name]
    module = importlib.import_module(module_name)
    return module, getattr(module, cls_name), keys


def _cmd_eval(args: argparse.Namespace) -> int:
    from scheetah.policy import PolicyError

    module, cls, keys = _experiment(args.experiment)
    cfg = config_from_args(cls, args)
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


def _cmd_eval_all(args: argparse.Namespace) -> int:
    from scheetah.eval.report import AllConfig, run_all
    from scheetah.policy import PolicyError

    cfg = config_from_args(AllConfig, args)
    if cfg.trials < 0:
        raise UserError("--trials must be 0 (each experiment's default) or positive")
    try:
        path = run_all(cfg, progress=lambda msg: print(msg, file=sys.stderr, flush=True), bar=True)
    except PolicyError as exc:
        raise UserError(str(exc)) from None
    print(f"report: {path}")
    return 0


def _cmd_model_export(args: argparse.Namespace) -> int:
    from scheetah.robot import robot_urdf, scene_mjcf

    text = scene_mjcf(args.robot) if args.format == "mjcf" else robot_urdf(args.robot)
    out = Path(args.out)
    if out.is_dir():
        raise UserError(f"--out {out} is a directory; give a file name")
    _write_atomic(out, text)
    print(out)
    return 0


def _cmd_model_write(args: argparse.Namespace) -> int:
    from scheetah.robot.files import write_model_files

    for path in write_model_files(Path(args.dir)):
        print(path)
    return 0


def _cmd_model_info(args: argparse.Namespace) -> int:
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


def build_parser() -> argparse.ArgumentParser:
    from scheetah.render import RenderConfig
    from scheetah.robot.spec import VARIANTS

    parser = _Parser(
        prog="scheetah",
        description="The S-Cheetah quadruped with a 3-DOF active spine: model, training, evaluation.",
    )
    parser.add_argument("--version", action="version", version=f"scheetah {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    render = sub.add_parser(
        "render",
        help="film the robot standing, then dropped from 2 m, to an MP4 and a PNG strip (offscreen)",
        description="Film the robot standing at home, then dropped from --drop-height, offscreen "
        "with MuJoCo's renderer: writes an MP4, a PNG strip and a still picture into --out.",
    )
    add_config_args(render, RenderConfig, choices={"robot": VARIANTS})
    render.set_defaults(func=_cmd_render)

    from scheetah.bench import BenchConfig

    bench = sub.add_parser(
        "bench",
        help="physics steps/s of the bare engine, the env, a naive loop and PPO training, in one run",
        description="Measure, on one model, num_envs and thread count: ceiling (bare mujoco.rollout / "
        "mujoco.batch), env (the full environment step), naive (a Python loop of mj_step), train (whole "
        "PPO iterations), and their ratios. Prints a table; --json writes the numbers.",
    )
    add_config_args(bench, BenchConfig, choices={"robot": VARIANTS})
    bench.add_argument("--json", metavar="FILE", help="also write the results as flat JSON")
    bench.set_defaults(func=_cmd_bench)

    from scheetah.tasks import TASKS

    train = sub.add_parser(
        "train",
        help="train a task with PPO (rsl-rl) into a run directory; --resume continues one",
        description="Train TASK for --robot with rsl-rl's PPO. Writes a run directory (config.json, "
        "TensorBoard events, atomic checkpoints every --save-interval iterations and on Ctrl-C/SIGTERM, "
        "and at the end exported/policy.onnx + exported/policy.json). Any config field can be set with "
        "--set KEY=VALUE (see --print-config for the keys).",
    )
    train.add_argument("task", choices=tuple(TASKS), help="gallop, turn or righting")
    train.add_argument("--robot", choices=VARIANTS, default=None, help="robot variant (default: spine)")
    train.add_argument("--num-envs", type=int, default=None, help="robots simulated together (default: 4096)")
    train.add_argument("--iterations", type=int, default=None, help="PPO iterations in total (task default)")
    train.add_argument("--seed", type=int, default=None, help="random seed (default: 0)")
    train.add_argument(
        "--threads", type=int, default=None, help="physics threads, 0 = all cores (default: 0)"
    )
    train.add_argument(
        "--compile",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="torch.compile the networks: a faster PPO update after a compilation at the start "
        "(default: off; needs a C++ compiler)",
    )
    train.add_argument(
        "--save-interval", type=int, default=None, help="iterations between checkpoints (default: 50)"
    )
    train.add_argument(
        "--resume", metavar="RUN_DIR", help="continue the run in RUN_DIR from its newest checkpoint"
    )
    train.add_argument("--log-dir", default="runs", help="where new run directories go (default: runs)")
    train.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="set any config field, e.g. ppo.learning_rate=5e-4",
    )
    train.add_argument(
        "--print-config", action="store_true", help="print the resolved config as JSON and exit"
    )
    train.add_argument(
        "--init-from",
        metavar="CHECKPOINT",
        help="start the networks from a checkpoint (or run directory) of the same robot: a warm start "
        "from an easier task",
    )
    train.add_argument(
        "--init-from-rigid",
        metavar="CHECKPOINT",
        help="start a spine run from a rigid-trunk checkpoint (or run directory): its leg weights, the "
        "spine's inputs weighing nothing and its outputs at zero (the spine held straight), their "
        "noise std init_spine_std",
    )
    train.add_argument("--no-progress", action="store_true", help="no progress bar")
    train.set_defaults(func=_cmd_train)

    export_run = sub.add_parser(
        "export",
        help="make a policy folder from a run: ONNX + policy.json, checkpoint, config, commands, curves",
        description="Export a checkpoint of a scheetah train run (default: its newest) into --out: "
        "policy.onnx and policy.json (what eval, play and other programs load), the checkpoint, the run's "
        "config.json and commands.txt, and curves.png. This is how policies/<task>-<robot>/ are made.",
    )
    export_run.add_argument("run_dir", help="a run directory of scheetah train")
    export_run.add_argument("--checkpoint", help="the model_<it>.pt to export (default: the newest)")
    export_run.add_argument("--out", required=True, help="the policy folder to write")
    export_run.set_defaults(func=_cmd_export)

    from scheetah.eval.track import TrackConfig
    from scheetah.play import PlayConfig

    play = sub.add_parser(
        "play",
        help="drive a policy: the viewer and the keyboard with a display, a video without one",
        description="Drive a policy. With a display: MuJoCo's viewer, arrow keys change speed and turn, "
        "space stops. Without a display (or with --record): a video of the commanded run in --out.",
    )
    add_config_args(play, PlayConfig)
    play.set_defaults(func=_cmd_play)

    evaluate = sub.add_parser("eval", help="measure policies (experiments write results.json and plots)")
    esub = evaluate.add_subparsers(dest="experiment", required=True, parser_class=_Parser)
    track = esub.add_parser(
        "track",
        help="does a policy hold a commanded velocity without falling? (mean v_x, falls)",
        description="Robots start standing; the command ramps to (vx, vy, wz); the second half of the run "
        "is measured: mean and spread of v_x, yaw rate, falls. Writes results.json and track.png.",
    )
    add_config_args(track, TrackConfig)
    track.set_defaults(func=_cmd_eval)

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
    speed.set_defaults(func=_cmd_eval)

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
    every.set_defaults(func=_cmd_eval_all)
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
    fig8.set_defaults(func=_cmd_eval)

    turn = esub.add_parser(
        "turn",
        help="the highest yaw rate a policy holds, in place and at 1 m/s (paper IV-B.1)",
        description="The speed protocol with the yaw-rate command, for v_x = 0 and v_x = --moving-vx: the "
        "median over trials of the highest held yaw rate. Writes results.json and turn.png.",
    )
    add_config_args(turn, TurnConfig, choices={"engine": ("mujoco", "bullet")})
    turn.set_defaults(func=_cmd_eval)

    righting = esub.add_parser(
        "righting",
        help="aerial self-righting from 2 m: success rate per initial orientation (paper IV-C)",
        description="Drops from --height with (roll, pitch) = (0, 90), (135, 45), (180, 0) degrees, random "
        "yaw, noise on roll and pitch, joints at default +- 0.1 rad. Success: upright within 25 degrees on "
        "three feet after --seconds, no trunk or spine-link contact. Writes results.json and righting.png.",
    )
    add_config_args(righting, RightingConfig, choices={"engine": ("mujoco", "bullet")})
    righting.set_defaults(func=_cmd_eval)

    curves = sub.add_parser(
        "curves",
        help="plot a run's TensorBoard curves (rewards, curriculum) to a PNG and print its milestones",
        description="Plot a run's TensorBoard curves to a PNG, then print, for each curriculum milestone "
        "(2, 4, 6 m/s; 2, 4, 6 rad/s where the yaw range grows), the first iteration whose command range "
        "reached it, the policy steps and the training hours it took.",
    )
    curves.add_argument("run_dir", help="a run directory of scheetah train")
    curves.add_argument("--out", help="PNG to write (default: RUN_DIR/curves.png)")
    curves.set_defaults(func=_cmd_curves)

    model = sub.add_parser("model", help="the robot model: export it, write its files, describe it")
    msub = model.add_subparsers(dest="model_command", required=True, parser_class=_Parser)
    export = msub.add_parser(
        "export",
        help="write one standalone MJCF or URDF file of a robot variant",
        description="Write one standalone file: MJCF (robot on a floor, loads with "
        "mujoco.MjModel.from_xml_path) or URDF (loads with pybullet.loadURDF).",
    )
    export.add_argument("--robot", choices=VARIANTS, default="spine", help="robot variant (default: spine)")
    export.add_argument(
        "--format", choices=("mjcf", "urdf"), default="mjcf", help="file format (default: mjcf)"
    )
    export.add_argument("--out", required=True, help="file to write")
    export.set_defaults(func=_cmd_model_export)

    write = msub.add_parser(
        "write",
        help="regenerate the committed model folders (robot.xml, scene.xml, robot.urdf per variant)",
    )
    write.add_argument("--dir", default="models", help="where the model folders go (default: models)")
    write.set_defaults(func=_cmd_model_write)

    info = msub.add_parser("info", help="print the compiled model's mass, joints and bodies as JSON")
    info.add_argument("--robot", choices=VARIANTS, default="spine", help="robot variant (default: spine)")
    info.set_defaults(func=_cmd_model_info)
    return parser


def _viewer_gl(argv: list[str]) -> None:
    """`scheetah play` with a display opens MuJoCo's GLFW viewer: rendering must then not be set to
    EGL (the default for offscreen use), or the process crashes on exit. It has to be chosen before
    the parser's imports load mujoco."""
    from scheetah.play import has_display

    if argv[:1] == ["play"] and "--record" not in argv and has_display():
        os.environ["MUJOCO_GL"] = "glfw"
        os.environ.pop("PYOPENGL_PLATFORM", None)


def main(argv: list[str] | None = None) -> int:
    _viewer_gl(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except BrokenPipeError:  # output piped into `head` and closed: not an error
        sys.stderr = open(os.devnull, "w")  # noqa: SIM115
        return 0
    except (UserError, ValueError, OSError) as exc:
        print(f"scheetah {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"scheetah {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
