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


def ang_vel_z_error_l1(s: State) -> torch.Tensor:
    """|ω*_z - ω_z|, rad/s: not a paper term (the paper has only the exponential kernel). A yaw
    rate far short of its command earns nothing from an exp kernel (std 1.6: 2.8 rad/s short earns
    5 % of it), so a policy there sees no gain in turning faster; this penalty pays the same for
    every rad/s of yaw rate gained, however far from the command. Used with a negative weight."""
    return (s.command[:, 2] - s.ang_vel_b[:, 2]).abs()


def lin_vel_x_error_l1(s: State) -> torch.Tensor:
    """|v*_x - v_x|, m/s: not a paper term, the forward counterpart of ``ang_vel_z_error_l1``. At an
    8 m/s command the kernel (std 0.8) of a gallop pair before the noise-floor stages (stage 7 of
    ``policies/gallop-spine/README.md``, stage 2 of gallop-rigid's) pays 0.04/s (spine, 6.28 m/s) and
    0.30/s (rigid, 6.65 m/s) and gains about 0.3/s per m/s more: a policy that far short of its
    command is hardly paid to run faster. This penalty pays the same for every m/s gained.
    ``scheetah analyse motors``: given stronger legs the rigid's gallop runs faster, the spine's
    does not: its legs are not pushing at their limits. Used with a negative weight."""
    return (s.command[:, 0] - s.lin_vel_b[:, 0]).abs()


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


# --- the paper's three terms (S-Cheetah, section III-C) ---------------------------------------

FRONT, REAR = (0, 1), (2, 3)
"""Foot indices of the front pair (FL, FR) and the rear pair (RL, RR) in ``spec.LEGS`` order."""


def next_touchdown(s: State) -> torch.Tensor:
    """Touchdown instant of each foot relative to now, s, (N, 4): for a foot on the floor the
    (negative) time since it landed; for a foot in the air its predicted landing, from the
    duration of its last flight (the release's prediction)."""
    in_air = (s.feet.last_air_time - s.feet.air_time).clamp_min(0.0)
    return torch.where(s.feet.contact, -s.feet.contact_time, in_air)


def pair_offset(s: State, pair: tuple[int, int], clip: float = 0.5) -> torch.Tensor:
    """Touchdown time offset between the two feet of a pair, |t_a - t_b|, clipped to ``clip``."""
    t = next_touchdown(s)
    return (t[:, pair[0]] - t[:, pair[1]]).abs().clamp_max(clip)


def gallop_gait(
    s: State,
    front_offset: float = 0.03,
    rear_offset: float = 0.015,
    sigma_sq: float = 0.01,
    command_threshold: float = 0.1,
    moving_threshold: float = 0.3,
) -> torch.Tensor:
    """Paper eq. (2)-(3), the gallop gait reward: r_pair = exp(-(δ - δ*)² / σ²) for the front and
    the rear pair, r_gait = r_front · r_rear. No constraint between the pairs, none on aerial phases.
    Release details: offsets from the contact timers, clipped to 0.5 s; σ² = 0.01; δ* = 0.03 s
    front, 0.015 s rear; active only when commanded or moving; scaled by uprightness
    clamp(-g_z, 0, 0.7) / 0.7."""
    r_front = torch.exp(-(pair_offset(s, FRONT) - front_offset).square() / sigma_sq)
    r_rear = torch.exp(-(pair_offset(s, REAR) - rear_offset).square() / sigma_sq)
    active = (s.command[:, :2].norm(dim=1) > command_threshold) | (
        s.lin_vel_b[:, :2].norm(dim=1) > moving_threshold
    )
    upright = (-s.gravity_b[:, 2]).clamp(0.0, 0.7) / 0.7
    return r_front * r_rear * active * upright


def _joint(s: State, name: str) -> int:
    return s.joint_names.index(name)


def leg_swing_velocity(s: State) -> torch.Tensor:
    """v̄_leg: mean of the rear thigh velocities and the sign-inverted front thigh velocities.
    With this project's thigh axis (positive swings the leg back) it is positive when the rear
    legs swing back and the front legs reach forward: the legs spread, a phase that wants
    spinal extension."""
    idx = [_joint(s, n) for n in ("RL_thigh", "RR_thigh", "FL_thigh", "FR_thigh")]
    v = s.joint_vel[:, idx]
    return (v[:, 0] + v[:, 1] - v[:, 2] - v[:, 3]) / 4.0


