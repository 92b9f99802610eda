"""The batched locomotion environment: rsl-rl's ``VecEnv`` over :class:`~scheetah.sim.batch.BatchSim`.

One control step: actions -> joint targets (``q* = q_default + scale * a``) -> 4 physics substeps in
C with the motors' controllers inside the engine -> state -> foot timers -> rewards ->
terminations -> resets -> observations. Everything after the physics is vectorised torch over
the batch; nothing loops over robots.
"""

from __future__ import annotations

import math

import numpy as np
import torch
from rsl_rl.env import VecEnv
from tensordict import TensorDict

from scheetah.envs.config import EnvConfig, physics_problem
from scheetah.envs.latency import ActionDelay
from scheetah.mdp import observations as obs
from scheetah.mdp import terminations
from scheetah.mdp.commands import Curriculum, ramp
from scheetah.mdp.commands import sample as sample_commands
from scheetah.mdp.math import euler_quat, quat_mul, quat_rotate_inverse, random_quat, yaw_quat
from scheetah.mdp.state import FootTimers, State
from scheetah.robot import spec
from scheetah.sim.batch import BatchSim
from scheetah.sim.terrain import BumpField

TRACKING = (("lin", "track_lin_vel_xy_exp"), ("ang", "track_ang_vel_z_exp"))
"""The curriculum's two ranges and the tracking term that scores each."""


def _f32(a: np.ndarray) -> torch.Tensor:
    return torch.from_numpy(np.asarray(a, dtype=np.float32))


