"""Velocity commands (v_x, v_y, ω_z): sampled per robot, resampled on a timer, small ones zeroed."""

from __future__ import annotations

from dataclasses import dataclass

import torch


@dataclass
class CommandConfig:
    """Uniform velocity commands, resampled every ``resample_s``."""

    lin_vel_x: tuple[float, float] = (-1.0, 1.0)
    """Range of the forward velocity command, m/s."""
    lin_vel_y: tuple[float, float] = (-0.5, 0.5)
    """Range of the lateral velocity command, m/s."""
    ang_vel_z: tuple[float, float] = (-1.0, 1.0)
    """Range of the yaw-rate command, rad/s."""
    resample_s: float = 10.0
    """Seconds between resamplings."""
    small_lin: float = 0.2
    """Linear commands with |v_xy| below this are zeroed (robot_lab)."""
    standing_fraction: float = 0.05
    """Fraction of robots commanded to stand still."""


def sample(cfg: CommandConfig, n: int, generator: torch.Generator | None = None) -> torch.Tensor:
    """(n, 3) commands drawn from the configured ranges."""
    lo = torch.tensor([cfg.lin_vel_x[0], cfg.lin_vel_y[0], cfg.ang_vel_z[0]])
    hi = torch.tensor([cfg.lin_vel_x[1], cfg.lin_vel_y[1], cfg.ang_vel_z[1]])
    cmd = lo + (hi - lo) * torch.rand(n, 3, generator=generator)
    small = cmd[:, :2].norm(dim=1) < cfg.small_lin
    cmd[:, :2] *= ~small.unsqueeze(1)
    still = torch.rand(n, generator=generator) < cfg.standing_fraction
    cmd[still] = 0.0
    return cmd