def spine_undulation(
    s: State,
    alpha: float = 10.0,
    theta_flex: float = 0.70,
    theta_ext: float = 0.20,
    w_b: float = 1.5,
    w_e: float = 2.0,
    phase_scale: float = 2.0,
) -> torch.Tensor:
    """Paper eq. (4)-(6), the spine undulation reward on the pitch joint:
    r_phase = tanh(θ̇_pitch · v̄_leg · α); s = sign(v̄_leg); r_amp = s · θ_pitch;
    r̄_amp = clamp(r_amp, 0, θ_th), θ_th = θ_ext when the phase wants extension (s > 0), θ_flex
    when it wants flexion; p = w_e · max(0, r_amp - θ_th)²; R = r_phase · (1 + w_b · r̄_amp) - p.
    Positive pitch is extension in this project's convention (the rear end rises), as the
    formula needs. Release: α = 10, θ_flex = 0.70, θ_ext = 0.20, w_b = 1.5, w_e = 2.0, r_phase x2."""
    i = _joint(s, "pitch_spine")
    theta, theta_dot = s.joint_pos[:, i], s.joint_vel[:, i]
    v_leg = leg_swing_velocity(s)
    r_phase = phase_scale * torch.tanh(theta_dot * v_leg * alpha)
    sign = torch.sign(v_leg)
    r_amp = sign * theta
    threshold = torch.where(sign > 0, torch.full_like(theta, theta_ext), torch.full_like(theta, theta_flex))
    r_amp_clamped = torch.minimum(r_amp.clamp_min(0.0), threshold)
    penalty = w_e * (r_amp - threshold).clamp_min(0.0).square()
    return r_phase * (1.0 + w_b * r_amp_clamped) - penalty


def spine_pitch_extension(s: State, limit: float = 0.15) -> torch.Tensor:
    """max(0, θ_pitch - limit): how far the pitch spine extends past ``limit`` in any phase (L1, so
    that a brief overshoot costs as much per radian as a long one). Not in the paper, whose eq. (6)
    penalises extension only while the legs' phase asks for extension (s > 0); measured on a
    gallop-spine trained without this term at 6 m/s, every step past 0.24 rad fell in the flexion phase
    (s < 0), where eq. (6) is silent, and those overshoots set the gallop's extension peak. Off
    (weight 0) unless set; the paper's gallop spans about [-0.6, 0.3] rad."""
    return (s.joint_pos[:, _joint(s, "pitch_spine")] - limit).clamp_min(0.0)


def spine_steering(s: State, omega_threshold: float = 0.3, k: float = 3.5) -> torch.Tensor:
    """Paper eq. (7), the spine steering reward on the yaw joint: R = 0 if |ω*_z| < ω_th, else
    tanh(-θ_yaw / ω*_z · k). In this project's convention (as in the release's) a negative yaw
    angle turns the front trunk left relative to the rear, so a left-turn command (ω*_z > 0)
    rewards a negative angle. Release: ω_th = 0.3 rad/s, k = 3.5."""
    theta = s.joint_pos[:, _joint(s, "yaw_spine")]
    w = s.command[:, 2]
    active = w.abs() >= omega_threshold
    safe = torch.where(active, w, torch.ones_like(w))
    return torch.tanh(-theta / safe * k) * active


def spine_yaw_bend(
    s: State, angle: float = 0.8, demand_low: float = 4.5, demand_high: float = 6.0, std: float = 0.5
) -> torch.Tensor:
    """exp(-(θ_yaw - θ*)² / std²) where a turn asks for more sideways acceleration than an unbent
    spine gives, 0 elsewhere (not a paper term; the paper reports the yaw spine "near its limit
    during fast turns"). The demand is the commanded v*_x |ω*_z|; above ``demand_low`` the target
    bend θ* grows linearly to ``angle`` at ``demand_high``, into the turn (negative for a left
    turn, as in :func:`spine_steering`). In place (v*_x = 0) and on the figure-8's arcs at 2 m/s
    (4 m/s²) it is silent. Why: the turn-spine of stage 8 (``policies/turn-spine/README.md``) with
    its yaw target pushed 0.8 rad into the turn turns 6.3-6.4 rad/s at (1 m/s, 5-8 rad/s) with the
    front trunk at 0.93 m/s, against 4.4 at 0.79 unbent (``scheetah analyse offsets``), but PPO does not
    find that bend from the unbent policy."""
    theta = s.joint_pos[:, _joint(s, "yaw_spine")]
    w = s.command[:, 2]
    demand = s.command[:, 0].clamp_min(0.0) * w.abs()
    share = ((demand - demand_low) / (demand_high - demand_low)).clamp(0.0, 1.0)
    target = -angle * torch.sign(w) * share
    return torch.exp(-(theta - target).square() / std**2) * (demand > demand_low)


