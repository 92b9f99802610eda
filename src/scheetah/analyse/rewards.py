"""What a policy is paid for, term by term, at fixed forward commands: each reward term per second.

Drives a policy at each forward command as ``eval speed`` does (its ramp, no randomisation) with
the reward terms and weights of the run that trained it (the policy folder's ``config.json``) and,
over the end of the hold, reports each term's mean reward per second of simulated time, weight and
the policy step included (the unit of ``Episode_Reward/<term>`` in TensorBoard), with the total,
the mean forward speed and the RMS error of the planar velocity the tracking kernel scores. It
shows where the tracking kernel has stopped paying (at an 8 m/s command and 6.2 m/s achieved,
5·exp(-1.8²/0.8²) ≈ 0.03 per second) and which terms a gait earns instead. A robot's control step
in which it falls (and is reset) counts for no term and is reported as a fall.

    scheetah analyse rewards policies/gallop-spine --vx 4,6.5,8

The gallop pair in ``policies/`` (iteration 200 of the spine's 13th stage and of the rigid's 7th)
at an 8 m/s command (4 robots, ``--vx 8``): spine 7.87 m/s (velocity error 0.24 m/s RMS), tracking
4.58/s, spine_undulation 2.48/s, upright 1.99/s, 9.57/s in all; rigid 7.89 m/s (0.20 m/s RMS),
tracking 4.70/s, 7.98/s in all. A pair from the shipped pair's lineage, spine stage 7 and rigid
stage 2 (``policies/gallop-*/README.md``; their folders are in git history), at the same command:
spine 6.28 m/s, tracking 0.04/s, undulation 2.30/s, feet_air_time 0.04/s, 5.52/s in all; rigid 6.65
m/s, tracking 0.30/s, 4.07/s in all. The air-time term (weight 1.2; 0.03/s for the rigid of
``policies/``, 0.04/s for both spines) is an event reward multiplied by the policy step, so it is
worth about a hundredth of what its weight suggests."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from pathlib import Path

from scheetah import checks as C


@dataclass(frozen=True)
class RewardsConfig(C.Checked):
    """What ``scheetah analyse rewards`` measures."""

    RULES = {
        "vx": C.listed(float, C.between(-12, 12)),
        "trials": C.between(1, 1024),
        "accel": C.positive,
        "hold_s": C.between(0, 600, open_low=True),
        "window_s": C.all_of(C.positive, C.than_field("<=", "hold_s")),
    }

    policy: str = field(default="", metadata={"positional": True, "required": True})
    """A policy folder with its run's config.json (policies/gallop-spine), or a run directory."""
    vx: str = "8.0"
    """Forward commands, m/s, comma-separated: one rollout each."""
    trials: int = 4
    """Robots driven together at each command."""
    accel: float = 2.0
    """Ramp of the forward command, m/s²."""
    hold_s: float = 5.0
    """How long each command is held after the ramp, s."""
    window_s: float = 3.0
    """The measured window: the end of the hold, s."""

    def commands(self) -> list[float]:
        """The forward commands, m/s."""
        return [float(v) for v in self.vx.split(",") if v.strip()]


def training_terms(folder: Path) -> dict:
    """The reward terms, by name, of the run that trained the policy in ``folder``."""
    from scheetah.errors import UserError
    from scheetah.train.config_io import load_run_config

    if not (folder / "config.json").is_file():
        raise UserError(
            f"{folder / 'config.json'}: missing (export the policy from its run to get the run's config)"
        )
    return load_run_config(folder).env.rewards


def _score_with(env, terms: dict) -> None:
    """Make ``env`` score ``terms`` (the eval env scores the default ones). Zero-weight terms add
    nothing, so the env skips them as it does its own."""
    import torch

    env.reward_terms = {name: t for name, t in terms.items() if t.weight != 0.0}
    env._weights = {name: t.weight for name, t in env.reward_terms.items()}  # the curriculum reads them
    env.episode_sums = {name: torch.zeros(env.num_envs) for name in env.reward_terms}


