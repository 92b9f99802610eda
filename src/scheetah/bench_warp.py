"""``scheetah bench --backend warp``: MuJoCo Warp's physics and training throughput, on a GPU or
on Warp's CPU device, in ``scheetah bench``'s JSON.

The ceiling is the engine alone (:meth:`~scheetah.sim.warp.WarpSim.advance`: every substep of a
control step, one CUDA graph on a GPU, no host traffic); ``env`` is the whole environment step
(host transfers, MDP, resets, randomisation) and ``train`` whole PPO iterations, each as a ratio to
that ceiling, measured in the same run from the same robot states.
"""

from __future__ import annotations

import platform
from collections.abc import Callable
from dataclasses import asdict

import mujoco
import numpy as np
import torch

from scheetah import bench


def _physics_rows(cfg: bench.BenchConfig, progress: Callable[[str], None]) -> dict:
    """The ceiling and the env, from one snapshot of the env's robots after a warm-up."""
    from scheetah.envs.locomotion import LocomotionEnv

    progress(f"warming up {cfg.num_envs} robots on MuJoCo Warp ({cfg.device}; kernels compile first) ...")
    env_cfg = bench._env_config(cfg.robot, cfg.num_envs, 1, cfg.conditions, 0, "warp", cfg.device)
    env = LocomotionEnv(env_cfg)
    sim, n, nstep = env.sim, cfg.num_envs, env.cfg.decimation
    gen = torch.Generator().manual_seed(0)

    def env_step() -> int:
        env.step(torch.randn(n, env.num_actions, generator=gen) * 0.5)
        return n * nstep

    for _ in range(25):  # 0.5 s: robots leave their reset poses
        env_step()
    snapshot = np.array(sim.qpos), np.array(sim.qvel)

    def restore() -> None:
        sim.qpos[:], sim.qvel[:] = snapshot
        sim.upload()

    def ceiling(seconds: float) -> float:
        restore()

        def once() -> int:
            sim.advance()
            return n * nstep

        return bench._rate(once, seconds)

    def env_rate(seconds: float) -> float:
        restore()
        return bench._rate(env_step, seconds)

    progress("ceiling (MuJoCo Warp alone) and env, interleaved ...")
    return bench._median_rounds({"ceiling": ceiling, "env": env_rate}, 3 * cfg.seconds, rounds=3)


def run_warp(cfg: bench.BenchConfig, progress: Callable[[str], None] = print) -> dict:
    """The warp rows of ``cfg`` (``scheetah bench``'s ``run`` for ``--backend warp``)."""
    import mujoco_warp
    import warp

    out: dict = {"robot": cfg.robot, "num_envs": cfg.num_envs, "backend": "warp", "device": cfg.device}
    out["conditions"] = cfg.conditions
    out.update(_physics_rows(cfg, progress))
    n = cfg.num_envs
    if cfg.train_iterations > 0:
        progress("train ...")
        hidden = tuple(int(h) for h in cfg.hidden_dims.split(","))
        # a CPU build of torch still times the GPU's physics, with the networks on the CPU
        networks = cfg.device if torch.cuda.is_available() else "cpu"
        out.update(
            bench.train_rate(
                cfg.robot, n, 1, cfg.train_iterations, hidden, cfg.compile, cfg.conditions,
                "warp", cfg.device, networks,
            )
        )  # fmt: skip
        out["train_networks_device"] = networks
        out["train_hidden_dims"] = cfg.hidden_dims
        out["train/ceiling"] = out["train"] / out["ceiling"]
    out["env/ceiling"] = out["env"] / out["ceiling"]

    out["mujoco"], out["mujoco_warp"], out["warp"] = (
        mujoco.__version__,
        mujoco_warp.__version__,
        warp.__version__,
    )
    out["torch"] = torch.__version__
    out["cpu"] = platform.processor() or platform.machine()
    out["config"] = asdict(cfg)
    return out
