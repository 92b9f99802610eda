"""``scheetah eval``: the paper's experiments on policy folders, one subcommand each."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from scheetah.config import add_config_args, config_from_args
from scheetah.errors import UserError
from scheetah.eval.registry import EXPERIMENTS


def _short(value) -> str:
    """One line of a result: numbers rounded, a nested table as compact JSON (results.json has all)."""
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, dict | list):
        text = json.dumps(value, separators=(", ", ": "), default=str)
        return text if len(text) <= 160 else text[:157] + "..."
    return str(value)


def cmd_eval(args: argparse.Namespace) -> int:
    from scheetah.eval import out_folder
    from scheetah.policy import PolicyError

    experiment = EXPERIMENTS[args.experiment]
    module, cls = experiment.load()
    keys = experiment.keys
    cfg = config_from_args(cls, args)
    out_folder(cfg.out, module.OUTPUTS)  # before the experiment, which writes its results last
    if (problem := cfg.problem()) is not None:
        raise UserError(problem)
    from scheetah.eval.progress import Bar

    try:
        result = module.evaluate(cfg, progress=Bar(log=lambda msg: print(msg, file=sys.stderr, flush=True)))
    except PolicyError as exc:
        raise UserError(str(exc)) from None
    for key in keys if keys is not None else [k for k in result if k != "config"]:
        print(f"{key}: {_short(result.get(key))}")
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


def cmd_eval_seeds(args: argparse.Namespace) -> int:
    from scheetah.eval.seeds import SeedsConfig, lines, run_seeds
    from scheetah.policy import PolicyError

    cfg = config_from_args(SeedsConfig, args)
    try:
        report = run_seeds(cfg, progress=lambda msg: print(msg, file=sys.stderr, flush=True))
    except PolicyError as exc:
        raise UserError(str(exc)) from None
    print("\n".join(lines(report)))
    print(f"results: {Path(cfg.out) / 'seeds.json'}")
    return 0


def add_eval_parser(sub, parser_class) -> None:
    """``scheetah eval``: one subcommand per registered experiment, then ``all``."""
    from scheetah.eval.report import AllConfig

    evaluate = sub.add_parser("eval", help="measure policies (experiments write results.json and plots)")
    esub = evaluate.add_subparsers(dest="experiment", required=True, parser_class=parser_class)
    for experiment in EXPERIMENTS.values():
        parser = esub.add_parser(experiment.name, help=experiment.help, description=experiment.description)
        add_config_args(parser, experiment.load()[1], choices=experiment.option_choices())
        parser.set_defaults(func=cmd_eval)
    every = esub.add_parser(
        "all",
        help="every experiment on the shipped policies/<task>-<robot>/ folders, and report.md",
        description="Runs speed (gallop policies), turn and figure8 (turn policies) and righting (righting "
        "policies) for spine and rigid, writes OUT/<experiment>-<robot>/results.json with plots, and "
        "OUT/report.md comparing them with the paper's MuJoCo and Isaac numbers.",
    )
    add_config_args(every, AllConfig)
    every.set_defaults(func=cmd_eval_all)
    from scheetah.eval.seeds import SeedsConfig

    seeds = esub.add_parser(
        "seeds",
        help="a recipe's runs on several seeds: every seed, the mean, the spread, the median seed",
        description="Runs each recipe run's policy through its task's experiment (gallop: top speed, "
        "turn: yaw rates, righting: success rates), writes OUT/<run>/ and OUT/seeds.json, and prints per "
        "recipe and robot every seed's numbers, their mean, standard deviation and range and the median "
        "seed (the one to ship), and where both robots ran the same seeds the spine's gain over the rigid "
        "twin seed by seed.",
    )
    add_config_args(seeds, SeedsConfig)
    seeds.set_defaults(func=cmd_eval_seeds)
