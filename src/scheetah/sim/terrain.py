"""Uneven ground: box bumps a few centimetres high around each robot, its own per simulation.

Each robot of a batch has ``count`` bumps (mocap boxes of ``build.BUMP_HALF_SIZE``) on a jittered
grid of ``spacing`` around it, each of a height drawn at every reset. The patch travels with the
robot: a bump left more than half the patch behind reappears half a patch ahead (the grid wraps
around the robot), so a robot that gallops 160 m in an episode meets bumps all the way while the
simulation holds only ``count`` of them. The bumps within ``clear_radius`` of a robot's reset
position start flat, so that no foot starts inside one.
"""

from __future__ import annotations

import functools
import math
import xml.etree.ElementTree as ET

import numpy as np

from scheetah.robot import spec
from scheetah.robot.build import scene_mjcf

BUMP_HALF_SIZE: tuple[float, float, float] = (0.1, 0.1, 0.05)
"""Half sizes of a ground bump's box, m: 0.2 m square, raised by sinking less of it into the floor."""


@functools.cache
def scene_with_bumps(variant: str, count: int) -> str:
    """The robot's scene (``build.scene_mjcf``) with ``count`` bumps, hidden under the floor until
    placed. They are mocap bodies, so each simulation of a batch places its own; they collide with
    the feet alone (contact bit 2, which only the feet carry): a trunk or thigh on a bump has
    already fallen, and every other pair the collision stage skips."""
    root = ET.fromstring(scene_mjcf(variant))
    world = root.find("worldbody")
    for geom in root.iter("geom"):
        if geom.get("name", "").endswith("_foot"):
            geom.set("contype", "3")
    size = " ".join(f"{x:g}" for x in BUMP_HALF_SIZE)
    for i in range(count):
        body = ET.SubElement(world, "body", {"name": f"bump{i}", "mocap": "true", "pos": "0 0 -1"})
        ET.SubElement(body, "geom", {
            "name": f"bump{i}", "type": "box", "size": size, "contype": "0", "conaffinity": "2",
            "friction": f"{spec.FRICTION} 0.005 0.0001", "solref": f"{spec.CONTACT_TIMECONST} 1",
            "rgba": "0.45 0.42 0.38 1",
        })  # fmt: skip
    return ET.tostring(root, encoding="unicode")


class BumpField:
    """Bump positions and heights for ``num_envs`` robots, written into the batch's ``mocap_pos``."""

    def __init__(
        self,
        num_envs: int,
        count: int,
        height: tuple[float, float],
        rng: np.random.Generator,
        spacing: float = 0.5,
        clear_radius: float = 0.5,
    ):
        self.side = math.ceil(math.sqrt(count))
        self.count, self.spacing, self.clear_radius = count, spacing, clear_radius
        self.extent = self.side * spacing
        """Width of the square patch the bumps wrap around in, m."""
        self.height = height
        self.rng = rng
        grid = (np.arange(self.side) + 0.5) * spacing - self.extent / 2
        gx, gy = np.meshgrid(grid, grid, indexing="ij")
        self._grid = np.stack([gx.ravel(), gy.ravel()], axis=1)[:count]
        self.xy = np.zeros((num_envs, count, 2))
        self.top = np.zeros((num_envs, count))
        """Height of each bump's top above the floor, m."""

    def reset(self, ids: np.ndarray, centre: np.ndarray, strength: float = 1.0) -> None:
        """New bumps for robots ``ids`` around their reset positions ``centre`` ``(k, 2)``, their
        heights scaled by ``strength`` (a curriculum's share of the full heights)."""
        k = len(ids)
        if k == 0:
            return
        jitter = self.rng.uniform(-0.25, 0.25, size=(k, self.count, 2)) * self.spacing
        offsets = self._grid[None] + jitter
        self.xy[ids] = centre[:, None, :] + offsets
        top = self.rng.uniform(*self.height, size=(k, self.count)) * strength
        top[np.linalg.norm(offsets, axis=2) < self.clear_radius] = 0.0
        self.top[ids] = top

    def follow(self, robot_xy: np.ndarray) -> None:
        """Wrap every bump into the patch centred on its robot ``(num_envs, 2)``."""
        half = self.extent / 2
        rel = self.xy - robot_xy[:, None, :]
        self.xy = robot_xy[:, None, :] + (rel + half) % self.extent - half

    def write(self, mocap_pos: np.ndarray) -> None:
        """Place the boxes: each sunk so that its top stands ``top`` above the floor."""
        mocap_pos[:, : self.count, :2] = self.xy
        mocap_pos[:, : self.count, 2] = self.top - BUMP_HALF_SIZE[2]
