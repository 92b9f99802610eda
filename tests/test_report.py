"""`scheetah eval all`: the report, and how it judges each target."""

from __future__ import annotations

import json
import shutil
from pathlib import Path


def test_eval_all_writes_the_report(zero_policy, tmp_path):
    from scheetah.eval.report import AllConfig, run_all

    shutil.copytree(zero_policy, tmp_path / "policies" / "gallop-spine")
    cfg = AllConfig(
        policies=str(tmp_path / "policies"), out=str(tmp_path / "out"), trials=2, experiments="speed"
    )
    report = run_all(cfg, progress=lambda msg: None).read_text()
    assert "| spine | 0.00 | 6.0 | 6.9 | none |" in report
    assert "| rigid | — | 4.8 | 6.0 | no policy |" in report
    assert json.loads((tmp_path / "out" / "speed-spine" / "results.json").read_text())["top_speed"] == 0.0


def test_report_judges_each_target_of_the_spine_policies():
    from scheetah.eval.report import render, targets

    results = {
        "speed-spine": {"top_speed": 6.2, "gait": "rotary gallop (G2)", "pitch_range": [-0.62, 0.25]},
        "speed-rigid": {"top_speed": 5.0, "gait": "half-bound", "pitch_range": None},
        "turn-spine": {"in_place": 5.0, "moving": 8.0},
        "figure8-spine": {"2.0": {"time": None, "path_error": None, "velocity_error": None}},
        "righting-spine": {"pitch90": 0.97, "roll135_pitch45": 0.91, "roll180": 0.99},
    }
    status = {name: (here, st) for name, here, _, _, st in targets(results)}
    assert status["top speed, spine (m/s)"] == ("6.20, rotary gallop (G2)", "reached")  # 6.2 < 6.9
    assert status["top speed gain, spine over rigid"] == ("+24.0 %", "reached")  # 6.2 / 5.0 = 1.24
    assert status["in-place turn, spine (rad/s)"] == ("5.00", "not reached")
    assert status["turn at 1 m/s, spine (rad/s)"] == ("8.00", "aim reached")
    assert status["figure-8 at 2.0 m/s, spine"] == ("no lap", "not reached")
    assert status["righting, spine (90° / 135°+45° / 180°)"] == ("97% / 91% / 99%", "reached")
    assert status["pitch spine range while galloping (rad)"] == ("[-0.62, 0.25]", "aim reached")
    # the speed alone is not enough: the gait must be the rotary gallop with two flights
    results["speed-spine"] = {"top_speed": 7.0, "gait": "half-bound", "pitch_range": [-0.1, 0.3]}
    status = {name: st for name, _, _, _, st in targets(results)}
    assert status["top speed, spine (m/s)"] == "not reached"
    assert status["pitch spine range while galloping (rad)"] == "not reached"  # 0.1 < 1.5 x 0.3
    assert "| in-place turn, spine (rad/s) | 5.00 | ≥ 5.3 | ≥ 7.2 | not reached |" in render(
        results, Path(".")
    )
    assert targets({})[0][-1] == "no policy"
    # the speed table names the stride and the busiest motor at the top target
    results["speed-rigid"]["gait_detail"] = {"stride_s": 0.125, "stride_hz": 8.0}
    results["speed-rigid"]["busiest_motor"] = {
        "joint": "FR_calf",
        "at_torque_limit": 0.52,
        "speed_p99": 19.0,
        "speed_limit": 21.0,
        "speed_p99_of_limit": 19.0 / 21.0,
    }
    results["speed-rigid"]["targets"] = [
        {"target": 1.0, "stride_hz": 7.14},
        {"target": 1.5, "stride_hz": None},  # no gait there: left out
        {"target": 2.0, "stride_hz": 7.4},
    ]
    table = render(results, Path("."))
    assert "- Stride frequency of rigid by target (m/s → Hz): 1.0 → 7.1, 2.0 → 7.4." in table
    assert "| 0.12 s (8.0 Hz) |" in table
    assert "FR_calf: 52 % of the time on the torque-speed line, p99 speed 19.0 of 21 rad/s" in table
    # the turn names the sideways push of the fastest held target at 1 m/s (a miss is not it)
    results["turn-spine"]["moving_targets"] = [
        {"target": 3.0, "achieved_mean": 3.0, "held": 4, "forward_speed": 1.01, "centripetal_accel": 3.03},
        {"target": 3.5, "achieved_mean": 3.2, "held": 0, "forward_speed": 0.7, "centripetal_accel": 2.24},
    ]
    line = "- spine at 1 m/s, the fastest held turn: forward 1.01 m/s, centripetal acceleration 3.03 m/s²"
    assert line in render(results, Path("."))
    # with 8 trials, a target 1 of 8 held is not the fastest held turn; 4 of 8 is
    results["turn-spine"]["config"] = {"trials": 8}
    results["turn-spine"]["moving_targets"][1]["held"] = 1
    assert line in render(results, Path("."))
    results["turn-spine"]["moving_targets"][1]["held"] = 4
    assert "forward 0.70 m/s, centripetal acceleration 2.24 m/s²" in render(results, Path("."))
    results["turn-spine"]["moving_targets"][1]["held"] = 0
    rule = "- At 1 m/s a target is held only with the mean forward speed within 20 % of the command"
    assert rule not in render(results, Path("."))  # results without the setting: no claim
    results["turn-spine"]["config"] = {"forward_tolerance": 0.2}
    assert rule in render(results, Path("."))
    # the centre of mass's speed beside the base's, where the results have it
    assert "centre of mass's speed" not in render(results, Path("."))
    results["turn-spine"]["in_place_targets"] = [
        {"target": 7.0, "achieved_mean": 7.1, "held": 4, "forward_speed": 0.67, "com_speed": 0.11},
    ]
    com = "- spine, the centre of mass's speed in the fastest held turn: in place 0.11 m/s (base forward 0.67"
    assert com in render(results, Path("."))
