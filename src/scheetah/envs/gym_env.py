"""A Gymnasium view of one robot, for users who bring their own RL library.

The same environment as the batched one (num_envs=1): same observations, rewards, resets.
``terminated`` is a fall; ``truncated`` is the time limit (or a diverged simulation).
"""

from __future__ import annotations

from dataclasses import replace

import gymnasium as gym
import numpy as np
import torch

from scheetah.envs.config import EnvConfig
from scheetah.envs.locomotion import LocomotionEnv


class ScheetahGymEnv(gym.Env):
    """``gymnasium.Env`` over a one-robot :class:`LocomotionEnv`; observations are the ``policy`` group."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50}

    def __init__(self, cfg: EnvConfig | None = None, render_mode: str | None = None):
        self.cfg = replace(cfg or EnvConfig(), num_envs=1, threads=1)
        self.env = LocomotionEnv(self.cfg)
        dim = self.env.obs_dims["policy"]
        clip = self.cfg.action_clip
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(dim,), dtype=np.float32)
        self.action_space = gym.spaces.Box(-clip, clip, shape=(self.env.num_actions,), dtype=np.float32)
        self.render_mode = render_mode
        self._renderer = None

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is not None:
            self.env.generator.manual_seed(seed)
            self.env.np_rng = np.random.default_rng(seed)
        obs, _ = self.env.reset()
        return self._obs(obs), {}

    def step(self, action):
        a = torch.as_tensor(np.asarray(action, dtype=np.float32)).reshape(1, -1)
        obs, reward, done, extras = self.env.step(a)
        truncated = bool(extras["time_outs"][0])
        terminated = bool(done[0]) and not truncated
        info = dict(extras["log"])
        return self._obs(obs), float(reward[0]), terminated, truncated, info

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        import mujoco

        if self._renderer is None:
            self._renderer = mujoco.Renderer(self.env.sim.model, 240, 320)
            self._data = mujoco.MjData(self.env.sim.model)
        self._data.qpos[:] = self.env.sim.qpos[0]
        mujoco.mj_forward(self.env.sim.model, self._data)
        self._renderer.update_scene(self._data)
        return self._renderer.render()

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    @staticmethod
    def _obs(obs) -> np.ndarray:
        return obs["policy"][0].numpy().astype(np.float32)


gym.register(id="scheetah/Locomotion-v0", entry_point="scheetah.envs.gym_env:ScheetahGymEnv")
