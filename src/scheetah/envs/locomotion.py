"""The batched locomotion environment: rsl-rl's ``VecEnv`` over ``sim.batch`` or ``sim.warp``.

One control step, in :meth:`LocomotionEnv.step`: actions (delayed per robot by ``envs.latency``)
-> joint targets (``q* = q_default + scale * a``) -> the substeps in one C call, the motors'
controllers inside the engine, on ground that ``sim.terrain`` moves with each robot -> state ->
rewards (``mdp.rewards``, each term weighted by the task) -> terminations (``mdp.terminations``)
-> resets, with ``envs.events`` drawing each reset robot's physics and the curriculum scorer
(``mdp.curriculum``) told which segments ended -> commands (``envs.commands``) and pushes
-> observations (``mdp.observations``). Everything after the physics is vectorised torch over the
batch; nothing loops over robots.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Iterator

import numpy as np
import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from scheetah.envs.commands import CommandManager
from scheetah.envs.config import EnvConfig, fall_roll_pitch
from scheetah.envs.events import DomainRandomizer, SpineAssist
from scheetah.envs.latency import ActionDelay
from scheetah.mdp import observations as obs
from scheetah.mdp import terminations
from scheetah.mdp.curriculum import CurriculumScorer
from scheetah.mdp.math import euler_quat, quat_mul, quat_rotate_inverse, random_quat, yaw_quat
from scheetah.mdp.state import FootTimers, State
from scheetah.robot import spec
from scheetah.sim import backends
from scheetah.sim.terrain import BumpField


def _f32(a: np.ndarray) -> torch.Tensor:
    return torch.from_numpy(np.asarray(a, dtype=np.float32))


@contextlib.contextmanager
def _one_torch_thread() -> Iterator[None]:
    """Torch on one thread for the env's own work, its previous count restored after.

    The env's tensors are a few thousand numbers per robot batch, too small for torch's worker
    threads to pay, and those workers keep spinning after each parallel op, taking the cores the
    physics threads step on: at 1024 robots on 2 cores the env ran at 0.80–0.83 of the physics
    ceiling with torch on 2 threads inside the step and at 0.82–0.87 with this (``scheetah bench``,
    docs/benchmarks.md). The learner's update keeps every thread.
    """
    threads = torch.get_num_threads()
    if threads == 1:
        yield
        return
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(threads)


class LocomotionEnv(VecEnv):
    """``num_envs`` robots, each alone on its own floor, stepped together."""

    def __init__(self, cfg: EnvConfig | None = None, iteration_steps: int = 0):
        """``iteration_steps``: control steps per training iteration (rsl-rl's ``num_steps_per_env``);
        at the last step of each the env scores its curriculum and moves its training aids on
        (``end_iteration``). 0: only when told (an evaluation's env never is)."""
        cfg = cfg or EnvConfig()
        self.cfg = cfg
        self.device = "cpu"
        self.sim = backends.create(
            cfg.backend, cfg.device, cfg.robot, cfg.num_envs, threads=cfg.threads, substeps=cfg.decimation,
            timestep=cfg.physics_dt, armature=cfg.armature,
            bumps=cfg.randomization.bump_count if cfg.randomization.bumps else 0,
        )  # fmt: skip
        self.num_envs = cfg.num_envs
        self.joint_names = self.sim.joint_names
        self.num_actions = len(self.joint_names)
        self.physics_dt = float(self.sim.model.opt.timestep)
        self.dt = self.physics_dt * cfg.decimation
        self.max_episode_length = math.ceil(cfg.episode_length_s / self.dt)
        self.generator = torch.Generator().manual_seed(cfg.seed)
        self.np_rng = np.random.default_rng(cfg.seed)
        self._fall_rp = fall_roll_pitch(cfg.fall_orientation)

        n, a = self.num_envs, self.num_actions
        self.default_joint_pos = torch.tensor([spec.default_angle(j) for j in self.joint_names])
        hip = cfg.hip_action_scale
        scales = [hip if spec.joint_kind(j) == "hip" else spec.action_scale(j) for j in self.joint_names]
        self.action_scale = torch.tensor(scales)
        self.ctrl_lo, self.ctrl_hi = _f32(self.sim.ctrl_range[:, 0]), _f32(self.sim.ctrl_range[:, 1])
        self.episode_length_buf = torch.zeros(n, dtype=torch.long)
        self.action, self.last_action = torch.zeros(n, a), torch.zeros(n, a)
        self.scorer = CurriculumScorer(cfg.commands, n, cfg.episode_length_s, self.dt)
        self.iteration_steps, self.iteration, self._iteration_step = iteration_steps, 0, 0
        self.curriculum, self.evaluators = self.scorer.state, self.scorer.evaluators
        self.commands = CommandManager(
            cfg.commands, n, self.dt, self.curriculum, self.generator, self._strength
        )
        # the manager's tensors, written in place: what the experiments set and the observations read
        self.command, self.command_target, self.jumping = (
            self.commands.command,
            self.commands.target,
            self.commands.jumping,
        )
        self.feet = FootTimers.zeros(n, debounce=cfg.contact_debounce_steps)
        # a zero-weight term adds nothing; skip it in the step (config.json still lists it)
        self.reward_terms = {k: t for k, t in cfg.rewards.items() if t.weight != 0.0}
        self._weights = {k: t.weight for k, t in self.reward_terms.items()}
        self.episode_sums = {name: torch.zeros(n) for name in self.reward_terms}
        self.recent_rewards: dict[str, float] = {}  # per-term mean episode reward per second, latest ends
        self.diverged_total = 0
        self._ctrl64 = np.zeros((n, a))
        self._gravity = torch.tensor([0.0, 0.0, -1.0]).expand(n, 3)
        self._last_joint_vel = torch.zeros(n, a)
        self.events = DomainRandomizer(
            self.sim, cfg.randomization, self.np_rng, self.generator, self.curriculum
        )
        self.friction = self.events.friction
        self._assist = SpineAssist.of(self.sim, self.cfg)
        r = cfg.randomization
        self.delay = ActionDelay(n, a, r.latency_steps, self.generator) if r.latency else None
        self.bumps = BumpField(n, r.bump_count, r.bump_height, self.np_rng) if r.bumps else None
        self._last_rec = np.zeros((n, cfg.decimation, self.sim.model.nsensordata))
        self._reset_envs(torch.arange(n))
        self.state = self._read_state(self._last_rec, fresh=torch.ones(n, dtype=torch.bool))
        self.obs_dims = {g: obs.dims(t, a) for g, t in obs.GROUPS.items()}

    # -- VecEnv ---------------------------------------------------------------------------------

    def get_observations(self) -> TensorDict:
        return self._observations(self.state)

    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        with _one_torch_thread():
            return self._step(actions)

    def _step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        actions = torch.nan_to_num(actions.detach().to("cpu", torch.float32), nan=0.0)
        actions = actions.clamp(-self.cfg.action_clip, self.cfg.action_clip)
        self.last_action, self.action = self.action, actions
        applied = actions if self.delay is None else self.delay.push(actions)
        targets = torch.clamp(
            self.default_joint_pos + self.action_scale * applied, self.ctrl_lo, self.ctrl_hi
        )
        self._ctrl64[:] = targets.numpy()
        self.sim.ctrl[:] = self._ctrl64
        if self.bumps is not None:
            self.bumps.follow(self.sim.qpos[:, :2])
            self.bumps.write(self.sim.mocap_pos)
        rec = self.sim.step()
        t0 = self.episode_length_buf.float() * self.dt
        self.episode_length_buf += 1
        diverged = torch.from_numpy(self.sim.diverged())
        self._last_rec = rec
        state = self._read_state(rec, t0=t0)

        reward = torch.zeros(self.num_envs)
        for name, term in self.reward_terms.items():
            value = torch.nan_to_num(term.func(state, **term.params), nan=0.0, posinf=0.0, neginf=0.0)
            value = value * (term.weight * self.dt)
            value[diverged] = 0.0
            self.episode_sums[name] += value
            reward += value

        illegal = terminations.illegal_contact(state, grace_s=self.cfg.contact_grace_s) & ~diverged
        time_out = (self.episode_length_buf >= self.max_episode_length) | diverged
        done = illegal | time_out
        extras: dict = {"time_outs": time_out, "log": {}}
        ids = done.nonzero().squeeze(1)
        if len(ids):
            self._log_episodes(ids, extras["log"], illegal, time_out & ~diverged, diverged)
            self._reset_envs(ids)
            self._patch_state(state, ids)
        self._advance_timers(ids)
        self.state = state
        self._iteration_step += 1
        if self._iteration_step == self.iteration_steps:
            extras["log"].update(self.end_iteration())
        return self._observations(state), reward, done, extras

    def reset(self) -> tuple[TensorDict, dict]:
        """Reset every robot (rsl-rl does not call this; Gymnasium-style users may)."""
        self._reset_envs(torch.arange(self.num_envs))
        self.state = self._read_state(self._last_rec, fresh=torch.ones(self.num_envs, dtype=torch.bool))
        return self.get_observations(), {}

    def close(self) -> None:
        pass

    # -- state ----------------------------------------------------------------------------------

    def _read_state(self, rec: np.ndarray, t0: torch.Tensor | None = None, fresh: torch.Tensor | None = None):
        """Build the batched :class:`State` from the physics arrays and this step's sensor record.

        ``fresh`` rows were just reset: their contact record is stale, so contacts read as none.
        """
        qpos = torch.from_numpy(self.sim.qpos).float()
        qvel = torch.from_numpy(self.sim.qvel).float()
        quat = qpos[:, 3:7]
        quat = quat / quat.norm(dim=1, keepdim=True).clamp_min(1e-9)
        gravity = self._gravity
        foot_found = torch.from_numpy(rec[:, :, self.sim.foot_found] > 0)
        if t0 is not None:
            self.feet.update(foot_found, t0, self.physics_dt)
        body_contact = torch.from_numpy((rec[:, :, self.sim.body_found] > 0).any(1))
        foot_force = _f32(rec[:, -1, self.sim.foot_force])
        foot_vel = _f32(rec[:, -1, self.sim.foot_vel]).reshape(-1, 4, 3)
        joint_vel = qvel[:, self.sim.vadr]
        joint_acc = (joint_vel - self._last_joint_vel) / self.dt
        self._last_joint_vel = joint_vel
        if fresh is not None and fresh.any():
            body_contact[fresh] = False
            foot_force[fresh] = 0.0
            joint_acc[fresh] = 0.0
        return State(
            base_pos=qpos[:, :3],
            base_quat=quat,
            lin_vel_b=quat_rotate_inverse(quat, qvel[:, :3]),
            ang_vel_b=qvel[:, 3:6],  # MuJoCo's free-joint angular velocity is in the body frame
            gravity_b=quat_rotate_inverse(quat, gravity),
            joint_pos=qpos[:, self.sim.qadr],
            joint_vel=joint_vel,
            default_joint_pos=self.default_joint_pos,
            joint_torque=_f32(self.sim.actuator_force),
            action=self.action,
            last_action=self.last_action,
            command=self.command,
            feet=self.feet,
            foot_force=foot_force,
            foot_vel=foot_vel,
            joint_acc=joint_acc,
            body_contact=body_contact,
            friction=self.friction,
            episode_time=self.episode_length_buf.float() * self.dt,
            dt=self.dt,
            joint_names=self.joint_names,
        )

    def _patch_state(self, s: State, ids: torch.Tensor) -> None:
        """Rewrite the rows of robots just reset, so observations show where they restart."""
        idx = ids.numpy()
        qpos = torch.from_numpy(self.sim.qpos[idx]).float()
        qvel = torch.from_numpy(self.sim.qvel[idx]).float()
        quat = qpos[:, 3:7] / qpos[:, 3:7].norm(dim=1, keepdim=True).clamp_min(1e-9)
        s.base_pos[ids] = qpos[:, :3]
        s.base_quat[ids] = quat
        s.lin_vel_b[ids] = quat_rotate_inverse(quat, qvel[:, :3])
        s.ang_vel_b[ids] = qvel[:, 3:6]
        s.gravity_b[ids] = quat_rotate_inverse(quat, self._gravity[: len(idx)])
        s.joint_pos[ids] = qpos[:, self.sim.qadr]
        s.joint_vel[ids] = qvel[:, self.sim.vadr]
        self._last_joint_vel[ids] = s.joint_vel[ids]
        s.joint_acc[ids] = 0.0
        s.foot_vel[ids] = 0.0
        s.joint_torque[ids] = 0.0
        s.body_contact[ids] = False
        s.foot_force[ids] = 0.0
        s.episode_time[ids] = 0.0

    def _observations(self, state: State) -> TensorDict:
        groups = {
            "policy": obs.compute(
                obs.POLICY, state, noise=self.cfg.observation_noise, generator=self.generator
            ),
            "critic": obs.compute(obs.CRITIC, state, noise=False),
        }
        for g in groups.values():
            torch.nan_to_num_(g, nan=0.0, posinf=0.0, neginf=0.0)
        return TensorDict(groups, batch_size=[self.num_envs])

    # -- commands, pushes -------------------------------------------------------------------------

    def _advance_timers(self, just_reset: torch.Tensor) -> None:
        due = self.commands.due(just_reset)
        if len(due):  # under segment scores a redraw ends one curriculum segment and opens the next
            segments = self.cfg.commands.curriculum_score == "segment"
            if segments:
                self._close_segments(due)
            self.commands.redraw(due)
            if segments:
                self._open_segments(due)
        self.commands.follow(self.episode_length_buf.float() * self.dt)
        if self.cfg.randomization.push:
            self.events.push(self.dt)

    def _strength(self) -> float:
        """The share of the conditions a reset draws (``randomization.conditions_curriculum``)."""
        return self.curriculum.lin_fraction if self.cfg.randomization.conditions_curriculum else 1.0

    def end_iteration(self) -> dict[str, float]:
        """The end of a training iteration: the command ranges grow from the segments scored since
        the last one (``CurriculumScorer.update``), the spine assist moves to the next iteration.
        Returns what to log of them (rsl-rl logs it from ``extras["log"]``)."""
        self._iteration_step = 0
        log = self.scorer.update(self._weights)
        self.set_iteration(self.iteration + 1)
        if self._assist is not None:
            log["Train/spine_assist_stiffness"] = self.spine_assist
        return log

    def _reset_envs(self, ids: torch.Tensor) -> None:
        k = len(ids)
        g = self.generator
        self.events.randomize(ids)
        qpos = torch.from_numpy(np.array(self.sim.model.key_qpos[self.sim.home])).repeat(k, 1)
        yaw = (2 * torch.rand(k, generator=g, dtype=torch.float64) - 1) * math.pi
        if not self.cfg.random_heading:
            yaw.fill_(self.cfg.heading)
        if self.cfg.reset_mode == "stand":
            qpos[:, 2] = spec.HOME_HEIGHT
            quat = yaw_quat(yaw)
        else:
            qpos[:, 2] = self.cfg.fall_height
            if self._fall_rp is None:
                quat = random_quat(k, g)
            else:
                noise = math.radians(self.cfg.fall_orientation_noise_deg)
                jitter = (2 * torch.rand(k, 2, generator=g, dtype=torch.float64) - 1) * noise
                roll = self._fall_rp[0] + jitter[:, 0]
                pitch = self._fall_rp[1] + jitter[:, 1]
                quat = quat_mul(yaw_quat(yaw), euler_quat(roll, pitch, torch.zeros(k, dtype=torch.float64)))
        qpos[:, 3:7] = quat
        noise = (
            2 * torch.rand(k, self.num_actions, generator=g, dtype=torch.float64) - 1
        ) * self.cfg.joint_noise
        joints = self.default_joint_pos.double() + noise
        lo, hi = torch.from_numpy(self.sim.model.jnt_range[1:].copy()).T  # hinge ranges, MuJoCo order
        qadr = torch.from_numpy(self.sim.qadr)
        qpos[:, qadr] = torch.clamp(joints, lo[qadr - 7], hi[qadr - 7])
        self.sim.reset(ids.numpy(), qpos=qpos.numpy(), qvel=0.0)
        if self.bumps is not None:
            self.bumps.reset(ids.numpy(), qpos[:, :2].numpy(), self._strength())
            self.bumps.write(self.sim.mocap_pos)
        self.feet.reset(ids)
        self.episode_length_buf[ids] = 0
        self.action[ids] = 0.0
        self.last_action[ids] = 0.0
        self.commands.reset_targets(ids)
        if self.delay is not None:
            self.delay.reset(ids, strength=self._strength())
        self.commands.reset_profiles(ids)
        self.events.push_timer[ids] = self.events.push_interval(k)
        for s in self.episode_sums.values():
            s[ids] = 0.0
        self._open_segments(ids)

    def randomize_episode_lengths(self) -> None:
        """Move every robot to a random point of its current episode (rsl-rl's
        ``init_at_random_ep_len``) so that episodes end spread over time. These cut first episodes
        are not scored by the curriculum: one that runs only the last steps of an episode, standing
        while its command ramps up from zero, tracks perfectly (seen: the range grew a step at
        once when they were scored)."""
        high = int(self.max_episode_length)
        self.episode_length_buf[:] = torch.randint(0, high, (self.num_envs,), generator=self.generator)
        self.state.episode_time[:] = self.episode_length_buf.float() * self.dt
        for s in self.episode_sums.values():
            s.zero_()
        self._open_segments(torch.arange(self.num_envs))
        self.scorer.never_fresh()

    def _now(self, ids: torch.Tensor) -> torch.Tensor:
        return self.episode_length_buf[ids].float() * self.dt

    def _open_segments(self, ids: torch.Tensor) -> None:
        """Start the curriculum segment of robots whose target was just drawn (reset or resample)."""
        self.scorer.open(ids, self._now(ids), self.episode_sums, self.commands.target[ids, 0])

    def _close_segments(self, ids: torch.Tensor, fell: torch.Tensor | None = None) -> None:
        self.scorer.close(ids, self._now(ids), self.episode_sums, self._weights, fell)

    def _log_episodes(self, ids, log: dict, illegal, time_out, diverged) -> None:
        seconds = self.cfg.episode_length_s
        for name, s in self.episode_sums.items():
            log[f"Episode_Reward/{name}"] = float(s[ids].mean()) / seconds
            self.recent_rewards[name] = log[f"Episode_Reward/{name}"]
        self._close_segments(ids, fell=illegal[ids] | diverged[ids])
        n_div = int(diverged[ids].sum())
        self.diverged_total += n_div
        log.update({"Episode_Termination/illegal_contact": int(illegal[ids].sum()),
                    "Episode_Termination/time_out": int(time_out[ids].sum()),
                    "Episode_Termination/diverged": n_div,
                    "Metrics/diverged_total": self.diverged_total})  # fmt: skip

    @property
    def spine_assist(self) -> float:
        """The spine joints' assisting spring now, N·m/rad (``EnvConfig.spine_assist_stiffness``)."""
        return 0.0 if self._assist is None else self._assist.stiffness

    def set_iteration(self, iteration: int) -> None:
        """The training iteration about to collect (a resumed run's first): the spine assist's
        spring (``EnvConfig.spine_assist_stiffness``) follows it."""
        self.iteration = iteration
        if self._assist is not None:
            self._assist.set_iteration(iteration)