class LocomotionEnv(VecEnv):
    """``num_envs`` robots, each alone on its own floor, stepped together."""

    def __init__(self, cfg: EnvConfig | None = None):
        cfg = cfg or EnvConfig()
        spec.check_variant(cfg.robot)
        if cfg.num_envs < 1 or cfg.decimation < 1 or cfg.episode_length_s <= 0:
            raise ValueError("num_envs and decimation must be positive, episode_length_s > 0")
        if (bad := physics_problem(cfg.physics_dt, cfg.armature)) is not None:
            raise ValueError(bad)
        if cfg.reset_mode not in ("stand", "fall"):
            raise ValueError(f"unknown reset_mode {cfg.reset_mode!r}: choose stand or fall")
        self.cfg = cfg
        self.device = "cpu"
        self.sim = BatchSim(
            cfg.robot, cfg.num_envs, nthread=cfg.threads or None, substeps=cfg.decimation,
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
        self._fall_rp = self._parse_orientation(cfg.fall_orientation)
        if cfg.commands.curriculum_score not in ("episode", "segment"):
            raise ValueError(
                "commands.curriculum_score must be 'episode' or 'segment', "
                f"got {cfg.commands.curriculum_score!r}"
            )

        n, a = self.num_envs, self.num_actions
        self.default_joint_pos = torch.tensor([spec.default_angle(j) for j in self.joint_names])
        hip = cfg.hip_action_scale
        scales = [hip if spec.joint_kind(j) == "hip" else spec.action_scale(j) for j in self.joint_names]
        self.action_scale = torch.tensor(scales)
        self.ctrl_lo = _f32(self.sim.ctrl_range[:, 0])
        self.ctrl_hi = _f32(self.sim.ctrl_range[:, 1])
        self.episode_length_buf = torch.zeros(n, dtype=torch.long)
        self.action = torch.zeros(n, a)
        self.last_action = torch.zeros(n, a)
        self.command = torch.zeros(n, 3)
        self.command_target = torch.zeros(n, 3)
        self.command_timer = torch.zeros(n)
        self.lin_accel = torch.zeros(n)
        self.yaw_accel = torch.zeros(n)
        self.yaw_start = torch.zeros(n)
        c = cfg.commands
        start = c.curriculum_start if c.curriculum else 1.0
        self.curriculum = Curriculum(lin_fraction=start, ang_fraction=start)
        self._score_sums = {"lin": 0.0, "ang": 0.0}
        self._score_counts = {"lin": 0, "ang": 0}
        self._epoch = {"lin": 0, "ang": 0}  # bumped when that range grows
        # Each robot's open curriculum segment (its episode, or its command segment): the range
        # epoch its target was drawn under, its start time and the tracking sums at its start.
        self._start_epoch = {"lin": torch.zeros(n, dtype=torch.long), "ang": torch.zeros(n, dtype=torch.long)}
        self._seg_t0 = torch.zeros(n)
        self._seg_base = {"lin": torch.zeros(n), "ang": torch.zeros(n)}
        self.push_timer = torch.zeros(n)
        self.feet = FootTimers.zeros(n, debounce=cfg.contact_debounce_steps)
        self.friction = torch.full((n,), spec.FRICTION)
        # a zero-weight term adds nothing; skip it in the step (config.json still lists it)
        self.reward_terms = {k: t for k, t in cfg.rewards.items() if t.weight != 0.0}
        self.episode_sums = {name: torch.zeros(n) for name in self.reward_terms}
        self.recent_rewards: dict[str, float] = {}
        """Per-term mean episode reward (per second) of the latest episodes to end."""
        self.diverged_total = 0
        self._ctrl64 = np.zeros((n, a))
        self._gravity = torch.tensor([0.0, 0.0, -1.0]).expand(n, 3)
        self._last_joint_vel = torch.zeros(n, a)
        self._init_randomization()
        self._init_spine_assist()
        r = cfg.randomization
        self.delay = ActionDelay(n, a, r.latency_steps, self.generator) if r.latency else None
        self.bumps = BumpField(n, r.bump_count, r.bump_height, self.np_rng) if r.bumps else None
        self.jumping = torch.zeros(n, dtype=torch.bool)
        """Robots whose current target was given at once (``commands.jump_fraction``)."""
        self._last_rec = np.zeros((n, cfg.decimation, self.sim.model.nsensordata))
        self._reset_envs(torch.arange(n))
        self.state = self._read_state(self._last_rec, fresh=torch.ones(n, dtype=torch.bool))
        self.obs_dims = {g: obs.dims(t, a) for g, t in obs.GROUPS.items()}

    # -- VecEnv ---------------------------------------------------------------------------------

    def get_observations(self) -> TensorDict:
        return self._observations(self.state)

    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        actions = torch.nan_to_num(actions.detach().to("cpu", torch.float32), nan=0.0)
        actions = actions.clamp(-self.cfg.action_clip, self.cfg.action_clip)
        self.last_action = self.action
        self.action = actions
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
        c = self.cfg.commands
        # A target drawn at a reset in this step starts its resample_s from the next step.
        self.command_timer -= self.dt
        self.command_timer[just_reset] += self.dt
        due = (self.command_timer <= 0).nonzero().squeeze(1)
        if len(due):
            segments = c.curriculum_score == "segment"
            if segments:
                self._close_segments(due)
            self.command_target[due] = self._sample_targets(len(due))
            self.command_timer[due] = c.resample_s
            self._draw_jumps(due)
            if segments:
                self._open_segments(due)
        target = self.command_target.clone()
        waiting = self.episode_length_buf.float() * self.dt < self.yaw_start
        target[:, 2] *= ~waiting
        if c.ramp:
            a_max = torch.stack([self.lin_accel, self.lin_accel, self.yaw_accel], dim=1)
            ramped = ramp(self.command, target, a_max, self.dt)
            self.command[:] = (
                torch.where(self.jumping[:, None], target, ramped) if c.jump_fraction else ramped
            )
        else:
            self.command[:] = target
        if self.cfg.randomization.push:
            self.push_timer -= self.dt
            due = (self.push_timer <= 0).nonzero().squeeze(1)
            if len(due):
                v = self.cfg.randomization.push_velocity
                kick = (2 * torch.rand(len(due), 2, generator=self.generator) - 1) * v
                self.sim.qvel[due.numpy(), :2] += kick.double().numpy()
                self.push_timer[due] = self._push_interval(len(due))

    def _draw_jumps(self, ids: torch.Tensor) -> None:
        """Which of these robots' new targets jump instead of ramping (no draw at all when none
        may: the random stream stays that of a run without jumps)."""
        if self.cfg.commands.jump_fraction > 0:
            draw = torch.rand(len(ids), generator=self.generator)
            self.jumping[ids] = draw < self.cfg.commands.jump_fraction

    def _sample_targets(self, k: int) -> torch.Tensor:
        cur = self.curriculum
        return sample_commands(self.cfg.commands, k, self.generator, cur.lin_fraction, cur.ang_fraction)

    def _uniform(self, k: int, bounds: tuple[float, float]) -> torch.Tensor:
        lo, hi = bounds
        return lo + (hi - lo) * torch.rand(k, generator=self.generator)

    def update_curriculum(self) -> dict[str, float]:
        """Grow the command ranges from the episodes ended since the last call (once per training
        iteration); returns the curriculum's state for logging, with each range's score (mean
        episodic tracking reward over its maximum) when episodes were scored."""
        c = self.cfg.commands
        scores: dict[str, float | None] = {}
        if c.curriculum:
            for key, term in TRACKING:
                weight = self.reward_terms[term].weight if term in self.reward_terms else 0.0
                n = self._score_counts[key]
                scores[key] = self._score_sums[key] / n if weight and n else None
            before = (self.curriculum.lin_fraction, self.curriculum.ang_fraction)
            self.curriculum.update(c, scores["lin"], scores["ang"])
            self._epoch["lin"] += int(self.curriculum.lin_fraction != before[0])
            self._epoch["ang"] += int(self.curriculum.ang_fraction != before[1])
        self._score_sums = {"lin": 0.0, "ang": 0.0}
        self._score_counts = {"lin": 0, "ang": 0}
        state = {
            "Curriculum/lin_fraction": self.curriculum.lin_fraction,
            "Curriculum/ang_fraction": self.curriculum.ang_fraction,
            "Curriculum/max_lin_vel_x": c.lin_vel_x[1] * self.curriculum.lin_fraction,
            "Curriculum/max_ang_vel_z": c.ang_vel_z[1] * self.curriculum.ang_fraction,
        }
        # The scores say whether a range waits for fresh episodes (score above its threshold, no
        # fresh episode ended yet) or for the policy (score under it); absent: no episode scored.
        for key, score in scores.items():
            if score is not None:
                state[f"Curriculum/{key}_score"] = score
        return state

    def _push_interval(self, k: int) -> torch.Tensor:
        lo, hi = self.cfg.randomization.push_interval_s
        return lo + (hi - lo) * torch.rand(k, generator=self.generator)

    # -- resets ---------------------------------------------------------------------------------

    @staticmethod
    def _parse_orientation(text: str) -> tuple[float, float] | None:
        if text == "random":
            return None
        try:
            roll, pitch = (math.radians(float(x)) for x in text.split(","))
        except ValueError:
            raise ValueError(
                f"fall_orientation must be 'random' or 'ROLL,PITCH' in degrees, got {text!r}"
            ) from None
        return roll, pitch

    def _reset_envs(self, ids: torch.Tensor) -> None:
        k = len(ids)
        g = self.generator
        self._randomize(ids)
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
            self.bumps.reset(ids.numpy(), qpos[:, :2].numpy())
            self.bumps.write(self.sim.mocap_pos)
        self.feet.reset(ids)
        self.episode_length_buf[ids] = 0
        self.action[ids] = 0.0
        self.last_action[ids] = 0.0
        c = self.cfg.commands
        self.command_target[ids] = self._sample_targets(k)
        self.command[ids] = 0.0 if c.ramp else self.command_target[ids]
        self._draw_jumps(ids)
        if self.delay is not None:
            self.delay.reset(ids)
        self.command_timer[ids] = c.resample_s
        self.lin_accel[ids] = self._uniform(k, c.lin_accel)
        self.yaw_accel[ids] = self._uniform(k, c.yaw_accel)
        self.yaw_start[ids] = self._uniform(k, c.yaw_delay_s)
        self.push_timer[ids] = self._push_interval(k)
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
        for key, _ in TRACKING:
            self._start_epoch[key][:] = -1  # no range's epoch: never fresh

    def _open_segments(self, ids: torch.Tensor) -> None:
        """Start the curriculum segment of robots whose target was just drawn (reset or resample)."""
        self._seg_t0[ids] = self.episode_length_buf[ids].float() * self.dt
        for key, term in TRACKING:
            self._start_epoch[key][ids] = self._epoch[key]
            if term in self.episode_sums:
                self._seg_base[key][ids] = self.episode_sums[term][ids]

    def _close_segments(self, ids: torch.Tensor, fell: torch.Tensor | None = None) -> None:
        """Score the ending segments of ``ids``: tracking reward over its maximum. A segment that
        ran its course (new target, time-out) is scored over its length; one cut by a fall (``fell``)
        over the length it would have run, so the fall loses the rest. With fresh scores, only
        segments whose targets were drawn under the current range count."""
        c = self.cfg.commands
        elapsed = self.episode_length_buf[ids].float() * self.dt - self._seg_t0[ids]
        if fell is not None and fell.any():
            left = self.cfg.episode_length_s - self._seg_t0[ids]
            if c.curriculum_score == "segment":
                left = torch.minimum(left, torch.tensor(c.resample_s))
            elapsed = torch.where(fell, left, elapsed)
        for key, term in TRACKING:
            scored = torch.ones(len(ids), dtype=torch.bool)
            if c.curriculum_fresh_scores:  # only targets drawn under the current range
                scored = self._start_epoch[key][ids] == self._epoch[key]
            weight = self.reward_terms[term].weight if term in self.reward_terms else 0.0
            if weight:
                gained = self.episode_sums[term][ids] - self._seg_base[key][ids]
                self._score_sums[key] += float((gained / (weight * elapsed.clamp_min(self.dt)))[scored].sum())
            self._score_counts[key] += int(scored.sum())

    def _log_episodes(self, ids, log: dict, illegal, time_out, diverged) -> None:
        seconds = self.cfg.episode_length_s
        for name, s in self.episode_sums.items():
            log[f"Episode_Reward/{name}"] = float(s[ids].mean()) / seconds
            self.recent_rewards[name] = log[f"Episode_Reward/{name}"]
        self._close_segments(ids, fell=illegal[ids] | diverged[ids])
        log["Episode_Termination/illegal_contact"] = int(illegal[ids].sum())
        log["Episode_Termination/time_out"] = int(time_out[ids].sum())
        n_div = int(diverged[ids].sum())
        log["Episode_Termination/diverged"] = n_div
        self.diverged_total += n_div
        log["Metrics/diverged_total"] = self.diverged_total

    # -- training aid ---------------------------------------------------------------------------

    def _init_spine_assist(self) -> None:
        cfg, m = self.cfg, self.sim.model
        self.spine_assist = 0.0
        """The spine joints' assisting spring now, N·m/rad (``EnvConfig.spine_assist_stiffness``)."""
        spine = [j for j in self.joint_names if spec.joint_kind(j) == "spine"]
        if cfg.spine_assist_stiffness <= 0 or not spine:
            self._assist = None
            return
        if cfg.spine_assist_stiffness > 1e5 or cfg.spine_assist_iterations < 1:
            raise ValueError("spine_assist_stiffness must be at most 1e5 with spine_assist_iterations >= 1")
        b = self.sim.batch
        self._assist = (
            b.expand("jnt_stiffness"), b.expand("dof_damping"),
            [m.joint(j).id for j in spine], [int(m.joint(j).dofadr[0]) for j in spine],
        )  # fmt: skip
        self.set_iteration(0)

    def set_iteration(self, iteration: int) -> None:
        """Tell the environment the training iteration (once per iteration): the spine assist's
        spring follows it."""
        if self._assist is None:
            return
        cfg = self.cfg
        frac = iteration / cfg.spine_assist_iterations
        k = cfg.spine_assist_stiffness * 0.01**frac if frac < 1 else 0.0
        stiffness, damping, jnt, dof = self._assist
        stiffness[:, jnt] = k
        damping[:, dof] = self.sim.model.dof_damping[dof] + 0.02 * k
        self.spine_assist = k

    # -- domain randomisation -------------------------------------------------------------------

    def _init_randomization(self) -> None:
        r, m, b = self.cfg.randomization, self.sim.model, self.sim.batch
        self._dr = {}
        if r.friction:
            self._dr["geom_friction"] = b.expand("geom_friction")
        if r.base_mass or r.link_mass or r.com:
            self._dr["body_mass"] = b.expand("body_mass")
            self._dr["body_inertia"] = b.expand("body_inertia")
            self._dr["body_ipos"] = b.expand("body_ipos")
        if r.gains:
            self._dr["actuator_gainprm"] = b.expand("actuator_gainprm")
        self._nominal = {k: getattr(m, k).copy() for k in self._dr}
        self._base_body = m.body("trunk_front").id

    def _randomize(self, ids: torch.Tensor) -> None:
        if not self._dr:
            return
        r, rng, idx = self.cfg.randomization, self.np_rng, ids.numpy()
        k = len(idx)
        if r.friction:
            mu = rng.uniform(*r.friction_range, size=k)
            self._dr["geom_friction"][idx, :, 0] = mu[:, None]  # robot and floor: the contact's max
            self.friction[ids] = torch.from_numpy(mu).float()
        if "body_mass" in self._dr:
            mass = np.repeat(self._nominal["body_mass"][None], k, 0)
            inertia = np.repeat(self._nominal["body_inertia"][None], k, 0)
            ipos = np.repeat(self._nominal["body_ipos"][None], k, 0)
            base = self._base_body
            if r.link_mass:
                scale = rng.uniform(*r.link_mass_scale, size=(k, mass.shape[1]))
                scale[:, : base + 1] = 1.0  # world and base are not links
                mass *= scale
                inertia *= scale[:, :, None]
            if r.base_mass:
                added = rng.uniform(*r.base_mass_range, size=k)
                ratio = (mass[:, base] + added) / mass[:, base]
                mass[:, base] *= ratio
                inertia[:, base] *= ratio[:, None]
            if r.com:
                ipos[:, base] += rng.uniform(-r.com_range, r.com_range, size=(k, 3))
            self._dr["body_mass"][idx] = mass
            self._dr["body_inertia"][idx] = inertia
            self._dr["body_ipos"][idx] = ipos
            self.sim.batch.set_const(idx)
        if r.gains:
            gain = np.repeat(self._nominal["actuator_gainprm"][None], k, 0)
            gain[:, :, 4] *= rng.uniform(*r.gain_scale, size=(k, gain.shape[1]))  # kp
            gain[:, :, 6] *= rng.uniform(*r.gain_scale, size=(k, gain.shape[1]))  # kd
            self._dr["actuator_gainprm"][idx] = gain
