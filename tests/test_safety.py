"""No file a user is given runs code, and resume survives what a crash leaves behind.

A crafted checkpoint whose pickle would create MARKER when unpickled goes through every path that
reads a checkpoint; MARKER must never appear. Then the resume path: a truncated newest checkpoint,
stale temporary files, a run killed before its first checkpoint, redone iterations in TensorBoard,
refused commands that must leave the run untouched, and run names taken in the same second.
"""

from __future__ import annotations

import os
import shutil
import time
from pathlib import Path

import pytest
import torch

from scheetah import checkpoint
from scheetah.cli import main
from scheetah.train.run import after_existing_events
from tests.helpers import IN_PROCESS as TINY

REPO = Path(__file__).resolve().parents[1]


class _Payload:
    """Unpickling this calls ``open(marker, "w")``: code run by merely loading the file."""

    def __init__(self, marker: Path):
        self.marker = str(marker)

    def __reduce__(self):
        return (open, (self.marker, "w"))


def craft(path: Path, marker: Path, like: Path | None = None) -> Path:
    """A checkpoint that looks like ours (``like``'s contents) plus the payload."""
    data = checkpoint.load(like) if like is not None else {"iter": 5, "infos": {}}
    data["infos"] = {**(data.get("infos") or {}), "payload": _Payload(marker)}
    torch.save(data, path)
    return path


def train(*args: str) -> int:
    return main(["train", "gallop", *TINY, *args])


@pytest.fixture(scope="module")
def run(tmp_path_factory) -> Path:
    log = tmp_path_factory.mktemp("runs")
    assert train("--iterations", "2", "--save-interval", "1", "--log-dir", str(log)) == 0
    (found,) = log.iterdir()
    return found


def test_the_payload_would_run_under_an_unsafe_load(tmp_path):
    """The crafted file really is dangerous: so the refusals below are what keep MARKER away."""
    marker = tmp_path / "MARKER"
    path = craft(tmp_path / "model_5.pt", marker)
    torch.load(path, weights_only=False)
    assert marker.exists()


def test_checkpoint_load_refuses_it(tmp_path):
    marker = tmp_path / "MARKER"
    path = craft(tmp_path / "model_5.pt", marker)
    with pytest.raises(checkpoint.CheckpointError, match="refused, it holds objects other than"):
        checkpoint.load(path)
    assert not marker.exists()


def test_every_shipped_checkpoint_loads_safely():
    found = sorted((REPO / "policies").glob("*/model_*.pt"))
    assert len(found) == 6
    for path in found:
        assert checkpoint.load(path)["iter"] == checkpoint.iteration(path)


def _evil_run(run: Path, tmp_path: Path, marker: Path) -> Path:
    """A copy of ``run`` whose newest checkpoint is the crafted one."""
    evil = tmp_path / "evil-run"
    shutil.copytree(run, evil)
    craft(evil / "model_9.pt", marker, like=run / "model_1.pt")
    return evil


@pytest.mark.parametrize(
    "argv",
    [
        ["train", "gallop", "--init-from", "{ckpt}", "--print-config"],
        ["train", "gallop", "--init-from", "{dir}", "--print-config"],
        ["export", "{dir}", "--out", "{out}"],
        ["export", "{dir}", "--checkpoint", "{ckpt}", "--out", "{out}"],
        ["eval", "track", "--policy", "{dir}", "--robots", "1", "--seconds", "1", "--out", "{out}"],
        ["analyse", "score", "{dir}", "--robots", "1", "--seconds", "1"],
    ],
    ids=[
        "init-from-file",
        "init-from-dir",
        "export",
        "export-checkpoint",
        "eval-track-run-dir",
        "analyse-score",
    ],
)
def test_every_command_refuses_it(run, tmp_path, capsys, argv):
    marker = tmp_path / "MARKER"
    evil = _evil_run(run, tmp_path, marker)
    fill = {"ckpt": str(evil / "model_9.pt"), "dir": str(evil), "out": str(tmp_path / "out")}
    assert main([a.format(**fill) for a in argv]) == 2
    err = capsys.readouterr().err.strip()
    assert "refused, it holds objects other than tensors" in err and len(err.splitlines()) == 1
    assert not marker.exists()


def test_init_from_rigid_refuses_it(tmp_path, capsys):
    marker = tmp_path / "MARKER"
    path = craft(tmp_path / "model_5.pt", marker)
    assert main(["train", "gallop", "--init-from-rigid", str(path), "--print-config"]) == 2
    assert "refused" in capsys.readouterr().err and not marker.exists()


def test_runner_load_and_the_analyses_refuse_it(run, tmp_path):
    from scheetah.envs.locomotion import LocomotionEnv
    from scheetah.train.run import Runner, load_run_config

    marker = tmp_path / "MARKER"
    evil = _evil_run(run, tmp_path, marker)
    cfg = load_run_config(run)
    runner = Runner(LocomotionEnv(cfg.env), cfg, log_dir=None)
    with pytest.raises(checkpoint.CheckpointError):
        runner.load(str(evil / "model_9.pt"))  # rsl-rl's own entry point
    from scheetah.analyse.tracking import action_std

    with pytest.raises(checkpoint.CheckpointError, match="refused"):
        action_std(evil)  # what scheetah analyse tracking reads
    assert not marker.exists()


