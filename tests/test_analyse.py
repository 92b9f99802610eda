"""``scheetah analyse noise``: falls under a policy's own exploration noise, from a tiny run."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from scheetah.cli import main
from tests.helpers import IN_PROCESS as TINY


@pytest.fixture(scope="module")
def run(tmp_path_factory) -> Path:
    log = tmp_path_factory.mktemp("runs")
    assert main(["train", "gallop", *TINY, "--iterations", "1", "--log-dir", str(log)]) == 0
    (found,) = log.iterdir()
    return found


def test_noise_reports_both_rates_and_the_spine_scale_acts_on_the_spine_alone(run, tmp_path):
    out = {}
    for scale in ("1", "0.5"):
        path = tmp_path / f"{scale}.json"
        argv = ["analyse", "noise", str(run), "--robots", "4", "--seconds", "0.4", "--spine-noise", scale]
        assert main([*argv, "--json", str(path)]) == 0
        out[scale] = json.loads(path.read_text())
    full, half = out["1"]["noise_std"], out["0.5"]["noise_std"]
    assert len(full) == 15 and full[:12] == half[:12]  # legs untouched
    assert half[12:] == pytest.approx([0.5 * s for s in full[12:]], abs=1e-3)  # yaw, pitch, roll spine
    for result in out.values():
        assert result["mean_falls_per_robot_minute"] >= 0 and result["noisy_falls_per_robot_minute"] >= 0


def test_both_passes_start_from_the_same_resets(run):
    from scheetah.analyse.noise import NoiseConfig, _falls_per_minute, _policy

    env, policy = _policy(NoiseConfig(run=str(run), robots=4, seconds=0.2))
    first = _falls_per_minute(env, policy, False, 10, seed=0)
    start = env.sim.qpos.copy()
    again = _falls_per_minute(env, policy, False, 10, seed=0)
    assert again == first and (env.sim.qpos == start).all()  # the same 10 steps, bit for bit


def test_a_bad_run_is_one_line(tmp_path, capsys):
    assert main(["analyse", "noise", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("scheetah analyse noise: error:") and len(err.splitlines()) == 1
