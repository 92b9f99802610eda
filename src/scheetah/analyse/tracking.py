"""How much the training's action noise costs a policy's yaw tracking.

The velocity curriculum is scored on training rollouts, which carry PPO's Gaussian action noise.
This drives a policy at a fixed command twice from the same resets, deterministic (its mean
action) and with that noise (the checkpoint's own std, clamped into the floors and cap of its
run's ``config.json`` as training samples it; ``--no-floors``: the std parameter alone), and
reports the yaw-tracking reward (exp(-(w* - w)^2 / 0.8^2), the turn task's term, averaged over
robots and control steps), the mean yaw rate, its spread and its jitter (each robot's standard
deviation over time, averaged over robots) after ``settle_s``.

At (0.3 m/s, 0.8 rad/s), 128 robots for 8 s, none falling: the shipped turn-spine tracks 0.894
deterministic (yaw rate 0.75 ± 0.28 rad/s) and 0.450 with its training noise (0.76 ± 1.12 rad/s,
jitter 1.12 rad/s; its run floors every action's std at 0.15 and the yaw spine's at 0.4, where
its checkpoint learned 0.02-0.35, 0.02 for the yaw spine); the turn-rigid tracks 0.986 (0.84 ±
0.09 rad/s) and 0.975 (0.83 ± 0.12). With the std parameter alone (``--no-floors``) the
turn-spine's noisy pass tracks 0.879 (jitter 0.30 rad/s): the floors, not the learned std, are
what the noise costs it.

    scheetah analyse tracking policies/turn-spine policies/turn-rigid --wz 0.8
    scheetah analyse tracking policies/turn-spine --wz 0.8 --no-floors
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path

from scheetah import checks as C

TRACKING_STD = 0.8
"""The width of the turn task's yaw-tracking term, rad/s."""


def tracking_reward(command, yaw_rate):
    """exp(-(command - yaw_rate)^2 / 0.8^2), elementwise (numpy arrays or floats)."""
    import numpy as np

    return np.exp(-np.square(np.asarray(command) - np.asarray(yaw_rate)) / TRACKING_STD**2)


@dataclass(frozen=True)
class TrackingConfig(C.Checked):
    """What ``scheetah analyse tracking`` measures."""

    RULES = {
        "policies": C.that(bool, "must name at least one policy"),
        "vx": C.between(-10, 10),
        "wz": C.between(-20, 20),
        "robots": C.between(1, 8192),
        "seconds": C.between(0, 600, open_low=True),
        "accel": C.positive,
        "settle_s": C.all_of(C.non_negative, C.than_field("<", "seconds")),
        "noise_scale": C.between(0, 10),
        "seed": C.non_negative,
    }

    policies: tuple[str, ...] = field(default=(), metadata={"positional": True, "required": True})
    """Policy folders or run directories, each with a model_*.pt (or a run's)."""
    vx: float = 0.3
    """Forward command, m/s."""
    wz: float = 0.8
    """Yaw-rate command, rad/s."""
    robots: int = 128
    """Robots driven together."""
    seconds: float = 8.0
    """Seconds of each pass."""
    accel: float = 3.0
    """Ramp of the commands, m/s² and rad/s²."""
    settle_s: float = 3.0
    """Control steps before this are left out (the ramp and the start)."""
    noise_scale: float = 1.0
    """Scale of the noise std (1: as trained; 0: the noisy pass is the deterministic one)."""
    floors: bool = True
    """Clamp the std into the run's noise floors and cap (ppo.min_noise_std, floor_joints_std, ...)
    as training samples its actions; --no-floors: the checkpoint's std parameter alone."""
    seed: int = 0
    """Seed of the env and of the noise: both passes start from the same resets."""


def _source(given: str, policy) -> Path:
    """The folder holding the policy's checkpoint: the one given (a policy folder or a run
    directory), else the one the policy was loaded from."""
    from scheetah import checkpoint
    from scheetah.errors import UserError

    for folder in dict.fromkeys((Path(given), Path(policy.folder))):
        if checkpoint.newest(folder) is not None:
            return folder
    raise UserError(f"{given}: no checkpoint (model_*.pt) there, whose std is the noise")


def action_std(folder: Path, joint_names: tuple[str, ...] | None = None) -> list[float]:
    """The Gaussian std parameter of the folder's newest checkpoint, per action; read only
    through :func:`scheetah.checkpoint.load` (weights only: a crafted file runs no code)."""
    import torch

    from scheetah import checkpoint
    from scheetah.errors import UserError

    ckpt = checkpoint.newest(folder)
    if ckpt is None:
        raise UserError(f"{folder}: no checkpoint (model_*.pt)")
    saved = checkpoint.load(ckpt)
    actor = saved.get("actor_state_dict") or saved.get("model_state_dict") or {}
    key = next((k for k in actor if k.endswith("std_param")), None)
    if key is None:
        raise UserError(f"{ckpt}: no action std (distribution.std_param) in its actor")
    std = actor[key].exp() if "log" in key else actor[key]  # a log-std parameter holds log(std)
    std = [float(x) for x in torch.as_tensor(std).flatten()]
    if joint_names is not None and len(std) != len(joint_names):
        raise UserError(f"{ckpt}: {len(std)} action stds for the policy's {len(joint_names)} joints")
    return std


