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
