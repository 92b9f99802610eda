"""``scheetah analyse stance``: a planted foot's velocity split by joint adds up to the centre of mass's
speed, sample by sample; the rigid robot has no spine term, the front feet none either."""

from __future__ import annotations

import contextlib
import io
import json
import re

import numpy as np
import pytest

from scheetah.cli import main

SHORT = ["--vx", "4", "--trials", "1", "--hold-s", "3", "--window-s", "2"]
"""One robot at 4 m/s, 3 s after the 2 s ramp, the last 2 s measured."""


@pytest.fixture(scope="module")
def rigid():
    from scheetah.analyse.stance import StanceConfig, stance_samples

    cfg = StanceConfig(policy="policies/gallop-rigid", vx=4.0, trials=1, hold_s=3.0, window_s=2.0)
    return stance_samples(cfg)


@pytest.fixture(scope="module")
def spine(tmp_path_factory):
    """The shipped gallop-spine through the command line: its printout and JSON."""
    path = tmp_path_factory.mktemp("stance") / "stance.json"
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["analyse", "stance", "policies/gallop-spine", *SHORT, "--json", str(path)]) == 0
    return out.getvalue(), json.loads(path.read_text())


def test_every_stance_sample_adds_up_to_the_centre_of_mass_speed(rigid):
    policy, samples = rigid
    assert policy.robot == "rigid"
    for leg, a in samples.items():
        assert len(a) > 10, leg  # a gallop plants every foot within 2 s
        com, legs, spine, trunk, slip = a.T
        np.testing.assert_allclose(com, legs + spine - trunk + slip, rtol=0, atol=1e-9, err_msg=leg)


def test_the_rigid_robot_has_no_spine_term_and_its_legs_carry_it(rigid):
    _, samples = rigid
    for leg, a in samples.items():
        com, legs, spine, _, slip = a.T
        assert (spine == 0.0).all(), leg  # no spine joint: exactly nothing
        assert com.mean() == pytest.approx(4.0, abs=0.4), leg  # it runs at its command
        assert legs.mean() > 3.0 and abs(slip.mean()) < 0.6, leg  # the legs sweep; a planted foot stays


def test_the_spine_moves_the_rear_feet_only(spine):
    _, result = spine
    assert result["robot"] == "spine" and result["config"]["vx"] == 4.0
    assert result["identity_residual"] < 1e-9
    legs = result["legs"]
    assert legs["FL"]["spine"] == 0.0 and legs["FR"]["spine"] == 0.0  # ahead of the spine joints
    assert legs["RL"]["spine"] > 0.5 and legs["RR"]["spine"] > 0.5  # it sweeps the rear feet back
    assert result["com_speed"] == pytest.approx(4.0, abs=0.4)


def test_the_printed_terms_add_up(spine):
    text, result = spine
    rows = re.findall(r"(\w\w): n +(\d+)  CoM ([\d.]+) = legs ([-+][\d.]+) \+ spine ([-+][\d.]+) - trunk "
                      r"([-+][\d.]+) \+ slip ([-+][\d.]+)", text)  # fmt: skip
    assert [r[0] for r in rows] == ["FL", "FR", "RL", "RR"]
    for leg, n, com, legs, spine, trunk, slip in rows:
        assert int(n) == result["legs"][leg]["samples"]
        assert float(com) == pytest.approx(float(legs) + float(spine) - float(trunk) + float(slip), abs=0.03)


def test_a_missing_policy_folder_is_one_line(tmp_path, capsys):
    assert main(["analyse", "stance", str(tmp_path / "nothing")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("scheetah analyse stance: error:") and "policy.json" in err
    assert len(err.splitlines()) == 1


def test_a_window_longer_than_the_hold_is_refused(capsys):
    assert main(["analyse", "stance", "policies/gallop-spine", "--hold-s", "2", "--window-s", "3"]) == 2
    assert "--window-s 3.0: must be at most hold_s" in capsys.readouterr().err
