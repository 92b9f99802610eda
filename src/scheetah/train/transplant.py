"""A rigid-trunk checkpoint as the start of an active-spine run (``--init-from-rigid``).

The spine robot is the rigid robot plus three spine joints, and its observation is the rigid
robot's with the spine joints' entries added to the per-joint terms (``mdp.observations``). So a
rigid policy carries over exactly: every weight from a rigid input goes to the same input of the
spine network, the spine inputs start with zero weight, and the spine outputs start at zero (the
spine held straight by its PD loop) with their own exploration noise. Measured before any
training: the shipped rigid turn policy, run on the spine robot this way, turns 4.3 rad/s in place
where the spine's own policy turns 3.2.
"""

from __future__ import annotations

import torch

from scheetah.mdp import observations as obs_layout
from scheetah.robot import spec

NORMALIZER_COUNT = 1_000_000
"""Samples the transplanted observation statistics count as: about 40 iterations of 1024 robots,
so that they adapt to the spine robot's own data (and the spine entries to theirs) within a few
dozen iterations instead of never (a long rigid run has counted 10^8)."""

SPINE_INPUT_VAR = 0.01
"""Starting variance of the spine entries of the observation statistics: a spread of 0.1, the order
of the spine joints' angles, velocities (scaled) and actions seen in spine runs (0.04-0.5)."""


def _joint_map() -> list[int]:
    """For each spine-robot joint, its index among the rigid robot's joints (-1: a spine joint)."""
    joints_r = spec.joint_names("rigid")
    return [joints_r.index(j) if j in joints_r else -1 for j in spec.joint_names("spine")]


def index_map(group: str) -> tuple[list[int], int]:
    """For each entry of the spine robot's ``group`` observation, the rigid robot's entry it
    copies (-1: a spine joint's, new), and the rigid observation's size."""
    joints = _joint_map()
    spine = obs_layout.layout(spec.joint_names("spine"))[group]
    rigid = obs_layout.layout(spec.joint_names("rigid"))[group]
    by_name = {t["name"]: t for t in rigid["terms"]}
    out: list[int] = []
    for t in spine["terms"]:
        r = by_name[t["name"]]
        if t["size"] == len(joints) and r["size"] == len(joints) - joints.count(-1):
            out += [r["start"] + j if j >= 0 else -1 for j in joints]
        elif t["size"] == r["size"]:
            out += list(range(r["start"], r["start"] + r["size"]))
        else:
            raise ValueError(f"observation term {t['name']!r} has no rigid counterpart")
    return out, rigid["size"]


def _widen(src: torch.Tensor, mapping: list[int], dim: int, fill: float) -> torch.Tensor:
    """``src`` with its ``dim`` axis rearranged to ``mapping`` (-1: a new entry, set to ``fill``)."""
    shape = list(src.shape)
    shape[dim] = len(mapping)
    out = torch.full(shape, fill, dtype=src.dtype)
    keep = [i for i, j in enumerate(mapping) if j >= 0]
    out.index_copy_(dim, torch.tensor(keep), src.index_select(dim, torch.tensor([mapping[i] for i in keep])))
    return out


def _network(sd: dict, group: str, outputs: list[int] | None, spine_std: float) -> dict:
    """One network's state dict, inputs (and, for the actor, outputs) widened to the spine robot:
    new inputs weigh nothing and their statistics start at mean 0, variance ``SPINE_INPUT_VAR``;
    new outputs start at zero with noise std ``spine_std``."""
    mapping, rigid_size = index_map(group)
    layers = sorted({int(k.split(".")[1]) for k in sd if k.startswith("mlp.") and k.endswith(".weight")})
    first, last = f"mlp.{layers[0]}", f"mlp.{layers[-1]}"
    if sd[f"{first}.weight"].shape[1] != rigid_size:
        raise ValueError(
            f"the checkpoint's {group} network takes {sd[f'{first}.weight'].shape[1]} inputs, "
            f"a rigid one {rigid_size}"
        )
    out = dict(sd)
    out[f"{first}.weight"] = _widen(sd[f"{first}.weight"], mapping, 1, 0.0)
    norm = "obs_normalizer."
    for key, fill in (("_mean", 0.0), ("_var", SPINE_INPUT_VAR), ("_std", SPINE_INPUT_VAR**0.5)):
        out[norm + key] = _widen(sd[norm + key], mapping, 1, fill)
    count = sd[norm + "count"]
    out[norm + "count"] = torch.minimum(count, torch.tensor(NORMALIZER_COUNT, dtype=count.dtype))
    if outputs is not None:
        out[f"{last}.weight"] = _widen(sd[f"{last}.weight"], outputs, 0, 0.0)
        out[f"{last}.bias"] = _widen(sd[f"{last}.bias"], outputs, 0, 0.0)
        out["distribution.std_param"] = _widen(sd["distribution.std_param"], outputs, 0, spine_std)
    return out


def rigid_to_spine(loaded: dict, spine_std: float) -> dict:
    """A rigid checkpoint's networks as a spine robot's (actor and critic; no optimizer state)."""
    return {
        "actor_state_dict": _network(loaded["actor_state_dict"], "policy", _joint_map(), spine_std),
        "critic_state_dict": _network(loaded["critic_state_dict"], "critic", None, spine_std),
        "iter": loaded.get("iter", 0),
        "infos": {**(loaded.get("infos") or {}), "robot": "spine"},
    }
