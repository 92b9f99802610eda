"""Gait analysis on ideal gaits whose answer is known by construction."""

from __future__ import annotations

import pytest

from scheetah.eval.gait import analyse, synthetic

DT, PERIOD = 0.005, 0.3


def gait(phases: dict[str, float], duty: float) -> dict:
    return analyse(synthetic(phases, duty, PERIOD, 3.0, DT), DT)


@pytest.mark.parametrize(
    "name,phases,duty",
    [
        ("pronk", {"FL": 0.0, "FR": 0.0, "RL": 0.0, "RR": 0.0}, 0.3),
        ("bound", {"FL": 0.5, "FR": 0.5, "RL": 0.0, "RR": 0.0}, 0.3),
        ("trot", {"FL": 0.5, "FR": 0.0, "RL": 0.0, "RR": 0.5}, 0.5),
        ("pace", {"FL": 0.0, "FR": 0.5, "RL": 0.0, "RR": 0.5}, 0.5),
        ("half-bound", {"FL": 0.5, "FR": 0.6, "RL": 0.0, "RR": 0.0}, 0.25),
        ("walk", {"RL": 0.0, "FL": 0.25, "RR": 0.5, "FR": 0.75}, 0.75),
    ],
)
def test_symmetric_and_paired_gaits(name, phases, duty):
    assert gait(phases, duty)["gait"] == name


def test_the_papers_rotary_gallop_with_two_aerial_phases():
    # LH -> RH -> RF -> LF, each foot down a quarter of the stride: flights after the hind pair and
    # after the fore pair (gathered and extended)
    g = gait({"RL": 0.0, "RR": 0.1, "FR": 0.5, "FL": 0.6}, 0.25)
    assert g["gait"] == "rotary gallop (G2)"
    assert g["footfall_order"] == ["LH", "RH", "RF", "LF"]
    assert g["aerial_phases_per_stride"] == pytest.approx(2.0)
    assert g["suspensions_per_stride"] == {"gathered": pytest.approx(1.0), "extended": pytest.approx(1.0)}
    assert g["stride_s"] == pytest.approx(PERIOD, abs=DT)
    assert g["duty_factor"]["FL"] == pytest.approx(0.25, abs=0.02)
    assert g["pair_offsets"]["front"] == pytest.approx(0.1, abs=0.02)


def test_transverse_gallop_and_one_aerial_phase():
    g = gait({"RL": 0.0, "RR": 0.1, "FL": 0.5, "FR": 0.6}, 0.25)
    assert g["gait"] == "transverse gallop (G2)" and g["footfall_order"] == ["LH", "RH", "LF", "RF"]
    # one flight, which follows the fore stance (the last foot to leave is LF): gathered only
    g = gait({"RL": 0.0, "RR": 0.1, "FR": 0.4, "FL": 0.5}, 0.3)
    assert g["gait"] == "rotary gallop (GG)"
    # the flight after the hind pair only: extended suspension
    g = gait({"RL": 0.0, "RR": 0.1, "FR": 0.55, "FL": 0.65}, 0.35)
    assert g["gait"] == "rotary gallop (GE)"
    # stances overlapping all round: no flight
    assert gait({"RL": 0.0, "RR": 0.1, "FR": 0.5, "FL": 0.6}, 0.45)["gait"] == "rotary gallop (G0)"


def test_standing_is_no_gait():
    import numpy as np

    assert analyse(np.ones((600, 4), bool), DT)["gait"] == "none"


def test_bounces_and_taps_do_not_change_the_answer():
    import numpy as np

    c = synthetic({"RL": 0.0, "RR": 0.1, "FR": 0.5, "FL": 0.6}, 0.25, PERIOD, 3.0, DT)
    noisy = c.copy()
    rng = np.random.default_rng(0)
    stance = np.flatnonzero(c[:, 0])
    noisy[rng.choice(stance, 40, replace=False), 0] = False  # one-sample bounces inside stances
    air = np.flatnonzero(~c[:, 2])
    taps = rng.choice(air[(air > 5) & (air < len(c) - 5)], 6, replace=False)
    noisy[taps, 2] = True  # single-sample taps in flight
    g = analyse(noisy, DT)
    assert g["gait"] == "rotary gallop (G2)" and g["stride_s"] == pytest.approx(PERIOD, abs=DT)


def test_gait_diagram_is_drawn(tmp_path):
    from scheetah.eval.gait import diagram

    c = synthetic({"RL": 0.0, "RR": 0.1, "FR": 0.5, "FL": 0.6}, 0.25, PERIOD, 1.0, DT)
    diagram(c, DT, tmp_path / "gait.png")
    assert (tmp_path / "gait.png").stat().st_size > 2000
