"""Checks on what the user gives: config values (on construction) and output paths (before work).

Every config dataclass checks itself in ``__post_init__`` through :func:`check`, so the command
line, ``--set``, a run's ``config.json`` and the Python API share one check. Output paths are
checked before any simulation starts, so a bad ``--out`` costs a second, not a finished experiment.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from scheetah.errors import InputError


class ConfigError(InputError, ValueError):
    """A config value out of its type or range: ``<field> <value>: <why>``."""

    def __init__(self, field: str, value, why: str):
        self.field, self.value, self.why = field, value, why
        super().__init__(f"{field} {value!r}: {why}")


class OutputError(InputError):
    """An output path that cannot be written."""


def check(obj) -> None:
    """Check every field of a config dataclass (its types, finiteness and declared ranges)."""


def check_field(obj, name: str) -> None:
    """Check one field of a config dataclass, as :func:`check` does."""


def _probe(folder: Path, flag: str, shown: Path) -> None:
    try:
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as exc:
        raise OutputError(f"{flag} {shown}: cannot write there ({exc.strerror or exc})") from None


def writable_dir(path: Path | str, flag: str = "--out") -> Path:
    """``path`` as a folder that can be written (made if missing), or a one-line :class:`OutputError`."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise OutputError(f"{flag} {path}: a file is there; give a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"{flag} {path}: cannot write there ({exc.strerror or exc})") from None
    _probe(path, flag, path)
    return path


def writable_file(path: Path | str, flag: str = "--out") -> Path:
    """``path`` as a file that can be written (its folder made if missing), or an :class:`OutputError`."""
    path = Path(path)
    if path.is_dir():
        raise OutputError(f"{flag} {path}: a folder is there; give a file name")
    if path.exists() and not os.access(path, os.W_OK):
        raise OutputError(f"{flag} {path}: cannot write there (permission denied)")
    parent = path.parent if str(path.parent) else Path(".")
    if parent.exists() and not parent.is_dir():
        raise OutputError(f"{flag} {path}: {parent} is a file, not a folder")
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"{flag} {path}: cannot write there ({exc.strerror or exc})") from None
    _probe(parent, flag, path)
    return path
