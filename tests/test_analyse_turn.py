"""``scheetah analyse turn``: the ground forces and the balance of a steady turn, against Newton, the
Coulomb cone and the tipping limit worked out from the printed numbers."""

from __future__ import annotations

import contextlib
import io
import json
import re

import pytest

from scheetah.cli import main

MASS = 19.72
"""kg, both robots (``body_subtreemass`` of the base)."""
G = 9.81


@pytest.fixture(scope="module")
def left_turn(tmp_path_factory):
    """The shipped turn-spine at (1 m/s, 5 rad/s), through the command line: its printout and JSON."""
    path = tmp_path_factory.mktemp("turn") / "turn.json"
    out = io.StringIO()
    argv = ["analyse", "turn", "policies/turn-spine", "--vx", "1", "--wz", "5", "--robots", "2"]
    with contextlib.redirect_stdout(out):
        assert main([*argv, "--json", str(path)]) == 0
    return out.getvalue(), json.loads(path.read_text())


def test_the_json_has_both_parts_of_the_same_rollout(left_turn):
    _, result = left_turn
    assert result["robot"] == "spine" and result["falls"] == 0
    assert result["config"]["wz"] == 5.0 and result["config"]["robots"] == 2
    assert set(result["grip"]["feet"]) == {"FL", "FR", "RL", "RR"}
    for key in ("com_inward_accel", "com_height", "outermost_stance_foot_outside", "static_tipping_limit"):
        assert key in result["balance"]
    assert result["grip"]["floor_friction"] == pytest.approx(1.0)  # the model's floor, μ 1
    assert result["yaw_rate"] > 3.0  # it turns (left: positive)


def test_the_floor_pushes_the_centre_of_mass_inward_at_its_speed_times_its_yaw_rate(left_turn):
    """Newton, horizontal: on a circle of radius v/ω the centre of mass accelerates inward at v·ω,
    and only the floor pushes it sideways."""
    _, r = left_turn
    g, b = r["grip"], r["balance"]
    assert g["inward_force_per_kg"] == pytest.approx(g["com_speed"] * r["yaw_rate"], rel=0.1)
    assert b["com_inward_accel"] == pytest.approx(b["com_speed"] * r["yaw_rate"], rel=0.1)
    assert b["com_speed"] < g["com_speed"]  # the 0.5 s averages take out the sway within a stride


def test_no_foot_pulls_harder_than_the_coulomb_cone_allows(left_turn):
    feet = left_turn[1]["grip"]["feet"]
    for name, foot in feet.items():
        assert 0 < foot["stance"] < 1, name
        assert foot["friction_use_max"] <= 1 + 1e-6, name  # MuJoCo's pyramid lies inside |F_t| <= μ F_n
        assert 0 <= foot["friction_use"] <= foot["friction_use_max"] and 0 <= foot["at_cone"] <= 1, name
    assert max(f["friction_use_max"] for f in feet.values()) > 0.95  # some sample works at the cone


def test_the_printed_tipping_limit_is_g_d_over_h(left_turn):
    text, _ = left_turn
    h, d, limit = map(float, re.search(r"height h ([\d.]+) m, outermost stance foot d ([\d.]+) m outside it: "
                                       r"static tipping limit g·d/h ([\d.]+)", text).groups())  # fmt: skip
    assert 0.1 < d < 0.3 and 0.3 < h < 0.4  # feet about 0.18 m either side, the CoM about 0.37 m up
    assert limit == pytest.approx(G * d / h, abs=0.03)  # the rounding of the printed d and h
    assert len(text.splitlines()) == 10


def test_a_robot_standing_still_has_its_weight_on_the_floor_and_no_inward_push():
    from scheetah.analyse.turn import TurnAnalysisConfig, measure

    cfg = TurnAnalysisConfig(policy="policies/turn-rigid", vx=0.0, wz=0.0, robots=1, hold_s=3.0, window_s=2.0)
    r = measure(cfg)
    g, b = r["grip"], r["balance"]
    assert abs(g["inward_force_per_kg"]) < 0.3 and abs(g["contacts_inward_per_kg"]) < 0.3
    assert g["com_speed"] < 0.1 and abs(r["yaw_rate"]) < 0.1
    weight = sum(f["stance"] * f["load"] for f in g["feet"].values())
    assert weight == pytest.approx(MASS * G, rel=0.02)  # 193.5 N: standing, the feet carry m·g
    assert g["contacts_up_per_kg"] == pytest.approx(G, rel=0.02)
    assert b["feet_on_floor"] > 3.5 and b["tilt_deg"] < 5


def test_a_right_turn_is_measured_toward_its_own_centre():
    from scheetah.analyse.turn import TurnAnalysisConfig, measure

    r = measure(TurnAnalysisConfig(policy="policies/turn-spine", vx=1.0, wz=-5.0, robots=1, hold_s=4.0))
    g = r["grip"]
    assert r["yaw_rate"] < -3.0
    assert g["inward_force_per_kg"] == pytest.approx(g["com_speed"] * -r["yaw_rate"], rel=0.1)
    assert r["balance"]["outermost_stance_foot_outside"] > 0.1


def test_a_missing_policy_folder_is_one_line(tmp_path, capsys):
    assert main(["analyse", "turn", str(tmp_path / "nothing")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("scheetah analyse turn: error:") and "policy.json" in err
    assert len(err.splitlines()) == 1


def test_a_smoothing_longer_than_half_the_window_is_refused(capsys):
    assert main(["analyse", "turn", "policies/turn-spine", "--window-s", "1", "--smooth-s", "0.5"]) == 2
    assert "--smooth-s 0.5: must be under half of window_s" in capsys.readouterr().err
