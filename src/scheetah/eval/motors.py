"""How hard a gait drives the motors: speed against the no-load speed, torque against the DC motor's
torque-speed line. A gait whose joints sit on that line cannot go faster by moving them faster, only
by moving them further (a longer stride) or differently."""

from __future__ import annotations

from functools import cache

import numpy as np

from scheetah.robot import build, spec


@cache
def _motors() -> dict[str, spec.Motor]:
    return {b.joint.name: b.joint.motor for b in build.iter_bodies(spec.robot()) if b.joint}


def motor(joint: str) -> spec.Motor:
    """The motor driving an actuated joint, by its full name, as the robot's tree assigns it."""
    return _motors()[joint]


def available_torque(torque: np.ndarray, speed: np.ndarray, m: spec.Motor) -> np.ndarray:
    """The most torque the motor can give in the direction of ``torque`` at joint ``speed``: it falls
    linearly from the stall torque at rest to zero at the no-load speed while driving (torque along
    the motion) and stays at the stall torque while braking."""
    driving = np.sign(torque) * speed
    return np.clip(m.stall_torque * (1.0 - driving / m.no_load_speed), 0.0, m.stall_torque)


def load(joint_vel: np.ndarray, joint_torque: np.ndarray, names: tuple[str, ...],
         margin: float = 0.95) -> dict[str, dict[str, float]]:  # fmt: skip
    """Per joint, over every sample of ``(..., joints)`` arrays: ``speed_p99`` (rad/s), the motor's
    no-load speed ``speed_limit``, their ratio ``speed_p99_of_limit``, and ``at_torque_limit``, the
    fraction of samples whose torque is at least ``margin`` of what the torque-speed line allows."""
    out = {}
    for j, name in enumerate(names):
        m = motor(name)
        v, tau = joint_vel[..., j].ravel(), joint_torque[..., j].ravel()
        p99 = float(np.percentile(np.abs(v), 99))
        limit = available_torque(tau, v, m)
        out[name] = {
            "speed_p99": p99,
            "speed_limit": m.no_load_speed,
            "speed_p99_of_limit": p99 / m.no_load_speed,
            "at_torque_limit": float(np.mean(np.abs(tau) >= margin * limit)),
        }
    return out


def busiest(loads: dict[str, dict[str, float]]) -> tuple[str, dict[str, float]]:
    """The joint most often at its torque-speed limit."""
    name = max(loads, key=lambda n: loads[n]["at_torque_limit"])
    return name, loads[name]
