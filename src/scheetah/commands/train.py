"""``scheetah train``, ``scheetah export`` and ``scheetah curves``: runs, policy folders, curves."""

from __future__ import annotations

import argparse
import json
import os
import shutil
from dataclasses import replace
from pathlib import Path

from scheetah.commands.args import CurvesArgs, ExportArgs
from scheetah.commands.train_args import TrainArgs
from scheetah.config import add_config_args, config_from_args
from scheetah.errors import UserError

RESUME_FIXED = ("set", "init_from", "init_from_rigid", "num_envs", "seed", "save_interval")
"""Options a resumed run cannot change: its config.json is the run's truth."""


def _resumed_config(args: TrainArgs):
    from scheetah.train.run import load_run_config

    run_dir = Path(args.resume)
    cfg = load_run_config(run_dir)
    if (args.task and args.task != cfg.task) or (args.robot and args.robot != cfg.env.robot):
        raise UserError(
            f"--resume {run_dir} is a {cfg.task} run of --robot {cfg.env.robot}, "
            f"not {args.task} / {args.robot}"
        )
    fixed = args.given(RESUME_FIXED)
    if fixed:
        raise UserError(
            f"{', '.join(fixed)} cannot change a run being resumed (its config.json is the run's truth)"
        )
    return cfg


def _new_config(args: TrainArgs):
    from scheetah.tasks import make_task
    from scheetah.train import overrides

    cfg = make_task(args.task, args.robot or "spine")
    env, ppo = cfg.env, cfg.ppo
    for name, value in (("num_envs", args.num_envs), ("seed", args.seed)):
        if value is not None:
            env = overrides.set_field(env, name, value, f"--{name.replace('_', '-')}")
    if args.save_interval is not None:
        ppo = overrides.set_field(ppo, "save_interval", args.save_interval, "--save-interval")
    cfg = replace(cfg, env=env, ppo=ppo)
    for assignment in args.set:
        cfg = overrides.apply(cfg, assignment)
    return cfg


def _warm_start_config(cfg, args: TrainArgs):
    """``cfg`` with ``--init-from`` / ``--init-from-rigid``, checked (the checkpoint read safely)."""
    from scheetah.train.run import load_init

    if args.init_from and args.init_from_rigid:
        raise UserError("give one of --init-from and --init-from-rigid")
    if cfg.init_optimizer and not args.resume and not args.init_from:
        raise UserError("init_optimizer=true takes --init-from's optimizer: give --init-from")
    if cfg.init_curriculum and not args.resume and not args.init_from:
        raise UserError("init_curriculum=true takes --init-from's curriculum: give --init-from")
    for name in ("init_optimizer", "init_curriculum"):
        if getattr(cfg, name) and args.init_from_rigid:
            raise UserError(f"{name}=true needs --init-from (same robot), not --init-from-rigid")
    if args.init_from_rigid:
        if cfg.env.robot != "spine":
            raise UserError("--init-from-rigid starts a --robot spine run; a rigid run takes --init-from")
        cfg = replace(cfg, init_from_rigid=True)
    init_from = args.init_from_rigid or args.init_from
    if init_from:
        flag = "--init-from-rigid" if cfg.init_from_rigid else "--init-from"
        if not Path(init_from).exists():
            raise UserError(f"{flag} {init_from}: no such checkpoint or run directory")
        robot = "rigid" if cfg.init_from_rigid else cfg.env.robot
        cfg = replace(cfg, init_from=str(load_init(Path(init_from), robot, flag)[0]))
    return cfg


def train_config(args: TrainArgs):
    """The run's config from the command line (a resumed run's from its config.json), checked."""
    from scheetah.train import overrides

    cfg = _resumed_config(args) if args.resume else _new_config(args)
    if args.iterations is not None:
        cfg = overrides.set_field(cfg, "iterations", args.iterations, "--iterations")
    cfg = overrides.run_options(cfg, args.threads, args.compile, args.backend, args.device)
    return _warm_start_config(cfg, args)


