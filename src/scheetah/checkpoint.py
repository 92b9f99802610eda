"""Reading and writing training checkpoints (``model_<iteration>.pt``) safely.

A checkpoint is a file users pass to each other, so reading one must never run code: every load
goes through :func:`load`, which uses ``torch.load(weights_only=True)`` (tensors, numbers, strings,
lists, dicts and nothing else; a pickle that names any other object is refused before anything of
it runs). Every write goes through :func:`save`: a temporary file, flushed to disk, renamed over the
target and the folder flushed, so that a crash or a power cut leaves either the old file or the
whole new one.
"""

from __future__ import annotations

import os
import pickle
import re
import zipfile
from pathlib import Path

import torch

from scheetah.errors import InputError

NAME = re.compile(r"^model_(\d+)\.pt$")
TEMP = re.compile(r"^model_\d+\.pt\.tmp\d+$")


class CheckpointError(InputError):
    """A checkpoint that cannot be used: unreadable, or holding objects other than plain data."""


def load(path: Path | str, map_location: str = "cpu") -> dict:
    """The checkpoint's contents as plain data, or a one-line :class:`CheckpointError`."""
    path = Path(path)
    try:
        data = torch.load(str(path), weights_only=True, map_location=map_location)
    except pickle.UnpicklingError:
        raise CheckpointError(
            f"{path}: refused, it holds objects other than tensors and plain data "
            "(a checkpoint that could run code when loaded)"
        ) from None
    except (RuntimeError, EOFError, OSError, zipfile.BadZipFile, ValueError) as exc:
        raise CheckpointError(f"{path}: not a readable checkpoint ({type(exc).__name__})") from None
    if not isinstance(data, dict):
        raise CheckpointError(f"{path}: not a scheetah checkpoint (holds a {type(data).__name__})")
    return data


def save(data: dict, path: Path | str) -> None:
    """Write ``data`` to ``path`` atomically and durably."""
    path = Path(path)
    tmp = path.with_name(f"{path.name}.tmp{os.getpid()}")
    with open(tmp, "wb") as f:
        torch.save(data, f)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
    fd = os.open(path.parent, os.O_RDONLY)
    try:
        os.fsync(fd)  # the rename itself reaches the disk
    finally:
        os.close(fd)


def iteration(path: Path) -> int | None:
    """The iteration in a checkpoint's file name, or None for another name."""
    m = NAME.match(path.name)
    return int(m.group(1)) if m else None


def newest(run_dir: Path) -> Path | None:
    """The highest-numbered ``model_<it>.pt`` of a run directory (readable or not)."""
    found = [(it, p) for p in run_dir.glob("model_*.pt") if (it := iteration(p)) is not None]
    return max(found)[1] if found else None


def newest_readable(run_dir: Path, warn=print) -> tuple[Path, dict] | None:
    """The newest checkpoint of ``run_dir`` that loads, with its contents; each newer one that
    does not is reported through ``warn`` and skipped. Stale temporary files of interrupted writes
    are removed. None when no checkpoint loads."""
    for tmp in run_dir.glob("model_*.pt.tmp*"):
        if TEMP.match(tmp.name):
            tmp.unlink(missing_ok=True)
    found = sorted(
        ((it, p) for p in run_dir.glob("model_*.pt") if (it := iteration(p)) is not None), reverse=True
    )
    for _, path in found:
        try:
            return path, load(path)
        except CheckpointError as exc:
            warn(f"warning: skipping {exc}")
    return None
