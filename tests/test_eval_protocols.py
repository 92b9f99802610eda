"""The experiments' protocols on known answers: turns, righting traces, play keys, motor load,
friction, batches of commands."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import torch

from scheetah.checks import ConfigError
from scheetah.policy import Policy, PolicyError


def test_centripetal_acceleration_of_a_circle_and_a_straight_line():
    from scheetah.eval.turn import centripetal_acceleration

    # 1 m/s around a 0.5 m circle at 2 rad/s: v ω = v² / R = 2 m/s², whatever the heading
    t = np.linspace(0.0, 3.0, 151)
    v = np.stack([np.cos(2 * t), np.sin(2 * t), np.zeros_like(t)], axis=1)
    v_world = np.stack([v, np.zeros_like(v)], axis=1)  # a second robot standing still
    wz = np.stack([np.full_like(t, 2.0), np.full_like(t, 2.0)], axis=1)
    a = centripetal_acceleration(v_world, wz)
    assert a[0] == pytest.approx(2.0) and a[1] == 0.0  # spinning on the spot pushes nothing sideways
    assert centripetal_acceleration(v_world, -wz)[0] == pytest.approx(2.0)  # right turns alike
    assert centripetal_acceleration(v_world, 0.0 * wz)[0] == 0.0  # straight on


def test_moving_turn_must_keep_its_forward_command():
    """At a 1 m/s command with the default 20 % tolerance, 0.85 m/s and 1.15 m/s keep it, 0.60 m/s
    (the session-11 rigid's fastest 'moving' turn) and 0.27 m/s do not; in place and with the test
    switched off every trial passes."""
    from scheetah.eval.turn import TurnConfig, tracks_forward

    forward = np.array([0.85, 1.15, 0.60, 0.27])
    assert tracks_forward(forward, 1.0, TurnConfig()).tolist() == [True, True, False, False]
    assert tracks_forward(forward, 0.0, TurnConfig()).all()
    assert tracks_forward(forward, 1.0, TurnConfig(forward_tolerance=-1.0)).all()
    half = TurnConfig(forward_tolerance=0.5)
    assert tracks_forward(forward, 2.0, half).tolist() == [False, True, False, False]
    with pytest.raises(ConfigError, match="forward_tolerance nan: must be a finite number"):
        TurnConfig(forward_tolerance=float("nan"))


def test_righting_writes_its_plot_traces_and_video(zero_policy, tmp_path):
    from scheetah.eval.report import AllConfig, run_all

    for robot in ("spine",):
        shutil.copytree(zero_policy, tmp_path / "policies" / f"righting-{robot}")
    cfg = AllConfig(
        policies=str(tmp_path / "policies"), out=str(tmp_path / "out"), trials=2, experiments="righting"
    )
    report = run_all(cfg, progress=lambda msg: None).read_text()
    folder = tmp_path / "out" / "righting-spine"
    result = json.loads((folder / "results.json").read_text())
    assert result["roll180"] == 0.0  # holding the default pose it lands on its back
    traces = np.load(folder / "traces.npz")
    assert traces["roll180_roll_deg"].shape == (150,)  # 3 s at 50 Hz, robot 0
    assert abs(traces["roll180_roll_deg"][0]) > 150  # released upside down
    assert (folder / "righting.mp4").stat().st_size > 1000 and (folder / "righting.png").exists()
    assert "![righting, spine against rigid](righting-compare.png)" in report
    assert (tmp_path / "out" / "righting-compare.png").stat().st_size > 1000


def test_eval_draws_a_progress_bar_in_simulated_seconds(zero_policy, tmp_path):
    import subprocess
    import sys

    proc = subprocess.run(
        [sys.executable, "-m", "scheetah.cli", "eval", "track", "--policy", str(zero_policy), "--robots", "2",
         "--seconds", "1.0", "--out", str(tmp_path)],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-1500:]
    assert "track spine: 100%" in proc.stderr and "1/1 s simulated" in proc.stderr
    # stdout: one short line per result, then where all of it is
    lines = proc.stdout.strip().splitlines()
    assert lines[-1] == f"results: {tmp_path / 'results.json'}" and all(len(x) <= 200 for x in lines)
    assert any(x.startswith("falls: ") for x in lines), lines


def test_play_keys_step_the_command():
    from scheetah.play import key_command

    c = np.array([1.0, 0.0, 0.0])
    c = key_command(c, 265)  # up
    assert c.tolist() == [1.5, 0.0, 0.0]
    c = key_command(key_command(c, 263), 263)  # left twice: turn left, positive yaw rate
    assert c.tolist() == [1.5, 0.0, 1.0]
    assert key_command(c, 65).tolist() == [1.5, 0.0, 1.0]  # other keys do nothing
    assert key_command(c, 32).tolist() == [0.0, 0.0, 0.0]  # space stops


@pytest.mark.skipif(shutil.which("xvfb-run") is None, reason="no Xvfb (scripts/setup.sh installs it)")
def test_play_opens_the_viewer_on_a_display(zero_policy, tmp_path):
    """With a display, `play` runs the policy in MuJoCo's viewer (GLFW), and exits cleanly."""
    import subprocess
    import sys

    proc = subprocess.run(
        ["xvfb-run", "-a", "-s", "-screen 0 800x600x24", sys.executable, "-m", "scheetah.cli", "play",
         "--policy", str(zero_policy), "--viewer-seconds", "2"],
        capture_output=True, text=True, timeout=120, cwd=tmp_path,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-1500:]
    steps = int(proc.stdout.split("viewer closed after ")[1].split()[0])
    assert steps >= 5  # it ran (real time is 100 steps in 2 s; a loaded CPU gives fewer)
    assert not list(tmp_path.glob("out/play/*.mp4"))  # the viewer, not the video


def test_robot_picks_the_shipped_policy_and_is_checked(zero_policy, tmp_path, monkeypatch):
    from scheetah.policy import resolve

    shipped = tmp_path / "policies" / "gallop-spine"
    shutil.copytree(zero_policy, shipped)
    monkeypatch.chdir(tmp_path)
    assert resolve("", "", "gallop").folder == Path("policies/gallop-spine")  # the default robot: spine
    with pytest.raises(PolicyError, match="gallop-rigid"):
        resolve("", "rigid", "gallop")  # nothing shipped for it
    with pytest.raises(PolicyError, match="for --robot spine, not rigid"):
        resolve(str(zero_policy), "rigid", "gallop")
    with pytest.raises(PolicyError, match="tripod"):
        resolve(str(zero_policy), "tripod", "gallop")


def test_a_sweep_goes_on_past_a_target_no_trial_holds():
    """It ends when every trial fell, or when two targets in a row add under 0.1 to the best mean."""
    from scheetah.eval.speed import sweep_over

    upright = np.zeros(4, dtype=bool)
    assert sweep_over([1.0], np.ones(4, dtype=bool))  # all four fell at the first target
    assert not sweep_over([1.0], upright)  # unheld (a wobble over 15 %) but standing: go on
    assert not sweep_over([1.0, 1.5, 1.95], upright)  # still rising
    assert sweep_over([1.0, 2.0, 2.05, 2.08], upright)  # 2.05 and 2.08 < 2.0 + 0.1
    assert sweep_over([0.0, 0.0, 0.0], upright)  # a policy that stands still


def test_motor_load_on_the_torque_speed_line():
    from scheetah.eval.motors import available_torque, busiest, load
    from scheetah.robot import spec

    leg = spec.LEG_MOTOR  # 33.5 N·m stall, 21 rad/s no-load
    # driving at half the no-load speed leaves half the stall torque; braking keeps all of it
    assert available_torque(np.array([5.0]), np.array([10.5]), leg) == pytest.approx([16.75])
    assert available_torque(np.array([-5.0]), np.array([10.5]), leg) == pytest.approx([33.5])
    assert available_torque(np.array([5.0]), np.array([30.0]), leg) == pytest.approx([0.0])
    # four samples of a calf: on the line (16.75 at 10.5), below it, braking at stall, at rest below
    vel = np.array([[10.5, 0.0], [10.5, 0.0], [-10.5, 0.0], [0.0, 0.0]])
    tau = np.array([[16.75, 0.0], [8.0, 0.0], [33.5, 0.0], [20.0, 49.0]])
    loads = load(vel, tau, ("FL_calf", "pitch_spine"))
    assert loads["FL_calf"]["at_torque_limit"] == pytest.approx(0.5)
    assert loads["FL_calf"]["speed_p99_of_limit"] == pytest.approx(10.5 / 21.0)
    assert loads["pitch_spine"]["at_torque_limit"] == pytest.approx(0.25)  # 49 of 50 at rest
    assert busiest(loads)[0] == "FL_calf"


def test_motor_limit_agrees_with_the_model():
    """The instrument's line is the one the MuJoCo motors follow: a large position error at a given
    speed gets exactly the torque ``available_torque`` allows."""
    import mujoco

    from scheetah.eval.motors import available_torque, motor
    from scheetah.robot import build

    model = build.load_model("spine")
    for joint in ("RL_thigh", "pitch_spine"):
        aid, jid = model.actuator(joint).id, model.joint(joint).id
        for speed, error in ((6.0, 1.0), (12.0, 1.0), (6.0, -1.0)):
            data = mujoco.MjData(model)
            mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
            data.qvel[model.jnt_dofadr[jid]] = speed
            data.ctrl[aid] = data.qpos[model.jnt_qposadr[jid]] + error
            mujoco.mj_forward(model, data)
            tau = float(data.actuator_force[aid])
            expect = float(available_torque(np.array([tau]), np.array([speed]), motor(joint))[0])
            assert abs(tau) == pytest.approx(expect, rel=0.01), (joint, speed, error)


def test_turn_right_commands_negative_yaw_rates(zero_policy, tmp_path, monkeypatch):
    """``--direction right`` sweeps the same targets with negative yaw-rate commands; a bad
    direction is a one-line problem."""
    from scheetah.eval import speed, turn

    asked = []
    real = speed.rollout_many

    def spy(policy, cfg, commands, *rest):
        asked.extend(wz for _, wz in commands)
        return real(policy, cfg, commands, *rest)

    monkeypatch.setattr(speed, "rollout_many", spy)
    cfg = turn.TurnConfig(
        policy=str(zero_policy), trials=2, hold_s=1.0, window_s=0.5, direction="right", out=str(tmp_path)
    )
    result = turn.evaluate(cfg)
    assert asked and all(wz < 0 for wz in asked) and asked[0] == -1.0
    assert result["direction"] == "right" and result["in_place"] == 0.0
    with pytest.raises(ConfigError, match="direction 'up'"):
        turn.TurnConfig(direction="up")


def test_the_eval_floor_friction_is_the_one_asked_for(zero_policy):
    """--friction sets the floor: a standing robot shoved to 1 m/s on a floor of friction 0.2 slides,
    slowing by mu g = 1.96 m/s², so 0.2 s later it moves at 1 - 0.2 * 9.81 * 0.2 = 0.61 m/s; on the
    model's floor (1.0) its feet grip and it slows far more. A coefficient of 0 is refused."""
    from scheetah.eval.rollout import eval_env
    from scheetah.eval.turn import TurnConfig

    def shoved(mu: float) -> float:
        env = eval_env(Policy(zero_policy), 1, 2.0, 0.0, 0.0, 0.0, 2.0, friction=mu, observation_noise=False)
        zero = torch.zeros(1, env.num_actions)
        for _ in range(25):  # settle on the feet
            env.step(zero)
        env.sim.qvel[:, 0] = 1.0
        for _ in range(10):  # 0.2 s
            env.step(zero)
        return float(env.sim.qvel[0, 0])

    assert shoved(0.2) == pytest.approx(1.0 - 0.2 * 9.81 * 0.2, abs=0.05)
    assert shoved(1.0) < 0.5
    with pytest.raises(ConfigError, match="friction 0.0"):
        TurnConfig(friction=0.0)


def test_a_batch_of_commands_runs_as_each_command_alone():
    """``run_many`` puts several commands' trials side by side (the sweeps' speed-up): each robot's
    motion, command and falls must be exactly those of a run of that command alone."""
    from scheetah.eval.rollout import eval_env, run, run_many
    from scheetah.policy import Policy

    policy = Policy(Path("policies/turn-spine"))
    commands, seconds = [(0.0, 3.0), (1.0, 5.0)], [0.6, 1.0]
    parts = run_many(policy, commands, seconds, 2, 2.0, observation_noise=False)
    for (vx, wz), s, part in zip(commands, seconds, parts, strict=True):
        alone = run(policy, eval_env(policy, 2, s, vx, 0.0, wz, 2.0, observation_noise=False), s)
        assert part.t.shape == alone.t.shape == (round(s / 0.02),)
        np.testing.assert_array_equal(part.command, alone.command)  # its own target, ramped from 0
        np.testing.assert_array_equal(part.joint_pos, alone.joint_pos)
        np.testing.assert_array_equal(part.qpos, alone.qpos)  # the rendered robot is its first trial
        np.testing.assert_array_equal(part.contact, alone.contact)
        np.testing.assert_array_equal(part.fell, alone.fell)
    assert parts[1].command[-1, 0, 2] == pytest.approx(2.0)  # 1 s of the 2 rad/s² ramp towards 5
