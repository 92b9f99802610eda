"""What both physics backends share: the robot's model as the env asks for it, and the index maps
from the canonical joint order to MuJoCo's addresses and sensor slices.

A backend (:class:`~scheetah.sim.batch.BatchSim` on C MuJoCo, :class:`~scheetah.sim.warp.WarpSim`
on MuJoCo Warp) exposes the same state arrays (``qpos``, ``qvel``, ``ctrl``, ``actuator_force``,
``mocap_pos``: numpy arrays, live between steps), ``step``, ``reset``, ``diverged``, and the
per-robot model fields that ``envs.events`` randomises (``expand``, ``set_const``).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from scheetah import checks as C
from scheetah.robot import build, spec
from scheetah.sim import BACKENDS


def device_ok(text: str) -> bool:
    """``cpu``, ``cuda`` or ``cuda:N``."""
    return text in ("cpu", "cuda") or (text.startswith("cuda:") and text[5:].isdigit())


BACKEND_RULES: dict[str, C.Rule] = {
    "backend": C.one_of(*BACKENDS),
    "device": C.that(device_ok, "must be cpu, cuda or cuda:N"),
}


@dataclass(frozen=True)
class BackendOptions(C.Checked):
    """Which engine simulates, and where: the options every command that simulates shares."""

    RULES = BACKEND_RULES

    backend: str = "mujoco"
    """Physics engine: mujoco (C MuJoCo on the CPU's cores) or warp (MuJoCo Warp; pip install
    'scheetah[gpu]')."""
    device: str = "cpu"
    """Where the warp backend simulates: cuda, cuda:N, or cpu (Warp's CPU device: for tests)."""


def load_model(robot: str, timestep: float | None, armature: float | None, bumps: int) -> mujoco.MjModel:
    """The robot's scene as the env configures it: its physics step, the joints' armature, and
    ``bumps`` ground bumps (``sim.terrain``)."""
    spec.check_variant(robot)
    if bumps:
        from scheetah.sim.terrain import scene_with_bumps

        m = mujoco.MjModel.from_xml_string(scene_with_bumps(robot, bumps))
    else:
        m = build.load_model(robot)
    if timestep is not None:
        m.opt.timestep = timestep
    if armature is not None:
        m.dof_armature[[m.joint(n).dofadr[0] for n in spec.joint_names(robot)]] = armature
        # the constants compiled from the file's armature (the joints' inverse weights, which scale
        # the contact solver's regularisation) must follow the new one, as they do in a model
        # compiled from a file with it (`scheetah model export`) and after the env's mass draws
        mujoco.mj_setConst(m, mujoco.MjData(m))
    return m


class SimLayout:
    """Where the env's quantities live in the model: set by each backend's constructor."""

    robot: str
    model: mujoco.MjModel
    num_envs: int
    substeps: int
    qpos: np.ndarray
    qvel: np.ndarray

    def _bind_layout(self) -> None:
        m = self.model
        self.joint_names = spec.joint_names(self.robot)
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
        self._failed: np.ndarray | None = None

    def fields_written(self) -> None:
        """Tell the engine that arrays from ``expand`` were written (C MuJoCo's are live views: a
        no-op; MuJoCo Warp uploads them before its next launch)."""

    def warning_counts(self) -> np.ndarray:
        """Total engine warnings raised so far by each robot, ``(num_envs,)``."""
        return np.zeros(self.num_envs, dtype=np.int64)

    def diverged(self, qvel_limit: float = 1e3) -> np.ndarray:
        """Robots whose state is non-finite or absurd, that raised a warning since the last call,
        or that the engine failed: a boolean mask."""
        bad = ~np.isfinite(self.qpos).all(1)
        bad |= ~(np.abs(self.qvel).max(1) <= qvel_limit)  # NaN compares false: caught here too
        counts = self.warning_counts()
        bad |= counts > self._warnings
        self._warnings = counts
        if self._failed is not None:
            bad[self._failed] = True
        return bad
