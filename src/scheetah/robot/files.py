"""The committed model folders (Menagerie layout), written from the spec and checked by a test."""

from __future__ import annotations

import textwrap
from pathlib import Path

from scheetah.robot import spec
from scheetah.robot.build import TIMESTEP, iter_bodies, robot_mjcf, robot_urdf, scene_mjcf
from scheetah.robot.spec import VARIANTS

_WHAT = {
    "spine": "S-Cheetah, a quadruped whose trunk is two rigid halves joined by a 3-DOF active spine "
    "(yaw, pitch and roll joints in series, front to rear): 15 actuated joints on a free-floating "
    "base, the front trunk.",
    "rigid": "The rigid-trunk twin of S-Cheetah, the paper's baseline: the same robot, masses and "
    "legs, with its three spine joints removed and the trunk welded straight. 12 actuated joints on "
    "a free-floating base, the front trunk.",
}


def _num(x: float) -> str:
    return f"{x:g}"


def model_readme(variant: str) -> str:
    """The model folder's README: what the model is, where its numbers come from, its units, mass,
    joints, actuators and files, all read from the spec."""
    name = f"scheetah_{variant}"
    tree = spec.robot()
    joints = {b.joint.name: b.joint for b in iter_bodies(tree) if b.joint is not None}
    names = spec.joint_names(variant)
    mass = sum(m.mass for b in iter_bodies(tree) for m in b.masses)
    lines = [
        f"# `{name}`",
        "",
        textwrap.fill(_WHAT[variant], 100),
        "",
        "Generated from `src/scheetah/robot/spec.py`, the one source of the robot's numbers, by",
        "`scheetah model write`; a test fails when these files differ from what the spec gives. Edit the",
        "spec, not these files.",
        "",
        "## Provenance",
        "",
        "The numbers come from Li and Bai (ShanghaiTech University), *S-Cheetah: A Novel Quadrupedal",
        "Robot with a 3-DOF Active Spine Learning Agile Locomotion*, and the authors' public training",
        "code (Apache-2.0), as collected in [`docs/paper.md`](../../docs/paper.md). No file of that",
        "release is copied. The collision shapes (boxes, capsules and sphere feet, no meshes), the motor",
        "armature and the contact stiffness are chosen here; `spec.py` says why, and",
        "[`docs/robot.md`](../../docs/robot.md) lists where the model departs from the sources.",
        "",
        "## Units and frames",
        "",
        "SI throughout: lengths in m, masses in kg, time in s, angles in rad, torques in N·m, gains in",
        "N·m/rad and N·m·s/rad, armature in kg·m². Frames: x forward, y left, z up, given with every",
        "joint at zero angle.",
        "",
        f"- Total mass: {mass:.2f} kg, in {sum(1 for _ in iter_bodies(tree))} bodies.",
        "- Base: `trunk_front` with the free joint `root`; IMU site `imu` at its origin.",
        f"- Keyframe `home`: base at {_num(spec.HOME_HEIGHT)} m, every joint at its default angle.",
        f"- Physics step of the MJCF: {_num(TIMESTEP)} s (`implicitfast`).",
        "",
        "## Joints",
        "",
        "In the order of `ctrl` and of every policy action. What each sign means:",
        "[`docs/robot.md`](../../docs/robot.md#joints-and-their-signs).",
        "",
        "| joint | axis | range (rad) | default angle (rad) |",
        "| --- | --- | --- | --- |",
    ]
    lines += _joint_rows(names, joints)
    lines += [
        "",
        "## Actuators",
        "",
        "One MuJoCo `dcmotor` per joint, named after it, with the motor's on-board PD position loop:",
        "`ctrl` is the target angle (rad), the torque kp (target − q) − kd q̇, clamped at the torque",
        "limit and falling linearly to zero at the no-load speed (the DC motor's torque-speed line). The",
        "URDF gives the same torque limit and speed as each joint's `effort` and `velocity`.",
        "",
        "| actuator | joint | torque limit (N·m) | no-load speed (rad/s) | Kp (N·m/rad) | Kd (N·m·s/rad) "
        "| armature (kg·m²) |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    lines += _actuator_rows(names, joints)
    lines += _files_and_license(name)
    return "\n".join(lines)


def _joint_rows(names, joints) -> list[str]:
    rows = []
    for j in names:
        lo, hi = joints[j].range
        rows.append(f"| `{j}` | {joints[j].axis} | {_num(lo)} … {_num(hi)} | {_num(spec.default_angle(j))} |")
    return rows


def _actuator_rows(names, joints) -> list[str]:
    rows = []
    for j in names:
        m = joints[j].motor
        rows.append(
            f"| `{j}` | `{j}` | {_num(m.stall_torque)} | {_num(m.no_load_speed)} | {_num(m.kp)} "
            f"| {_num(m.kd)} | {_num(m.armature)} |"
        )
    return rows


def _files_and_license(name: str) -> list[str]:
    return [
        "",
        "## Files",
        "",
        "| file | what it is |",
        "| --- | --- |",
        f"| `scene.xml` | the robot on a floor, with light and sky: includes `{name}.xml`; load this one |",
        f"| `{name}.xml` | the robot alone (MJCF): bodies, joints, actuators, sensors, the `home` keyframe |",
        f"| `{name}.urdf` | the same robot as URDF, for other engines (it loads with `pybullet.loadURDF`) |",
        "",
        "```python",
        "import mujoco",
        "",
        f'model = mujoco.MjModel.from_xml_path("models/{name}/scene.xml")',
        "```",
        "",
        "## License",
        "",
        "Apache-2.0, as the rest of this repository.",
        "",
    ]


def model_files() -> dict[str, str]:
    """Relative path -> text of every generated model file."""
    files: dict[str, str] = {}
    for variant in VARIANTS:
        folder = f"scheetah_{variant}"
        files[f"{folder}/scheetah_{variant}.xml"] = robot_mjcf(variant)
        files[f"{folder}/scene.xml"] = scene_mjcf(variant, include=f"scheetah_{variant}.xml")
        files[f"{folder}/scheetah_{variant}.urdf"] = robot_urdf(variant)
        files[f"{folder}/README.md"] = model_readme(variant)
    return files


def write_model_files(root: Path) -> list[Path]:
    """Write every model file under ``root``; return the paths written."""
    written = []
    for rel, text in model_files().items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
        written.append(path)
    return written
