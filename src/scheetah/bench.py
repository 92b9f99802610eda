"""``scheetah bench``: physics steps per second of every way to step the robot, in one run.

All rows use the same model, the same ``num_envs`` and the same thread count, so their ratios
say how close the environment (and training) come to what this machine can physically do.
"""

from __future__ import annotations

import contextlib
import io
import json
import platform
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field

import mujoco
import numpy as np
import torch

from scheetah import checks as C
from scheetah.robot import spec
from scheetah.sim.base import BACKEND_RULES, BackendOptions


@dataclass(frozen=True)
class BenchConfig(BackendOptions):
    """What ``scheetah bench`` measures."""

    RULES = {
        **BACKEND_RULES,
        "robot": C.one_of(*spec.VARIANTS),
        "num_envs": C.at_least(1),
        "threads": C.non_negative,
        "seconds": C.positive,
        "naive_envs": C.at_least(1),
        "train_iterations": C.non_negative,
        "hidden_dims": C.listed(int, C.at_least(1)),
    }

    robot: str = "spine"
    """Robot variant: spine or rigid."""
    num_envs: int = 4096
    """Robots stepped together in every row."""
    threads: int = 0
    """Physics threads; 0 uses every core."""
    seconds: float = 3.0
    """Minimum measuring time of each physics row (after a warm-up)."""
    naive_envs: int = 256
    """Robots the naive Python loop steps per measurement (its cost per robot does not depend on
    how many there are)."""
    train_iterations: int = 2
    """PPO iterations timed for the ``train`` row (0 skips it)."""
    hidden_dims: str = "256,128,64"
    """Actor/critic hidden layers of the ``train`` row (the training default; the paper's are
    512,256,128)."""
    compile: bool = False
    """torch.compile the networks of the ``train`` row (about 35 s of compilation first)."""
    peers: bool = True
    """Also measure MuJoCo Warp on the CPU as a peer row, if it is installed."""
    json: str | None = field(default=None, metadata={"metavar": "FILE"})
    """also write the results as flat JSON"""
    conditions: bool = False
    """Measure the env and training with the recipes' conditions on (action latency and ground
    bumps; both change the step, the other conditions only its numbers)."""


def _env_config(robot: str, n: int, threads: int, conditions: bool, seed: int = 0, backend: str = "mujoco",
                device: str = "cpu"):  # fmt: skip
    from scheetah.envs.config import DomainRandConfig, EnvConfig

    rand = DomainRandConfig(latency=conditions, bumps=conditions)
    return EnvConfig(
        robot=robot,
        num_envs=n,
        threads=threads,
        seed=seed,
        randomization=rand,
        backend=backend,
        device=device,
    )


def _rate(fn: Callable[[], int], seconds: float) -> float:
    """Calls ``fn`` (which returns physics steps done) until ``seconds`` pass; steps per second."""
    steps, start = 0, time.perf_counter()
    while True:
        steps += fn()
        elapsed = time.perf_counter() - start
        if elapsed >= seconds:
            return steps / elapsed


