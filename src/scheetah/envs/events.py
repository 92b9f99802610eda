"""Events of the environment besides its resets: domain randomisation at every reset, pushes.

Each part is switched in ``DomainRandConfig``; what it draws comes from the environment's own
generators, in the order the environment calls these, so a seed gives the same robots.
"""

from __future__ import annotations

import numpy as np
import torch

from scheetah.envs.config import DomainRandConfig
from scheetah.robot import spec
from scheetah.sim.base import SimLayout


class DomainRandomizer:
    """Per-robot physics drawn at every reset (``randomize``) and pushes now and then (``push``)."""

    def __init__(
        self, sim: SimLayout, cfg: DomainRandConfig, np_rng: np.random.Generator, generator: torch.Generator,
        curriculum=None,
    ):  # fmt: skip
        self.sim, self.cfg, self.np_rng, self.generator = sim, cfg, np_rng, generator
        self.curriculum = curriculum
        """The env's ``Curriculum`` (its ``lin_fraction`` scales ``friction_curriculum``)."""
        n = sim.num_envs
        self.friction = torch.full((n,), spec.FRICTION)
        """Each robot's foot-floor friction coefficient now."""
        self.push_timer = torch.zeros(n)
        r, m = cfg, sim.model
        self.fields = {}
        if r.friction:
            self.fields["geom_friction"] = sim.expand("geom_friction")
        if r.base_mass or r.link_mass or r.com:
            self.fields["body_mass"] = sim.expand("body_mass")
            self.fields["body_inertia"] = sim.expand("body_inertia")
            self.fields["body_ipos"] = sim.expand("body_ipos")
        if r.gains:
            self.fields["actuator_gainprm"] = sim.expand("actuator_gainprm")
        self.nominal = {k: getattr(m, k).copy() for k in self.fields}
        self.base_body = m.body("trunk_front").id

    def randomize(self, ids: torch.Tensor) -> None:
        """New friction, masses, centre of mass and gains for robots ``ids`` (numpy's generator)."""
        if not self.fields:
            return
        r, rng, idx = self.cfg, self.np_rng, ids.numpy()
        k = len(idx)
        if r.friction:
            lo, hi = r.friction_range
            if r.friction_curriculum and self.curriculum is not None:
                lo = hi - (hi - lo) * self.curriculum.lin_fraction
            mu = rng.uniform(lo, hi, size=k)
            self.fields["geom_friction"][idx, :, 0] = mu[:, None]  # robot and floor: the contact's max
            self.friction[ids] = torch.from_numpy(mu).float()
        if "body_mass" in self.fields:
            mass = np.repeat(self.nominal["body_mass"][None], k, 0)
            inertia = np.repeat(self.nominal["body_inertia"][None], k, 0)
            ipos = np.repeat(self.nominal["body_ipos"][None], k, 0)
            base = self.base_body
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
            self.fields["body_mass"][idx] = mass
            self.fields["body_inertia"][idx] = inertia
            self.fields["body_ipos"][idx] = ipos
            self.sim.set_const(idx)
        if r.gains:
            gain = np.repeat(self.nominal["actuator_gainprm"][None], k, 0)
            gain[:, :, 4] *= rng.uniform(*r.gain_scale, size=(k, gain.shape[1]))  # kp
            gain[:, :, 6] *= rng.uniform(*r.gain_scale, size=(k, gain.shape[1]))  # kd
            self.fields["actuator_gainprm"][idx] = gain
        self.sim.fields_written()

    def push_interval(self, k: int) -> torch.Tensor:
        """Seconds until each of ``k`` robots' next push."""
        lo, hi = self.cfg.push_interval_s
        return lo + (hi - lo) * torch.rand(k, generator=self.generator)

    def push(self, dt: float) -> None:
        """Advance the push timers one control step; robots whose timer ran out get a horizontal
        velocity change of up to ``push_velocity`` on each axis."""
        self.push_timer -= dt
        due = (self.push_timer <= 0).nonzero().squeeze(1)
        if len(due):
            v = self.cfg.push_velocity
            kick = (2 * torch.rand(len(due), 2, generator=self.generator) - 1) * v
            self.sim.qvel[due.numpy(), :2] += kick.double().numpy()
            self.push_timer[due] = self.push_interval(len(due))


class SpineAssist:
    """A training aid (``EnvConfig.spine_assist_stiffness``): a spring on each spine joint towards
    straight, with a damper of 2 % of it, held for ``spine_assist_hold`` iterations, then fading
    geometrically to 1 % over ``spine_assist_iterations`` and then gone."""

    def __init__(self, sim: SimLayout, stiffness: float, iterations: int, spine: list[str], hold: int = 0):
        m = sim.model
        self.hold = hold
        self.sim, self.start, self.iterations, self.nominal_damping = (
            sim,
            stiffness,
            iterations,
            m.dof_damping,
        )
        self.jnt_stiffness, self.dof_damping = sim.expand("jnt_stiffness"), sim.expand("dof_damping")
        self.jnt = [m.joint(j).id for j in spine]
        self.dof = [int(m.joint(j).dofadr[0]) for j in spine]
        self.stiffness = 0.0
        self.set_iteration(0)

    @classmethod
    def of(cls, sim: SimLayout, cfg) -> SpineAssist | None:
        """The assist ``cfg`` (an ``EnvConfig``) asks for, or None (off, or no spine joints)."""
        spine = [j for j in sim.joint_names if spec.joint_kind(j) == "spine"]
        if cfg.spine_assist_stiffness <= 0 or not spine:
            return None
        if cfg.spine_assist_stiffness > 1e5 or cfg.spine_assist_iterations < 1:
            raise ValueError("spine_assist_stiffness must be at most 1e5 with spine_assist_iterations >= 1")
        return cls(sim, cfg.spine_assist_stiffness, cfg.spine_assist_iterations, spine, cfg.spine_assist_hold)

    def set_iteration(self, iteration: int) -> None:
        frac = max(0, iteration - self.hold) / self.iterations
        k = self.start * 0.01**frac if frac < 1 else 0.0
        self.jnt_stiffness[:, self.jnt] = k
        self.dof_damping[:, self.dof] = self.nominal_damping[self.dof] + 0.02 * k
        self.sim.fields_written()
        self.stiffness = k
