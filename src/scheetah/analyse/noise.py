"""How often a checkpoint falls in its own training env, with the mean action and with its noise.

The forward-command curriculum scores the noisy training rollouts, not the mean action that
``scheetah eval`` measures, so a policy that tracks a command well when evaluated can still hold
its curriculum back by falling under its own exploration noise. This builds the run's training env
(its randomisation and conditions included) with every robot commanded one fixed forward speed,
drives it for ``seconds`` with the checkpoint's mean action and then, from the same resets, with
actions drawn from its Gaussian (its noise cap and floors applied), and counts the falls
(illegal-contact or diverged terminations) per robot-minute. ``spine_noise`` scales the spine
joints' noise std, to tell the spine's own noise from the legs'.

Measured on the from-scratch pair of ``docs/training.md`` (256 robots, 2.4 m/s, mean / noisy):
the spine robot 0.12 / 1.08 falls per robot-minute (0.12 / 0.91 with its spine's noise at a
quarter; the noisy figures carry about ±0.05 of sampling spread), the rigid 0.00 / 0.31.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, replace

import torch

from scheetah import checks as C


@dataclass(frozen=True)
class NoiseConfig(C.Checked):
    """What ``scheetah analyse noise`` measures."""

    RULES = {
        "vx": C.between(-10, 10),
        "robots": C.between(1, 8192),
        "seconds": C.between(0.1, 600),
        "spine_noise": C.between(0, 10),
        "seed": C.non_negative,
    }

    run: str = field(default="", metadata={"positional": True, "required": True})
    """A training run directory (its config.json builds the env)."""
    checkpoint: str | None = None
    """Its model_N.pt to measure (default: the run's newest)."""
    vx: float = 2.4
    """Forward command of every robot, m/s."""
    robots: int = 256
    """Robots driven together."""
    seconds: float = 10.0
    """Seconds of each pass."""
    spine_noise: float = 1.0
    """Scale of the spine joints' noise std (1: as trained)."""
    seed: int = 0
    """Seed of the env: both passes start from the same resets."""


def _policy(cfg: NoiseConfig):
    from scheetah.analyse import restored, run_and_checkpoint

    task, ckpt = run_and_checkpoint(cfg.run, cfg.checkpoint)
    commands = replace(task.env.commands, lin_vel_x=(cfg.vx, cfg.vx), curriculum_start=1.0)
    env_cfg = replace(task.env, num_envs=cfg.robots, threads=1, seed=cfg.seed, commands=commands)
    env, runner = restored(replace(task, env=env_cfg, init_from=""), ckpt)
    return env, runner.alg.get_policy()


def _scale_spine_noise(env, policy, scale: float) -> list[float]:
    """Scale the spine joints' std parameter in place; every action's std after it, as sampled
    (within the distribution's floors and cap)."""
    from scheetah.robot import spec

    spine = [i for i, n in enumerate(env.joint_names) if spec.joint_kind(n) == "spine"]
    for name, p in policy.named_parameters():
        if "std" in name:
            with torch.no_grad():
                if "log" in name:  # rsl-rl's noise_std_type "log" stores log(std)
                    p[spine] += math.log(max(scale, 1e-12))
                else:
                    p[spine] *= scale
            std = p.detach().exp() if "log" in name else p.detach()
            low, high = getattr(policy.distribution, "std_range", (0.0, float("inf")))
            return [round(float(x), 3) for x in std.clamp(low, high)]  # as the actions are drawn
    return []


def _falls_per_minute(env, policy, stochastic: bool, steps: int, seed: int) -> float:
    import numpy as np

    env.generator.manual_seed(seed)  # in place: every part of the env holding them sees the reseed
    env.np_rng.bit_generator.state = np.random.default_rng(seed).bit_generator.state
    torch.manual_seed(seed)
    env.reset()
    obs, falls = env.get_observations(), 0
    with torch.no_grad():
        for _ in range(steps):
            obs, _, done, extras = env.step(policy(obs, stochastic_output=stochastic))
            falls += int((done & ~extras["time_outs"]).sum())
    return falls / (env.num_envs * steps * env.dt / 60.0)


def measure(cfg: NoiseConfig) -> dict:
    """Falls per robot-minute with the mean action and with the policy's noise."""
    env, policy = _policy(cfg)
    std = _scale_spine_noise(env, policy, cfg.spine_noise)
    steps = int(round(cfg.seconds / env.dt))
    mean = _falls_per_minute(env, policy, False, steps, cfg.seed)
    noisy = _falls_per_minute(env, policy, True, steps, cfg.seed)
    return {"mean_falls_per_robot_minute": mean, "noisy_falls_per_robot_minute": noisy, "noise_std": std,
            "config": asdict(cfg)}  # fmt: skip


def cmd_noise(args) -> int:
    from scheetah.analyse import write_json
    from scheetah.config import config_from_args

    cfg = config_from_args(NoiseConfig, args)
    result = measure(cfg)
    print(f"noise std: {result['noise_std']}")
    print(f"mean actions:  {result['mean_falls_per_robot_minute']:.3f} falls per robot-minute")
    print(f"noisy actions: {result['noisy_falls_per_robot_minute']:.3f} falls per robot-minute")
    write_json(result, args.json)
    return 0


def add_parser(asub, parser_class) -> None:
    """``scheetah analyse noise``."""
    from scheetah.analyse import add_analysis

    add_analysis(
        asub, "noise", NoiseConfig, cmd_noise,
        help="falls per robot-minute of a checkpoint in its training env, mean action against its noise",
        description="The run's training env, every robot at one forward command: falls per robot-minute "
        "with the checkpoint's mean action and, from the same resets, with its exploration noise. A "
        "policy that tracks well when evaluated can still hold its curriculum back by falling under its "
        "own noise (the curriculum scores the noisy training rollouts).",
    )  # fmt: skip
