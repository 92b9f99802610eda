"""``scheetah bench``: physics steps per second of every way to step the robot, in one run.

All rows use the same model, the same ``num_envs`` and the same thread count, so their ratios
say how close the environment (and training) come to what this machine can physically do.
"""

from __future__ import annotations

import json
import platform
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass

import mujoco
import numpy as np
import torch


@dataclass
class BenchConfig:
    """What ``scheetah bench`` measures."""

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
    hidden_dims: str = "512,256,128"
    """Actor/critic hidden layers of the ``train`` row."""
    peers: bool = True
    """Also measure MuJoCo Warp on the CPU as a peer row, if it is installed."""


def _timed(fn: Callable[[], int], seconds: float) -> float:
    """Calls ``fn`` (which returns physics steps done) until ``seconds`` pass; steps per second."""
    fn()  # warm-up
    steps, start = 0, time.perf_counter()
    while True:
        steps += fn()
        elapsed = time.perf_counter() - start
        if elapsed >= seconds:
            return steps / elapsed


def ceiling_rollout(model: mujoco.MjModel, n: int, threads: int, seconds: float, nstep: int = 4) -> float:
    """Bare ``mujoco.rollout`` with a persistent pool, constant controls, state chained in C."""
    from mujoco import rollout

    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    size = mujoco.mj_stateSize(model, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    state = np.empty(size)
    mujoco.mj_getState(model, data, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    init = np.tile(state, (n, 1))
    ctrl = np.tile(data.ctrl, (n, nstep, 1))
    datas = [mujoco.MjData(model) for _ in range(threads)]
    with rollout.Rollout(nthread=threads) as pool:
        holder = {"s": init}

        def once() -> int:
            states, _ = pool.rollout(model, datas, holder["s"], ctrl)
            holder["s"] = states[:, -1]
            return n * nstep

        return _timed(once, seconds)


def ceiling_batch(model: mujoco.MjModel, n: int, threads: int, seconds: float, nstep: int = 4) -> float:
    """Bare ``mujoco.batch.Batch.step``: the state stays in C between calls."""
    from mujoco import batch

    b = batch.Batch(model, nsim=n, nthread=threads)
    b.reset(keyframe=model.key("home").id)

    def once() -> int:
        b.step(nstep=nstep)
        return n * nstep

    return _timed(once, seconds)


def naive(model: mujoco.MjModel, n: int, seconds: float, nstep: int = 4) -> float:
    """One ``MjData`` per robot stepped in a Python loop, as a Gymnasium vector env would: set the
    targets, ``mj_step`` the substeps, read an observation, for one robot after another."""
    datas = [mujoco.MjData(model) for _ in range(n)]
    for d in datas:
        mujoco.mj_resetDataKeyframe(model, d, model.key("home").id)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-0.1, 0.1, size=(n, model.nu)) + datas[0].ctrl

    def once() -> int:
        for i, d in enumerate(datas):
            d.ctrl[:] = actions[i]
            for _ in range(nstep):
                mujoco.mj_step(model, d)
            _ = np.concatenate([d.qpos[3:], d.qvel, d.sensordata])
        return n * nstep

    return _timed(once, seconds)


def env_rate(robot: str, n: int, threads: int, seconds: float) -> float:
    """The full environment step with random actions (domain randomisation and resets on)."""
    from scheetah.envs.config import EnvConfig
    from scheetah.envs.locomotion import LocomotionEnv

    env = LocomotionEnv(EnvConfig(robot=robot, num_envs=n, threads=threads))
    gen = torch.Generator().manual_seed(0)

    def once() -> int:
        env.step(torch.randn(n, env.num_actions, generator=gen) * 0.5)
        return n * env.cfg.decimation

    return _timed(once, seconds)


def train_rate(robot: str, n: int, threads: int, iterations: int, hidden: tuple[int, ...]) -> dict:
    """Whole PPO iterations (collection + update), as physics steps simulated per second."""
    from scheetah.envs.config import EnvConfig
    from scheetah.envs.locomotion import LocomotionEnv
    from scheetah.train.ppo import PPOConfig, make_runner

    env = LocomotionEnv(EnvConfig(robot=robot, num_envs=n, threads=threads))
    ppo = PPOConfig(hidden_dims=hidden)
    runner = make_runner(env, ppo, log_dir=None)
    runner.learn(1)  # warm-up: allocations, first normaliser pass
    start = time.perf_counter()
    runner.learn(iterations)
    elapsed = time.perf_counter() - start
    steps = n * ppo.num_steps_per_env * env.cfg.decimation * iterations
    return {"train": steps / elapsed, "train_iteration_s": elapsed / iterations}


def run(cfg: BenchConfig, progress: Callable[[str], None] = print) -> dict:
    from scheetah.robot import build
    from scheetah.sim.batch import default_threads

    model = build.load_model(cfg.robot)
    threads = cfg.threads or default_threads()
    torch.set_num_threads(threads)
    out: dict = {"robot": cfg.robot, "num_envs": cfg.num_envs, "threads": threads}
    progress("ceiling (mujoco.rollout) ...")
    out["ceiling_rollout"] = ceiling_rollout(model, cfg.num_envs, threads, cfg.seconds)
    progress("ceiling (mujoco.batch) ...")
    out["ceiling_batch"] = ceiling_batch(model, cfg.num_envs, threads, cfg.seconds)
    out["ceiling"] = max(out["ceiling_rollout"], out["ceiling_batch"])
    progress("env ...")
    out["env"] = env_rate(cfg.robot, cfg.num_envs, threads, cfg.seconds)
    if threads > 1:
        progress("env, 1 thread ...")
        out["env_1thread"] = env_rate(cfg.robot, cfg.num_envs, 1, cfg.seconds)
        out["env_thread_scaling"] = out["env"] / out["env_1thread"]
    progress("naive ...")
    out["naive"] = naive(model, min(cfg.naive_envs, cfg.num_envs), cfg.seconds)
    if cfg.train_iterations > 0:
        progress("train ...")
        hidden = tuple(int(h) for h in cfg.hidden_dims.split(","))
        out.update(train_rate(cfg.robot, cfg.num_envs, threads, cfg.train_iterations, hidden))
        out["train_hidden_dims"] = cfg.hidden_dims
    if cfg.peers:
        from scheetah.peers import measure_mujoco_warp

        progress("peer: MuJoCo Warp on CPU ...")
        peer = measure_mujoco_warp(build.scene_mjcf(cfg.robot), nworld=min(cfg.num_envs, 256))
        if "steps_per_s" in peer:
            out["mujoco_warp_cpu"] = peer["steps_per_s"]
        out["mujoco_warp_cpu_info"] = peer
    out["env/ceiling"] = out["env"] / out["ceiling"]
    out["env/naive"] = out["env"] / out["naive"]
    if "train" in out:
        out["train/ceiling"] = out["train"] / out["ceiling"]
    out["mujoco"] = mujoco.__version__
    out["torch"] = torch.__version__
    out["cpu"] = platform.processor() or platform.machine()
    out["config"] = asdict(cfg)
    return out


def table(result: dict) -> str:
    rows = [("ceiling (rollout)", "ceiling_rollout"), ("ceiling (batch)", "ceiling_batch"), ("env", "env"),
            ("env, 1 thread", "env_1thread"), ("naive", "naive"), ("train", "train"),
            ("MuJoCo Warp CPU", "mujoco_warp_cpu")]  # fmt: skip
    lines = [
        f"scheetah bench: {result['robot']}, num_envs {result['num_envs']}, threads {result['threads']}",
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
            f"{k} {result[k]:.3f}" for k in ("env/ceiling", "train/ceiling", "env/naive") if k in result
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