# --- supporting terms of the release's run task (robot_lab) -----------------------------------


def feet_contact_without_cmd(s: State) -> torch.Tensor:
    """Feet on the floor while the command is zero (stand on four feet when asked to stand)."""
    still = s.command.norm(dim=1) < 0.1
    return s.feet.contact.float().sum(1) * still


def stand_still(s: State) -> torch.Tensor:
    """Joint deviation from the default pose while the command is zero."""
    still = s.command.norm(dim=1) < 0.1
    return (s.joint_pos - s.default_joint_pos).abs().sum(1) * still


def joint_deviation_l1(
    s: State, joints: tuple[str, ...] = ("hip", "yaw_spine", "roll_spine")
) -> torch.Tensor:
    """Σ |q - q_default| over the joints whose names end with one of ``joints`` (release: hips,
    spine yaw and roll)."""
    idx = [i for i, n in enumerate(s.joint_names) if n.endswith(joints)]
    if not idx:
        return torch.zeros_like(s.episode_time)
    return (s.joint_pos[:, idx] - s.default_joint_pos[idx]).abs().sum(1)


def joint_pos_limits(
    s: State, lower: torch.Tensor | None = None, upper: torch.Tensor | None = None
) -> torch.Tensor:
    """How far joints are past 95 % of their range (soft limits)."""
    if lower is None or upper is None:
        from scheetah.robot import spec

        rng = [
            spec.RANGES[n] if n.endswith("_spine") else spec.RANGES[n.split("_")[1]] for n in s.joint_names
        ]
        lo, hi = torch.tensor(rng).T
        mid, half = (lo + hi) / 2, (hi - lo) / 2 * 0.95
        lower, upper = mid - half, mid + half
    return ((lower - s.joint_pos).clamp_min(0.0) + (s.joint_pos - upper).clamp_min(0.0)).sum(1)


def feet_air_time_variance(s: State) -> torch.Tensor:
    """Variance across feet of the last flight and of the last stance durations (even gaits)."""
    air = s.feet.last_air_time.clamp_max(0.5)
    stance = s.feet.last_contact_time.clamp_max(0.5)
    return air.var(dim=1) + stance.var(dim=1)


def feet_slide(s: State) -> torch.Tensor:
    """Horizontal speed of the feet that are on the floor."""
    return (s.foot_vel[:, :, :2].norm(dim=2) * s.feet.contact).sum(1)


def contact_forces(s: State, threshold: float = 500.0) -> torch.Tensor:
    """Foot normal forces above ``threshold``, N (hard landings)."""
    return (s.foot_force - threshold).clamp_min(0.0).sum(1)


def joint_acc_l2(s: State) -> torch.Tensor:
    return s.joint_acc.square().sum(1)


def base_height_exp(s: State, target: float = 0.37, std: float = 0.1) -> torch.Tensor:
    """exp(-(h - target)² / std²): the base at standing height (self-righting's goal)."""
    return torch.exp(-(s.base_pos[:, 2] - target).square() / std**2)


def bank_into_turn(s: State, std: float = 0.25, max_accel: float = 8.0) -> torch.Tensor:
    """exp(-(g_y - sin φ*)² / std²), φ* = atan(v_x ω_z / g): the trunk leaning into its turn as a
    coordinated turn does (not a paper term; the paper reports that the roll spine "banks into the
    turn"). ``g_y`` is the lateral component of gravity in the base frame, positive when the trunk
    leans left; v_x ω_z is the measured forward speed times yaw rate, the centripetal acceleration
    of a circle, held to ±``max_accel``. Leaning in moves the stance feet outward of the centre of
    mass, which is what lets the floor push it inward harder before the outer feet carry all of
    its weight (``scheetah analyse turn``)."""
    accel = (s.lin_vel_b[:, 0] * s.ang_vel_b[:, 2]).clamp(-max_accel, max_accel)
    target = accel / torch.sqrt(accel.square() + 9.81**2)  # sin(atan(a / g))
    return torch.exp(-(s.gravity_b[:, 1] - target).square() / std**2)


def feet_on_floor(s: State) -> torch.Tensor:
    """Number of feet touching the floor, upright only (standing on four feet)."""
    return s.feet.contact.float().sum(1) * (-s.gravity_b[:, 2]).clamp_min(0.0)
