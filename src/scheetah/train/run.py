"""``scheetah train``: a run directory, rsl-rl's OnPolicyRunner, atomic checkpoints, resume, export.

A run directory holds ``config.json`` (the resolved config), TensorBoard events, ``model_<it>.pt``
checkpoints (written to a temporary file, then renamed) and at the end ``exported/policy.onnx``
and ``policy.json``. A checkpoint carries, besides rsl-rl's networks and optimizer, the curriculum,
the adaptive learning rate and every random generator: ``--resume`` goes on where the run stopped.
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import json
import os
import signal
import time
from collections.abc import Callable
from pathlib import Path

import torch
from rsl_rl.runners import OnPolicyRunner

from scheetah import checkpoint
from scheetah.envs.locomotion import LocomotionEnv
from scheetah.tasks import TaskConfig
from scheetah.train.config_io import (  # noqa: F401 - the run's config API, also importable from here
    TrainError,
    config_from_dict,
    config_to_dict,
    load_run_config,
)
from scheetah.train.export import (  # noqa: F401 - also importable from here
    CHECKPOINT,
    export,
    policy_description,
    solver_options,
)
from scheetah.train.noise import act_on_the_mean, cap_noise, floor_noise
from scheetah.train.ppo import train_cfg


class _Stop(Exception):
    pass


# --- the runner ----------------------------------------------------------------------------------


def _configure_cpu_distributed(runner: OnPolicyRunner) -> None:
    """rsl-rl's multi-GPU path with gloo on CPU: the same data-parallel PPO (rank 0 broadcasts the
    parameters, gradients are all-reduced), each process with its own env batch."""
    runner.gpu_world_size = int(os.getenv("WORLD_SIZE", "1"))
    runner.is_distributed = runner.gpu_world_size > 1
    runner.gpu_local_rank = int(os.getenv("LOCAL_RANK", "0"))
    runner.gpu_global_rank = int(os.getenv("RANK", "0"))
    if not runner.is_distributed:
        runner.cfg["multi_gpu"] = None
        return
    runner.cfg["multi_gpu"] = {
        "global_rank": runner.gpu_global_rank,
        "local_rank": runner.gpu_local_rank,
        "world_size": runner.gpu_world_size,
    }
    if not torch.distributed.is_initialized():
        torch.distributed.init_process_group(
            backend="gloo", rank=runner.gpu_global_rank, world_size=runner.gpu_world_size
        )


class Runner(OnPolicyRunner):
    """OnPolicyRunner with atomic checkpoints that carry the whole training state."""

    def __init__(self, env: LocomotionEnv, cfg: TaskConfig, log_dir: str | None):
        self.task_cfg = cfg
        device = cfg.ppo.device
        if device == "cuda" and int(os.getenv("WORLD_SIZE", "1")) > 1:
            device = f"cuda:{int(os.getenv('LOCAL_RANK', '0'))}"
        super().__init__(env, train_cfg(cfg.ppo), log_dir=log_dir, device=device)
        if cfg.ppo.min_spine_noise_std > 0 or cfg.ppo.floor_joints_std > 0:
            floor_noise(self, cfg.ppo)
        if cfg.ppo.max_noise_std > 0:
            cap_noise(self, cfg.ppo.max_noise_std)
        if cfg.env.commands.curriculum_evaluators > 0:
            act_on_the_mean(self, env.evaluators)

    def _configure_multi_gpu(self) -> None:
        if self.device == "cpu":
            _configure_cpu_distributed(self)
        else:
            super()._configure_multi_gpu()

    def training_state(self) -> dict:
        env: LocomotionEnv = self.env  # type: ignore[assignment]
        return {
            "robot": env.cfg.robot,
            "task": self.task_cfg.task,
            "curriculum": dataclasses.asdict(env.curriculum),
            "learning_rate": self.alg.learning_rate,
            "torch_rng": torch.get_rng_state(),
            "env_generator": env.generator.get_state(),
            "env_np_rng": env.np_rng.bit_generator.state,
        }

    def save(self, path: str, infos: dict | None = None) -> None:
        if self.gpu_global_rank != 0:
            return
        saved = self.alg.save()
        saved["iter"] = self.current_learning_iteration
        saved["infos"] = {**(infos or {}), **self.training_state()}
        checkpoint.save(saved, path)  # a crash mid-write never leaves a truncated checkpoint

    def load(self, path: str, load_cfg: dict | None = None, strict: bool = True, map_location=None) -> dict:
        """rsl-rl's entry point, reading the file as :func:`scheetah.checkpoint.load` does (never
        running code from it)."""
        loaded = checkpoint.load(path, map_location or self.device)
        if self.alg.load(loaded, load_cfg, strict):
            self.current_learning_iteration = loaded["iter"]
        return loaded.get("infos") or {}

    def restore(self, path: Path, loaded: dict | None = None) -> None:
        """Continue from checkpoint ``path`` (``loaded``: its contents, if already read)."""
        env: LocomotionEnv = self.env  # type: ignore[assignment]
        if loaded is None:
            loaded = checkpoint.load(path, self.device)
        infos = loaded.get("infos") or {}
        if infos.get("robot") not in (None, env.cfg.robot):
            raise TrainError(f"checkpoint {path} is for --robot {infos['robot']}, not {env.cfg.robot}")
        try:
            if self.alg.load(loaded, None, True):
                self.current_learning_iteration = loaded["iter"]
        except Exception as exc:  # noqa: BLE001
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
            raise TrainError(
                f"checkpoint {path} does not fit this run: {type(exc).__name__} {first}"
            ) from None
        if "curriculum" in infos:
            env.curriculum.lin_fraction = infos["curriculum"]["lin_fraction"]
            env.curriculum.ang_fraction = infos["curriculum"]["ang_fraction"]
        if "learning_rate" in infos:
            self.alg.learning_rate = infos["learning_rate"]
        if "torch_rng" in infos:
            torch.set_rng_state(infos["torch_rng"])
            env.generator.set_state(infos["env_generator"])
            env.np_rng.bit_generator.state = infos["env_np_rng"]
        self.current_learning_iteration += 1  # the saved iteration is done


def newest_checkpoint(run_dir: Path) -> Path | None:
    """The highest-numbered checkpoint of a run directory."""
    return checkpoint.newest(run_dir)


def export_checkpoint(run_dir: Path, checkpoint: Path | None = None, out: Path | None = None) -> Path:
    """Export one checkpoint of a run (default: its newest) to ``out`` (default: RUN_DIR/exported)."""
    cfg = load_run_config(run_dir)
    checkpoint = checkpoint or newest_checkpoint(run_dir)
    if checkpoint is None or not checkpoint.is_file():
        raise TrainError(f"{run_dir}: no checkpoint (model_*.pt) to export")
    if not CHECKPOINT.search(checkpoint.name):
        raise TrainError(f"{checkpoint}: checkpoints are named model_<iteration>.pt")
    cfg = dataclasses.replace(cfg, env=dataclasses.replace(cfg.env, num_envs=1, threads=1), init_from="")
    with contextlib.redirect_stdout(io.StringIO()):  # rsl-rl prints the networks
        runner = Runner(LocomotionEnv(cfg.env), cfg, log_dir=None)
    runner.restore(checkpoint)
    return export(runner, out or run_dir / "exported", checkpoint.name)


def load_init(path: Path, robot: str, flag: str = "--init-from") -> tuple[Path, dict]:
    """The checkpoint ``init_from`` names (a run directory means its newest), checked to be a
    readable checkpoint of ``robot``; errors name ``flag``."""
    if path.is_dir():
        found = newest_checkpoint(path)
        if found is None:
            raise TrainError(f"{flag} {path}: no checkpoint (model_*.pt) in it")
        path = found
    try:
        loaded = checkpoint.load(path)
    except checkpoint.CheckpointError as exc:
        raise TrainError(f"{flag} {exc}") from None
    infos = loaded.get("infos") or {}
    if infos.get("robot") not in (None, robot):
        raise TrainError(f"{flag} {path} is a checkpoint of --robot {infos['robot']}, not {robot}")
    return path, loaded


def warm_start(runner: Runner, path: Path, cfg: TaskConfig | None = None) -> None:
    """Start ``runner``'s networks from another run's checkpoint of the same robot (``init_from``;
    its optimizer and curriculum too if asked), or of the rigid twin (``init_from_rigid``)."""
    env: LocomotionEnv = runner.env  # type: ignore[assignment]
    if cfg is not None and cfg.init_from_rigid:
        from scheetah.train.transplant import rigid_to_spine

        path, loaded = load_init(path, "rigid", "--init-from-rigid")
        try:
            loaded = rigid_to_spine(loaded, cfg.init_spine_std)
        except (KeyError, ValueError) as exc:
            raise TrainError(f"--init-from-rigid {path}: not a rigid checkpoint that fits ({exc})") from None
    else:
        path, loaded = load_init(path, env.cfg.robot)
    optimizer = cfg is not None and cfg.init_optimizer and not cfg.init_from_rigid
    try:
        runner.alg.load(loaded, {"actor": True, "critic": True, "optimizer": optimizer}, True)
    except Exception as exc:  # noqa: BLE001
        raise TrainError(f"init_from {path} does not fit this run: {type(exc).__name__}") from None
    if cfg is not None and cfg.init_curriculum and not cfg.init_from_rigid:
        reached = (loaded.get("infos") or {}).get("curriculum") or {}
        values = [reached.get(key) for key in ("lin_fraction", "ang_fraction")]
        if not all(isinstance(v, int | float) and 0.0 < v <= 1.0 for v in values):
            raise TrainError(f"init_curriculum=true: {path} holds no curriculum (fractions in (0, 1])")
        env.curriculum.lin_fraction, env.curriculum.ang_fraction = map(float, values)


# --- the loop -------------------------------------------------------------------------------------


def train(
    cfg: TaskConfig,
    run_dir: Path,
    resume: bool = False,
    show_progress: bool = True,
    on_ready: Callable[[], None] | None = None,
) -> Path:
    """Train ``cfg`` into ``run_dir`` (resuming its newest readable checkpoint if asked); returns
    the exported policy's folder. ``on_ready`` is called once every check has passed and the run
    is about to learn (the command line records itself there, so a refused command leaves no trace)."""
    rank = int(os.getenv("RANK", "0"))
    world = int(os.getenv("WORLD_SIZE", "1"))
    if cfg.ppo.device != "cpu" and not torch.cuda.is_available():
        raise TrainError(f"--device {cfg.ppo.device}: this torch has no CUDA (a CPU build, or no GPU driver)")
    if world > 1:  # each process its own robots, and its own GPU as rsl-rl gives its networks
        device = f"cuda:{int(os.getenv('LOCAL_RANK', '0'))}" if cfg.env.device == "cuda" else cfg.env.device
        env_cfg = dataclasses.replace(cfg.env, seed=cfg.env.seed + rank, device=device)
        cfg = dataclasses.replace(cfg, env=env_cfg)
    torch.manual_seed(cfg.env.seed)
    torch.set_num_threads(max(1, (cfg.env.threads or len(os.sched_getaffinity(0))) // world))
    # the env ends each iteration itself (its curriculum, the spine assist) and logs it through rsl-rl
    env = LocomotionEnv(cfg.env, iteration_steps=cfg.ppo.num_steps_per_env)
    with contextlib.redirect_stdout(io.StringIO()):  # rsl-rl prints the networks and the git state
        runner = Runner(env, cfg, log_dir=str(run_dir) if rank == 0 else None)
    start = _start(runner, cfg, run_dir, resume, rank)
    if cfg.iterations <= start:
        raise TrainError(
            f"--iterations {cfg.iterations}: {run_dir} has done {start} iterations already; "
            "give more to train further"
        )
    if on_ready is not None:
        on_ready()
    _quiet_logging_writer(runner, purge_from=start)
    return _learn(runner, env, cfg, run_dir, start, show_progress, rank, world)


def _start(runner: Runner, cfg: TaskConfig, run_dir: Path, resume: bool, rank: int) -> int:
    """Restore or warm-start ``runner``; the first iteration still to train."""
    if resume:
        say = print if rank == 0 else (lambda *_a, **_k: None)
        found = checkpoint.newest_readable(run_dir, warn=lambda msg: say(msg, flush=True))
        if found is None and checkpoint.newest(run_dir) is not None:
            raise TrainError(
                f"--resume {run_dir}: none of its checkpoints is readable; remove them (model_*.pt) "
                "to train it again from iteration 0"
            )
        if found is None:
            say(f"{run_dir}: no checkpoint yet; training from iteration 0 with its config.json")
            return 0
        path, loaded = found
        runner.restore(path, loaded)
        say(f"resuming from {path.name}: iteration {runner.current_learning_iteration} of {cfg.iterations}")
        return runner.current_learning_iteration
    if cfg.init_from:
        warm_start(runner, Path(cfg.init_from), cfg)
        if rank == 0:
            print(f"networks start from {cfg.init_from}", flush=True)
    return 0


def _quiet_logging_writer(runner: Runner, purge_from: int) -> None:
    """rsl-rl's TensorBoard writer, started without its "Storing git diff" lines (they break the
    progress bar), and, on a resumed run, with redone iterations replacing what an interrupted run
    logged for them (TensorBoard's ``purge_step``) instead of appearing twice."""
    logger = runner.logger
    original = logger.init_logging_writer

    def init_logging_writer() -> None:
        with contextlib.redirect_stdout(io.StringIO()):
            original()
        from torch.utils.tensorboard import SummaryWriter

        if purge_from > 0 and isinstance(logger.writer, SummaryWriter):
            logger.writer.close()
            after_existing_events(Path(logger.log_dir))
            logger.writer = SummaryWriter(log_dir=logger.log_dir, flush_secs=10, purge_step=purge_from)

    logger.init_logging_writer = init_logging_writer  # type: ignore[method-assign]


def after_existing_events(log_dir: Path) -> None:
    """Wait, if need be, until an event file opened now sorts after every one in ``log_dir``.

    TensorBoard reads a folder's event files in name order, and a name starts with the second it
    was opened in and ends with a per-process counter compared as text ("10" before "9"): a file
    opened in the same second as the newest could be read first, and its purge of the redone
    iterations would then be applied before the steps it is meant to replace. (Files from a machine
    whose clock runs seconds ahead are not waited for.)"""
    stamps = [p.name.split(".")[3] for p in log_dir.glob("events.out.tfevents.*")]
    newest = max((int(s) for s in stamps if s.isdigit()), default=None)
    wait = 0.0 if newest is None else newest + 1 - time.time()
    if 0 < wait <= 1:
        time.sleep(wait)


SHOWN = ("track_lin_vel_xy_exp", "track_ang_vel_z_exp", "gallop_gait", "spine_undulation", "upright")
"""The reward terms the progress bar shows (per second of episode), where the task has them."""


def _postfix(env: LocomotionEnv, steps_per_s: float) -> dict:
    c, rewards = env.cfg.commands, env.recent_rewards
    post = {
        "steps/s": f"{steps_per_s:,.0f}",
        "vx_max": f"{c.lin_vel_x[1] * env.curriculum.lin_fraction:.1f}",
        "wz_max": f"{c.ang_vel_z[1] * env.curriculum.ang_fraction:.1f}",
    }
    for k in SHOWN:
        if k in rewards:
            post[k.replace("_exp", "").replace("track_", "")] = f"{rewards[k]:.2f}"
    return post


def _learn(
    runner: Runner, env: LocomotionEnv, cfg: TaskConfig, run_dir: Path, start: int, show_progress: bool,
    rank: int, world: int,
) -> Path:  # fmt: skip
    from tqdm import tqdm

    remaining = cfg.iterations - start
    env.set_iteration(start)

    bar = tqdm(
        total=cfg.iterations,
        initial=start,
        disable=not show_progress or rank != 0,
        unit="it",
        dynamic_ncols=True,
    )
    stop = {"signal": None}
    steps_per_it = env.num_envs * cfg.ppo.num_steps_per_env * world
    original_log = runner.logger.log

    def log(**kw):
        with contextlib.redirect_stdout(io.StringIO()):  # our progress bar instead of rsl-rl's block
            original_log(**kw)
        elapsed = kw["collect_time"] + kw["learn_time"]
        bar.set_postfix(_postfix(env, steps_per_it / max(elapsed, 1e-9)), refresh=False)
        bar.update(1)
        if stop["signal"] is not None:
            runner.current_learning_iteration = kw["it"]
            runner.save(str(run_dir / f"model_{kw['it']}.pt"))
            raise _Stop

    runner.logger.log = log  # type: ignore[method-assign]

    def on_signal(signum, _frame):
        stop["signal"] = signum

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    t0 = time.time()
    if cfg.random_episode_start:
        env.randomize_episode_lengths()
    try:
        runner.learn(remaining)
    except _Stop:
        bar.close()
        raise KeyboardInterrupt(
            f"stopped by signal {stop['signal']}; checkpoint saved in {run_dir}"
        ) from None
    finally:
        for s, h in old.items():
            signal.signal(s, h)
    bar.close()
    if rank != 0:
        _leave_process_group()
        return run_dir / "exported"
    out = export(runner, run_dir / "exported")
    (run_dir / "summary.json").write_text(
        json.dumps(
            {"iterations": cfg.iterations, "wall_s": time.time() - t0, "steps": steps_per_it * remaining},
            indent=2,
        )
    )
    _leave_process_group()
    return out


def _leave_process_group() -> None:
    """Every rank waits for rank 0's export, then closes gloo together: a rank that exits while its
    peer still holds the connection can abort in gloo's teardown (seen once in CI: SIGABRT on rank 1
    of the two-process test)."""
    if torch.distributed.is_available() and torch.distributed.is_initialized():
        torch.distributed.barrier()
        torch.distributed.destroy_process_group()
