"""``scheetah analyse score``: the forward curriculum's score of a checkpoint, from a tiny run."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import torch

from scheetah.cli import main
from tests.helpers import IN_PROCESS as TINY


@pytest.fixture(scope="module")
def run(tmp_path_factory) -> Path:
    """A one-iteration gallop run whose checkpoint's forward range is set to half the task's."""
    log = tmp_path_factory.mktemp("runs")
    argv = ["train", "gallop", *TINY, "--iterations", "1", "--log-dir", str(log),
            "--set", "env.commands.curriculum_edge=true"]  # fmt: skip
    assert main(argv) == 0
    (found,) = log.iterdir()
    (ckpt,) = found.glob("model_*.pt")
    saved = torch.load(ckpt, weights_only=True)
    saved["infos"]["curriculum"]["lin_fraction"] = 0.5
    torch.save(saved, ckpt)
    return found


def _score(run: Path, tmp_path: Path, *extra: str) -> dict:
    path = tmp_path / "score.json"
    assert main(["analyse", "score", str(run), "--robots", "4", *extra, "--json", str(path)]) == 0
    return json.loads(path.read_text())


def test_the_range_is_the_checkpoints_and_the_top_quarter_is_scored(run, tmp_path, capsys):
    r = _score(run, tmp_path, "--seconds", "1", "--start-s", "2")
    # the gallop's 0-8 m/s at half: 4 m/s; its top quarter (edge_width 0.25) from 3 m/s
    assert r["range_m_s"] == pytest.approx(4.0) and r["scored_from_m_s"] == pytest.approx(3.0)
    # one second is all inside the first two seconds of the episode: every scored step is there
    first = r["phases"]["first 2 s"]
    assert first["share"] == 1.0 and 0.0 <= first["tracking"] <= 1.0
    assert r["segments"] == 0 and r["score"] is None  # no 10 s segment ended in 1 s
    assert "score none scored over 0 segments" in capsys.readouterr().out


def test_without_the_start_every_scored_step_is_ramp_or_hold(run, tmp_path):
    r = _score(run, tmp_path, "--seconds", "1", "--start-s", "0")
    phases = r["phases"]
    assert phases["first 0 s"]["share"] == 0.0
    assert sum(p["share"] for p in phases.values()) == pytest.approx(1.0)
    assert phases["held 4+ s"]["share"] == 0.0  # nothing is held 4 s within 1 s


def test_without_gains_every_robot_has_the_nominal_motors(run):
    from scheetah.analyse.score import ScoreConfig, _env_and_policy

    def gains(**kw) -> np.ndarray:
        env, _ = _env_and_policy(ScoreConfig(run=str(run), robots=4, **kw))
        return np.array(env.sim.expand("actuator_gainprm")), np.array(env.sim.model.actuator_gainprm)

    drawn, nominal = gains()
    assert not (drawn == nominal).all()  # the run's draws, kp and kd each 0.5-2 x
    assert (gains(without=("gains",))[0] == nominal).all()
    assert (gains(set=("env.randomization.gains=false",))[0] == nominal).all()
    narrow, _ = gains(set=("env.randomization.gain_scale=0.9,1.1",))
    kp = narrow[:, :, 4] / nominal[:, 4]  # gainprm[4] is the motor's kp (envs.events)
    assert 0.9 <= kp.min() and kp.max() <= 1.1 and kp.std() > 0


def test_a_part_that_does_not_exist_is_one_line(run, capsys):
    assert main(["analyse", "score", str(run), "--without", "motors"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("scheetah analyse score: error: --without") and len(err.splitlines()) == 1


def test_a_bad_set_is_one_line(run, capsys):
    assert main(["analyse", "score", str(run), "--set", "env.randomization.gain_scale=2,1"]) == 2
    err = capsys.readouterr().err.strip()
    assert "gain_scale" in err and len(err.splitlines()) == 1


def test_a_run_without_a_checkpoint_is_one_line(run, tmp_path, capsys):
    shutil.copy(run / "config.json", tmp_path / "config.json")
    assert main(["analyse", "score", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert "no checkpoint" in err and len(err.splitlines()) == 1
