"""Run directories: their names, and what a run records of the commands that made it."""

from __future__ import annotations

import datetime
import json
import os
import shlex
import sys
from pathlib import Path

from scheetah.errors import UserError
from scheetah.train.config_io import config_to_dict


def new_run_dir(log_dir: Path, name: str) -> Path:
    """A run directory of its own: ``NAME-<stamp>``, with ``-2``, ``-3``, ... for runs started in
    the same second (``mkdir`` is atomic, so two processes never take the same one)."""
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    log_dir.mkdir(parents=True, exist_ok=True)
    for n in range(1, 1000):
        run_dir = log_dir / (f"{name}-{stamp}" if n == 1 else f"{name}-{stamp}-{n}")
        try:
            run_dir.mkdir()
            return run_dir
        except FileExistsError:
            continue
    raise UserError(f"--log-dir {log_dir}: no free run directory name for {name}-{stamp}")


def record(run_dir: Path, cfg, rank: int) -> None:
    """Write config.json and append the command line to commands.txt: done only once the run has
    passed every check, so a refused command changes nothing in the run directory."""
    if rank != 0:
        return
    write_atomic(run_dir / "config.json", json.dumps(config_to_dict(cfg), indent=2))
    with open(run_dir / "commands.txt", "a") as log:  # the exact commands that made this run
        stamp = datetime.datetime.now().isoformat(timespec="seconds")
        log.write(f"{stamp}  scheetah {' '.join(shlex.quote(a) for a in sys.argv[1:])}\n")


def write_atomic(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    tmp.write_text(text)
    tmp.replace(path)
