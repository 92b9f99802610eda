"""The robot's left-right mirror (reflection in the trunk's x-z plane), for observations and actions.

Both robots are mirror-symmetric and every reward term is too (the gallop gait reward compares
absolute touchdown offsets, the spine steering reward the signs of the yaw joint and the yaw
command), so the mirror image of a good state-action pair is a good one. rsl-rl's symmetry
extension (Mittal et al., ICRA 2024) uses :func:`mirror` to add the mirrored samples to every PPO
mini-batch (``ppo.symmetry_augmentation``) or to penalise a policy that is not its own mirror image
(``ppo.mirror_loss_coef``). Without it a gallop keeps one lead leg and the turns are lopsided:
turn policies trained without it turn right and left at different rates.

Under the reflection y -> -y a vector keeps its x and z and flips y; an angular velocity (an axial
vector) flips x and z and keeps y. So the hips (x axes) and the yaw (z) and roll (x) spine joints
flip sign, the thighs, calves and the pitch spine (y axes) keep theirs, and left and right legs
swap.
"""

from __future__ import annotations

from functools import cache

import torch
from tensordict import TensorDict

from scheetah.mdp import observations
from scheetah.robot import spec

_SWAP = {"FL": "FR", "FR": "FL", "RL": "RR", "RR": "RL"}
_FLIP_JOINTS = ("hip", "yaw_spine", "roll_spine")

VECTOR_SIGNS: dict[str, tuple[float, float, float]] = {
    "base_lin_vel": (1.0, -1.0, 1.0),
    "base_ang_vel": (-1.0, 1.0, -1.0),
    "projected_gravity": (1.0, -1.0, 1.0),
    "velocity_command": (1.0, -1.0, -1.0),  # (v_x, v_y, ω_z)
}
"""The three-wide observation terms: each component's sign under the mirror."""
UNCHANGED = ("friction", "base_height")
"""Scalar terms the mirror leaves alone."""


def mirrored_name(joint: str) -> str:
    """The joint on the other side: ``FL_hip`` -> ``FR_hip``; spine joints map to themselves."""
    leg, _, rest = joint.partition("_")
    return f"{_SWAP[leg]}_{rest}" if leg in _SWAP else joint


def joint_mirror(joint_names: tuple[str, ...]) -> tuple[list[int], list[float]]:
    """For each joint slot: the slot it is read from in the mirrored vector, and the sign applied."""
    index = [joint_names.index(mirrored_name(n)) for n in joint_names]
    sign = [-1.0 if any(n.endswith(f) for f in _FLIP_JOINTS) else 1.0 for n in joint_names]
    return index, sign


@cache
def group_mirror(group: str, robot: str) -> tuple[torch.Tensor, torch.Tensor]:
    """Column index and sign that mirror one observation group: ``out = x[:, index] * sign``."""
    names = spec.joint_names(robot)
    j_index, j_sign = joint_mirror(names)
    index: list[int] = []
    sign: list[float] = []
    start = 0
    for t in observations.GROUPS[group]:
        w = t.width(len(names))
        if t.name in VECTOR_SIGNS:
            index += [start, start + 1, start + 2]
            sign += list(VECTOR_SIGNS[t.name])
        elif t.size == "A":
            index += [start + i for i in j_index]
            sign += j_sign
        elif t.name == "foot_contact":
            index += [start + spec.LEGS.index(_SWAP[leg]) for leg in spec.LEGS]
            sign += [1.0] * 4
        elif t.name in UNCHANGED:
            index += list(range(start, start + w))
            sign += [1.0] * w
        else:  # a new term must say how it mirrors before training can mirror it
            raise ValueError(f"observation term {t.name!r} has no mirror rule in scheetah.mdp.symmetry")
        start += w
    return torch.tensor(index), torch.tensor(sign)


def mirror_group(x: torch.Tensor, group: str, robot: str) -> torch.Tensor:
    """The mirror image of a batch of one group's observations, (N, D)."""
    index, sign = group_mirror(group, robot)
    return x[:, index] * sign.to(x.dtype)


@cache
def _action_mirror(robot: str) -> tuple[torch.Tensor, torch.Tensor]:
    index, sign = joint_mirror(spec.joint_names(robot))
    return torch.tensor(index), torch.tensor(sign)


def mirror_actions(a: torch.Tensor, robot: str) -> torch.Tensor:
    """The mirror image of a batch of actions (joint order of ``spec.joint_names(robot)``)."""
    index, sign = _action_mirror(robot)
    return a[:, index] * sign.to(a.dtype)


def mirror(env, obs=None, actions=None):
    """rsl-rl's ``data_augmentation_func``: each batch followed by its mirror image, (2N, ...)."""
    robot = env.cfg.robot
    out_obs = out_act = None
    if obs is not None:
        mirrored = TensorDict(
            {key: mirror_group(obs[key], key, robot) for key in obs.keys()}, batch_size=obs.batch_size
        )
        out_obs = torch.cat([obs, mirrored], dim=0)
    if actions is not None:
        out_act = torch.cat([actions, mirror_actions(actions, robot)], dim=0)
    return out_obs, out_act