def test_resume_skips_it_and_goes_on_from_the_run_s_own(run, tmp_path, capsys):
    marker = tmp_path / "MARKER"
    evil = _evil_run(run, tmp_path, marker)
    assert main(["train", "gallop", "--resume", str(evil), "--iterations", "3", "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert "warning: skipping" in out and "resuming from model_1.pt: iteration 2 of 3" in out
    assert (evil / "model_2.pt").is_file() and not marker.exists()


def test_a_truncated_newest_checkpoint_falls_back_and_stale_temps_go(run, tmp_path, capsys):
    copy = tmp_path / "run"
    shutil.copytree(run, copy)
    (copy / "model_1.pt").write_bytes((run / "model_1.pt").read_bytes()[:1000])  # a crash mid-copy
    stale = copy / "model_1.pt.tmp12345"
    stale.write_bytes(b"half a checkpoint")
    assert main(["train", "gallop", "--resume", str(copy), "--iterations", "2", "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert "model_1.pt: not a readable checkpoint" in out
    assert "resuming from model_0.pt: iteration 1 of 2" in out
    assert not stale.exists() and checkpoint.load(copy / "model_1.pt")["iter"] == 1


def test_a_run_killed_before_its_first_checkpoint_resumes_from_zero(run, tmp_path, capsys):
    copy = tmp_path / "run"
    shutil.copytree(run, copy, ignore=shutil.ignore_patterns("model_*", "events.*"))
    assert main(["train", "gallop", "--resume", str(copy), "--iterations", "1", "--no-progress"]) == 0
    assert "no checkpoint yet; training from iteration 0" in capsys.readouterr().out
    assert (copy / "model_0.pt").is_file()


def test_redone_iterations_replace_their_tensorboard_steps(run, tmp_path):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    copy = tmp_path / "run"
    shutil.copytree(run, copy)
    (copy / "model_1.pt").unlink()  # iteration 1 was logged, its checkpoint lost: it is redone
    assert main(["train", "gallop", "--resume", str(copy), "--iterations", "3", "--no-progress"]) == 0
    events = EventAccumulator(str(copy), size_guidance={"scalars": 0})  # the folder, as TensorBoard reads it
    events.Reload()
    assert [e.step for e in events.Scalars("Curriculum/max_lin_vel_x")] == [0, 1, 2]  # not [0, 1, 1, 2]


def test_an_event_file_opened_after_a_resume_sorts_after_the_old_ones(tmp_path):
    now = int(time.time())
    (
        tmp_path / f"events.out.tfevents.{now:010d}.host.1.99999"
    ).touch()  # this second, a counter that sorts last
    after_existing_events(tmp_path)
    assert int(time.time()) > now  # a new file's name now starts with a later second
    (tmp_path / f"events.out.tfevents.{now + 3600:010d}.host.1.0").touch()  # a clock an hour ahead
    start = time.time()
    after_existing_events(tmp_path)
    assert time.time() - start < 0.5  # is not waited for


def test_refused_commands_leave_the_run_as_it_was(run, tmp_path, capsys):
    before = {p.name: p.read_bytes() for p in run.iterdir() if p.is_file()}
    assert main(["train", "gallop", "--resume", str(run), "--iterations", "2", "--no-progress"]) == 2
    assert "has done 2 iterations already" in capsys.readouterr().err
    assert main(["train", "gallop", "--resume", str(run), "--seed", "3"]) == 2
    after = {p.name: p.read_bytes() for p in run.iterdir() if p.is_file()}
    assert after == before  # commands.txt and config.json byte for byte


def test_a_new_run_refused_while_it_is_set_up_leaves_no_folder(tmp_path, capsys, monkeypatch):
    from scheetah.train import run as run_module

    def fail(*_a, **_k):
        raise run_module.TrainError("refused for the test")

    monkeypatch.setattr(run_module, "_start", fail)
    assert train("--iterations", "2", "--log-dir", str(tmp_path / "runs")) == 2
    assert "refused for the test" in capsys.readouterr().err
    assert list((tmp_path / "runs").iterdir()) == []


def test_runs_started_in_the_same_second_get_their_own_folders(tmp_path, monkeypatch):
    import datetime

    from scheetah.train.folders import new_run_dir

    class Frozen(datetime.datetime):
        @classmethod
        def now(cls, tz=None):
            return cls(2026, 1, 2, 3, 4, 5)

    monkeypatch.setattr(datetime, "datetime", Frozen)
    names = [new_run_dir(tmp_path, "gallop-spine").name for _ in range(3)]
    assert names == [
        "gallop-spine-20260102-030405",
        "gallop-spine-20260102-030405-2",
        "gallop-spine-20260102-030405-3",
    ]


def test_a_save_reaches_the_disk_before_it_replaces_the_old_file(tmp_path, monkeypatch):
    synced = []
    real = os.fsync
    monkeypatch.setattr(os, "fsync", lambda fd: (synced.append(fd), real(fd))[1])
    checkpoint.save({"iter": 1}, tmp_path / "model_1.pt")
    assert len(synced) == 2  # the file, then its folder (the rename)
    assert checkpoint.load(tmp_path / "model_1.pt") == {"iter": 1}
    assert [p.name for p in tmp_path.iterdir()] == ["model_1.pt"]
