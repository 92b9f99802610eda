"""The exploration noise's bounds, per action: floors (``ppo.min_noise_std``, the spine's and named
joints') and a cap (``ppo.max_noise_std``), on rsl-rl's scalar std parameter."""

from __future__ import annotations

import torch
from rsl_rl.runners import OnPolicyRunner

from scheetah.robot import spec
from scheetah.train.config_io import TrainError
from scheetah.train.ppo import PPOConfig


def floor_noise(runner: OnPolicyRunner, cfg: PPOConfig) -> None:
    """Per-action noise floors: ``min_noise_std`` for every action, ``min_spine_noise_std`` for the
    spine joints and ``floor_joints_std`` for ``floor_joints`` (the highest floor that applies).
    rsl-rl's ``std_range`` is one scalar pair; its clamp takes tensors as well, so both ends become
    per-action tensors."""
    names = runner.env.joint_names  # type: ignore[attr-defined]
    dist = runner.alg.actor.distribution
    if getattr(dist, "std_type", None) != "scalar":
        raise TrainError("per-joint noise floors need rsl-rl's scalar std parameter")
    low = torch.full((len(names),), max(cfg.min_noise_std, 1e-6), device=dist.std_param.device)
    if cfg.min_spine_noise_std > 0:
        spine = [i for i, n in enumerate(names) if spec.joint_kind(n) == "spine"]
        if not spine:
            raise TrainError("ppo.min_spine_noise_std: the rigid robot has no spine joints")
        low[spine] = low[spine].clamp(min=cfg.min_spine_noise_std)
    if cfg.floor_joints_std > 0:
        chosen = [i for i, n in enumerate(names) if n.endswith(tuple(cfg.floor_joints))]
        if not chosen:
            raise TrainError(f"ppo.floor_joints {','.join(cfg.floor_joints)}: no joint of this robot")
        low[chosen] = low[chosen].clamp(min=cfg.floor_joints_std)
    dist.std_range = [low, torch.full_like(low, float(dist.std_range[1]))]


def cap_noise(runner: OnPolicyRunner, cap: float) -> None:
    """Hold every action's noise std parameter at ``cap`` or under, after every PPO update. Clamping
    only where actions are sampled (rsl-rl's ``std_range``) leaves a parameter above the cap with no
    gradient, so it never comes down: the noise would stay pinned at the cap for the whole run."""
    dist = runner.alg.actor.distribution
    if getattr(dist, "std_type", None) != "scalar":
        raise TrainError("ppo.max_noise_std needs rsl-rl's scalar std parameter")
    with torch.no_grad():
        dist.std_param.clamp_(max=cap)
    update = runner.alg.update

    def capped_update(*args, **kwargs):
        out = update(*args, **kwargs)
        with torch.no_grad():
            dist.std_param.clamp_(max=cap)
        return out

    runner.alg.update = capped_update  # type: ignore[method-assign]


def act_on_the_mean(runner: OnPolicyRunner, rows: torch.Tensor) -> None:
    """Robots ``rows`` (a boolean mask) act on the policy's mean action in training rollouts: the
    curriculum's evaluators (``commands.curriculum_evaluators``). Their stored log-probabilities are
    those of the actions they took, so PPO's ratios stay consistent, and their advantages are set
    to zero after normalisation, so that they add nothing to the policy's surrogate loss: with
    them in it, every evaluator transition (the mean, and mostly better than average since no noise
    spoils it) pulls the noise toward zero. Measured on a gallop spine run resumed at iteration 988
    with a tenth of its robots as evaluators: the policy's entropy fell from -2.8 to -7.3 in 70
    iterations where before it fell by 0.015 per iteration. The critic still learns from them."""
    alg = runner.alg
    if alg.normalize_advantage_per_mini_batch:
        raise TrainError("curriculum evaluators need the advantages normalised over the whole batch")
    act = alg.act
    rows = rows.to(runner.device)

    def act_with_evaluators(obs):
        actions = act(obs)  # the same tensor as the stored transition's actions
        actions[rows] = alg.actor.output_mean[rows].detach()
        alg.transition.actions_log_prob = alg.actor.get_output_log_prob(actions).detach()
        return actions

    compute_returns = alg.compute_returns

    def compute_returns_without_evaluators(obs):
        compute_returns(obs)
        alg.storage.advantages[:, rows] = 0.0  # (steps, robots, 1)

    alg.act = act_with_evaluators
    alg.compute_returns = compute_returns_without_evaluators
