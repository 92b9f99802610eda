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


def index_map(group: str) -> tuple[list[int], int]:
    """For each entry of the spine robot's ``group`` observation, the rigid robot's entry it
    copies (-1: a spine joint's, new), and the rigid observation's size."""
    joints_s, joints_r = spec.joint_names("spine"), spec.joint_names("rigid")
    spine, rigid = obs_layout.layout(joints_s)[group], obs_layout.layout(joints_r)[group]
    by_name = {t["name"]: t for t in rigid["terms"]}
    out: list[int] = []
    for t in spine["terms"]:
        r = by_name[t["name"]]
        if t["size"] == len(joints_s) and r["size"] == len(joints_r):
            out += [r["start"] + joints_r.index(j) if j in joints_r else -1 for j in joints_s]
        elif t["size"] == r["size"]:
            out += list(range(r["start"], r["start"] + r["size"]))
        else:
            raise ValueError(f"observation term {t['name']!r} has no rigid counterpart")
    return out, rigid["size"]


def _normalizer(sd: dict, prefix: str, idx: torch.Tensor, new: torch.Tensor) -> dict:
    out = {}
    for key, fill in (("_mean", 0.0), ("_var", SPINE_INPUT_VAR), ("_std", SPINE_INPUT_VAR**0.5)):
        src = sd[prefix + key]
        dst = torch.full((src.shape[0], len(idx)), fill, dtype=src.dtype)
        dst[:, ~new] = src[:, idx[~new]]
        out[prefix + key] = dst
    count = sd[prefix + "count"]
    out[prefix + "count"] = torch.minimum(count, torch.tensor(NORMALIZER_COUNT, dtype=count.dtype))
    return out


def _network(sd: dict, group: str, outputs: list[int] | None, spine_std: float) -> dict:
    """One network's state dict, inputs (and, for the actor, outputs) widened to the spine robot."""
    mapping, rigid_size = index_map(group)
    idx = torch.tensor([max(i, 0) for i in mapping])
    new = torch.tensor([i < 0 for i in mapping])
    layers = sorted({int(k.split(".")[1]) for k in sd if k.startswith("mlp.") and k.endswith(".weight")})
    first, last = layers[0], layers[-1]
    out = dict(sd)
    w = sd[f"mlp.{first}.weight"]
    if w.shape[1] != rigid_size:
        raise ValueError(
            f"the checkpoint's {group} network takes {w.shape[1]} inputs, a rigid one {rigid_size}"
        )
    wide = torch.zeros((w.shape[0], len(idx)), dtype=w.dtype)
    wide[:, ~new] = w[:, idx[~new]]
    out[f"mlp.{first}.weight"] = wide
    out |= _normalizer(sd, "obs_normalizer.", idx, new)
    if outputs is not None:
        o = torch.tensor([max(i, 0) for i in outputs])
        fresh = torch.tensor([i < 0 for i in outputs])
        for key in (f"mlp.{last}.weight", f"mlp.{last}.bias"):
            src = sd[key]
            dst = torch.zeros((len(o),) + src.shape[1:], dtype=src.dtype)
            dst[~fresh] = src[o[~fresh]]
            out[key] = dst
        std = sd["distribution.std_param"]
        dst = torch.full((len(o),), spine_std, dtype=std.dtype)
        dst[~fresh] = std[o[~fresh]]
        out["distribution.std_param"] = dst
    return out


def rigid_to_spine(loaded: dict, spine_std: float) -> dict:
    """A rigid checkpoint's networks as a spine robot's (actor and critic; no optimizer state)."""
    joints_s, joints_r = spec.joint_names("spine"), spec.joint_names("rigid")
    actions = [joints_r.index(j) if j in joints_r else -1 for j in joints_s]
    return {
        "actor_state_dict": _network(loaded["actor_state_dict"], "policy", actions, spine_std),
        "critic_state_dict": _network(loaded["critic_state_dict"], "critic", None, spine_std),
        "iter": loaded.get("iter", 0),
        "infos": {**(loaded.get("infos") or {}), "robot": "spine"},
    }
