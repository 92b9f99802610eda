"""Analyses behind ``scheetah analyse``: each module one measurement, with its config and
``add_parser`` (registered in ``scheetah.commands.analyse.ANALYSES``); what their commands share
is here."""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable
from dataclasses import dataclass, field


def write_json(result: dict, path: str | None) -> None:
    """``result`` as JSON into ``path`` (``--json``), when one was given."""
    if path:
        from scheetah.checks import writable_file

        writable_file(path, "--json").write_text(json.dumps(result, indent=2, default=str))


def measured(cls: type, measure: Callable, args: argparse.Namespace, **overrides) -> tuple:
    """``(cfg, measure(cfg))``: the config built from the command line (``overrides`` on top), the
    ``--json`` file checked before the work, a policy that cannot be read a one-line error."""
    from scheetah.checks import writable_file
    from scheetah.config import config_from_args
    from scheetah.errors import UserError
    from scheetah.policy import PolicyError

    cfg = config_from_args(cls, args, **overrides)
    if getattr(args, "json", None):
        writable_file(args.json, "--json")  # before the rollouts, which take a while
    try:
        return cfg, measure(cfg)
    except PolicyError as exc:
        raise UserError(str(exc)) from None


def run_and_checkpoint(run: str, ckpt: str | None):
    """A training run's task config (its config.json) and its checkpoint to measure (``ckpt``, or
    the run's newest); none to measure is a one-line error."""
    from pathlib import Path

    from scheetah import checkpoint
    from scheetah.errors import UserError
    from scheetah.train.run import load_run_config

    task = load_run_config(Path(run))
    path = Path(ckpt) if ckpt else checkpoint.newest(Path(run))
    if path is None or not path.is_file():
        raise UserError(f"{ckpt or run}: no checkpoint (model_*.pt) to measure")
    return task, path


def restored(task, path):
    """The env of ``task`` and a runner with the checkpoint at ``path`` loaded (its curriculum too)."""
    import contextlib
    import io

    from scheetah.envs.locomotion import LocomotionEnv
    from scheetah.train.run import Runner

    with contextlib.redirect_stdout(io.StringIO()):  # rsl-rl prints the networks
        env = LocomotionEnv(task.env)
        runner = Runner(env, task, log_dir=None)
    runner.restore(path)
    return env, runner


@dataclass(frozen=True)
class OutputArgs:
    """What every analysis writes besides its printout (not part of the measurement's config)."""

    json: str | None = field(default=None, metadata={"metavar": "FILE"})
    """also write the numbers as JSON"""


def add_analysis(asub, name: str, cls: type, func: Callable, help: str, description: str,
                 extra: tuple[type, ...] = ()) -> argparse.ArgumentParser:  # fmt: skip
    """The subcommand ``name``: one argument per field of ``cls`` (its policy or run a positional
    one, by the field's metadata), then those of each ``extra`` dataclass and ``--json FILE``, run by
    ``func``."""
    from scheetah.config import add_config_args

    parser = asub.add_parser(name, help=help, description=description)
    for klass in (cls, *extra, OutputArgs):
        add_config_args(parser, klass)
    parser.set_defaults(func=func)
    return parser
