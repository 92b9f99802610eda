"""Training conditions of a real robot: action latency and commands that jump instead of ramping."""

from __future__ import annotations

import math

import pytest
import torch

from scheetah.envs.config import DomainRandConfig, EnvConfig
from scheetah.envs.locomotion import LocomotionEnv
from scheetah.mdp.commands import CommandConfig


def env_with(n: int, randomization: DomainRandConfig | None = None, **commands) -> LocomotionEnv:
    cmd = CommandConfig(lin_vel_x=(1.0, 2.0), lin_vel_y=(0.0, 0.0), ang_vel_z=(0.0, 0.0), small_lin=0.0,
                        standing_fraction=0.0, lin_accel=(1.0, 1.0), **commands)  # fmt: skip
    rand = randomization or DomainRandConfig.off()
    return LocomotionEnv(EnvConfig(num_envs=n, threads=1, randomization=rand, commands=cmd))


def test_a_delayed_action_reaches_the_motors_exactly_its_delay_later():
    rand = DomainRandConfig.off()
    rand = DomainRandConfig(**{**rand.__dict__, "latency": True, "latency_steps": (0, 2)})
    env = env_with(12, rand)
    delay = env.delay.delay.clone()
    assert set(delay.tolist()) == {0, 1, 2}  # 12 robots: each delay drawn (p of a miss < 0.01)
    home = env.default_joint_pos
    sent = []
    for t in range(5):
        action = torch.full((12, env.num_actions), 0.01 * (t + 1))
        sent.append(action)
        env.step(action)
        ctrl = torch.from_numpy(env.sim.ctrl.copy()).float()
        for i in range(12):
            d = int(delay[i])
            # before its first action arrives, a robot's motors hold the default pose (zero action)
            want = home if t < d else env.default_joint_pos + env.action_scale * sent[t - d][i]
            assert torch.allclose(ctrl[i], want, atol=1e-6), (t, i, d)
    assert torch.equal(env.action, sent[-1])  # the policy observes its own last action


def test_latency_off_sends_each_action_at_once():
    env = env_with(3)
    assert env.delay is None
    action = torch.full((3, env.num_actions), 0.02)
    env.step(action)
    want = env.default_joint_pos + env.action_scale * action[0]
    assert torch.allclose(torch.from_numpy(env.sim.ctrl[0].copy()).float(), want, atol=1e-6)


def test_a_jumping_command_reaches_its_target_in_one_step_a_ramped_one_moves_a_max_dt():
    jumping, ramped = env_with(4, jump_fraction=1.0), env_with(4, jump_fraction=0.0)
    for env in (jumping, ramped):
        env.step(torch.zeros(4, env.num_actions))
    assert torch.allclose(jumping.command[:, 0], jumping.command_target[:, 0])
    assert (jumping.command_target[:, 0] >= 1.0).all()
    # paper eq. (1): a_max dt = 1 m/s^2 x 0.02 s per control step
    assert torch.allclose(ramped.command[:, 0], torch.full((4,), 0.02), atol=1e-6)


def test_the_share_of_jumping_targets_is_the_one_asked_for():
    n, p = 4000, 0.3
    env = env_with(n, jump_fraction=p)
    share = env.jumping.float().mean().item()
    assert share == pytest.approx(p, abs=4 * math.sqrt(p * (1 - p) / n))  # 4 binomial std: 0.029
