"""The second engine: PyBullet on the URDF with the exported policy's motor model."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

pytest.importorskip("pybullet")

from scheetah.policy import Policy  # noqa: E402


def test_bullet_motor_follows_the_torque_speed_line(zero_policy):  # noqa: F811
    from scheetah.eval.bullet import BulletRobot

    robot = BulletRobot(Policy(zero_policy))
    robot.reset(height=1.5)
    i = robot.names.index("FL_calf")
    q, _ = robot.joints()
    target = q.copy()
    target[i] += 1.0
    for speed, expected in ((0.0, 33.5), (10.5, 16.75), (21.0, 0.0), (-10.5, 33.5)):
        robot.p.resetJointState(robot.body, robot.idx[i], q[i], speed, physicsClientId=robot.client)
        assert robot.torques(target)[i] == pytest.approx(expected, abs=0.05), speed
    robot.close()


def test_targets_are_clamped_as_mujoco_clamps_them(zero_policy):  # noqa: F811
    from scheetah.eval.bullet import BulletRobot

    robot = BulletRobot(Policy(zero_policy))
    robot.reset()
    seen = []
    robot.torques = lambda target: seen.append(target) or np.zeros(len(target))
    robot.step(np.full(len(robot.names), 100.0))  # every target far past its joint's range
    clamp = np.array(json.loads((zero_policy / "policy.json").read_text())["target_clamp"])
    np.testing.assert_array_equal(seen[0], clamp[:, 1])
    robot.close()


def test_a_flying_robot_keeps_its_momentum(zero_policy):  # noqa: F811
    """No drag but the floor's: in free fall without gravity a thrown robot keeps its speed (with
    Bullet's default link damping, 0.04 linear, it would lose (0.04 + 0.04 * 5) * 5 = 1.2 m/s in
    the first second)."""
    from scheetah.eval.bullet import BulletRobot

    robot = BulletRobot(Policy(zero_policy))
    robot.reset(height=5.0)
    p, c = robot.p, robot.client
    p.setGravity(0, 0, 0, physicsClientId=c)
    p.resetBaseVelocity(robot.body, [5.0, 0.0, 0.0], [0.0, 0.0, 0.0], physicsClientId=c)
    for _ in range(int(round(1.0 / robot.dt))):
        p.stepSimulation(physicsClientId=c)  # no motor torques: the joints swing free
    _, _, lin, _ = robot.base()
    robot.close()
    # the base may trade a little speed with the swinging limbs, the whole robot none
    assert lin[0] == pytest.approx(5.0, abs=0.1)


def test_bullet_robot_stands_on_the_zero_policy(zero_policy):  # noqa: F811
    from scheetah.eval.bullet import run

    trace = run(Policy(zero_policy), trials=1, seconds=2.0, vx=0.0, vy=0.0, wz=0.0, accel=2.0)
    assert not trace.fell.any()
    assert abs(trace.vx[-50:].mean()) < 0.1 and trace.upright.min() > 0.95  # it sways, goes nowhere
    assert trace.contact[-20:].all()  # four feet down


def test_speed_eval_runs_in_bullet(zero_policy, tmp_path):  # noqa: F811
    from scheetah.eval.speed import SpeedConfig, evaluate

    cfg = SpeedConfig(
        policy=str(zero_policy), trials=1, hold_s=1.0, window_s=0.5, engine="bullet", out=str(tmp_path)
    )
    result = evaluate(cfg)
    assert result["engine"] == "bullet" and result["top_speed"] == 0.0
    assert json.loads((tmp_path / "results.json").read_text())["engine"] == "bullet"
    shutil.rmtree(tmp_path)
    np.testing.assert_equal(result["targets"][0]["target"], 1.0)


def test_report_puts_both_engines_side_by_side(zero_policy, tmp_path):  # noqa: F811
    from scheetah.eval.report import AllConfig, run_all

    shutil.copytree(zero_policy, tmp_path / "policies" / "gallop-spine")
    cfg = AllConfig(policies=str(tmp_path / "policies"), out=str(tmp_path / "out"), trials=1,
                    experiments="speed", engines="mujoco,bullet")  # fmt: skip
    report = run_all(cfg, progress=lambda msg: None).read_text()
    assert "## Second engine" in report and "| speed top_speed | spine | 0.00 | 0.00 |" in report