class _Rows:
    """The env and its ceilings, measured from the same robot states.

    The cost of a physics step depends on what the robots are doing (contacts, solver
    iterations), so every row starts from one snapshot of the env's own batch after a warm-up
    (robots standing, walking, fallen, randomised), and the rows are measured in interleaved
    rounds so that a drift of the machine's speed hits them all alike.
    """

    def __init__(self, robot: str, n: int, threads: int, seed: int = 0, conditions: bool = False):
        from scheetah.envs.locomotion import LocomotionEnv

        self.env = LocomotionEnv(_env_config(robot, n, threads, conditions, seed))
        self.n, self.threads = n, threads
        self.gen = torch.Generator().manual_seed(seed)
        for _ in range(25):  # 0.5 s: robots leave their reset poses
            self._env_step()
        self.snapshot = self.env.sim.batch.state.copy()
        self.model = self.env.sim.model
        self._physics_s, self._physics_steps, self.env_physics = 0.0, 0, 0.0
        self._step_physics = self.env.sim.step
        self.env.sim.step = self._timed_physics

    def _timed_physics(self):
        start = time.perf_counter()
        rec = self._step_physics()
        self._physics_s += time.perf_counter() - start
        self._physics_steps += self.n * self.env.cfg.decimation
        return rec

    def _env_step(self) -> int:
        self.env.step(torch.randn(self.n, self.env.num_actions, generator=self.gen) * 0.5)
        return self.n * self.env.cfg.decimation

    def restore(self) -> None:
        self.env.sim.batch.state[:] = self.snapshot

    def env_rate(self, seconds: float) -> float:
        """The full environment step with random actions (randomisation, resets, all of it). The
        time its physics call takes is kept apart (``env_physics``: the same steps over that time
        alone), to tell the env's own work from what the physics loses inside the env."""
        self.restore()
        self._physics_s, self._physics_steps = 0.0, 0
        rate = _rate(self._env_step, seconds)
        self.env_physics = self._physics_steps / self._physics_s
        return rate

    def last_env_physics(self, _seconds: float) -> float:
        """The physics rate inside the env row measured last (a row of the same round)."""
        return self.env_physics

    def ceiling_batch(self, seconds: float) -> float:
        """Bare ``mujoco.batch`` steps of the same robots (same randomised models), constant
        controls, no Python work between calls."""
        self.restore()
        b, nstep = self.env.sim.batch, self.env.cfg.decimation

        def once() -> int:
            b.step(nstep=nstep)
            return self.n * nstep

        return _rate(once, seconds)

    def initial_states(self) -> np.ndarray:
        """The snapshot as ``mujoco.rollout`` full-physics states (time, qpos, qvel)."""
        return np.concatenate([np.zeros((self.n, 1)), self.qpos_snapshot(), self.qvel_snapshot()], axis=1)

    def qpos_snapshot(self) -> np.ndarray:
        self.restore()
        return np.array(self.env.sim.qpos)

    def qvel_snapshot(self) -> np.ndarray:
        self.restore()
        return np.array(self.env.sim.qvel)

    def ceiling_rollout(self, seconds: float) -> float:
        """Bare ``mujoco.rollout`` (persistent pool) from the same states, the nominal model,
        constant controls, the state chained from call to call."""
        from mujoco import rollout

        m, nstep = self.model, self.env.cfg.decimation
        self.restore()
        init = self.initial_states()
        ctrl = np.repeat(np.array(self.env.sim.ctrl)[:, None, :], nstep, axis=1)
        datas = [mujoco.MjData(m) for _ in range(self.threads)]
        with rollout.Rollout(nthread=self.threads) as pool:
            holder = {"s": init}

            def once() -> int:
                states, _ = pool.rollout(m, datas, holder["s"], ctrl)
                holder["s"] = states[:, -1]
                return self.n * nstep

            once()  # the pool's first call starts its threads
            holder["s"] = init
            return _rate(once, seconds)

    def naive(self, count: int, seconds: float) -> float:
        """One ``MjData`` per robot stepped in a Python loop, as a Gymnasium vector env would: set
        the targets, ``mj_step`` the substeps, read an observation, one robot after another. The
        first ``count`` robots of the snapshot, the nominal model."""
        m, nstep = self.model, self.env.cfg.decimation
        qpos, qvel = self.qpos_snapshot(), self.qvel_snapshot()
        ctrl = np.array(self.env.sim.ctrl)
        datas = []
        for i in range(count):
            d = mujoco.MjData(m)
            d.qpos[:], d.qvel[:], d.ctrl[:] = qpos[i], qvel[i], ctrl[i]
            datas.append(d)

        def once() -> int:
            for i, d in enumerate(datas):
                d.ctrl[:] = ctrl[i]
                for _ in range(nstep):
                    mujoco.mj_step(m, d)
                _ = np.concatenate([d.qpos[3:], d.qvel, d.sensordata])
            return count * nstep

        return _rate(once, seconds)


def _median_rounds(
    rows: dict[str, Callable[[float], float]], seconds: float, rounds: int
) -> dict[str, float]:
    results: dict[str, list[float]] = {k: [] for k in rows}
    for _ in range(rounds):
        for name, fn in rows.items():
            results[name].append(fn(seconds / rounds))
    return {k: float(np.median(v)) for k, v in results.items()}


def train_rate(
    robot: str, n: int, threads: int, iterations: int, hidden: tuple[int, ...], compile: bool = False,
    conditions: bool = False, backend: str = "mujoco", device: str = "cpu", networks: str | None = None,
) -> dict:  # fmt: skip
    """Whole PPO iterations (collection + update), as physics steps simulated per second; the
    physics on ``device``, the networks on ``networks`` (default: the same)."""
    from scheetah.envs.locomotion import LocomotionEnv
    from scheetah.train.ppo import PPOConfig, make_runner

    env = LocomotionEnv(_env_config(robot, n, threads, conditions, 0, backend, device))
    ppo = PPOConfig(hidden_dims=hidden, save_interval=10**9, compile=compile, device=networks or device)
    with contextlib.redirect_stdout(io.StringIO()):  # rsl-rl prints the networks
        runner = make_runner(env, ppo, log_dir=None)
    runner.learn(1)  # warm-up: allocations, first normaliser pass
    start = time.perf_counter()
    runner.learn(iterations)
    elapsed = time.perf_counter() - start
    steps = n * ppo.num_steps_per_env * env.cfg.decimation * iterations
    return {"train": steps / elapsed, "train_iteration_s": elapsed / iterations}


