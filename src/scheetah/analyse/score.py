"""What a checkpoint's forward curriculum score is made of, in its own training env.

The forward range grows only when its score reaches ``lin_threshold`` (0.8): the tracking reward
a robot earned over a command segment, over the most it could have earned. This builds the run's
training env at the checkpoint's curriculum (its randomisation and conditions included, or with
some of them off: ``without``), drives it with the mean action (or the training noise), and
gives the score the curriculum itself computes from those segments (``CurriculumScorer``, the
same edge and freshness rules), then the tracking kernel of the scored targets split by phase:
the first seconds of an episode, the command's ramp, and the hold by seconds since the command
reached its target.

Measured on the no-conditions gallops of docs/training.md at a 5.6 m/s range (targets from 4.2
m/s scored), mean action, 128 robots for 30 s: the stiff-first spine at iteration 1097 scores 0.55
with every randomisation, 0.74 with the motor gains nominal (``--without gains``) and 0.88 with no
randomisation; the rigid at 456 scores 0.62, 0.81 and 0.91. The gains' draws (kp and kd each
0.5–2 × nominal, robot_lab's default) are what hold both under the threshold.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields, replace

import torch

from scheetah import checks as C
from scheetah.envs.config import DomainRandConfig

PARTS = tuple(
    f.name
    for f in fields(DomainRandConfig)
    if f.type in (bool, "bool") and not f.name.endswith("_curriculum")
)
"""The randomisations and conditions that ``without`` may turn off (DomainRandConfig's switches)."""

HELD_BINS = ((0.0, 1.0), (1.0, 2.0), (2.0, 4.0), (4.0, float("inf")))
"""Seconds since the command reached its target, for the hold's split."""


@dataclass(frozen=True)
class ScoreConfig(C.Checked):
    """What ``scheetah analyse score`` measures."""

    RULES = {
        "robots": C.between(1, 8192),
        "seconds": C.between(1, 600),
        "start_s": C.between(0, 60),
        "without": C.each(C.one_of(*PARTS)),
        "seed": C.non_negative,
    }

    run: str = field(default="", metadata={"positional": True, "required": True})
    """A training run directory (its config.json builds the env)."""
    checkpoint: str | None = None
    """Its model_N.pt to measure (default: the run's newest); its curriculum sets the range."""
    robots: int = 128
    """Robots driven together."""
    seconds: float = 30.0
    """Seconds driven (three command segments of the gallop's 10 s)."""
    start_s: float = 2.0
    """The first seconds of an episode, counted apart from the ramp and the hold."""
    without: tuple[str, ...] = ()
    """Randomisations or conditions to turn off, one per flag (gains, push, friction, ...)."""
    set: tuple[str, ...] = field(default=(), metadata={"metavar": "KEY=VALUE"})
    """A change to the run's config before the env is built, as ``scheetah train --set`` takes it
    (``env.randomization.gain_scale=0.8,1.25``), one per flag."""
    noisy: bool = False
    """Draw the actions from the policy's noise, as training does (default: the mean action)."""
    seed: int = 1
    """Seed of the env."""


def _env_and_policy(cfg: ScoreConfig):
    from scheetah.analyse import restored, run_and_checkpoint
    from scheetah.errors import UserError
    from scheetah.train import overrides

    task, ckpt = run_and_checkpoint(cfg.run, cfg.checkpoint)
    if not task.env.commands.curriculum:
        raise UserError(f"{cfg.run}: its run has no curriculum to score")
    for assignment in cfg.set:
        task = overrides.apply(task, assignment)
    rand = replace(task.env.randomization, **{part: False for part in cfg.without})
    commands = replace(task.env.commands, curriculum_evaluators=0.0)  # every robot scored, as acted
    env_cfg = replace(task.env, num_envs=cfg.robots, threads=1, seed=cfg.seed, commands=commands,
                      randomization=rand)  # fmt: skip
    env, runner = restored(replace(task, env=env_cfg, init_from=""), ckpt)  # the checkpoint's curriculum too
    env.reset()  # every robot starts an episode under the restored range
    return env, runner.alg.get_policy()


class _Phases:
    """Sums of the tracking kernel over scored targets' steps, by phase."""

    def __init__(self, n: int):
        self.sums: dict[str, list[float]] = {}
        self.held = torch.zeros(n)

    def add(self, name: str, kernel: torch.Tensor, mask: torch.Tensor) -> None:
        s = self.sums.setdefault(name, [0.0, 0])
        s[0] += float(kernel[mask].sum())
        s[1] += int(mask.sum())

    def table(self) -> dict[str, dict[str, float]]:
        total = sum(n for _, n in self.sums.values()) or 1
        return {k: {"tracking": s / max(n, 1), "share": n / total} for k, (s, n) in self.sums.items()}


def measure(cfg: ScoreConfig) -> dict:
    """The curriculum's forward score of the rollout and its tracking by phase."""
    from scheetah.mdp.commands import edge_floor

    env, policy = _env_and_policy(cfg)
    term = env.reward_terms["track_lin_vel_xy_exp"]
    c = env.cfg.commands
    floor = edge_floor(c, env.curriculum.lin_fraction) if c.curriculum_edge else -float("inf")
    phases, falls = _Phases(env.num_envs), 0
    obs = env.get_observations()
    steps = int(round(cfg.seconds / env.dt))
    with torch.no_grad():
        for _ in range(steps):
            target, command = env.command_target[:, 0].clone(), env.command[:, 0].clone()
            started = env.episode_length_buf.float() * env.dt
            obs, _, done, extras = env.step(policy(obs, stochastic_output=cfg.noisy))
            falls += int((done & ~extras["time_outs"]).sum())
            kernel = term.func(env.state, **term.params)
            scored = (target >= floor) & ~done
            ramp = (command - target).abs() > 1e-3
            start = started < cfg.start_s
            phases.held = torch.where(ramp | start, torch.zeros_like(phases.held), phases.held + env.dt)
            phases.add(f"first {cfg.start_s:g} s", kernel, scored & start)
            phases.add("ramp", kernel, scored & ramp & ~start)
            for lo, hi in HELD_BINS:
                inside = (phases.held > lo) & (phases.held <= hi)
                label = f"held {lo:g}+ s" if hi == float("inf") else f"held {lo:g}-{hi:g} s"
                phases.add(label, kernel, scored & ~ramp & ~start & inside)
    sums, counts = env.scorer.sums["lin"], env.scorer.counts["lin"]
    return {
        "range_m_s": c.lin_vel_x[1] * env.curriculum.lin_fraction,
        "scored_from_m_s": None if floor == -float("inf") else float(floor),
        "score": sums / counts if counts else None,
        "segments": counts,
        "threshold": c.lin_threshold,
        "falls_per_robot_minute": falls / (env.num_envs * steps * env.dt / 60.0),
        "phases": phases.table(),
        "config": asdict(cfg),
    }


def cmd_score(args) -> int:
    from scheetah.analyse import measured, write_json

    _, r = measured(ScoreConfig, measure, args)
    score = "none scored" if r["score"] is None else f"{r['score']:.3f}"
    edge = "" if r["scored_from_m_s"] is None else f", targets from {r['scored_from_m_s']:.2f} m/s scored"
    falls = f"{r['falls_per_robot_minute']:.2f} falls per robot-minute"
    print(f"range {r['range_m_s']:.2f} m/s{edge}: score {score} over {r['segments']} segments "
          f"(threshold {r['threshold']}), {falls}")  # fmt: skip
    for name, p in r["phases"].items():
        print(f"  {name:<14} tracking {p['tracking']:.3f} over {p['share']:.0%} of the scored steps")
    write_json(r, args.json)
    return 0


def add_parser(asub, parser_class) -> None:
    """``scheetah analyse score``."""
    from scheetah.analyse import add_analysis

    add_analysis(
        asub, "score", ScoreConfig, cmd_score,
        help="what a checkpoint's forward curriculum score is made of, in its training env",
        description="The run's training env at the checkpoint's curriculum, driven with its mean action "
        "(or its noise): the forward score the curriculum computes (it grows the range at lin_threshold) "
        "and the tracking of the scored targets by phase (an episode's start, the command's ramp, the "
        "hold by seconds held). --without turns randomisations or conditions off, one per flag, and --set "
        "changes the run's config, to see what holds the score down.",
    )  # fmt: skip
