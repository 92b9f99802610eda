"""``scheetah analyse``: measurements that explain a training result or a policy's limits.

Each analysis is one module of ``scheetah.analyse`` listed in ``ANALYSES``; the module defines
``add_parser(asub, parser_class)``, which adds its subcommand and sets its ``func``. Its results go
to stdout as short lines and, with ``--json FILE``, as JSON.
"""

from __future__ import annotations

import importlib

ANALYSES: dict[str, str] = {
    "noise": "scheetah.analyse.noise",
    "motors": "scheetah.analyse.motors",
    "rewards": "scheetah.analyse.rewards",
    "stance": "scheetah.analyse.stance",
    "turn": "scheetah.analyse.turn",
    "offsets": "scheetah.analyse.offsets",
    "tracking": "scheetah.analyse.tracking",
    "physics": "scheetah.analyse.physics",
    "score": "scheetah.analyse.score",
}
"""Subcommand name -> the module that implements it."""


def add_analyse_parser(sub, parser_class) -> None:
    analyse = sub.add_parser(
        "analyse", help="measurements that explain a training result or a policy's limits"
    )
    asub = analyse.add_subparsers(dest="analysis", required=True, parser_class=parser_class)
    for module in ANALYSES.values():
        importlib.import_module(module).add_parser(asub, parser_class)