def run(cfg: BenchConfig, progress: Callable[[str], None] = print) -> dict:
    from scheetah.sim.batch import default_threads

    if cfg.backend != "mujoco" or cfg.device != "cpu":  # bench_warp.run_warp measures MuJoCo Warp
        from scheetah.errors import InputError

        raise InputError(
            f"--backend {cfg.backend} --device {cfg.device}: bench.run measures C MuJoCo on the CPU"
        )

    threads = cfg.threads or default_threads()
    torch.set_num_threads(threads)
    out: dict = {
        "robot": cfg.robot,
        "num_envs": cfg.num_envs,
        "threads": threads,
        "conditions": cfg.conditions,
    }
    progress(f"warming up {cfg.num_envs} robots ...")
    rows = _Rows(cfg.robot, cfg.num_envs, threads, conditions=cfg.conditions)
    progress("ceiling (mujoco.rollout, mujoco.batch) and env, interleaved ...")
    out.update(
        _median_rounds(
            {
                "ceiling_rollout": rows.ceiling_rollout,
                "ceiling_batch": rows.ceiling_batch,
                "env": rows.env_rate,
                "env_physics": rows.last_env_physics,
            },
            3 * cfg.seconds,
            rounds=3,
        )
    )
    out["ceiling"] = max(out["ceiling_rollout"], out["ceiling_batch"])
    if threads > 1:
        progress("env and ceiling, 1 thread ...")
        one = _Rows(cfg.robot, cfg.num_envs, 1, conditions=cfg.conditions)
        r1 = _median_rounds({"env": one.env_rate, "ceiling": one.ceiling_batch}, 2 * cfg.seconds, rounds=2)
        out["env_1thread"], out["ceiling_1thread"] = r1["env"], r1["ceiling"]
        out["env_thread_scaling"] = out["env"] / out["env_1thread"]
        del one
    progress("naive ...")
    out["naive"] = rows.naive(min(cfg.naive_envs, cfg.num_envs), cfg.seconds)
    del rows
    if cfg.train_iterations > 0:
        progress("train ...")
        hidden = tuple(int(h) for h in cfg.hidden_dims.split(","))
        out.update(
            train_rate(
                cfg.robot, cfg.num_envs, threads, cfg.train_iterations, hidden, cfg.compile, cfg.conditions
            )
        )
        out["train_hidden_dims"] = cfg.hidden_dims
    if cfg.peers:
        from scheetah.peers import measure_mujoco_warp

        progress("peer: MuJoCo Warp on CPU ...")
        peer = measure_mujoco_warp(cfg.robot, nworld=min(cfg.num_envs, 256))
        if "steps_per_s" in peer:
            out["mujoco_warp_cpu"] = peer["steps_per_s"]
        out["mujoco_warp_cpu_info"] = peer
    out["env/ceiling"] = out["env"] / out["ceiling"]
    out["env/naive"] = out["env"] / out["naive"]
    out["env/env_physics"] = out["env"] / out["env_physics"]
    if "train" in out:
        out["train/ceiling"] = out["train"] / out["ceiling"]
    out["mujoco"] = mujoco.__version__
    out["torch"] = torch.__version__
    out["cpu"] = platform.processor() or platform.machine()
    out["config"] = asdict(cfg)
    return out


def table(result: dict) -> str:
    rows = [
        *([("ceiling (engine)", "ceiling")] if "device" in result else []),
        ("ceiling (rollout)", "ceiling_rollout"),
        ("ceiling (batch)", "ceiling_batch"),
        ("env", "env"),
        ("env's physics", "env_physics"),
        ("ceiling, 1 thread", "ceiling_1thread"),
        ("env, 1 thread", "env_1thread"),
        ("naive", "naive"),
        ("train", "train"),
        ("MuJoCo Warp CPU", "mujoco_warp_cpu"),
    ]
    lines = [
        f"scheetah bench: {result['robot']}, num_envs {result['num_envs']}, "
        + (f"MuJoCo Warp on {result['device']}" if "device" in result else f"threads {result['threads']}"),
        f"{'row':<20}{'physics steps/s':>18}{'x ceiling':>12}",
    ]
    for label, key in rows:
        if key in result:
            lines.append(f"{label:<20}{result[key]:>18,.0f}{result[key] / result['ceiling']:>12.3f}")
    info = result.get("mujoco_warp_cpu_info", {})
    if "error" in info:
        lines.append(f"{'MuJoCo Warp CPU':<20}{'-':>18}   ({info['error']})")
    lines.append(
        "ratios: "
        + ", ".join(
            f"{k} {result[k]:.3f}"
            for k in ("env/ceiling", "env/env_physics", "train/ceiling", "env/naive")
            if k in result
        )
    )
    if "env_thread_scaling" in result:
        lines.append(
            f"env thread scaling: {result['env_thread_scaling']:.2f}x on {result['threads']} threads"
        )
    return "\n".join(lines)


def write_json(result: dict, path: str) -> None:
    with open(path, "w") as f:
        json.dump(result, f, indent=2)