def cmd_train(parsed: argparse.Namespace) -> int:
    from scheetah.commands import recipes
    from scheetah.config import config_from_args

    args = config_from_args(TrainArgs, parsed)
    if args.list_recipes:  # before torch and rsl-rl are imported: a listing takes a second
        return recipes.list_recipes()
    from scheetah.checks import writable_dir
    from scheetah.train.folders import new_run_dir, record
    from scheetah.train.run import config_to_dict, train

    if args.recipe or (args.resume and (Path(args.resume) / "recipe.json").is_file()):
        if args.task:
            raise UserError(f"give TASK or --recipe, not both (a recipe names its tasks: {args.task})")
        return recipes.cmd_recipe(args)
    if args.smoke:
        raise UserError("--smoke runs a recipe's stages: give --recipe NAME")
    if not args.task and not args.resume:
        raise UserError("give a TASK (gallop, turn, righting) or --recipe NAME (see --list-recipes)")
    cfg = train_config(args)
    if args.print_config:
        print(json.dumps(config_to_dict(cfg), indent=2))
        return 0
    rank = int(os.environ.get("RANK", "0"))  # under torchrun only rank 0 writes the run directory
    created = False
    if args.resume:
        run_dir = Path(args.resume)
    elif rank == 0:
        run_dir, created = (
            new_run_dir(writable_dir(args.log_dir, "--log-dir"), f"{cfg.task}-{cfg.env.robot}"),
            True,
        )
        print(f"run: {run_dir}", flush=True)
    else:  # the other ranks write nothing; their run_dir only names what rank 0 exports
        run_dir = Path(args.log_dir) / f"{cfg.task}-{cfg.env.robot}"
    try:
        out = train(
            cfg, run_dir, resume=bool(args.resume), show_progress=args.progress,
            on_ready=lambda: record(run_dir, cfg, rank),
        )  # fmt: skip
    except KeyboardInterrupt as exc:
        print(
            f"scheetah train: {exc or 'interrupted'}; "
            f"resume with: scheetah train {cfg.task} --resume {run_dir}"
        )
        return 130
    except BaseException:
        if created and not (run_dir / "config.json").exists():
            shutil.rmtree(run_dir, ignore_errors=True)  # refused before it began: leave nothing
        raise
    if rank == 0:
        print(f"policy: {out / 'policy.onnx'}\nlayout: {out / 'policy.json'}")
    return 0


def cmd_export(args: argparse.Namespace) -> int:
    from scheetah.train.run import export_checkpoint, newest_checkpoint

    args = config_from_args(ExportArgs, args)
    run_dir = Path(args.run_dir)
    if not run_dir.is_dir():
        raise UserError(f"{run_dir} is not a run directory")
    checkpoint = Path(args.checkpoint) if args.checkpoint else newest_checkpoint(run_dir)
    if checkpoint is None or not checkpoint.is_file():
        raise UserError(f"{args.checkpoint or run_dir}: no checkpoint (model_*.pt) to export")
    out = Path(args.out)
    if out.exists() and any(out.glob("model_*.pt")) and not (out / checkpoint.name).exists():
        raise UserError(f"--out {out} already holds another checkpoint; remove it or choose another folder")
    from scheetah.checks import writable_dir

    writable_dir(out, "--out")
    export_checkpoint(run_dir, checkpoint, out)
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


def cmd_curves(args: argparse.Namespace) -> int:
    from scheetah.train.curves import milestone_lines, milestones, plot, read_scalars

    args = config_from_args(CurvesArgs, args)
    run_dirs = [Path(d) for d in args.run_dir]
    for run_dir in run_dirs:
        if not (run_dir / "config.json").is_file():
            raise UserError(f"{run_dir} is not a run directory (no config.json)")
    if len(run_dirs) > 1:
        from scheetah.checks import writable_file
        from scheetah.train.curves import ceiling_table, compare, run_labels

        print(compare(run_dirs, writable_file(args.out or "curriculum.png", "--out")))
        print("\n".join(ceiling_table(run_dirs, run_labels(run_dirs))))
        return 0
    run_dir = run_dirs[0]
    scalars = read_scalars(run_dir)
    print(plot(run_dir, Path(args.out) if args.out else run_dir / "curves.png", scalars))
    for line in milestone_lines(milestones(run_dir, scalars)):
        print(line)
    return 0


def add_train_parser(sub) -> None:
    train = sub.add_parser(
        "train",
        help="train a task with PPO (rsl-rl) into a run directory; --resume continues one",
        description="Train TASK for --robot with rsl-rl's PPO. Writes a run directory (config.json, "
        "TensorBoard events, atomic checkpoints every --save-interval iterations and on Ctrl-C/SIGTERM, "
        "and at the end exported/policy.onnx + exported/policy.json). Any config field can be set with "
        "--set KEY=VALUE (see --print-config for the keys).",
    )
    add_config_args(train, TrainArgs)
    train.set_defaults(func=cmd_train)


def add_run_parsers(sub) -> None:
    """``export`` and ``curves``: what is made from a finished or running run directory."""
    add_export_parser(sub)
    add_curves_parser(sub)


def add_export_parser(sub) -> None:
    export_run = sub.add_parser(
        "export",
        help="make a policy folder from a run: ONNX + policy.json, checkpoint, config, commands, curves",
        description="Export a checkpoint of a scheetah train run (default: its newest) into --out: "
        "policy.onnx and policy.json (what eval, play and other programs load), the checkpoint, the run's "
        "config.json and commands.txt, and curves.png. This is how policies/<task>-<robot>/ are made.",
    )
    add_config_args(export_run, ExportArgs)
    export_run.set_defaults(func=cmd_export)


def add_curves_parser(sub) -> None:
    curves = sub.add_parser(
        "curves",
        help="plot a run's TensorBoard curves (rewards, curriculum) to a PNG and print its milestones",
        description="Plot a run's TensorBoard curves to a PNG, then print, for each curriculum milestone "
        "(2, 4, 6 m/s; 2, 4, 6 rad/s where the yaw range grows), the first iteration whose command range "
        "reached it, the policy steps and the training hours it took. Given several runs, plot their "
        "command ceilings against policy steps on one PNG instead.",
    )
    add_config_args(curves, CurvesArgs)
    curves.set_defaults(func=cmd_curves)
