"""``scheetah analyse rewards``: each reward term per second, with the training run's weights."""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import pytest

from scheetah.analyse.rewards import RewardsConfig, measure
from scheetah.cli import main

POLICIES = Path(__file__).resolve().parents[1] / "policies"
SHORT = {"vx": "1.0", "trials": 2, "hold_s": 1.5, "window_s": 1.0}
"""The shipped rigid gallop at 1 m/s, which it tracks within about 0.1 m/s: a few seconds each."""


def reweighted(folder: Path, to: Path, weights: dict[str, float]) -> Path:
    """A copy of a policy folder whose run's config.json gives some terms other weights."""
    to.mkdir()
    for name in ("policy.json", "policy.onnx", "config.json"):
        shutil.copy(folder / name, to / name)
    config = json.loads((to / "config.json").read_text())
    for name, weight in weights.items():
        config["env"]["rewards"][name]["weight"] = weight
    (to / "config.json").write_text(json.dumps(config))
    return to


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> tuple[dict, dict]:
    """The same rollout scored twice: with the run's weights, and with upright's doubled and the
    gait reward's set to 0."""
    other = reweighted(
        POLICIES / "gallop-rigid", tmp_path_factory.mktemp("policy") / "gallop-rigid",
        {"upright": 4.0, "gallop_gait": 0.0},
    )  # fmt: skip
    base = measure(RewardsConfig(policy=str(POLICIES / "gallop-rigid"), **SHORT))
    return base["commands"][0], measure(RewardsConfig(policy=str(other), **SHORT))["commands"][0]


def test_the_terms_add_up_to_the_reward_the_env_paid(runs):
    for run in runs:
        assert sum(t["rate"] for t in run["terms"].values()) == pytest.approx(run["total"], rel=1e-5)
        assert run["falls"] == 0 and run["total"] > 0


def test_each_term_scales_with_its_weight_and_nothing_else_changes(runs):
    base, other = runs
    assert set(base["terms"]) == set(other["terms"])  # every term of the run's config, zero or not
    assert other["terms"]["gallop_gait"] == {"weight": 0.0, "rate": 0.0}
    assert base["terms"]["gallop_gait"]["rate"] > 0.5  # it did pay, with its weight of 1.2
    assert other["terms"]["upright"]["rate"] == pytest.approx(2 * base["terms"]["upright"]["rate"], rel=1e-6)
    # Rewards do not act on the motion: the same rollout, so the same speed and the same other terms.
    assert other["speed"] == base["speed"]
    for name in set(base["terms"]) - {"upright", "gallop_gait"}:
        assert other["terms"][name]["rate"] == pytest.approx(base["terms"][name]["rate"], rel=1e-6, abs=1e-9)


def test_the_tracking_term_pays_the_kernel_of_the_measured_error(runs):
    base, _ = runs
    config = json.loads((POLICIES / "gallop-rigid" / "config.json").read_text())["env"]["rewards"]
    weight, std = config["track_lin_vel_xy_exp"]["weight"], config["track_lin_vel_xy_exp"]["params"]["std"]
    rms, rate = base["tracking_error_rms"], base["terms"]["track_lin_vel_xy_exp"]["rate"]
    assert 0.0 < rms < 0.3 and base["speed"] == pytest.approx(1.0, abs=0.15)
    # exp(-e²/σ²) is convex in e², so its mean is at least the kernel of the mean square error
    # (Jensen), and at most 1 per second of weight: per second of simulated time, not per step.
    assert weight * math.exp(-(rms**2) / std**2) <= rate <= weight
    # |v*_x - v_x| <= |v*_xy - v_xy| and a mean is at most the RMS: the forward penalty's bound.
    x_weight = config["lin_vel_x_error_l1"]["weight"]
    assert 0.0 < base["terms"]["lin_vel_x_error_l1"]["rate"] / x_weight <= rms


def test_the_command_prints_each_command_and_writes_json(tmp_path, capsys):
    path = tmp_path / "rewards.json"
    short = ["--trials", "1", "--hold-s", "1", "--window-s", "0.5", "--accel", "4"]
    assert (
        main(
            ["analyse", "rewards", str(POLICIES / "gallop-rigid"), "--vx", "1,2", *short, "--json", str(path)]
        )
        == 0
    )
    out = capsys.readouterr().out.splitlines()
    result = json.loads(path.read_text())
    assert set(result) == {"policy", "robot", "commands", "config"} and result["robot"] == "rigid"
    assert [run["vx"] for run in result["commands"]] == [1.0, 2.0]
    heads = [line for line in out if not line.startswith("  ")]
    assert len(heads) == 2 and " at 1 m/s (1 robots, last 0.5 s)" in heads[0] and " at 2 m/s " in heads[1]
    assert any(line.split()[0] == "track_lin_vel_xy_exp" for line in out if line.startswith("  "))


def test_a_policy_folder_without_its_run_config_is_one_line(tmp_path, capsys):
    folder = tmp_path / "bare"
    folder.mkdir()
    for name in ("policy.json", "policy.onnx"):
        shutil.copy(POLICIES / "gallop-rigid" / name, folder / name)
    assert main(["analyse", "rewards", str(folder)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("scheetah analyse rewards: error:") and len(err.splitlines()) == 1
    assert "config.json: missing" in err


@pytest.mark.parametrize(
    ("args", "says"), [(["missing-folder"], "no policy.json"), (["x", "--vx", "8,a"], "--vx")]
)
def test_bad_input_is_one_line_and_exit_2(args, says, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["analyse", "rewards", *args]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("scheetah analyse rewards: error:") and len(err.splitlines()) == 1
    assert says in err
