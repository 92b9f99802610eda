"""``scheetah train --recipe NAME``: every stage of a recipe, from nothing to a policy folder.

Each stage is an ordinary run directory inside the recipe run, trained and resumed by the same
code as ``scheetah train TASK``; a stage that has finished is never trained again, so ``--resume``
after an interruption anywhere (SIGKILL included) goes on from the newest checkpoint of the stage
it was in.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import TYPE_CHECKING

from scheetah.train import recipe as rc

if TYPE_CHECKING:
    from scheetah.commands.train_args import TrainArgs


def list_recipes() -> int:
    for name in rc.names():
        r = rc.load(name)
        print(f"{name}: {r.description}")
        for i, s in enumerate(r.stages):
            start = "from scratch" if s.start == "scratch" else f"from stage {s.start}"
            print(f"  {i + 1}. {s.name}: {s.task}, {s.iterations} iterations x {s.num_envs} robots, {start}")
        print(f"  budget: {r.policy_steps() / 1e6:.1f} M policy steps per robot")
    return 0


def _finished(run_dir: Path) -> bool:
    return (run_dir / "summary.json").is_file() and (run_dir / "exported" / "policy.json").is_file()


def _run_options(cfg, options: dict):
    """``cfg`` with the options that change how a stage runs, not what it learns
    (``train.overrides.run_options``): a resumed stage takes them as a new one does."""
    from scheetah.train.overrides import run_options

    return run_options(cfg, **options)


def _train_stage(recipe: rc.Recipe, index: int, robot: str, seed: int, smoke: bool, recipe_dir: Path,
                 show_progress: bool, options: dict) -> Path:  # fmt: skip
    from scheetah.train.folders import record
    from scheetah.train.run import load_run_config, train

    stage = recipe.stages[index]
    run_dir = rc.stage_dir(recipe_dir, index, stage)
    if _finished(run_dir):
        return run_dir
    print(f"stage {index + 1}/{len(recipe.stages)}: {stage.name} ({stage.task}) in {run_dir}", flush=True)
    if (run_dir / "config.json").is_file():
        cfg = _run_options(load_run_config(run_dir), options)
        train(
            cfg, run_dir, resume=True, show_progress=show_progress, on_ready=lambda: record(run_dir, cfg, 0)
        )
        return run_dir
    shutil.rmtree(run_dir, ignore_errors=True)  # stopped before its first check passed: nothing to keep
    run_dir.mkdir(parents=True)
    cfg = _run_options(rc.stage_config(recipe, index, robot, seed, smoke, recipe_dir), options)
    train(cfg, run_dir, show_progress=show_progress, on_ready=lambda: record(run_dir, cfg, 0))
    return run_dir


def _stage_totals(run_dir: Path) -> tuple[int, float, dict]:
    """(policy steps, training hours, curriculum milestones) of one finished stage."""
    from scheetah.train.curves import milestones, read_scalars

    cfg = json.loads((run_dir / "config.json").read_text())
    per_it = int(cfg["env"]["num_envs"]) * int(cfg["ppo"]["num_steps_per_env"])
    scalars = read_scalars(run_dir)
    seconds = sum(
        t for tag in ("Perf/collection_time", "Perf/learning_time") for _, t in scalars.get(tag, [])
    )
    return int(cfg["iterations"]) * per_it, seconds / 3600, {"rows": milestones(run_dir, scalars)}


def training_json(recipe: rc.Recipe, robot: str, seed: int, stage_dirs: list[Path]) -> dict:
    """What the policy folder says of how it was made: the recipe, robot, seed, policy steps and
    hours over every stage, and the policy steps (counted over every stage before) at which the
    curriculum first reached 2, 4 and 6 (m/s for the gallop, rad/s for the turn; null where
    never), in any stage of the last stage's task: a gallop recipe whose second stage opens the
    whole range counts a level from where its first stage reached it."""
    steps, hours = 0, 0.0
    task = recipe.stages[-1].task
    command = "max_ang_vel_z" if task == "turn" else "max_lin_vel_x"
    steps_to: dict[str, int | None] = {}
    for stage, d in zip(recipe.stages, stage_dirs, strict=True):
        s, h, m = _stage_totals(d)
        for r in m["rows"] if stage.task == task else []:
            level = f"{r['level']:g}"
            if r["command"] == command and steps_to.get(level) is None:
                steps_to[level] = steps + r["policy_steps"] if r["iteration"] is not None else None
        steps, hours = steps + s, hours + h
    return {"recipe": recipe.name, "robot": robot, "seed": seed, "policy_steps": steps,
            "hours": round(hours, 3), "steps_to": steps_to}  # fmt: skip


def run(recipe_dir: Path, show_progress: bool = True, options: dict | None = None) -> Path:
    """Train every stage of the recipe run in ``recipe_dir`` still to do; returns its policy folder."""
    from scheetah.train.curves import plot
    from scheetah.train.run import export_checkpoint, newest_checkpoint

    recipe, robot, seed, smoke = rc.read_truth(recipe_dir)
    dirs = [
        _train_stage(recipe, i, robot, seed, smoke, recipe_dir, show_progress, options or {})
        for i in range(len(recipe.stages))
    ]
    last, policy = dirs[-1], recipe_dir / "policy"
    ckpt = newest_checkpoint(last)
    export_checkpoint(last, ckpt, policy)
    shutil.copy2(ckpt, policy / ckpt.name)
    shutil.copy2(last / "config.json", policy / "config.json")
    plot(last, policy / "curves.png")
    if (last / "commands.txt").is_file():
        shutil.copy2(last / "commands.txt", policy / "commands.txt")
    made = training_json(recipe, robot, seed, dirs)
    (policy / "training.json").write_text(json.dumps(made, indent=2))
    (policy / "README.md").write_text(policy_readme(recipe, made, ckpt.name, smoke))
    return policy


def policy_readme(recipe: rc.Recipe, made: dict, checkpoint: str, smoke: bool = False) -> str:
    """The policy folder's README: what the policy is, the one command that makes it, its stages,
    its cost and curriculum milestones (``made``: its training.json), and its files."""
    from scheetah.eval.registry import experiment_for_task

    robot, seed, task = made["robot"], made["seed"], recipe.stages[-1].task
    experiment = experiment_for_task(task)[0].name
    seed_flag = (f" --seed {seed}" if seed else "") + (" --smoke" if smoke else "")
    rows = [
        f"| {i + 1}. {s.name} | {s.task} | {rc.SMOKE_ITERATIONS if smoke else s.iterations} × "
        f"{rc.SMOKE_ENVS if smoke else s.num_envs} | {s.start} |"
        for i, s in enumerate(recipe.stages)
    ]
    levels = ", ".join(
        f"{k}: {v / 1e6:.1f} M" if v is not None else f"{k}: never" for k, v in made["steps_to"].items()
    )
    unit = "rad/s" if task == "turn" else "m/s"
    return "\n".join([
        f"# {recipe.name}-{robot}: {recipe.description}", "",
        f"Made from nothing by `scheetah train --recipe {recipe.name} --robot {robot}{seed_flag}`"
        f" ({made['policy_steps'] / 1e6:.1f} M policy steps, {made['hours']:.2f} h of collection and"
        " learning); the recipe is `scheetah/recipes/" + recipe.name + ".toml`, where each setting"
        " says why it is there.", "",
        "| stage | task | iterations × robots | networks start from |", "| --- | --- | --- | --- |",
        *rows, "",
        f"Curriculum (policy steps at which the commanded range reached each level, {unit}): "
        f"{levels or 'none grows in this task'}.", "",
        f"Measure it: `scheetah eval {experiment} --policy <this folder> --out <dir>`.", "",
        f"Files: `policy.onnx` + `policy.json` (the exported policy: what eval, play and other programs"
        f" load), `{checkpoint}` (the last stage's checkpoint), `config.json` (its resolved config),"
        " `commands.txt`, `curves.png` (its training curves), `training.json` (the numbers above).", "",
    ])  # fmt: skip


def cmd_recipe(args: TrainArgs) -> int:
    from scheetah.checks import writable_dir
    from scheetah.errors import UserError
    from scheetah.train.folders import new_run_dir

    fixed = ("set", "init_from", "init_from_rigid", "iterations", "num_envs", "save_interval")
    if args.resume:
        fixed += ("recipe", "robot", "seed", "smoke")
    given = args.given(fixed)
    if given:
        why = "its recipe.json is the run's truth" if args.resume else "a recipe sets these itself"
        raise UserError(f"{', '.join(given)}: {why}")
    if args.resume:
        recipe_dir = Path(args.resume)
    else:
        recipe = rc.load(args.recipe)
        robot = args.robot or "spine"
        name = f"recipe-{recipe.name}-{robot}" + ("-smoke" if args.smoke else "")
        recipe_dir = new_run_dir(writable_dir(args.log_dir, "--log-dir"), name)
        rc.write_truth(recipe_dir, recipe, robot, args.seed or 0, args.smoke)
    print(f"recipe run: {recipe_dir}", flush=True)
    try:
        options = {
            "threads": args.threads,
            "compile": args.compile,
            "backend": args.backend,
            "device": args.device,
        }
        policy = run(recipe_dir, show_progress=args.progress, options=options)
    except KeyboardInterrupt as exc:
        print(f"scheetah train: {exc or 'interrupted'}; resume with: scheetah train --resume {recipe_dir}")
        return 130
    print(f"policy: {policy}")
    return 0
