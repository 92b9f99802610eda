"""``scheetah eval seeds``: one recipe trained on several seeds, measured side by side.

A training result is one draw: a recipe run on another seed can end a few tenths of a m/s apart.
This runs each run's policy through the experiment of its task (the gallop's top speed, the
turn's yaw rates, the righting rates; the numbers ``eval all`` compares between engines), then
reports per recipe and robot every seed, the mean, the spread and the median seed (the one to
ship, never the best), and where both robots ran the same seeds, the spine's gain over the rigid
twin seed by seed.
"""

from __future__ import annotations

import json
import statistics
from dataclasses import dataclass, field
from pathlib import Path

from scheetah import checks as C
from scheetah.errors import InputError
from scheetah.sim.base import BACKEND_RULES, BackendOptions

OUTPUTS = ("seeds.json",)


@dataclass(frozen=True)
class SeedsConfig(BackendOptions):
    """A recipe's runs on several seeds."""

    RULES = {**BACKEND_RULES, "trials": C.non_negative}

    runs: tuple[str, ...] = field(default=(), metadata={"positional": True, "required": True})
    """Recipe run directories (each with policy/training.json, as scheetah train --recipe writes
    them) or policy folders holding training.json."""
    trials: int = 0
    """Trials per policy; 0: each experiment's quick default, as eval all takes."""
    out: str = "out/seeds"
    """Folder for <run>/results.json of each policy and seeds.json."""


def policy_folder(run: Path) -> tuple[Path, dict]:
    """The policy folder of a recipe run (or the folder itself) and its training.json, or a one-line
    error naming what is missing."""
    for folder in (run / "policy", run):
        made = folder / "training.json"
        if made.is_file():
            try:
                data = json.loads(made.read_text())
            except (OSError, ValueError) as exc:
                raise InputError(f"{made}: not readable as JSON ({exc})") from None
            missing = [k for k in ("recipe", "robot", "seed") if k not in data]
            if missing:
                raise InputError(f"{made}: no {', '.join(missing)}")
            return folder, data
    raise InputError(
        f"{run}: no policy/training.json (a finished scheetah train --recipe run) nor training.json"
    )


def summarise(values: dict[int, float]) -> dict:
    """Per-seed values of one number: the mean, the sample standard deviation, the range and the
    median seed (with an even count the lower of the middle two: a seed that was run)."""
    seeds = sorted(values, key=lambda s: (values[s], s))
    ordered = [values[s] for s in seeds]
    return {
        "by_seed": {str(s): values[s] for s in sorted(values)},
        "mean": statistics.fmean(ordered),
        "std": statistics.stdev(ordered) if len(ordered) > 1 else 0.0,
        "min": ordered[0],
        "max": ordered[-1],
        "median_seed": seeds[(len(seeds) - 1) // 2],
    }


def gains(spine: dict[int, float], rigid: dict[int, float]) -> dict | None:
    """The spine's gain over the rigid twin, (spine - rigid) / rigid, on the seeds both ran (and
    where the rigid's number is not 0: a rate the rigid never reaches has no ratio)."""
    shared = sorted(s for s in set(spine) & set(rigid) if rigid[s] != 0)
    if not shared:
        return None
    return summarise({s: (spine[s] - rigid[s]) / rigid[s] for s in shared})


def _measure(folder: Path, out: Path, cfg: SeedsConfig, progress) -> tuple[str, dict]:
    """The experiment of the policy's task on it: its name and the numbers it compares."""
    from scheetah.eval.progress import Bar
    from scheetah.eval.registry import experiment_for_task
    from scheetah.policy import Policy

    task = Policy(folder).task
    try:
        experiment, run = experiment_for_task(task)
    except KeyError:
        raise InputError(f"{folder}: its policy.json's task {task!r} has no experiment") from None
    module, config_cls = experiment.load()
    # no video: a comparison of numbers (every experiment a task is measured by films by default)
    run_cfg = config_cls(policy=str(folder), trials=cfg.trials or run.trials, out=str(out),
                         backend=cfg.backend, device=cfg.device, video=False)  # fmt: skip
    result = module.evaluate(run_cfg, progress=Bar(log=progress, enabled=False))
    return experiment.name, {k: float(result[k]) for k in experiment.compared}


def run_seeds(cfg: SeedsConfig, progress=print) -> dict:
    """Measure every run of ``cfg`` and write ``seeds.json``; returns what it wrote."""
    from scheetah.eval import out_folder

    if not cfg.runs:
        raise InputError("no runs given: name the recipe run directories to compare")
    found = [(Path(r), *policy_folder(Path(r))) for r in cfg.runs]  # every run checked first
    out = out_folder(cfg.out, OUTPUTS)
    names = [run.resolve().name for run, _, _ in found]
    if len(set(names)) < len(names):
        raise InputError("two runs share a folder name: their results would overwrite each other")
    rows = []
    for name, (run, folder, made) in zip(names, found, strict=True):
        progress(f"{name}: {made['recipe']} {made['robot']} seed {made['seed']}")
        experiment, numbers = _measure(folder, out / name, cfg, progress)
        rows.append({"run": str(run), **{k: made[k] for k in ("recipe", "robot", "seed")},
                     "experiment": experiment, "results": numbers})  # fmt: skip
    report = {"runs": rows, "groups": group(rows)}
    (out / "seeds.json").write_text(json.dumps(report, indent=2) + "\n")
    return report


def group(rows: list[dict]) -> list[dict]:
    """Per recipe and robot: each measured number summarised over its seeds; per recipe with both
    robots, the gain of the first number on the shared seeds."""
    groups: dict[tuple[str, str], list[dict]] = {}
    for row in rows:
        groups.setdefault((row["recipe"], row["robot"]), []).append(row)
    out, first = [], {}
    for (recipe, robot), members in groups.items():
        seeds = [m["seed"] for m in members]
        if len(set(seeds)) < len(seeds):
            raise InputError(f"{recipe} {robot}: seed {max(seeds, key=seeds.count)} given twice")
        by_key = {k: {m["seed"]: m["results"][k] for m in members} for k in members[0]["results"]}
        out.append(
            {"recipe": recipe, "robot": robot, "numbers": {k: summarise(v) for k, v in by_key.items()}}
        )
        first[recipe, robot] = next(iter(by_key.items()))
    for g in out:
        if g["robot"] == "spine" and (g["recipe"], "rigid") in first:
            key, spine = first[g["recipe"], "spine"]
            if (gain := gains(spine, first[g["recipe"], "rigid"][1])) is not None:
                g["gain_over_rigid"] = {"number": key, **gain}
    return out


def lines(report: dict) -> list[str]:
    """The summary as printed: one line per recipe, robot and number, then the gains."""
    text = []
    for g in report["groups"]:
        for key, s in g["numbers"].items():
            per = ", ".join(f"seed {seed} {v:.3g}" for seed, v in s["by_seed"].items())
            text.append(f"{g['recipe']} {g['robot']} {key}: {per}; mean {s['mean']:.3g}, std {s['std']:.2g}, "
                        f"range {s['min']:.3g}-{s['max']:.3g}; median seed {s['median_seed']}")  # fmt: skip
        if "gain_over_rigid" in g:
            s = g["gain_over_rigid"]
            per = ", ".join(f"seed {seed} {100 * v:+.1f} %" for seed, v in s["by_seed"].items())
            spread = f"mean {100 * s['mean']:+.1f} %, range {100 * s['min']:+.1f} to {100 * s['max']:+.1f} %"
            text.append(f"{g['recipe']} spine over rigid ({s['number']}): {per}; {spread}")
    return text
