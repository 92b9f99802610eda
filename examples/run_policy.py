"""Run an exported scheetah policy in MuJoCo with nothing but mujoco, onnxruntime and numpy.

    scheetah model export --robot spine --format mjcf --out spine.xml
    python examples/run_policy.py --model spine.xml --policy policies/gallop-spine --vx 3 --seconds 8

Every fact about the policy comes from its ``policy.json``: the observation layout (term names,
sizes, scales), the joint order, the default joint positions, the action scale and clip, the
control and physics steps and the armature. The robot starts standing at the model's ``home``
keyframe, the command ramps from 0 to (vx, vy, wz) at ``--accel`` (paper eq. 1), and the mean
forward speed of the base over the last ``--window`` seconds is printed, measured as
``scheetah eval track`` measures it (the base frame's x velocity after each control step).

Observations are built as the training environment builds them, without noise (the noise is
a training device; evaluation has none):

- ``base_lin_vel``: the free joint's linear velocity (MuJoCo gives it in the world frame) rotated
  into the base body's frame;
- ``base_ang_vel``: the free joint's angular velocity (MuJoCo gives it in the body frame already);
- ``projected_gravity``: the unit vector (0, 0, -1) in the base frame;
- ``velocity_command``: the ramped command (v_x, v_y, ω_z);
- ``joint_pos_rel``, ``joint_vel``: joint angles minus the defaults, joint velocities, in the
  policy's joint order;
- ``last_action``: the policy's own previous output, clipped to ±action_clip (zero at the start).

Each term is multiplied by its scale. The action becomes the joint targets
``clip(default + action_scale * clip(action, ±action_clip), ctrlrange)``, held for ``decimation``
physics steps; the motors' PD controllers and torque-speed limits are in the model's actuators.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import mujoco
import numpy as np
import onnxruntime as ort

GRAVITY = np.array([0.0, 0.0, -1.0])


def load_model(path: str, desc: dict) -> mujoco.MjModel:
    """The MJCF with the policy's physics: its time step and armature (the exported model carries
    the robot spec's 2.5 ms and 0.002 kg m², which some policies were not trained on), and its
    solver settings where policy.json records them (older files do not: the model's own are kept)."""
    model = mujoco.MjModel.from_xml_path(path)
    model.opt.timestep = float(desc["physics_dt"])
    solver = desc.get("solver") or {}
    if "integrator" in solver:
        model.opt.integrator = getattr(mujoco.mjtIntegrator, "mjINT_" + solver["integrator"].upper())
    if "cone" in solver:
        model.opt.cone = getattr(mujoco.mjtCone, "mjCONE_" + solver["cone"].upper())
    for key in ("iterations", "ls_iterations"):
        if key in solver:
            setattr(model.opt, key, int(solver[key]))
    if desc.get("armature") is not None:  # None: the policy ran on the model's own armature
        for name in desc["joint_order"]:
            model.dof_armature[model.joint(name).dofadr[0]] = float(desc["armature"])
        # what MuJoCo compiled from the file's armature (the joints' inverse weights, which scale
        # the contact solver's regularisation) is computed again for the new one
        mujoco.mj_setConst(model, mujoco.MjData(model))
    return model


def base_joint(model: mujoco.MjModel, desc: dict) -> int:
    """The free joint of the base body policy.json names, or the model's only free joint."""
    if "base_body" in desc:
        body = model.body(desc["base_body"]).id
        return int(model.body_jntadr[body])
    free = [j for j in range(model.njnt) if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE]
    if len(free) != 1:
        raise SystemExit(f"the model has {len(free)} free joints; policy.json names no base_body")
    return free[0]


class Robot:
    """The policy's view of the model: its joints, in its order, and its observation."""

    def __init__(self, model: mujoco.MjModel, desc: dict):
        self.model, self.desc = model, desc
        names = desc["joint_order"]
        self.qadr = np.array([model.joint(n).qposadr[0] for n in names])
        self.vadr = np.array([model.joint(n).dofadr[0] for n in names])
        self.act = np.array([model.actuator(n).id for n in names])  # actuators are named after joints
        self.ctrl_lo, self.ctrl_hi = model.actuator_ctrlrange[self.act].T
        self.default = np.array(desc["default_joint_pos"])
        self.scale = np.array(desc["action_scale"])
        self.clip = float(desc["action_clip"])
        joint = base_joint(model, desc)
        self.base_q, self.base_v = model.jnt_qposadr[joint], model.jnt_dofadr[joint]
        self.terms = desc["observation"]["terms"]

    def base_rotation(self, data: mujoco.MjData) -> np.ndarray:
        """World-from-base rotation matrix of the (normalised) base quaternion."""
        quat = data.qpos[self.base_q + 3 : self.base_q + 7].copy()
        quat /= max(np.linalg.norm(quat), 1e-9)
        rot = np.zeros(9)
        mujoco.mju_quat2Mat(rot, quat)
        return rot.reshape(3, 3)

    def forward_speed(self, data: mujoco.MjData) -> float:
        """The base's x velocity in its own frame, m/s."""
        return float((self.base_rotation(data).T @ data.qvel[self.base_v : self.base_v + 3])[0])

    def observe(self, data: mujoco.MjData, command: np.ndarray, action: np.ndarray) -> np.ndarray:
        rot_t = self.base_rotation(data).T
        v = self.base_v
        values = {
            "base_lin_vel": rot_t @ data.qvel[v : v + 3],
            "base_ang_vel": data.qvel[v + 3 : v + 6],
            "projected_gravity": rot_t @ GRAVITY,
            "velocity_command": command,
            "joint_pos_rel": data.qpos[self.qadr] - self.default,
            "joint_vel": data.qvel[self.vadr],
            "last_action": action,
        }
        obs = np.zeros(self.desc["observation"]["size"], dtype=np.float32)
        for term in self.terms:
            if term["name"] not in values:
                raise SystemExit(f"policy.json's observation term {term['name']!r} is unknown to this script")
            value = np.asarray(values[term["name"]], dtype=np.float64)
            if value.shape != (term["size"],):
                raise SystemExit(
                    f"observation term {term['name']}: {value.shape[0]} values, not {term['size']}"
                )
            obs[term["start"] : term["start"] + term["size"]] = value * term["scale"]
        return np.nan_to_num(obs, nan=0.0, posinf=0.0, neginf=0.0)

    def targets(self, action: np.ndarray) -> np.ndarray:
        return np.clip(self.default + self.scale * action, self.ctrl_lo, self.ctrl_hi)


def run(model_path: str, policy_dir: str, command: tuple[float, float, float], seconds: float,
        accel: float = 2.0, window: float | None = None) -> dict:  # fmt: skip
    """Drive the robot for ``seconds``; the mean forward speed over the last ``window`` (default:
    the second half, as ``scheetah eval track``) and the lowest uprightness."""
    folder = Path(policy_dir)
    desc = json.loads((folder / "policy.json").read_text())
    model = load_model(model_path, desc)
    robot = Robot(model, desc)
    session = ort.InferenceSession(str(folder / desc.get("onnx", {}).get("file", "policy.onnx")),
                                   providers=["CPUExecutionProvider"])  # fmt: skip
    input_name = session.get_inputs()[0].name
    decimation, control_dt = int(desc["decimation"]), float(desc["control_dt"])
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)  # standing, the default pose
    mujoco.mj_forward(model, data)
    steps = round(seconds / control_dt)
    measured = round((seconds / 2 if window is None else window) / control_dt)
    target, cmd = np.array(command, dtype=np.float64), np.zeros(3)
    action = np.zeros(len(robot.qadr), dtype=np.float32)
    obs = robot.observe(data, cmd, action)
    speeds, upright = [], 1.0
    for _ in range(steps):
        raw = session.run(None, {input_name: obs[None]})[0][0]
        action = np.clip(np.nan_to_num(raw, nan=0.0), -robot.clip, robot.clip).astype(np.float32)
        data.ctrl[robot.act] = robot.targets(action)
        for _ in range(decimation):
            mujoco.mj_step(model, data)
        # paper eq. (1): the command moves towards its target by at most accel x dt per step
        cmd = cmd + np.clip(target - cmd, -accel * control_dt, accel * control_dt)
        speeds.append(robot.forward_speed(data))
        upright = min(upright, float(-(robot.base_rotation(data).T @ GRAVITY)[2]))
        obs = robot.observe(data, cmd, action)
    return {"mean_vx": float(np.mean(speeds[-measured:])), "upright_min": upright, "steps": steps}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--model", required=True, help="MJCF from `scheetah model export --format mjcf`")
    parser.add_argument("--policy", required=True, help="folder with policy.onnx and policy.json")
    parser.add_argument("--vx", type=float, default=2.0, help="forward velocity command, m/s (default 2)")
    parser.add_argument("--vy", type=float, default=0.0, help="lateral velocity command, m/s (default 0)")
    parser.add_argument("--wz", type=float, default=0.0, help="yaw-rate command, rad/s (default 0)")
    parser.add_argument("--seconds", type=float, default=8.0, help="length of the run, s (default 8)")
    parser.add_argument("--accel", type=float, default=2.0, help="ramp of the command, m/s² (default 2)")
    parser.add_argument(
        "--window", type=float, default=None, help="measured end of the run, s (default: half)"
    )
    args = parser.parse_args(argv)
    result = run(args.model, args.policy, (args.vx, args.vy, args.wz), args.seconds, args.accel, args.window)
    print(json.dumps(result))
    if result["upright_min"] < 0.0:
        print("the robot fell over: its base was past sideways at some point")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
