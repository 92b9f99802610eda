"""Termination terms: each ``(state, **params) -> (N,)`` bool tensor."""

from __future__ import annotations

import torch

from scheetah.mdp.state import State
from scheetah.robot import spec

FALL_GEOMS: tuple[str, ...] = (
    "trunk_front",
    "yaw_link",
    "pitch_link",
    "trunk_rear",
    *(f"{leg}_thigh" for leg in spec.LEGS),
)
"""A floor contact of any of these ends the episode (calves may brush the floor)."""

_FALL_IDX = torch.tensor([spec.CONTACT_GEOMS.index(g) for g in FALL_GEOMS])


def illegal_contact(s: State, grace_s: float = 0.1) -> torch.Tensor:
    """Trunk, spine-link or thigh contact with the floor after ``grace_s`` from the reset."""
    return s.body_contact[:, _FALL_IDX].any(1) & (s.episode_time > grace_s)
