"""Velocity commands (v_x, v_y, ω_z): targets sampled per robot, reached through the paper's
acceleration-limited ramp (eq. 1), the yaw target optionally delayed, the ranges grown by the
velocity curriculum (paper III-B)."""

from __future__ import annotations

from dataclasses import dataclass

import torch

from scheetah import checks as C


@dataclass(frozen=True)
class CommandConfig(C.Checked):
    """Velocity commands. Ranges are the full ranges; the curriculum samples a fraction of them."""

    RULES = {
        "lin_vel_x": C.span(),
        "lin_vel_y": C.span(),
        "ang_vel_z": C.span(),
        "resample_s": C.positive,
        "small_lin": C.non_negative,
        "standing_fraction": C.between(0, 1),
        "lin_accel": C.span(C.non_negative),
        "yaw_accel": C.span(C.non_negative),
        "yaw_delay_s": C.span(C.non_negative),
        "curriculum_start": C.between(0, 1),
        "jump_fraction": C.between(0, 1),
        "curriculum_step": C.between(0, 1),
        "curriculum_score": C.one_of("episode", "segment"),
        "lin_threshold": C.between(0, 1),
        "ang_threshold": C.between(0, 1),
        "curriculum_evaluators": C.between(0, 1),
        "curriculum_min_scores": C.at_least(1),
        "edge_share": C.between(0, 1),
        "edge_width": C.between(0, 1),
    }

    lin_vel_x: tuple[float, float] = (-1.0, 1.0)
    """Full range of the forward velocity command, m/s."""
    lin_vel_y: tuple[float, float] = (-0.5, 0.5)
    """Full range of the lateral velocity command, m/s."""
    ang_vel_z: tuple[float, float] = (-1.0, 1.0)
    """Full range of the yaw-rate command, rad/s."""
    resample_s: float = 10.0
    """Seconds between new targets."""
    small_lin: float = 0.2
    """Linear targets with |v_xy| below this are zeroed (robot_lab)."""
    standing_fraction: float = 0.05
    """Fraction of targets that are 'stand still'."""
    ramp: bool = True
    """Reach targets through the acceleration-limited ramp of paper eq. (1)."""
    jump_fraction: float = 0.0
    """Share of new targets given at once instead of through the ramp, as a joystick gives a
    step (0: every target ramped, the paper's method)."""
    lin_accel: tuple[float, float] = (0.5, 6.0)
    """Range of the per-episode linear acceleration limit a_max, m/s² (release, run-turn task)."""
    yaw_accel: tuple[float, float] = (0.0, 3.0)
    """Range of the per-episode yaw acceleration limit, rad/s² (release, run-turn task)."""
    yaw_delay_s: tuple[float, float] = (0.0, 0.0)
    """The yaw target starts this long (uniform range) after the episode's start, so that the robot
    first reaches a steady forward speed (the turning task)."""
    curriculum: bool = False
    """Grow the sampled ranges from ``curriculum_start`` of full while tracking is good."""
    curriculum_start: float = 0.1
    """Starting fraction of the full ranges."""
    curriculum_step: float = 0.1
    """Growth of the fraction per iteration while the tracking reward is above its threshold."""
    curriculum_fresh_scores: bool = True
    """Score only episodes that started under the current range. Off, episodes begun under a
    narrower range keep the score high for up to one episode after a growth step, and the range
    races ahead several steps at once (seen: 0.8 to 3.2 m/s in a few iterations, then a stall)."""
    curriculum_score: str = "episode"
    """What one curriculum score covers: ``episode`` (the paper: an ended episode's tracking reward
    over its maximum) or ``segment`` (one command target's ``resample_s``, or less where the
    episode's end cuts it; a fall still loses the rest of its segment). With fresh scores a growth
    step waits for one whole episode (20 s: 42 iterations of 24 steps) under ``episode`` and for one
    segment (10 s) under ``segment``."""
    curriculum_evaluators: float = 0.0
    """Share of the robots (the last of the batch) that act on the policy's mean action in training
    rollouts, without exploration noise; above 0 the curriculum scores their segments alone, so
    the ranges grow with what the policy can do rather than with what its noise lets it do. Their
    transitions train the critic but not the policy (their advantages are zero:
    ``train.noise.act_on_the_mean``)."""
    edge_width: float = 0.25
    """The top of the forward range, as a share of its current ceiling: targets from
    (1 - edge_width) × ceiling up to the ceiling (``edge_share``, ``curriculum_edge``)."""
    edge_share: float = 0.0
    """Share of the forward targets drawn from the top of the current range (``edge_width``)
    instead of the whole of it, so that training spends that share of its targets where the
    policy is at its limit (0: uniform over the range, the paper's method)."""
    curriculum_edge: bool = False
    """Score the forward range on the segments whose target lies in its top ``edge_width`` alone.
    Over the whole range, a policy that tracks up to 5 m/s and falls short above scores over 0.8
    at a 6.4 m/s ceiling (most targets are ones it tracks); at the top, the ceiling grows only
    where the policy runs it. The yaw range is scored as before."""
    curriculum_min_scores: int = 1
    """Scored segments (or episodes) a range's score needs before it decides whether the range
    grows; with fewer, the scores wait for the next iteration's. With ``curriculum_evaluators`` a
    tenth of 1024 robots ends about 2.5 forward-edge segments an iteration, and one lucky
    iteration over the threshold would grow the range on two or three samples."""
    lin_threshold: float = 0.8
    """Linear range grows while the mean episodic linear tracking reward exceeds this share of its
    maximum."""
    ang_threshold: float = 0.6
    """Angular range grows while the mean episodic yaw tracking reward exceeds this share of its
    maximum."""


