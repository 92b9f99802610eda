"""The batched environment: shapes, actions, resets, divergence, contact timers, time-outs, rsl-rl."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
import torch

from scheetah.envs.config import DomainRandConfig, EnvConfig
from scheetah.envs.locomotion import LocomotionEnv
from scheetah.mdp import observations as obs
from scheetah.robot import spec


def quiet(**kw) -> EnvConfig:
    """No randomisation, no observation noise, no joint noise: deterministic physics."""
    base = dict(
        num_envs=4, threads=1, randomization=DomainRandConfig.off(), observation_noise=False, joint_noise=0.0
    )
    base.update(kw)
    return EnvConfig(**base)


@pytest.mark.parametrize("robot,a", [("spine", 15), ("rigid", 12)])
def test_observation_groups_shapes_and_dtypes(robot, a):
    env = LocomotionEnv(EnvConfig(robot=robot, num_envs=8, threads=1))
    o = env.get_observations()
    assert set(o.keys()) == {"policy", "critic"}
    assert o["policy"].shape == (8, 12 + 3 * a) and o["policy"].dtype == torch.float32
    assert o["critic"].shape == (8, 12 + 3 * a + 6) and o["critic"].dtype == torch.float32
    o, r, d, e = env.step(torch.zeros(8, a))
    assert r.shape == (8,) and r.dtype == torch.float32 and d.shape == (8,) and d.dtype == torch.bool
    assert e["time_outs"].shape == (8,)
    lay = obs.layout(env.joint_names)
    assert lay["policy"]["size"] == o["policy"].shape[1] and lay["critic"]["size"] == o["critic"].shape[1]
    # the layout is what the tensor holds: the command block reads the command
    cmd = next(t for t in lay["policy"]["terms"] if t["name"] == "velocity_command")
    assert o["policy"][:, cmd["start"] : cmd["start"] + 3] == pytest.approx(env.command)


def test_observation_noise_only_on_policy():
    env = LocomotionEnv(EnvConfig(num_envs=4, threads=1, randomization=DomainRandConfig.off()))
    a, b = env.get_observations(), env.get_observations()
    assert not torch.equal(a["policy"], b["policy"])
    assert torch.equal(a["critic"], b["critic"])


def test_each_action_moves_the_joint_it_names():
    names = spec.joint_names("spine")
    n = len(names)
    env = LocomotionEnv(quiet(num_envs=n + 1))
    actions = torch.zeros(n + 1, n)
    for i in range(n):
        actions[i, i] = 2.0  # robot i raises joint i's target; robot n is the reference
    for _ in range(15):
        env.step(actions)
    q = env.state.joint_pos
    moved = q[:n] - q[n]
    for i, name in enumerate(names):
        want = 2.0 * spec.action_scale(name)
        assert moved[i, i] > 0.4 * want, (name, float(moved[i, i]))
        others = moved[i].clone()
        others[i] = 0
        assert moved[i, i] > others.abs().max(), name


def test_diverged_robot_is_reset_alone():
    env = LocomotionEnv(quiet(num_envs=4))
    for _ in range(3):
        env.step(torch.zeros(4, 15))
    env.sim.qvel[2, :] = np.nan  # poison one robot
    o, r, d, e = env.step(torch.zeros(4, 15))
    assert d.tolist() == [False, False, True, False]
    assert e["time_outs"][2] and e["log"]["Episode_Termination/diverged"] == 1
    assert env.episode_length_buf.tolist() == [4, 4, 0, 4]
    assert torch.isfinite(o["policy"]).all() and torch.isfinite(o["critic"]).all() and torch.isfinite(r).all()
    assert env.sim.qpos[2, 2] == pytest.approx(spec.HOME_HEIGHT)
    o, r, d, e = env.step(torch.zeros(4, 15))  # and the batch goes on
    assert not d.any() and torch.isfinite(r).all()


def test_stand_reset_matches_spec():
    env = LocomotionEnv(EnvConfig(num_envs=16, threads=1, joint_noise=0.1))
    s = env.state
    assert s.base_pos[:, 2] == pytest.approx(torch.full((16,), spec.HOME_HEIGHT))
    assert s.gravity_b == pytest.approx(torch.tensor([0.0, 0.0, -1.0]).expand(16, 3), abs=1e-6)
    dev = (s.joint_pos - s.default_joint_pos).abs()
    assert dev.max() <= 0.1 + 1e-6 and dev.max() > 0.05  # noisy, within the noise
    assert s.lin_vel_b.abs().max() == 0 and s.ang_vel_b.abs().max() == 0


def test_fall_reset_given_and_random_orientation():
    env = LocomotionEnv(quiet(num_envs=8, reset_mode="fall", fall_height=2.0, fall_orientation="90,0"))
    s = env.state
    assert s.base_pos[:, 2] == pytest.approx(torch.full((8,), 2.0))
    # rolled 90 degrees (left side up): gravity points along the base's -y
    assert s.gravity_b == pytest.approx(torch.tensor([0.0, -1.0, 0.0]).expand(8, 3), abs=1e-5)
    env = LocomotionEnv(quiet(num_envs=256, reset_mode="fall", fall_orientation="random"))
    gz = env.state.gravity_b[:, 2]
    assert gz.min() < -0.9 and gz.max() > 0.9  # upright and fully inverted both occur
    assert gz.mean().abs() < 0.15  # uniform over rotations: mean of g_z is 0


def test_contact_timers_on_a_scripted_drop():
    env = LocomotionEnv(quiet(num_envs=2, reset_mode="fall", fall_height=1.0, fall_orientation="0,0"))
    model = env.sim.model
    # where physics says the feet land: free fall of the lowest foot point to the floor
    import mujoco

    d = mujoco.MjData(model)
    d.qpos[:] = env.sim.qpos[0]
    mujoco.mj_kinematics(model, d)
    gap = min(d.site(f"{leg}_foot").xpos[2] for leg in spec.LEGS) - spec.FOOT_RADIUS
    t_expected = math.sqrt(2 * gap / 9.81)
    while not env.feet.contact.all():
        env.step(torch.zeros(2, 15))
        assert env.state.episode_time[0] < 1.0
    td = env.feet.touchdown_t
    assert td == pytest.approx(torch.full((2, 4), t_expected), abs=2 * env.physics_dt)
    assert env.feet.last_air_time == pytest.approx(td, abs=1e-5)  # in the air since the reset
    assert env.feet.first_contact.any()
    assert (env.feet.air_time == 0).all()
    # standing: every foot down, its stance as long as the time since it landed
    env = LocomotionEnv(quiet(num_envs=2))
    for _ in range(50):
        env.step(torch.zeros(2, 15))
    assert env.feet.contact.all() and not env.feet.first_contact.any()
    stance = env.state.episode_time[:, None] - env.feet.touchdown_t
    assert env.feet.contact_time == pytest.approx(stance, abs=1e-4)


def test_time_out_is_not_a_failure_and_a_fall_is():
    env = LocomotionEnv(quiet(num_envs=2, episode_length_s=0.2))  # 10 control steps
    for k in range(10):
        o, r, d, e = env.step(torch.zeros(2, 15))
        assert d.any() == (k == 9)
    assert d.all() and e["time_outs"].all()
    # upside down from 0.6 m: the trunk hits the floor, a failure
    env = LocomotionEnv(quiet(num_envs=2, reset_mode="fall", fall_height=0.6, fall_orientation="180,0"))
    for _ in range(50):
        o, r, d, e = env.step(torch.zeros(2, 15))
        if d.any():
            break
    assert d.all() and not e["time_outs"].any()
    assert e["log"]["Episode_Termination/illegal_contact"] == 2


def test_domain_randomization_varies_per_robot_and_switches_off():
    env = LocomotionEnv(EnvConfig(num_envs=8, threads=1))
    fr = env.sim.batch.expanded("geom_friction")[:, 0, 0]
    assert len(set(np.round(fr, 6))) == 8 and fr.min() >= 0.3 and fr.max() <= 1.0
    mass = env.sim.batch.expanded("body_mass").sum(1)
    assert mass.std() > 0.1
    kp = env.sim.batch.expanded("actuator_gainprm")[:, :, 4]
    assert kp.min() >= 0.5 * 80 - 1e-9 and kp.max() <= 2 * 150 + 1e-9 and kp.std() > 1
    env = LocomotionEnv(quiet(num_envs=8))
    assert env.sim.batch.expanded("geom_friction") is None and env.sim.batch.expanded("body_mass") is None


def test_pushes_change_base_velocity():
    rand = replace(DomainRandConfig.off(), push=True, push_interval_s=(0.02, 0.02), push_velocity=0.5)
    env = LocomotionEnv(quiet(num_envs=4, randomization=rand))
    env.step(torch.zeros(4, 15))
    env.step(torch.zeros(4, 15))
    assert env.state.lin_vel_b[:, :2].abs().max() > 0.05


def test_trains_with_rsl_rl_and_round_trips(tmp_path):
    from scheetah.train.ppo import PPOConfig, make_runner

    env = LocomotionEnv(EnvConfig(num_envs=16, threads=1))
    ppo = PPOConfig(hidden_dims=(32, 32), num_steps_per_env=8)
    runner = make_runner(env, ppo, log_dir=None)
    runner.learn(2)
    path = tmp_path / "model.pt"
    runner.save(str(path))
    o = env.get_observations()
    a1 = runner.get_inference_policy()(o)
    other = make_runner(LocomotionEnv(EnvConfig(num_envs=16, threads=1)), ppo, log_dir=None)
    other.load(str(path))
    a2 = other.get_inference_policy()(o)
    assert torch.allclose(a1, a2) and a1.shape == (16, 15)


def test_min_noise_std_floors_the_exploration_noise():
    """ppo.min_noise_std: a policy whose learned std is 0.05 (a collapsed spine joint) samples its
    actions with std 0.4 when the floor is 0.4, and with its own 0.05 without one."""
    from scheetah.train.ppo import PPOConfig, make_runner

    env = LocomotionEnv(EnvConfig(num_envs=512, threads=1))
    obs = env.get_observations()
    for floor, expected in ((0.0, 0.05), (0.4, 0.4)):
        ppo = PPOConfig(hidden_dims=(16, 16), init_noise_std=0.05, min_noise_std=floor)
        actor = make_runner(env, ppo, log_dir=None).alg.actor
        noise = (actor(obs, stochastic_output=True) - actor(obs)).std(0)
        assert noise.shape == (15,)
        assert torch.allclose(noise, torch.full((15,), expected), rtol=0.15), (floor, noise)


def test_min_spine_noise_std_floors_the_spine_alone():
    """ppo.min_spine_noise_std 0.3 on a policy whose std is 0.05 everywhere: the three spine actions
    sample with std 0.3, the twelve leg actions keep 0.05; the rigid robot refuses it."""
    from scheetah.tasks import make_task
    from scheetah.train import overrides
    from scheetah.train.run import Runner, TrainError

    cfg = overrides.with_values(make_task("gallop", "spine"), {
        "env.num_envs": 512, "env.threads": 1,
        "ppo.hidden_dims": (16, 16), "ppo.init_noise_std": 0.05, "ppo.min_spine_noise_std": 0.3,
    })  # fmt: skip
    env = LocomotionEnv(cfg.env)
    obs = env.get_observations()
    actor = Runner(env, cfg, log_dir=None).alg.actor
    noise = (actor(obs, stochastic_output=True) - actor(obs)).std(0)
    expected = torch.tensor([0.05] * 12 + [0.3] * 3)  # legs first, then yaw, pitch, roll spine
    assert torch.allclose(noise, expected, rtol=0.15), noise
    rigid = overrides.with_values(make_task("gallop", "rigid"), {
        "env.num_envs": 4, "env.threads": 1, "ppo.hidden_dims": (16, 16), "ppo.min_spine_noise_std": 0.3,
    })  # fmt: skip
    with pytest.raises(TrainError, match="no spine joints"):
        Runner(LocomotionEnv(rigid.env), rigid, log_dir=None)


def test_floor_joints_floors_the_named_joints_on_either_robot():
    """ppo.floor_joints hip,roll_spine at 0.5 on a policy whose std is 0.05: the four hips and the
    roll spine sample with std 0.5, the other actions keep 0.05, on the rigid robot the hips alone;
    a name that matches no joint of the robot is refused."""
    from scheetah.tasks import make_task
    from scheetah.train import overrides
    from scheetah.train.run import Runner, TrainError

    for robot, size in (("spine", 15), ("rigid", 12)):
        cfg = overrides.with_values(make_task("turn", robot), {
            "env.num_envs": 512, "env.threads": 1, "ppo.hidden_dims": (16, 16), "ppo.init_noise_std": 0.05,
            "ppo.floor_joints": ("hip", "roll_spine"), "ppo.floor_joints_std": 0.5,
        })  # fmt: skip
        env = LocomotionEnv(cfg.env)
        obs = env.get_observations()
        actor = Runner(env, cfg, log_dir=None).alg.actor
        noise = (actor(obs, stochastic_output=True) - actor(obs)).std(0)
        expected = torch.full((size,), 0.05)
        expected[[0, 3, 6, 9]] = 0.5  # each leg's hip, thigh, calf in turn
        if robot == "spine":
            expected[14] = 0.5  # yaw, pitch, roll spine after the legs
        assert torch.allclose(noise, expected, rtol=0.15), (robot, noise)
    cfg = overrides.with_values(cfg, {"ppo.floor_joints": ("roll_spine",)})
    with pytest.raises(TrainError, match="no joint of this robot"):
        Runner(LocomotionEnv(cfg.env), cfg, log_dir=None)


def test_gymnasium_view_passes_the_checker():
    from gymnasium.utils.env_checker import check_env

    from scheetah.envs.gym_env import ScheetahGymEnv

    env = ScheetahGymEnv(EnvConfig(randomization=DomainRandConfig.off()))
    check_env(env, skip_render_check=True)
    obs0, _ = env.reset(seed=3)
    assert obs0.shape == env.observation_space.shape
    total = 0.0
    for _ in range(20):
        obs1, r, terminated, truncated, _ = env.step(env.action_space.sample() * 0.01)
        total += r
    assert np.isfinite(total)


def test_foot_timers_bridge_short_gaps_and_date_lift_offs():
    from scheetah.mdp.state import FootTimers

    dt = 0.005
    pattern = [0, 0, 1, 1, 0, 1, 1, 1, 0, 0, 0, 0, 0, 0, 1, 1]  # one foot, one substep per record
    feet = FootTimers.zeros(1, debounce=2)
    events = []
    for k, c in enumerate(pattern):
        rec = torch.zeros(1, 1, 4, dtype=torch.bool)
        rec[0, 0, 0] = bool(c)
        feet.update(rec, torch.tensor([k * dt]), dt)
        events.append((bool(feet.first_contact[0, 0]), bool(feet.first_air[0, 0])))
    downs = [k for k, (d, _) in enumerate(events) if d]
    ups = [k for k, (_, u) in enumerate(events) if u]
    assert downs == [2, 14]  # the one-substep gap at 4 did not end the stance
    assert ups == [10]  # seen two substeps late ...
    assert float(feet.liftoff_t[0, 0]) == pytest.approx(8 * dt)  # ... and dated to when it happened
    assert float(feet.last_contact_time[0, 0]) == pytest.approx(6 * dt)  # stance from 2 to 8
    assert float(feet.last_air_time[0, 0]) == pytest.approx(6 * dt)  # flight from 8 to 14


def test_zero_weight_terms_are_not_computed_in_the_step():
    """The turn task's narrow yaw kernel is off (weight 0): the env leaves it out of the step;
    with a weight set it is summed like any other term."""
    from scheetah.tasks import make_task
    from scheetah.train import overrides

    cfg = overrides.with_values(make_task("turn", "rigid"), {"env.num_envs": 2, "env.threads": 1})
    assert "track_ang_vel_z_fine" not in LocomotionEnv(cfg.env).reward_terms
    cfg = overrides.apply(cfg, "env.rewards.track_ang_vel_z_fine.weight=4")
    env = LocomotionEnv(cfg.env)
    assert env.reward_terms["track_ang_vel_z_fine"].weight == 4.0
    env.step(torch.zeros(2, env.num_actions))
    assert float(env.episode_sums["track_ang_vel_z_fine"].min()) > 0.0


def test_the_spine_assist_stiffens_the_spine_and_fades_out():
    """``spine_assist_stiffness``: the spring fades geometrically to nothing, and a standing robot
    that swings its rear legs far back bends its pitch spine a fifth as much under it."""
    cfg = EnvConfig(robot="spine", num_envs=1, threads=1, randomization=DomainRandConfig.off(),
                    spine_assist_stiffness=3000.0, spine_assist_iterations=100, joint_noise=0.0)  # fmt: skip
    env = LocomotionEnv(cfg)
    assert env.spine_assist == 3000.0
    env.set_iteration(50)
    assert env.spine_assist == pytest.approx(3000.0 * 0.1)  # geometric: halfway is 10 %
    env.set_iteration(100)
    assert env.spine_assist == 0.0

    def bend(iteration: int) -> float:
        env.set_iteration(iteration)
        env.reset()
        pitch = env.joint_names.index("pitch_spine")
        lift = torch.zeros(1, 15)
        lift[0, [env.joint_names.index(f"R{s}_thigh") for s in "LR"]] = -4.0  # rear thighs 1 rad forward
        worst = 0.0
        for _ in range(25):  # 0.5 s
            env.step(lift)
            worst = max(worst, abs(float(env.sim.qpos[0, env.sim.qadr[pitch]])))
        return worst

    free, held = bend(100), bend(0)
    assert held < 0.2 * free and free > 0.02


def test_the_spine_assist_holds_its_stiffness_before_it_fades():
    """``spine_assist_hold``: full stiffness for the held iterations, then the same geometric fade
    shifted by them (10 % halfway through the fade, gone at its end)."""
    assist = dict(spine_assist_stiffness=3000.0, spine_assist_iterations=100, spine_assist_hold=40)
    env = LocomotionEnv(EnvConfig(robot="spine", num_envs=1, threads=1, **assist))
    env.set_iteration(40)
    assert env.spine_assist == 3000.0
    env.set_iteration(90)
    assert env.spine_assist == pytest.approx(300.0)
    env.set_iteration(140)
    assert env.spine_assist == 0.0


def test_the_step_runs_torch_on_one_thread_and_gives_the_rest_back():
    """The env's own torch work runs on one thread (torch's spinning workers would take the
    physics threads' cores) and the caller's thread count is restored for the learner."""
    env = LocomotionEnv(quiet(num_envs=2))
    seen = []
    name, term = next(iter(env.reward_terms.items()))
    func = term.func
    spy = lambda state, **kw: (seen.append(torch.get_num_threads()), func(state, **kw))[1]  # noqa: E731
    env.reward_terms[name] = replace(term, func=spy)
    before = torch.get_num_threads()
    torch.set_num_threads(2)
    try:
        env.step(torch.zeros(2, env.num_actions))
        assert seen == [1]
        assert torch.get_num_threads() == 2
    finally:
        torch.set_num_threads(before)
