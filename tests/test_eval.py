"""Policies from outside: loading an exported folder, the tracking check, the video of `play`."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import torch

from scheetah.checks import ConfigError
from scheetah.policy import Policy, PolicyError
from scheetah.tasks import make_task


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    from scheetah.train.run import train

    cfg = make_task("gallop", "spine")
    cfg.iterations, cfg.env.num_envs, cfg.env.threads = 1, 8, 1
    cfg.ppo.hidden_dims, cfg.ppo.num_steps_per_env = (16,), 8
    return train(cfg, tmp_path_factory.mktemp("run"), show_progress=False)


@pytest.fixture(scope="module")
def zero_policy(exported, tmp_path_factory):
    """A known answer: a policy that always outputs 0 holds the default pose, so it stands still."""
    folder = tmp_path_factory.mktemp("zero")
    shutil.copy(exported / "policy.json", folder / "policy.json")
    dim = json.loads((exported / "policy.json").read_text())["observation"]["size"]
    net = torch.nn.Linear(dim, 15)
    torch.nn.init.zeros_(net.weight)
    torch.nn.init.zeros_(net.bias)
    torch.onnx.export(
        net,
        (torch.zeros(1, dim),),
        str(folder / "policy.onnx"),
        input_names=["obs"],
        output_names=["actions"],
        dynamic_axes={"obs": {0: "batch"}, "actions": {0: "batch"}},
        dynamo=False,
    )
    return folder


def test_policy_loads_and_runs_any_batch(exported):
    policy = Policy(exported)
    assert policy.robot == "spine" and policy.task == "gallop"
    assert policy(np.zeros((5, 57), np.float32)).shape == (5, 15)
    assert Policy(exported.parent).folder == exported  # a run directory works too


def test_policy_refuses_wrong_robot_and_corrupt_files(exported, tmp_path):
    with pytest.raises(PolicyError, match="rigid"):
        Policy(exported, robot="rigid")
    broken = tmp_path / "broken"
    shutil.copytree(exported, broken)
    (broken / "policy.onnx").write_bytes(b"garbage")
    with pytest.raises(PolicyError, match="cannot load"):
        Policy(broken)
    with pytest.raises(PolicyError, match="no policy.json"):
        Policy(tmp_path / "nowhere")


def test_the_hip_action_scale_travels_from_training_to_every_evaluation(exported, tmp_path):
    """A policy trained with env.hip_action_scale 0.25 is evaluated with it (policy.json carries
    it): a hip action of 1 sets that hip's target 0.25 rad from its default, not the release's
    0.125; a thigh's scale that is not the robot's is refused in one line."""
    from scheetah.eval.rollout import eval_env

    desc = json.loads((exported / "policy.json").read_text())
    assert desc["action_scale"][:3] == [0.125, 0.25, 0.25]  # FL hip, thigh, calf: the release's
    wide = tmp_path / "wide"
    shutil.copytree(exported, wide)
    desc["action_scale"] = [
        0.25 if n.endswith("_hip") else s
        for n, s in zip(desc["joint_order"], desc["action_scale"], strict=True)
    ]
    (wide / "policy.json").write_text(json.dumps(desc))
    policy = Policy(wide)
    assert policy.hip_action_scale == 0.25
    env = eval_env(policy, 1, 1.0, 0.0, 0.0, 0.0, 2.0)
    hip = policy.joint_order.index("FL_hip")
    action = torch.zeros(1, 15)
    action[0, hip] = 1.0
    env.step(action)
    assert env.sim.ctrl[0, hip] == pytest.approx(0.25)  # hip default 0 + 0.25 x 1
    desc["action_scale"][policy.joint_order.index("FL_thigh")] = 0.5
    (wide / "policy.json").write_text(json.dumps(desc))
    with pytest.raises(PolicyError, match="action scale of FL_thigh is 0.5, not 0.25"):
        Policy(wide)
    # and training writes what it trained with
    from scheetah.envs.config import EnvConfig
    from scheetah.envs.locomotion import LocomotionEnv
    from scheetah.train.run import policy_description

    trained = policy_description(
        LocomotionEnv(EnvConfig(num_envs=1, threads=1, hip_action_scale=0.2)), "turn"
    )
    assert trained["action_scale"][hip] == 0.2 and trained["action_scale"][hip + 1] == 0.25


def test_the_physics_step_and_armature_travel_from_training_to_every_evaluation(exported, tmp_path):
    """A policy trained at 2.5 ms steps with no armature (env.physics_dt, env.decimation,
    env.armature) is evaluated so: 8 steps per 20 ms control step, and the calf, now without the
    0.01 kg m^2 of rotor inertia, gets further towards a 0.25 rad step of its target in one control
    step. A policy.json whose step and decimation do not make its control_dt is refused."""
    from scheetah.eval.rollout import eval_env
    from scheetah.train.run import policy_description

    desc = json.loads((exported / "policy.json").read_text())
    assert (desc["physics_dt"], desc["decimation"], desc["armature"]) == (0.005, 4, 0.01)
    light = tmp_path / "light"
    shutil.copytree(exported, light)
    light_physics = {"physics_dt": 0.0025, "decimation": 8, "armature": 0.0}
    (light / "policy.json").write_text(json.dumps(desc | light_physics))
    moved = {}
    for name, folder in (("spec", exported), ("light", light)):
        policy = Policy(folder)
        env = eval_env(policy, 1, 1.0, 0.0, 0.0, 0.0, 2.0, observation_noise=False)
        calf = policy.joint_order.index("FL_calf")
        q0 = float(env.sim.qpos[0, env.sim.qadr[calf]])
        action = torch.zeros(1, 15)
        action[0, calf] = 1.0
        env.step(action)
        moved[name] = float(env.sim.qpos[0, env.sim.qadr[calf]]) - q0
        if name == "light":
            assert env.physics_dt == 0.0025 and env.dt == pytest.approx(0.02) and env.sim.substeps == 8
            assert env.sim.model.dof_armature[env.sim.vadr].max() == 0.0
            assert policy_description(env, "gallop")["armature"] == 0.0
    assert 0 < moved["spec"] < moved["light"] < 0.3
    (light / "policy.json").write_text(json.dumps(desc | {"physics_dt": 0.0025}))
    with pytest.raises(PolicyError, match="physics_dt x decimation must be control_dt"):
        Policy(light)


def test_track_on_the_zero_policy_stands_still(zero_policy, tmp_path):
    from scheetah.eval.track import TrackConfig, evaluate

    result = evaluate(TrackConfig(policy=str(zero_policy), vx=1.0, robots=4, seconds=2.0, out=str(tmp_path)))
    assert result["falls"] == 0
    assert abs(result["mean_vx"]) < 0.05  # holding the default pose goes nowhere
    assert result["vx_error"] == pytest.approx(1.0, abs=0.05)
    assert json.loads((tmp_path / "results.json").read_text())["robots"] == 4
    assert (tmp_path / "track.png").stat().st_size > 1000


def test_play_records_a_video_without_a_display(zero_policy, tmp_path, monkeypatch):
    import imageio.v3 as iio

    from scheetah.play import PlayConfig, record

    monkeypatch.delenv("DISPLAY", raising=False)
    path = record(PlayConfig(policy=str(zero_policy), seconds=0.4, out=str(tmp_path)), width=160, height=120)
    frames = iio.imread(path, plugin="FFMPEG", index=None)
    assert frames.shape[0] == 20 and frames.shape[1:3] == (120, 160)


def test_speed_metrics_on_known_answers():
    from scheetah.eval.speed import held, top_speeds, window_stats

    steady = np.full((150, 3), 3.0)  # a base moved at exactly 3 m/s for 3 s, three trials
    mean, std = window_stats(steady)
    assert mean == pytest.approx([3.0, 3.0, 3.0]) and std == pytest.approx([0.0, 0.0, 0.0])
    no = np.zeros(3, bool)
    assert held(mean, std, fell=no, upright_min=np.ones(3)).all()
    surging = np.tile([2.0, 4.0], 75)[:, None]  # mean 3, std 1 > 15 % of 3
    m, s = window_stats(surging)
    assert not held(m, s, fell=no[:1], upright_min=np.ones(1)).any()
    assert not held(mean, std, fell=np.array([True, False, False]), upright_min=np.ones(3))[0]
    # A gait's swing within each stride: 3 ± 0.9 at 5 Hz, sampled at 50 Hz. Raw: std 0.9/√2 = 0.64,
    # 21 % of the mean, not steady. Averaged over 25 samples (0.5 s = 2.5 strides) only half a
    # stride is left over: steady.
    t = np.arange(150) * 0.02
    striding = (3.0 + 0.9 * np.sin(2 * np.pi * 5.0 * t))[:, None]
    m, s = window_stats(striding)
    assert s[0] == pytest.approx(0.9 / np.sqrt(2), rel=0.01) and not held(m, s, no[:1], np.ones(1)).any()
    m, s = window_stats(striding, smooth=25)
    assert m[0] == pytest.approx(3.0, abs=0.01) and s[0] < 0.05 * 3.0
    assert held(m, s, no[:1], np.ones(1)).all()
    # A speed that falls from 4 to 2 m/s across the window stays unsteady after averaging: the
    # ramp's std is its range / √12, 0.58 raw, 1.68 / √12 = 0.48 (16 % of 3) over the 126 averages.
    falling = np.linspace(4.0, 2.0, 150)[:, None]
    m, s = window_stats(falling, smooth=25)
    assert s[0] == pytest.approx(2.0 * 125 / 149 / np.sqrt(12), rel=0.02)
    assert not held(m, s, no[:1], np.ones(1)).any()
    # A standing robot's steady drift of 5 cm/s holds no target.
    m, s = window_stats(np.full((150, 1), 0.05), smooth=25)
    assert s[0] == pytest.approx(0.0, abs=1e-12) and not held(m, s, no[:1], np.ones(1)).any()
    # per trial: the best target it held; a miss at a slower target (its own run) does not count
    achieved = np.array([[1.0, 1.1], [1.6, 1.4], [2.1, 2.2]])
    ok = np.array([[True, False], [True, False], [False, True]])
    assert top_speeds(achieved, ok).tolist() == [1.6, 2.2]
    assert top_speeds(achieved, np.zeros_like(ok)).tolist() == [0.0, 0.0]


def test_speed_on_the_zero_policy_holds_nothing(zero_policy, tmp_path):
    from scheetah.eval.speed import SpeedConfig, evaluate

    result = evaluate(
        SpeedConfig(policy=str(zero_policy), trials=2, hold_s=1.0, window_s=0.5, out=str(tmp_path))
    )
    assert result["top_speed"] == 0.0 and result["gait"] == "none"
    # a robot that stands still gains nothing from target to target: the sweep ends within a few
    # targets (saturated), not at 12 m/s
    assert len(result["targets"]) <= 4
    assert json.loads((tmp_path / "results.json").read_text())["top_speed"] == 0.0


def test_righting_verdict_on_known_answers():
    from scheetah.eval.righting import success

    touched = np.array([False, True, False, False, False])
    gz = np.array([-1.0, -1.0, -0.85, -0.95, 1.0])  # level; level; tilted 32 deg; tilted 18 deg; inverted
    feet = np.array([4, 4, 4, 3, 0])
    assert success(touched, gz, feet).tolist() == [True, False, False, True, False]
    assert not success(np.array([False]), np.array([-1.0]), np.array([2]))[0]  # two feet are not a stand


def test_righting_on_the_zero_policy(zero_policy, tmp_path):
    """Dropped upside down holding the default pose, it lands on its back: every trial fails. Dropped
    upright from a low height, it lands on its feet: every trial succeeds (a scripted landing)."""
    from scheetah.eval.righting import RightingConfig, drop

    cfg = RightingConfig(policy=str(zero_policy), trials=4, seconds=2.0, out=str(tmp_path))
    back = drop(Policy(zero_policy), cfg, 180.0, 0.0)
    assert back["success"] == 0.0 and back["trunk_touched"] == 4
    low = RightingConfig(policy=str(zero_policy), trials=4, seconds=2.0, height=0.45, noise_deg=0.0)
    upright = drop(Policy(zero_policy), low, 0.0, 0.0)
    assert upright["success"] == 1.0 and upright["trunk_touched"] == 0


def test_turn_on_the_zero_policy_turns_nothing(zero_policy, tmp_path):
    from scheetah.eval.turn import TurnConfig, evaluate

    cfg = TurnConfig(policy=str(zero_policy), trials=2, hold_s=1.0, window_s=0.5, out=str(tmp_path))
    result = evaluate(cfg)
    assert result["in_place"] == 0.0 and result["moving"] == 0.0
    assert (tmp_path / "turn.png").exists()
    first = result["in_place_targets"][0]  # a robot that stands still does not hold 1 rad/s
    assert first["target"] == 1.0 and first["held"] == 0 and abs(first["achieved_mean"]) < 0.3
    moving = result["moving_targets"][0]  # nor does it move forward at 1 m/s or push sideways
    assert abs(moving["forward_speed"]) < 0.3 and moving["centripetal_accel"] < 0.1
    assert first["com_speed"] < 0.1 and moving["com_speed"] < 0.1  # its centre of mass stays too


def test_centre_of_mass_moves_with_the_base_and_beside_it_when_the_spine_bends():
    import mujoco

    from scheetah.eval.rollout import com_xy
    from scheetah.robot import build

    model = build.load_model("spine")
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    home = data.qpos.copy()
    yaw = model.joint("yaw_spine").qposadr[0]
    bent = np.stack([home, home, home, home])
    bent[1, :2] += (1.0, 2.0)  # the whole robot carried 1 m forward and 2 m to the left
    bent[2, yaw], bent[3, yaw] = -1.0, 1.0
    com = com_xy(model, data, bent) - bent[:, :2]
    assert com[1] == pytest.approx(com[0], abs=1e-9)  # the same offset, wherever the robot stands
    assert com[0, 0] < -0.05 and abs(com[0, 1]) < 1e-3  # straight: behind the front trunk, centred
    # bent into a left turn (yaw -1 rad), the rear trunk swings out and the centre of mass moves
    # 0.1-0.2 m to the base's left: a pivot about it carries the base forward at that radius times ω
    assert 0.1 < com[2, 1] < 0.2 and com[3, 1] == pytest.approx(-com[2, 1], abs=1e-3)


def test_com_speed_of_a_circle_and_of_standing_still():
    from scheetah.eval.turn import com_speed

    # around a 0.5 m circle at 2 rad/s: 1 m/s; the second robot stands
    t = np.arange(0.0, 3.0, 0.02)
    circle = 0.5 * np.stack([np.cos(2 * t), np.sin(2 * t)], axis=1)
    com = np.stack([circle, np.zeros_like(circle)], axis=1)
    speed = com_speed(com, 0.02)
    assert speed[0] == pytest.approx(1.0, rel=1e-3) and speed[1] == 0.0
    assert com_speed(None, 0.02) is None  # PyBullet records no centre of mass


def test_figure8_path_and_a_five_centimetre_offset():
    from scheetah.eval.figure8 import path_error, path_points

    path = path_points(spacing=0.005)
    length = np.linalg.norm(np.diff(path, axis=0), axis=1).sum()
    assert length == pytest.approx(4 + 4 + 2 * (np.pi + 2 * np.arcsin(1 / np.sqrt(5))), abs=0.02)
    assert length == pytest.approx(16.14, abs=0.02)  # the paper's "about 16.1 m"
    assert np.abs(path[0]).max() < 1e-9 and np.abs(path[-1]).max() < 1e-9  # a lap from the crossing
    assert path[:, 0].max() == pytest.approx(np.sqrt(5) + 1, abs=0.01)  # the far side of the right arc
    tangent = np.gradient(path, axis=0)
    normal = np.stack([-tangent[:, 1], tangent[:, 0]], axis=1)
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    assert path_error(path + 0.05 * normal) == pytest.approx(0.05, abs=1e-3)
    assert path_error(path) == pytest.approx(0.0, abs=1e-4)  # chords of the 1 cm polyline


def test_figure8_exact_lap_time_counts_the_ramp_from_the_stand():
    """At 2 m/s with the 2 m/s² ramp: 1 s of ramp covers 1 m, the other 16.138 - 0.05 - 1 m take
    7.544 s at 2 m/s, 8.544 s in all; a ramp of 1000 m/s² leaves the distance over v_x."""
    from scheetah.eval.figure8 import exact_lap_time

    assert exact_lap_time(2.0) == pytest.approx(8.544, abs=2e-3)
    assert exact_lap_time(2.0, accel=1000.0) == pytest.approx((16.138 - 0.05) / 2.0, abs=2e-3)
    assert exact_lap_time(1.0) == pytest.approx(0.5 + (16.088 - 0.25) / 1.0, abs=2e-3)


def test_figure8_pursuit_gain_asks_an_arc_its_own_yaw_rate():
    """A robot on the right arc (clockwise, R = 1 m), facing along it: the default gain commands
    v_x / R, the yaw rate the arc needs; the old fixed gain of 3 asked for 0.75 of 2 rad/s."""
    from scheetah.eval.figure8 import Figure8Config, Tracker, heading_error, path_points, pursuit_gain

    path = path_points()
    tracker = Tracker(path, 1)
    centre = np.array([np.sqrt(5), 0.0])
    xy = centre + np.array([[0.0, 1.0]])  # the top of the right circle, on the arc
    for p in path[: int(np.argmin(np.linalg.norm(path - xy, axis=1))) + 1 : 20]:
        tracker.update(p[None])  # progress along the first straight and onto the arc
    tracker.update(xy)
    yaw = np.array([0.0])  # clockwise at the top: facing +x
    error = heading_error(tracker, xy, yaw, 0.5)
    cfg = Figure8Config()
    assert pursuit_gain(cfg, 2.0) == pytest.approx(8.0)
    assert pursuit_gain(cfg, 2.0) * error[0] == pytest.approx(-2.0, rel=0.03)  # right turn: negative
    assert pursuit_gain(Figure8Config(gain=3.0), 2.0) * error[0] == pytest.approx(-0.75, rel=0.03)
    for bad in ({"gain": -1.0}, {"lookahead": 0.0}):
        with pytest.raises(ConfigError):
            Figure8Config(**bad)


def test_figure8_on_the_zero_policy_never_finishes(zero_policy, tmp_path):
    from scheetah.eval.figure8 import Figure8Config, evaluate

    cfg = Figure8Config(policy=str(zero_policy), speeds="1.0", trials=2, timeout_s=2.0, out=str(tmp_path))
    result = evaluate(cfg)
    assert result["1.0"]["completed"] == 0 and result["1.0"]["time"] is None
    assert (tmp_path / "figure8.mp4").stat().st_size > 1000 and (tmp_path / "figure8.png").exists()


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
    assert status["top speed gain, spine over rigid"] == ("+24%", "reached")  # 6.2 / 5.0 = 1.24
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