def ramp(current: torch.Tensor, target: torch.Tensor, a_max: torch.Tensor, dt: float) -> torch.Tensor:
    """Paper eq. (1): v_{t+1} = v_t + clamp(v* - v_t, -a_max·Δt, +a_max·Δt)."""
    step = a_max * dt
    return current + torch.maximum(torch.minimum(target - current, step), -step)


def edge_floor(cfg: CommandConfig, lin_fraction: float) -> float:
    """Where the top ``edge_width`` of the forward range begins at curriculum ``lin_fraction``."""
    lo, hi = (x * lin_fraction for x in cfg.lin_vel_x)
    return hi - (hi - lo) * cfg.edge_width


def sample(
    cfg: CommandConfig,
    n: int,
    generator: torch.Generator | None = None,
    lin_fraction: float = 1.0,
    ang_fraction: float = 1.0,
) -> torch.Tensor:
    """(n, 3) targets from the configured ranges, each scaled by its curriculum fraction."""
    lo = torch.tensor(
        [cfg.lin_vel_x[0] * lin_fraction, cfg.lin_vel_y[0] * lin_fraction, cfg.ang_vel_z[0] * ang_fraction]
    )
    hi = torch.tensor(
        [cfg.lin_vel_x[1] * lin_fraction, cfg.lin_vel_y[1] * lin_fraction, cfg.ang_vel_z[1] * ang_fraction]
    )
    cmd = lo + (hi - lo) * torch.rand(n, 3, generator=generator)
    if cfg.edge_share > 0:  # no draw when off: the same random stream as without the option
        edge = torch.rand(n, generator=generator) < cfg.edge_share
        floor = edge_floor(cfg, lin_fraction)
        top = hi[0] - (hi[0] - floor) * torch.rand(n, generator=generator)
        cmd[:, 0] = torch.where(edge, top, cmd[:, 0])
    small = cmd[:, :2].norm(dim=1) < cfg.small_lin
    cmd[:, :2] *= ~small.unsqueeze(1)
    still = torch.rand(n, generator=generator) < cfg.standing_fraction
    cmd[still] = 0.0
    return cmd


@dataclass
class Curriculum:
    """The velocity range curriculum's state: one fraction for linear, one for angular ranges."""

    lin_fraction: float = 1.0
    ang_fraction: float = 1.0

    def update(self, cfg: CommandConfig, lin_score: float | None, ang_score: float | None) -> None:
        """Grow each range by ``curriculum_step`` when its score (mean episodic tracking reward
        over its maximum) exceeds its threshold; the two are independent."""
        if lin_score is not None and lin_score > cfg.lin_threshold:
            self.lin_fraction = min(1.0, self.lin_fraction + cfg.curriculum_step)
        if ang_score is not None and ang_score > cfg.ang_threshold:
            self.ang_fraction = min(1.0, self.ang_fraction + cfg.curriculum_step)
