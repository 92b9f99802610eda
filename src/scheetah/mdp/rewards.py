"""Reward terms: each a pure function ``(state, **params) -> (N,)`` tensor.

Weights and parameters live in the task config (:class:`RewardTerm`); the environment multiplies
each term by its weight and by the control step (Isaac Lab / robot_lab convention), sums them, and
logs each term's episode sum as ``Episode_Reward/<name>``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import torch

from scheetah.mdp.state import State


@dataclass(frozen=True)
class RewardTerm:
    func: Callable[..., torch.Tensor]
    weight: float
    params: dict = field(default_factory=dict)


def track_lin_vel_xy_exp(s: State, std: float = 0.5) -> torch.Tensor:
    """exp(-|v*_xy - v_xy|² / std²), velocities in the yaw-aligned base frame (robot_lab)."""
    err = (s.command[:, :2] - s.lin_vel_b[:, :2]).square().sum(1)
    return torch.exp(-err / std**2)


def track_ang_vel_z_exp(s: State, std: float = 0.5) -> torch.Tensor:
    """exp(-(ω*_z - ω_z)² / std²)."""
    return torch.exp(-(s.command[:, 2] - s.ang_vel_b[:, 2]).square() / std**2)


def lin_vel_z_l2(s: State) -> torch.Tensor:
    """Vertical base velocity, squared."""
    return s.lin_vel_b[:, 2].square()


def ang_vel_xy_l2(s: State) -> torch.Tensor:
    """Roll and pitch rates of the base, squared."""
    return s.ang_vel_b[:, :2].square().sum(1)


def flat_orientation_l2(s: State) -> torch.Tensor:
    """Tilt of the base: the horizontal part of gravity in the base frame, squared."""
    return s.gravity_b[:, :2].square().sum(1)


def upright(s: State) -> torch.Tensor:
    """1 when level, 0 on the side, negative upside down: -g_z in the base frame."""
    return -s.gravity_b[:, 2]


def action_rate_l2(s: State) -> torch.Tensor:
    return (s.action - s.last_action).square().sum(1)


def joint_torques_l2(s: State) -> torch.Tensor:
    return s.joint_torque.square().sum(1)


def joint_power(s: State) -> torch.Tensor:
    """Mechanical power drawn, Σ|τ·q̇|."""
    return (s.joint_torque * s.joint_vel).abs().sum(1)


def undesired_contacts(s: State) -> torch.Tensor:
    """Number of trunk, spine-link, thigh and calf shapes touching the floor."""
    return s.body_contact.float().sum(1)


def feet_air_time(s: State, threshold: float = 0.06) -> torch.Tensor:
    """Σ over feet touching down now of (last flight time - threshold), only while commanded to
    move (legged_gym / robot_lab)."""
    moving = s.command[:, :2].norm(dim=1) > 0.1
    gain = ((s.feet.last_air_time - threshold) * s.feet.first_contact).sum(1)
    return gain * moving


def alive(s: State) -> torch.Tensor:
    return torch.ones_like(s.episode_time)
