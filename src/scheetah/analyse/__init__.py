"""Analyses behind ``scheetah analyse``: each module one measurement, with its config and
``add_parser`` (registered in ``scheetah.commands.analyse.ANALYSES``)."""

from __future__ import annotations

import json


def write_json(result: dict, path: str | None) -> None:
    """``result`` as JSON into ``path`` (``--json``), when one was given."""
    if path:
        from scheetah.checks import writable_file

        writable_file(path, "--json").write_text(json.dumps(result, indent=2, default=str))
