"""``scheetah analyse tracking``: what a policy's own action noise costs its yaw tracking."""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import torch

from scheetah.analyse.tracking import TrackingConfig, drive, noise_std, sampled_std, tracking_reward
from scheetah.cli import main

SPINE = str(Path(__file__).resolve().parents[1] / "policies" / "turn-spine")
SHORT = ["--robots", "2", "--seconds", "1.5", "--settle-s", "0.5"]


def test_the_reward_is_the_turn_tasks_gaussian_of_the_yaw_error():
    assert tracking_reward(0.8, 0.8) == 1.0  # a perfect track
    assert tracking_reward(0.8, 0.0) == pytest.approx(math.exp(-1.0))  # one width (0.8 rad/s) off
    assert tracking_reward(0.8, 1.6) == pytest.approx(math.exp(-1.0))
    assert tracking_reward(0.0, 0.4) == pytest.approx(math.exp(-0.25))


def test_the_std_is_clamped_into_the_runs_floors_and_cap():
    ppo = SimpleNamespace(
        min_noise_std=0.15, min_spine_noise_std=0.3, floor_joints=("yaw_spine",), floor_joints_std=0.5,
        max_noise_std=0.35,
    )  # fmt: skip
    names = ("FL_hip", "FL_thigh", "yaw_spine", "pitch_spine")
    # under the floor, inside, under the named joint's floor, over the cap (spine floor 0.3 passed)
    assert sampled_std([0.1, 0.2, 0.01, 0.9], names, ppo) == [0.15, 0.2, 0.35, 0.35]
    ppo.max_noise_std = 0.0  # no cap
    assert sampled_std([0.1, 0.2, 0.01, 0.9], names, ppo) == [0.15, 0.2, 0.5, 0.9]


def test_the_shipped_turn_spine_samples_its_floors():
    """Its run floors every action at 0.15 and the yaw spine at 0.4 (policies/turn-spine/config.json),
    above the std parameters its checkpoint learned for those joints."""
    from scheetah import checkpoint
    from scheetah.policy import Policy

    policy = Policy(Path(SPINE))
    raw = checkpoint.load(Path(SPINE) / "model_50.pt")["actor_state_dict"]["distribution.std_param"]
    assert raw[0] < 0.15 and raw[12] < 0.4 and raw[2] > 0.15  # FL_hip, yaw_spine, FL_calf
    ckpt, floored = noise_std(SPINE, policy, floors=True)
    assert ckpt.endswith("model_50.pt")
    assert floored[0] == 0.15 and floored[12] == 0.4 and floored[2] == pytest.approx(float(raw[2]))
    _, alone = noise_std(SPINE, policy, floors=False)
    assert alone == pytest.approx(raw.tolist())


def expected_reward(mean: float, spread: float, command: float) -> float:
    """E[exp(-(c - w)^2 / s0^2)] for w ~ N(mean, spread^2): s0 / sqrt(s0^2 + 2 spread^2) times
    exp(-(c - mean)^2 / (s0^2 + 2 spread^2))."""
    var = 0.64 + 2 * spread**2
    return math.sqrt(0.64 / var) * math.exp(-((command - mean) ** 2) / var)


def test_noise_costs_tracking_and_the_reward_matches_the_yaw_rates_spread():
    from scheetah.policy import Policy

    policy = Policy(Path(SPINE))
    cfg = TrackingConfig(policies=(SPINE,), robots=4, seconds=3.0, settle_s=1.5)
    clean = drive(policy, cfg, None)
    assert drive(policy, cfg, np.zeros(15, dtype=np.float32)) == clean  # the same resets, bit for bit
    _, std = noise_std(SPINE, policy, floors=True)
    noisy = drive(policy, cfg, np.asarray(std, dtype=np.float32))
    assert noisy["yaw_rate_jitter"] > 1.5 * clean["yaw_rate_jitter"]
    assert noisy["yaw_tracking"] < clean["yaw_tracking"]
    for r in (clean, noisy):
        # the yaw rate is near-Gaussian, so the mean reward follows from its mean and spread alone
        guess = expected_reward(r["yaw_rate_mean"], r["yaw_rate_std"], 0.8)
        assert r["yaw_tracking"] == pytest.approx(guess, abs=0.03), r
        assert r["yaw_rate_jitter"] <= r["yaw_rate_std"] + 1e-6  # within robots: part of the spread


def test_the_command_with_no_noise_gives_two_equal_passes(tmp_path, capsys):
    path = tmp_path / "tracking.json"
    assert main(["analyse", "tracking", SPINE, *SHORT, "--noise-scale", "0", "--json", str(path)]) == 0
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 2 and "deterministic" in out[0] and "with training noise" in out[1]
    result = json.loads(path.read_text())
    assert set(result) == {"policies", "config"} and result["config"]["noise_scale"] == 0.0
    (row,) = result["policies"]
    assert set(row) == {"policy", "robot", "checkpoint", "noise_std", "deterministic", "noisy"}
    assert row["noisy"] == row["deterministic"]
    assert set(row["noisy"]) == {"yaw_tracking", "yaw_rate_mean", "yaw_rate_std", "yaw_rate_jitter", "falls"}
    assert len(row["noise_std"]) == 15 and row["noise_std"][12] == 0.4


class _Payload:
    """Unpickling this calls ``open(marker, "w")``: code run by merely loading the file."""

    def __init__(self, marker: Path):
        self.marker = str(marker)

    def __reduce__(self):
        return (open, (self.marker, "w"))


def _folder(tmp_path: Path, *names: str) -> Path:
    folder = tmp_path / "policy"
    folder.mkdir()
    for name in names:
        shutil.copy(Path(SPINE) / name, folder / name)
    return folder


def test_a_checkpoint_that_would_run_code_is_refused(tmp_path, capsys):
    marker = tmp_path / "MARKER"
    folder = _folder(tmp_path, "policy.json", "policy.onnx", "config.json")
    torch.save({"actor_state_dict": {}, "infos": {"payload": _Payload(marker)}}, folder / "model_9.pt")
    assert main(["analyse", "tracking", str(folder), *SHORT]) == 2
    err = capsys.readouterr().err.strip()
    assert "refused, it holds objects other than tensors" in err and len(err.splitlines()) == 1
    assert not marker.exists()


@pytest.mark.parametrize(
    "files, extra, says",
    [
        (None, [], "no/such: no policy.json"),
        (("policy.json", "policy.onnx", "config.json"), [], "no checkpoint (model_*.pt)"),
        (("policy.json", "policy.onnx", "model_50.pt"), [], "no config.json with the noise floors"),
        (("policy.json", "policy.onnx", "model_50.pt"), ["--seconds", "1", "--settle-s", "2"], "--settle-s"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, files, extra, says):
    folder = "no/such" if files is None else str(_folder(tmp_path, *files))
    assert main(["analyse", "tracking", folder, *SHORT, *extra]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("scheetah analyse tracking: error:") and len(err.splitlines()) == 1, err
    assert says in err, err


def test_no_floors_needs_no_run_config(tmp_path, capsys):
    folder = _folder(tmp_path, "policy.json", "policy.onnx", "model_50.pt")
    argv = ["analyse", "tracking", str(folder), "--robots", "1", "--seconds", "0.4", "--settle-s", "0.2"]
    assert main([*argv, "--no-floors"]) == 0
    assert "yaw tracking" in capsys.readouterr().out
