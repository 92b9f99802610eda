"""The left-right mirror of observations and actions (scheetah.mdp.symmetry) against the physics."""

import pytest
import torch

from scheetah.envs.config import DomainRandConfig, EnvConfig
from scheetah.envs.locomotion import LocomotionEnv
from scheetah.mdp import symmetry
from scheetah.mdp.commands import CommandConfig
from scheetah.robot import spec


def test_joint_mirror_swaps_sides_and_flips_the_x_and_z_axes():
    names = spec.joint_names("spine")
    index, sign = symmetry.joint_mirror(names)
    a = torch.arange(1.0, len(names) + 1.0)[None]
    m = symmetry.mirror_actions(a, "spine")[0]
    at = {n: float(m[i]) for i, n in enumerate(names)}
    # FL_hip takes FR_hip's value (slot 4 → value 4), sign flipped; thighs and calves keep signs
    assert at["FL_hip"] == -4.0 and at["FR_hip"] == -1.0
    assert at["FL_thigh"] == 5.0 and at["RR_calf"] == 9.0
    assert (at["yaw_spine"], at["pitch_spine"], at["roll_spine"]) == (-13.0, 14.0, -15.0)
    assert torch.equal(symmetry.mirror_actions(m[None], "spine"), a)  # a mirror twice is the identity


@pytest.mark.parametrize("robot", ["spine", "rigid"])
def test_mirrored_actions_give_the_mirrored_robot(robot):
    """Two robots dropped from the same (symmetric) pose, commanded (v_x, v_y, ω_z) and
    (v_x, -v_y, -ω_z): fed random actions and their mirror images, the second one's observations
    stay the mirror image of the first's. This checks every sign of the mirror against the engine:
    in the air each joint's swing turns the trunk, so a hip with the wrong sign would turn the
    second trunk the wrong way. (In the air because contacts amplify the model's one asymmetry, the
    spine links' 5 mm side offsets, into visible differences within a few steps; the gap here stays
    under 0.015.)"""
    commands = CommandConfig(
        lin_vel_x=(1.0, 1.0), lin_vel_y=(0.4, 0.4), ang_vel_z=(1.5, 1.5), resample_s=1e9, small_lin=0.0,
        standing_fraction=0.0, ramp=False,
    )  # fmt: skip
    cfg = EnvConfig(
        robot=robot, num_envs=2, threads=1, commands=commands, randomization=DomainRandConfig.off(),
        joint_noise=0.0, random_heading=False, observation_noise=False, episode_length_s=100.0,
    )  # fmt: skip
    env = LocomotionEnv(cfg)
    env.reset()
    env.sim.qpos[:, 2] = 2.5  # 25 control steps of free fall: no contacts
    env.command_target[1] = torch.tensor([1.0, -0.4, -1.5])
    g = torch.Generator().manual_seed(0)
    moved = 0.0
    for _ in range(25):
        a0 = 0.8 * torch.randn(1, env.num_actions, generator=g)
        obs, *_ = env.step(torch.cat([a0, symmetry.mirror_actions(a0, robot)]))
        for group in ("policy", "critic"):
            want = symmetry.mirror_group(obs[group][:1], group, robot)
            assert torch.allclose(obs[group][1:], want, atol=0.03), group
        moved = max(moved, float(obs["policy"][0, 9 : 9 + env.num_actions].abs().max()))
    assert moved > 0.3  # the joints really moved away from the stand
    # the commands went in mirrored: ω_z observed with opposite signs
    assert float(obs["policy"][0, 11]) == pytest.approx(1.5) and float(obs["policy"][1, 11]) == pytest.approx(
        -1.5
    )


def test_an_observation_term_without_a_mirror_rule_is_refused(monkeypatch):
    from scheetah.mdp import observations

    extra = observations.ObsTerm("mystery", observations.base_height, 1)
    monkeypatch.setitem(observations.GROUPS, "policy", observations.POLICY + (extra,))
    symmetry.group_mirror.cache_clear()
    try:
        with pytest.raises(ValueError, match="mystery"):
            symmetry.group_mirror("policy", "spine")
    finally:
        symmetry.group_mirror.cache_clear()


def test_rsl_rl_augmentation_appends_the_mirror_images():
    """``mirror`` is what rsl-rl calls: the batch, then its mirror image, for every group."""
    from types import SimpleNamespace

    from tensordict import TensorDict

    env = SimpleNamespace(cfg=SimpleNamespace(robot="spine"))
    g = torch.Generator().manual_seed(0)
    obs = TensorDict(
        {"policy": torch.randn(3, 57, generator=g), "critic": torch.randn(3, 63, generator=g)}, [3]
    )
    actions = torch.randn(3, 15, generator=g)
    out_obs, out_act = symmetry.mirror(env, obs, actions)
    assert out_obs.batch_size == torch.Size([6]) and out_act.shape == (6, 15)
    assert torch.equal(out_obs["policy"][:3], obs["policy"])
    assert torch.equal(out_obs["critic"][3:], symmetry.mirror_group(obs["critic"], "critic", "spine"))
    assert float(out_act[3, 12]) == -float(actions[0, 12])  # the yaw spine flips sign
    assert symmetry.mirror(env, None, actions)[0] is None
