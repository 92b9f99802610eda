"""``scheetah eval robust``: every condition run and written, the conditions really applied."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import torch

from scheetah.cli import main
from scheetah.eval.robust import CONDITIONS, RobustConfig, condition_env, evaluate
from scheetah.policy import Policy

SHIPPED = Path(__file__).resolve().parents[1] / "policies" / "gallop-spine"
QUICK = {"trials": 2, "accel": 20.0, "hold_s": 0.4, "window_s": 0.2}
"""Short runs: the ramp to 6 m/s takes 0.3 s, 0.7 s in all per condition."""


@pytest.fixture(scope="module")
def zero_policy(tmp_path_factory) -> Path:
    """The shipped gallop's policy.json with a network that always outputs 0: it holds the default
    pose and stands, a known answer that needs no training."""
    folder = tmp_path_factory.mktemp("zero")
    shutil.copy(SHIPPED / "policy.json", folder / "policy.json")
    desc = json.loads((folder / "policy.json").read_text())
    dim, actions = desc["observation"]["size"], len(desc["joint_order"])
    net = torch.nn.Linear(dim, actions)
    torch.nn.init.zeros_(net.weight)
    torch.nn.init.zeros_(net.bias)
    torch.onnx.export(
        net, (torch.zeros(1, dim),), str(folder / "policy.onnx"), input_names=["obs"],
        output_names=["actions"], dynamic_axes={"obs": {0: "batch"}, "actions": {0: "batch"}}, dynamo=False,
    )  # fmt: skip
    return folder


@pytest.fixture(scope="module")
def quick(zero_policy, tmp_path_factory) -> tuple[dict, Path]:
    """The experiment's result on the zero policy, and its out folder."""
    out = tmp_path_factory.mktemp("robust")
    return evaluate(RobustConfig(policy=str(zero_policy), out=str(out), **QUICK)), out


def test_every_condition_is_run_and_written(quick):
    result, tmp_path = quick
    rows = result["rows"]
    # the gallop's two speeds under every condition, the jump at the fastest only
    assert [(r["condition"], r["command"][0]) for r in rows] == [
        (c.name, v) for c in CONDITIONS for v in ((6.0,) if c.jump else (3.0, 6.0))
    ]
    for r in rows:
        assert r["trials"] == 2 and 0 <= r["falls"] <= 2 and 0 <= r["diverged"] <= 2
        assert 0 <= r["up"] <= 2 - max(r["falls"], r["diverged"])  # a robot may fall, then diverge
        # holding the default pose runs nowhere, whatever the command (in 0.7 s it is still settling
        # from the reset's drop: up to 0.24 m/s of sway on the slippery floors)
        assert r["mean_vx"] is None if r["up"] == 0 else abs(r["mean_vx"]) < 0.5
    by_name = {r["condition"]: r for r in rows}
    assert by_name["latency 40 ms"]["latency_steps"] == 2 and by_name["friction 0.2"]["friction"] == 0.2
    assert json.loads((tmp_path / "results.json").read_text())["rows"] == rows
    table = (tmp_path / "robust.md").read_text()
    for c in CONDITIONS:
        assert f"| {c.name} |" in table


def test_the_conditions_reach_the_env(zero_policy):
    policy = Policy(zero_policy)
    c = {c.name: c for c in CONDITIONS}
    commands = ((3.0, 0.0), (6.0, 0.0))
    nominal = condition_env(policy, c["nominal"], commands, 2, 1.0, 2.0)
    assert nominal.delay is None and nominal.command_target[:, 0].tolist() == [3.0, 3.0, 6.0, 6.0]
    late = condition_env(policy, c["latency 40 ms"], commands, 2, 1.0, 2.0)
    assert late.delay.delay.tolist() == [2, 2, 2, 2]
    assert condition_env(policy, c["latency 20 ms"], commands, 2, 1.0, 2.0).delay.delay.tolist() == [1] * 4
    home, action = late.default_joint_pos, torch.full((4, late.num_actions), 0.4)
    for step in range(3):  # the motors get the first action two control steps (40 ms) late
        late.step(action)
        want = home if step < 2 else home + late.action_scale * action[0]
        assert torch.allclose(torch.from_numpy(late.sim.ctrl[0].copy()).float(), want, atol=1e-6), step
    slippery = condition_env(policy, c["friction 0.2"], commands, 2, 1.0, 2.0)
    assert slippery.friction.tolist() == pytest.approx([0.2] * 4)
    # every geom: the contact takes the max
    assert np.allclose(slippery.events.fields["geom_friction"][:, :, 0], 0.2)
    jump = condition_env(policy, c["jump"], commands[-1:], 2, 1.0, 2.0)
    jump.step(torch.zeros(2, jump.num_actions))
    assert jump.command[:, 0].tolist() == [6.0, 6.0]  # at once, not 2 m/s² x 20 ms
    nominal.step(torch.zeros(4, nominal.num_actions))
    assert nominal.command[:, 0].tolist() == pytest.approx([0.04] * 4)
    assert nominal.bumps is None and slippery.bumps is None  # a flat floor but under bumps
    bumpy = condition_env(policy, c["bumps 0-4 cm"], commands, 2, 1.0, 2.0)
    top = bumpy.bumps.top
    assert top.max() <= 0.04 and top.max() > 0.02 and (top >= 0).all()  # 25 bumps a robot, some high


def test_cli_runs_it_and_refuses_no_trials(zero_policy, tmp_path, capsys):
    args = ["eval", "robust", "--policy", str(zero_policy), "--out", str(tmp_path)]
    quick = ["--accel", "20", "--hold-s", "0.4", "--window-s", "0.2"]
    assert main([*args, "--trials", "2", *quick]) == 0
    assert "nominal, 3 m/s" in capsys.readouterr().out and (tmp_path / "robust.md").is_file()
    assert main([*args, "--trials", "0"]) == 2
    assert "--trials" in capsys.readouterr().err


def test_eval_all_runs_it_on_the_gallop_and_turn_policies_and_reports_it(quick, tmp_path, monkeypatch):
    from scheetah.eval import report, robust

    result, _ = quick
    policies = tmp_path / "policies"
    for task in ("gallop", "turn"):
        shutil.copytree(SHIPPED.parent / f"{task}-spine", policies / f"{task}-spine")
    ran = []

    def fake(cfg, progress=None):  # the planning is under test here, the experiment above
        ran.append(cfg)
        return result

    monkeypatch.setattr(robust, "evaluate", fake)
    cfg = report.AllConfig(
        policies=str(policies), out=str(tmp_path / "out"), experiments="robust,robust-turn"
    )
    text = report.run_all(cfg, progress=lambda msg: None).read_text()
    assert [(Path(c.policy).name, c.trials, Path(c.out).name) for c in ran] == [
        ("gallop-spine", 4, "robust-spine"),
        ("turn-spine", 4, "robust-turn-spine"),
    ]
    assert "## Robustness" in text and "2 trials (robots) per row" in text
    assert "| friction 0.2 | 6 m/s | 0/2 |" in text and "| — | — |" in text  # no rigid policy there


def test_it_refuses_a_bad_out_before_simulating_and_has_help(capsys, monkeypatch):
    def work(*args, **kwargs):
        raise AssertionError("simulated before its outputs were checked")

    monkeypatch.setattr("scheetah.eval.robust.evaluate", work)
    assert main(["eval", "robust", "--out", "/proc/x"]) == 2
    assert "/proc/x" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit_info:
        main(["eval", "robust", "--help"])
    assert exit_info.value.code == 0 and "--trials" in capsys.readouterr().out
