"""A policy folder from a trained runner: ``policy.onnx`` and ``policy.json``, the deployable spec.

``policy.json`` says everything a program outside this project needs to run the ONNX model: what
each observation term is measured on and in which frame, the joint order, default pose, action
scale, clip and target clamp, the commands the policy was trained on, the start pose and the
physics it must run on (time step, substeps, armature, solver, MuJoCo version).
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import json
import os
import re
from pathlib import Path

import torch

from scheetah.envs.locomotion import LocomotionEnv
from scheetah.mdp import observations as obs_layout
from scheetah.robot import spec

CHECKPOINT = re.compile(r"model_(\d+)\.pt$")


def policy_description(env: LocomotionEnv, task: str) -> dict:
    """Enough for a program outside this project to run the exported policy."""
    names = env.joint_names
    arm = float(env.sim.model.dof_armature[env.sim.vadr].max())  # one value for every motor
    return {
        "format": "scheetah-policy/1",
        "robot": env.cfg.robot,
        "task": task,
        "onnx": {"file": "policy.onnx", "input": "obs", "output": "actions", "batch": "any"},
        "observation": obs_layout.layout(names)["policy"],
        "critic_observation": obs_layout.layout(names)["critic"],
        "joint_order": list(names),
        "default_joint_pos": [spec.default_angle(n) for n in names],
        "action_scale": [round(float(x), 6) for x in env.action_scale],
        "action_clip": env.cfg.action_clip,
        "target": "q_target = default_joint_pos + action_scale * clip(action, -action_clip, action_clip)",
        "control_dt": env.dt,
        "physics_dt": env.physics_dt,
        "decimation": env.cfg.decimation,
        "armature": arm,
        "motors": _motors(names, arm),
        "target_clamp": [
            [round(float(lo), 6), round(float(hi), 6)]
            for lo, hi in zip(env.ctrl_lo, env.ctrl_hi, strict=True)
        ],
        "start_pose": {
            "base_height": spec.HOME_HEIGHT,
            "joint_pos": "default_joint_pos, each joint uniform within +-joint_noise rad at a reset",
            "joint_noise": env.cfg.joint_noise,
        },
        "commands": _command_profile(env.cfg.commands),
        # what examples/run_policy.py would otherwise take from the model file on trust
        "base_body": env.sim.model.body(int(env.sim.model.jnt_bodyid[0])).name,  # joint 0: the free joint
        "solver": solver_options(env.sim.model),
        "observation_notes": OBSERVATION_NOTES,
    }


OBSERVATION_NOTES = {
    "base_lin_vel": "the base body's free-joint linear velocity (world frame in MuJoCo) in the base frame",
    "base_ang_vel": "the base body's free-joint angular velocity (MuJoCo gives it in the base frame)",
    "projected_gravity": "the unit vector (0, 0, -1) in the base frame",
    "velocity_command": "(v_x, v_y, w_z), ramped from 0 at a_max (paper eq. 1) unless given at once",
    "joint_pos_rel": "joint angles minus default_joint_pos, in joint_order",
    "joint_vel": "joint velocities, in joint_order",
    "last_action": "the policy's previous output clipped to +-action_clip, unscaled (zero after a reset; the "
    "action itself, not the one a latency delays)",
    "noise": "evaluation adds none; training adds each term's uniform noise before scaling",
}
"""How each policy observation term is computed: written into policy.json for programs outside
this project."""


def _motors(names, armature: float) -> dict:
    """The motors the robot has: the rigid twin's file lists no spine motor."""
    motors = {"legs": dataclasses.asdict(spec.LEG_MOTOR) | {"armature": armature}}
    if any(spec.joint_kind(n) == "spine" for n in names):
        motors["spine"] = dataclasses.asdict(spec.SPINE_MOTOR) | {"armature": armature}
    return motors


def _command_profile(c) -> dict:
    """The velocity commands the policy was trained on: full ranges, how targets are reached."""
    return {
        "frame": "base yaw frame: v_x forward, v_y left (m/s), w_z counter-clockwise (rad/s)",
        "lin_vel_x": list(c.lin_vel_x), "lin_vel_y": list(c.lin_vel_y), "ang_vel_z": list(c.ang_vel_z),
        "ramp": c.ramp, "lin_accel": list(c.lin_accel), "yaw_accel": list(c.yaw_accel),
        "yaw_delay_s": list(c.yaw_delay_s), "resample_s": c.resample_s, "jump_fraction": c.jump_fraction,
    }  # fmt: skip


def solver_options(model) -> dict:
    """The MuJoCo solver settings of a model, as MJCF ``<option>`` attribute values."""
    import mujoco

    o = model.opt
    return {
        "integrator": mujoco.mjtIntegrator(o.integrator).name.removeprefix("mjINT_").lower(),
        "cone": mujoco.mjtCone(o.cone).name.removeprefix("mjCONE_").lower(),
        "iterations": int(o.iterations),
        "ls_iterations": int(o.ls_iterations),
        "mujoco": mujoco.__version__,
    }


def export(runner, out: Path, checkpoint: str | None = None) -> Path:
    """``policy.onnx`` (one self-contained file, observation normaliser included, any batch size)
    and ``policy.json`` describing how to feed it (and which checkpoint it came from)."""
    import logging
    import warnings

    out.mkdir(parents=True, exist_ok=True)
    model = runner.alg.get_policy().as_onnx(verbose=False)
    model.to("cpu").eval()
    dim = runner.env.obs_dims["policy"]
    logging.getLogger("torch.onnx").setLevel(logging.ERROR)
    with contextlib.redirect_stdout(io.StringIO()), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        torch.onnx.export(
            model,
            (torch.zeros(1, dim),),
            str(out / "policy.onnx"),
            input_names=["obs"],
            output_names=["actions"],
            dynamic_axes={"obs": {0: "batch"}, "actions": {0: "batch"}},
            opset_version=18,
            dynamo=False,  # the TorchScript exporter: one file, a dynamic batch axis
        )
    desc = policy_description(runner.env, runner.task_cfg.task)
    desc["checkpoint"] = checkpoint or f"model_{runner.current_learning_iteration}.pt"
    desc["iteration"] = int(CHECKPOINT.search(desc["checkpoint"]).group(1))
    tmp = out / f"policy.json.tmp{os.getpid()}"
    tmp.write_text(json.dumps(desc, indent=2))
    os.replace(tmp, out / "policy.json")
    return out
