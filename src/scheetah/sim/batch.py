"""The batched MuJoCo stepper: thousands of robots stepped in C on every core, no RL in it.

A thin layer over ``mujoco.batch.Batch`` (persistent thread pool, the Global Interpreter Lock
released while stepping). It owns the index maps from the canonical joint order to MuJoCo's
addresses and the sensor slices, and it tells which robots diverged.
"""

from __future__ import annotations

import os

import mujoco
import numpy as np
from mujoco import batch

from scheetah.robot import build, spec


def default_threads() -> int:
    """Threads for the physics: every core this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


class BatchSim:
    """``num_envs`` independent robots (each alone on its own floor) of one variant.

    State arrays (``qpos``, ``qvel``, ``ctrl``) are live views: writing them changes the
    simulation at its next call. ``step`` returns the sensor readings of every substep.
    """

    def __init__(
        self,
        robot: str,
        num_envs: int,
        nthread: int | None = None,
        substeps: int = 4,
        timestep: float | None = None,
        armature: float | None = None,
        bumps: int = 0,
    ):
        spec.check_variant(robot)
        if num_envs < 1:
            raise ValueError(f"num_envs must be at least 1, got {num_envs}")
        self.robot = robot
        if bumps:
            from scheetah.sim.terrain import scene_with_bumps

            self.model = mujoco.MjModel.from_xml_string(scene_with_bumps(robot, bumps))
        else:
            self.model = build.load_model(robot)
        m = self.model
        if timestep is not None:
            m.opt.timestep = timestep
        if armature is not None:
            m.dof_armature[[m.joint(n).dofadr[0] for n in spec.joint_names(robot)]] = armature
        self.num_envs = num_envs
        self.substeps = substeps
        self.nthread = max(1, min(nthread or default_threads(), num_envs))
        self.batch = batch.Batch(self.model, nsim=num_envs, nthread=self.nthread)
        # Non-persistent batches fill bound fields only for fields bound before a call: bind all now.
        self.qpos = self.batch.bind("qpos")
        self.qvel = self.batch.bind("qvel")
        self.ctrl = self.batch.bind("ctrl")
        self.actuator_force = self.batch.bind("actuator_force")
        self.mocap_pos = self.batch.bind("mocap_pos") if bumps else None
        m = self.model
        self.joint_names = spec.joint_names(robot)
        self.qadr = np.array([m.joint(n).qposadr[0] for n in self.joint_names])
        self.vadr = np.array([m.joint(n).dofadr[0] for n in self.joint_names])
        # actuators are declared in the canonical order (the builder guarantees it)
        assert [m.actuator(i).name for i in range(m.nu)] == list(self.joint_names)
        self.ctrl_range = m.actuator_ctrlrange.copy()
        self.home = m.key("home").id
        adr = lambda name: int(m.sensor(name).adr[0])  # noqa: E731
        # The builder lays the contact sensors out back to back (feet: found + 3 force values,
        # then one count per geom), so they are read with basic slices: views, no copies.
        first, g = adr(f"{spec.LEGS[0]}_contact"), len(spec.CONTACT_GEOMS)
        assert [adr(f"{leg}_contact") for leg in spec.LEGS] == list(range(first, first + 16, 4))
        assert [adr(f"{c}_contact") for c in spec.CONTACT_GEOMS] == list(range(first + 16, first + 16 + g))
        self.foot_found = slice(first, first + 16, 4)
        self.foot_force = slice(first + 1, first + 17, 4)  # the normal force follows the count
        self.body_found = slice(first + 16, first + 16 + g)
        fv = adr(f"{spec.LEGS[0]}_foot_vel")
        assert [adr(f"{leg}_foot_vel") for leg in spec.LEGS] == list(range(fv, fv + 12, 3))
        self.foot_vel = slice(fv, fv + 12)
        self._sensor_buf = {"sensordata": np.zeros((num_envs, substeps, m.nsensordata))}
        self._warnings = np.zeros(num_envs, dtype=np.int64)
        self._failed: np.ndarray | None = None
        self.reset()

    # -- stepping -------------------------------------------------------------------------------

    def step(self) -> np.ndarray:
        """Advance every robot ``substeps`` physics steps with the current ``ctrl``.

        Returns the sensor data recorded after each substep, ``(num_envs, substeps, nsensordata)``.
        A robot that raises a MuJoCo error keeps its state and is reported by :meth:`diverged`.
        """
        try:
            out = self.batch.rollout(self.substeps, record=["sensordata"], out=self._sensor_buf)
            self._failed = None
        except batch.SimulationError as exc:  # only the failing robots stop; the rest ran
            out = self._sensor_buf
            self._failed = np.asarray(exc.ids)
        return out["sensordata"]

    def warning_counts(self) -> np.ndarray:
        """Total MuJoCo warnings raised so far by each robot, ``(num_envs,)``."""
        return self.batch.warning[:, :, 1].sum(axis=1)

    def diverged(self, qvel_limit: float = 1e3) -> np.ndarray:
        """Robots whose state is non-finite or absurd, that raised a warning since the last call,
        or that MuJoCo failed: a boolean mask."""
        bad = ~np.isfinite(self.qpos).all(1)
        bad |= ~(np.abs(self.qvel).max(1) <= qvel_limit)  # NaN compares false: caught here too
        counts = self.warning_counts()
        bad |= counts > self._warnings
        self._warnings = counts
        if self._failed is not None:
            bad[self._failed] = True
        return bad

    # -- resets ---------------------------------------------------------------------------------

    def reset(
        self, ids: np.ndarray | None = None, qpos: np.ndarray | None = None, qvel: np.ndarray | None = None
    ):
        """Reset robots to ``home`` (all when ``ids`` is None), then set ``qpos``/``qvel`` rows if
        given, and recompute their derived quantities."""
        ids_arg = None if ids is None else np.asarray(ids, dtype=np.int64)
        if ids_arg is not None and ids_arg.size == 0:
            return
        self.batch.reset(ids_arg, keyframe=self.home, stage=mujoco.mjtStage.mjSTAGE_NONE)
        rows = slice(None) if ids_arg is None else ids_arg
        if qpos is not None:
            self.qpos[rows] = qpos
        if qvel is not None:
            self.qvel[rows] = qvel
        self.batch.forward(ids_arg)
        self._warnings = self.warning_counts()
        self._failed = None
