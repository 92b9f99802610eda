"""``scheetah analyse offsets``: fixed joint-target offsets during a turn, on the shipped turn policies."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from scheetah.analyse.offsets import OffsetsConfig, action_offset, measure, parse_set, parse_sets
from scheetah.cli import main

POLICIES = Path(__file__).resolve().parents[1] / "policies"
SPINE, RIGID = str(POLICIES / "turn-spine"), str(POLICIES / "turn-rigid")
SHORT = {"vx": 1.0, "wz": 3.0, "trials": 1, "hold_s": 1.5, "window_s": 1.0}
"""A 3 s run of one robot: 1.5 s of ramp (3 rad/s at 2 rad/s²), then 1.5 s of hold."""


def test_offset_sets_are_read_as_written():
    assert parse_set("0") == {}
    assert parse_set(" yaw_spine=-0.4, FR_hip=0.1 ") == {"yaw_spine": -0.4, "FR_hip": 0.1}
    assert parse_sets("0;yaw_spine=-0.4;yaw_spine=-0.8") == [
        ("0", {}),
        ("yaw_spine=-0.4", {"yaw_spine": -0.4}),
        ("yaw_spine=-0.8", {"yaw_spine": -0.8}),
    ]


@pytest.mark.parametrize(
    "text, why",
    [
        ("yaw_spine", "is not JOINT=RAD"),
        ("0,yaw_spine=1", "'0' is not JOINT=RAD"),
        ("=1", "is not JOINT=RAD"),
        ("yaw_spine=abc", "finite number"),
        ("yaw_spine=nan", "finite number"),
        ("yaw_spine=1,yaw_spine=2", "offset twice"),
        ("tail=0.3", "unknown joint 'tail'"),
        ("0;;yaw_spine=1", "empty offset set"),
        ("", "empty offset set"),
    ],
)
def test_a_malformed_set_is_refused_with_its_reason(text, why):
    with pytest.raises(ValueError, match=re.escape(why)):
        parse_sets(text)


def test_an_offset_in_radians_is_divided_by_the_joints_action_scale():
    from scheetah.policy import Policy

    policy = Policy(Path(SPINE))
    off = action_offset({"yaw_spine": -0.4, "FL_calf": 0.05}, policy)
    expected = np.zeros(15, dtype=np.float32)
    expected[12] = -0.4 / 0.25  # the target moves by scale * action: 0.25 rad per unit for both
    expected[2] = 0.05 / 0.25
    assert off.dtype == np.float32 and np.array_equal(off, expected)


@pytest.fixture(scope="module")
def offset_rows() -> list[dict]:
    return measure(OffsetsConfig(policy=SPINE, offsets="0;yaw_spine=-0.4", **SHORT))["sets"]


def test_no_offset_is_the_plain_rollout_bit_for_bit(offset_rows):
    from scheetah.eval.speed import rollout
    from scheetah.eval.turn import TurnConfig
    from scheetah.policy import Policy

    turn = TurnConfig(trials=1, hold_s=SHORT["hold_s"], window_s=SHORT["window_s"], video=False)
    plain = rollout(Policy(Path(SPINE)), turn, 3.0 / 2.0 + SHORT["hold_s"], 1.0, 3.0)
    n = 50  # 1 s window at the policy's 0.02 s control step
    assert offset_rows[0]["yaw_rate"] == float(plain.wz[-n:].mean())
    assert offset_rows[0]["forward_speed"] == float(plain.vx[-n:].mean())
    assert offset_rows[0]["joint_angle"]["yaw_spine"] == float(plain.joint_pos[-n:, :, 12].mean())


def test_an_offset_moves_the_joint_by_about_itself(offset_rows):
    plain, bent = offset_rows
    assert plain["offsets"] == {} and bent["offsets"] == {"yaw_spine": -0.4}
    shift = bent["joint_angle"]["yaw_spine"] - plain["joint_angle"]["yaw_spine"]
    # the PD target moves 0.4 rad into the turn; the policy, reacting, bends further (its turn reward
    # pays for the bend) or takes some back, but keeps most of it
    assert -1.0 < shift < -0.2, shift
    for row in offset_rows:
        # one trial: v·ω is the product of the two means, up to float32 rounding
        assert row["v_omega"] == pytest.approx(row["yaw_rate"] * row["forward_speed"], rel=1e-5)
        assert row["fell"] == 0 and len(row["yaw_rate_per_trial"]) == 1


@pytest.fixture(scope="module")
def still_policy(tmp_path_factory) -> Path:
    """turn-spine's description with a network that always outputs 0: every target is the default
    pose, so what moves a joint is its offset alone."""
    import torch

    folder = tmp_path_factory.mktemp("still")
    desc = json.loads((Path(SPINE) / "policy.json").read_text())
    desc.pop("onnx", None)
    (folder / "policy.json").write_text(json.dumps(desc))
    net = torch.nn.Linear(desc["observation"]["size"], 15)
    torch.nn.init.zeros_(net.weight)
    torch.nn.init.zeros_(net.bias)
    batch = {"obs": {0: "batch"}, "actions": {0: "batch"}}
    torch.onnx.export(
        net, (torch.zeros(1, desc["observation"]["size"]),), str(folder / "policy.onnx"),
        input_names=["obs"], output_names=["actions"], dynamic_axes=batch, dynamo=False,
    )  # fmt: skip
    return folder


def test_with_no_policy_action_the_joint_settles_at_its_offset(still_policy):
    """A standing robot's yaw spine turns in the horizontal plane, so gravity does not load it: its PD
    motor holds it at its target, the default 0 plus the offset."""
    cfg = OffsetsConfig(policy=str(still_policy), offsets="0;yaw_spine=-0.4;yaw_spine=0.2", **SHORT)
    rows = measure(cfg)["sets"]
    angles = [r["joint_angle"]["yaw_spine"] for r in rows]
    assert angles == pytest.approx([0.0, -0.4, 0.2], abs=0.005), angles
    assert [r["fell"] for r in rows] == [0, 0, 0]


def test_the_command_prints_each_set_and_writes_json(tmp_path, capsys):
    path = tmp_path / "offsets.json"
    argv = ["analyse", "offsets", SPINE, "--vx", "1", "--wz", "2", "--trials", "1", "--hold-s", "1"]
    assert main([*argv, "--window-s", "0.5", "0", "FL_hip=0.1", "--json", str(path)]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert [li.split()[0] for li in lines] == ["0", "FL_hip=0.1"]
    for li in lines:
        yaw, fwd, vw = (float(x) for x in re.findall(r"(-?\d+\.\d\d) (?:rad/s|m/s²|m/s)", li)[:3])
        # each printed to 0.01: their product's rounding error is at most 0.005 (|yaw| + |fwd|) + 0.005
        assert abs(vw - yaw * fwd) <= 0.005 * (abs(yaw) + abs(fwd)) + 0.0051, li
    result = json.loads(path.read_text())
    assert set(result) == {"policy", "robot", "sets", "config"} and result["robot"] == "spine"
    assert [r["label"] for r in result["sets"]] == ["0", "FL_hip=0.1"]
    assert set(result["sets"][1]) >= {"yaw_rate", "forward_speed", "v_omega", "fell", "joint_angle"}
    assert result["config"]["offsets"] == "0;FL_hip=0.1" and result["config"]["wz"] == 2.0
    assert math.isfinite(result["sets"][1]["joint_angle"]["FL_hip"])


@pytest.mark.parametrize(
    "argv, says",
    [
        ([RIGID, "yaw_spine=-0.4"], "'yaw_spine' is not a joint of the rigid robot"),
        ([SPINE, "tail=1"], "offset set 'tail=1': unknown joint 'tail'"),
        ([SPINE, "yaw_spine=lots"], "offset set 'yaw_spine=lots':"),
        ([SPINE, "--offsets", "0;yaw_spine"], "--offsets '0;yaw_spine': 'yaw_spine' is not JOINT=RAD"),
        ([SPINE, "--offsets", "0", "FL_hip=1"], "as arguments or as --offsets, not both"),
        ([SPINE, "--window-s", "9"], "--window-s 9.0: must be at most hold_s"),
        (["no/such/policy", "0"], "no/such/policy: no policy.json"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(argv, says, capsys):
    assert main(["analyse", "offsets", *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("scheetah analyse offsets: error:") and len(err.splitlines()) == 1, err
    assert says in err, err
