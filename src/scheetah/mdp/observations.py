"""Observation terms and the layout of every observation group, in one place.

The layout (order, sizes, scales, noise) is :data:`POLICY` and :data:`CRITIC`; :func:`layout`
writes it out as JSON-able data next to every exported policy.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import torch

from scheetah.mdp.state import State


def base_lin_vel(s: State) -> torch.Tensor:
    """Base linear velocity in the base frame. On the policy side this stands for what an onboard
    state estimator (leg odometry fused with the IMU) gives, hence its noise."""
    return s.lin_vel_b


def base_ang_vel(s: State) -> torch.Tensor:
    """Gyro: base angular velocity in the base frame."""
    return s.ang_vel_b


def projected_gravity(s: State) -> torch.Tensor:
    """Gravity direction in the base frame (from the IMU's orientation)."""
    return s.gravity_b


def velocity_command(s: State) -> torch.Tensor:
    """The commanded (v_x, v_y, ω_z)."""
    return s.command


def joint_pos_rel(s: State) -> torch.Tensor:
    """Joint angles relative to the default pose."""
    return s.joint_pos - s.default_joint_pos


def joint_vel(s: State) -> torch.Tensor:
    return s.joint_vel


def last_action(s: State) -> torch.Tensor:
    """The action applied at this step (the policy's previous output)."""
    return s.action


def foot_contact(s: State) -> torch.Tensor:
    """Privileged: each foot touches the floor (1) or not (0)."""
    return s.feet.contact.float()


def friction(s: State) -> torch.Tensor:
    """Privileged: the foot-floor friction coefficient."""
    return s.friction.unsqueeze(1)


def base_height(s: State) -> torch.Tensor:
    """Privileged: base height above the floor."""
    return s.base_pos[:, 2:3]


@dataclass(frozen=True)
class ObsTerm:
    """One block of an observation vector: ``(func(state) + noise) * scale``."""

    name: str
    func: Callable[[State], torch.Tensor]
    size: str | int
    """Width: an int, or ``"A"`` for the number of actuated joints."""
    scale: float = 1.0
    noise: float = 0.0
    """Half-width of uniform noise added before scaling, in the term's own units (policy only)."""

    def width(self, num_actions: int) -> int:
        return num_actions if self.size == "A" else int(self.size)


POLICY: tuple[ObsTerm, ...] = (
    ObsTerm("base_lin_vel", base_lin_vel, 3, scale=2.0, noise=0.1),
    ObsTerm("base_ang_vel", base_ang_vel, 3, scale=0.25, noise=0.2),
    ObsTerm("projected_gravity", projected_gravity, 3, noise=0.05),
    ObsTerm("velocity_command", velocity_command, 3),
    ObsTerm("joint_pos_rel", joint_pos_rel, "A", noise=0.01),
    ObsTerm("joint_vel", joint_vel, "A", scale=0.05, noise=1.5),
    ObsTerm("last_action", last_action, "A"),
)
"""The actor's observation, noisy. Scales and noise as robot_lab's defaults (training.md)."""

CRITIC: tuple[ObsTerm, ...] = tuple(ObsTerm(t.name, t.func, t.size, t.scale) for t in POLICY) + (
    ObsTerm("foot_contact", foot_contact, 4),
    ObsTerm("friction", friction, 1),
    ObsTerm("base_height", base_height, 1),
)
"""The critic's observation: the policy terms without noise, plus privileged terms."""

GROUPS: dict[str, tuple[ObsTerm, ...]] = {"policy": POLICY, "critic": CRITIC}


def compute(
    terms: tuple[ObsTerm, ...], s: State, noise: bool, generator: torch.Generator | None = None
) -> torch.Tensor:
    """Concatenate the terms of a group into one (N, D) tensor."""
    parts = []
    for t in terms:
        value = t.func(s)
        if noise and t.noise:
            value = value + (2 * torch.rand(value.shape, generator=generator) - 1) * t.noise
        parts.append(value * t.scale if t.scale != 1.0 else value)
    return torch.cat(parts, dim=1)


def dims(terms: tuple[ObsTerm, ...], num_actions: int) -> int:
    return sum(t.width(num_actions) for t in terms)


def layout(joint_names: tuple[str, ...]) -> dict:
    """The observation layout as data: for each group, each term's slice, scale and noise."""
    out: dict = {}
    for group, terms in GROUPS.items():
        start, rows = 0, []
        for t in terms:
            w = t.width(len(joint_names))
            rows.append({"name": t.name, "start": start, "size": w, "scale": t.scale, "noise": t.noise})
            start += w
        out[group] = {"size": start, "terms": rows}
    return out
