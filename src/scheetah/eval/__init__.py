"""Measuring instruments: experiments run on policies, results as JSON first, pictures second."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path


def out_folder(path: Path | str, names: Iterable[str] = (), flag: str = "--out") -> Path:
    """``path`` as a folder that can be written (made if missing) where each of ``names`` can be
    written too, or a one-line ``OutputError``. Experiments call it before they simulate: a bad
    ``--out`` found when the results are written would throw the whole run away."""
    from scheetah.checks import writable_dir, writable_file

    out = writable_dir(path, flag)
    for name in names:
        writable_file(out / name, flag)
    return out