def sampled_std(std: list[float], joint_names: tuple[str, ...], ppo) -> list[float]:
    """``std`` clamped as training samples actions: the floors of ``train.noise.floor_noise``
    (``min_noise_std`` for all, ``min_spine_noise_std`` for the spine, ``floor_joints_std`` for
    ``floor_joints``) and the cap ``max_noise_std``."""
    from scheetah.robot import spec

    high = ppo.max_noise_std or 1e6
    out = []
    for s, name in zip(std, joint_names, strict=True):
        low = max(ppo.min_noise_std, 1e-6)
        if spec.joint_kind(name) == "spine":
            low = max(low, ppo.min_spine_noise_std)
        if ppo.floor_joints_std > 0 and name.endswith(tuple(ppo.floor_joints)):
            low = max(low, ppo.floor_joints_std)
        out.append(min(max(s, low), high))
    return out


def noise_std(given: str, policy, floors: bool) -> tuple[str, list[float]]:
    """The checkpoint the noise comes from and the std of its actions."""
    from scheetah import checkpoint
    from scheetah.errors import UserError
    from scheetah.train.config_io import load_run_config

    folder = _source(given, policy)
    std = action_std(folder, policy.joint_order)
    if floors:
        if not (folder / "config.json").is_file():
            raise UserError(f"{folder}: no config.json with the noise floors (--no-floors: the std alone)")
        std = sampled_std(std, policy.joint_order, load_run_config(folder).ppo)
    return str(checkpoint.newest(folder)), std


def drive(policy, cfg: TrackingConfig, std) -> dict:
    """One pass of ``cfg.robots`` robots under the command, actions plus ``std`` times Gaussian
    noise (None: the mean action alone): yaw tracking and yaw-rate statistics after ``settle_s``."""
    import numpy as np
    import torch

    from scheetah.eval.rollout import eval_env

    env = eval_env(policy, cfg.robots, cfg.seconds, cfg.vx, 0.0, cfg.wz, cfg.accel, seed=cfg.seed, threads=1)
    obs = env.get_observations()
    rng = np.random.default_rng(cfg.seed)
    first = int(round(cfg.settle_s / env.dt))
    rates, commands, falls = [], [], 0
    for i in range(int(round(cfg.seconds / env.dt))):
        actions = policy(obs["policy"].numpy())
        if std is not None:
            actions = actions + rng.normal(size=actions.shape).astype(np.float32) * std
        obs, _, done, extras = env.step(torch.from_numpy(actions))
        falls += int((done & ~extras["time_outs"]).sum())
        if i >= first:
            rates.append(env.state.ang_vel_b[:, 2].numpy().copy())
            commands.append(env.state.command[:, 2].numpy().copy())
    rate, command = np.array(rates), np.array(commands)
    return {
        "yaw_tracking": float(tracking_reward(command, rate).mean()),
        "yaw_rate_mean": float(rate.mean()),
        "yaw_rate_std": float(rate.std()),
        "yaw_rate_jitter": float(rate.std(0).mean()),
        "falls": falls,
    }


def measure_one(given: str, cfg: TrackingConfig) -> dict:
    """One policy: its noise std, then the deterministic and the noisy pass."""
    import numpy as np

    from scheetah.errors import UserError
    from scheetah.policy import PolicyError, resolve

    try:
        policy = resolve(given, "", "turn")
    except PolicyError as exc:
        raise UserError(str(exc)) from None
    ckpt, std = noise_std(given, policy, cfg.floors)
    noisy = np.asarray(std, dtype=np.float32) * np.float32(cfg.noise_scale)
    return {
        "policy": given,
        "robot": policy.robot,
        "checkpoint": ckpt,
        "noise_std": [round(s, 4) for s in std],
        "deterministic": drive(policy, cfg, None),
        "noisy": drive(policy, cfg, noisy),
    }


def measure(cfg: TrackingConfig, report: Callable[[dict], None] | None = None) -> dict:
    """Every policy of ``cfg`` (``report(row)`` as each is done)."""
    rows = []
    for given in cfg.policies:
        rows.append(measure_one(given, cfg))
        if report is not None:
            report(rows[-1])
    return {"policies": rows, "config": asdict(cfg)}


def lines(row: dict) -> list[str]:
    """One policy's result as the command prints it."""
    out = []
    for key, label in (("deterministic", "deterministic"), ("noisy", "with training noise")):
        r = row[key]
        out.append(
            f"{row['policy']}: {label:20s} yaw tracking {r['yaw_tracking']:.3f}, yaw rate "
            f"{r['yaw_rate_mean']:.2f} ± {r['yaw_rate_std']:.2f} rad/s, jitter {r['yaw_rate_jitter']:.2f} "
            f"rad/s, falls {r['falls']}"
        )
    return out


def cmd_tracking(args) -> int:
    from scheetah.analyse import write_json
    from scheetah.config import config_from_args

    cfg = config_from_args(TrackingConfig, args)
    result = measure(cfg, report=lambda row: print("\n".join(lines(row)), flush=True))
    write_json(result, args.json)
    return 0


def add_parser(asub, parser_class) -> None:
    """``scheetah analyse tracking``."""
    from scheetah.analyse import add_analysis

    add_analysis(
        asub, "tracking", TrackingConfig, cmd_tracking,
        help="what the training's action noise costs a policy's yaw tracking, deterministic against noisy",
        description="Drives each policy at one command twice from the same resets, with its mean action "
        "and with its checkpoint's Gaussian action noise (clamped into its run's noise floors and cap, as "
        "training samples it), and prints the yaw-tracking reward exp(-(w*-w)^2/0.8^2), the yaw rate's "
        "mean, spread and jitter after settle_s: the curriculum scores the noisy training rollouts.",
    )  # fmt: skip