def rates(policy, terms: dict, cfg: RewardsConfig, vx: float) -> dict:
    """One rollout at forward command ``vx``: each term's and the total reward per second over the
    window (per robot), the mean forward speed, the RMS planar velocity error and the falls."""
    import numpy as np
    import torch

    from scheetah.eval.rollout import eval_env

    seconds = abs(vx) / cfg.accel + cfg.hold_s
    env = eval_env(policy, cfg.trials, seconds, vx, 0.0, 0.0, cfg.accel)
    _score_with(env, terms)
    steps, keep = int(round(seconds / env.dt)), int(round(cfg.window_s / env.dt))
    gained = {name: 0.0 for name in env.reward_terms}
    total, falls, speed, error = 0.0, 0, [], []
    obs = env.get_observations()
    for k in range(steps):
        before = {name: s.clone() for name, s in env.episode_sums.items()}
        obs, reward, done, _ = env.step(torch.from_numpy(policy(obs["policy"].numpy())))
        if k < steps - keep:
            continue
        # A reset zeroes the episode sums, so a falling robot's step is lost to the terms: it is
        # left out of the total too, and so of every other average, which then add up.
        kept = ~done
        for name, s in env.episode_sums.items():
            gained[name] += float((s - before[name])[kept].sum())
        total += float(reward[kept].sum())
        falls += int(done.sum())
        state = env.state
        speed.append(state.lin_vel_b[kept, 0].numpy().copy())
        error.append((state.command[kept, :2] - state.lin_vel_b[kept, :2]).square().sum(1).numpy().copy())
    robot_seconds = cfg.trials * keep * env.dt
    per_term = {
        name: {"weight": t.weight, "rate": gained.get(name, 0.0) / robot_seconds} for name, t in terms.items()
    }
    return {
        "vx": vx,
        "speed": float(np.concatenate(speed).mean()),
        "tracking_error_rms": float(np.sqrt(np.concatenate(error).mean())),
        "total": total / robot_seconds,
        "falls": falls,
        "terms": per_term,
    }


def measure(cfg: RewardsConfig) -> dict:
    """Each forward command's reward per second, term by term, with the run's terms and weights."""
    from scheetah.policy import Policy

    policy = Policy(Path(cfg.policy))
    terms = training_terms(Path(cfg.policy))
    runs = [rates(policy, terms, cfg, vx) for vx in cfg.commands()]
    return {"policy": cfg.policy, "robot": policy.robot, "commands": runs, "config": asdict(cfg)}


def _lines(result: dict, shown: float = 0.005) -> list[str]:
    """Per command its speed and total, then its terms paying at least ``shown`` per second, the
    largest first."""
    cfg = result["config"]
    lines = []
    for run in result["commands"]:
        head = f"{cfg['policy']} at {run['vx']:g} m/s ({cfg['trials']} robots, last {cfg['window_s']:g} s)"
        lines.append(f"{head}: {run['speed']:.2f} m/s (velocity error RMS {run['tracking_error_rms']:.2f}), "
                     f"reward {run['total']:.2f}/s, {run['falls']} fell")  # fmt: skip
        for name, term in sorted(run["terms"].items(), key=lambda kv: -abs(kv[1]["rate"])):
            if abs(term["rate"]) >= shown:
                lines.append(f"  {name:28s} {term['rate']:+.3f}/s (weight {term['weight']:g})")
    return lines


def cmd_rewards(args) -> int:
    from scheetah.analyse import measured, write_json

    _, result = measured(RewardsConfig, measure, args)
    print("\n".join(_lines(result)))
    write_json(result, args.json)
    return 0


def add_parser(asub, parser_class) -> None:
    """``scheetah analyse rewards``."""
    from scheetah.analyse import add_analysis

    add_analysis(
        asub, "rewards", RewardsConfig, cmd_rewards,
        help="what a policy is paid for at fixed forward commands: each reward term per second",
        description="Drives a policy at each forward command as eval speed does, scored with the reward "
        "terms and weights of the run that trained it (the folder's config.json), and prints each term's "
        "reward per second over the end of the hold (the unit of Episode_Reward/<term> in TensorBoard), "
        "with the total, the speed and the velocity error the tracking kernel scores.",
    )  # fmt: skip
