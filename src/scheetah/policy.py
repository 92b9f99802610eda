"""Load an exported policy folder (``policy.onnx`` + ``policy.json``) and run it on observations."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from scheetah.errors import InputError
from scheetah.mdp import observations as obs_layout
from scheetah.robot import spec


class PolicyError(InputError):
    """The folder is not a usable policy for the request: one line for the user."""


def exported_run(run_dir: Path) -> Path:
    """A run directory's ``exported/`` folder, exported again first when its newest checkpoint is
    not the one ``exported/policy.json`` names (a run still training, or stopped by a signal)."""
    from scheetah.train.run import TrainError, export_checkpoint, newest_checkpoint

    exported = run_dir / "exported"
    newest = newest_checkpoint(run_dir)
    if newest is None or not (run_dir / "config.json").is_file():
        if (exported / "policy.json").is_file():
            return exported
        raise PolicyError(f"{run_dir}: a run directory with no checkpoint (model_*.pt) and no export")
    try:
        current = json.loads((exported / "policy.json").read_text()).get("checkpoint")
    except (OSError, json.JSONDecodeError, AttributeError):
        current = None
    if current != newest.name:
        try:
            export_checkpoint(run_dir, newest, exported)
        except TrainError as exc:
            raise PolicyError(str(exc)) from None
    return exported


def resolve(policy: str, robot: str, task: str, policies: str = "policies") -> Policy:
    """The policy an experiment runs: ``policy`` (a folder or run directory) checked against
    ``robot`` when both are given, else the shipped ``policies/<task>-<robot>/`` (robot default
    spine)."""
    if robot and robot not in spec.VARIANTS:
        raise PolicyError(f"--robot {robot!r}: choose one of {', '.join(spec.VARIANTS)}")
    if policy:
        return Policy(Path(policy), robot=robot or None)
    return Policy(Path(policies) / f"{task}-{robot or 'spine'}")


class Policy:
    """A policy as a program outside this project would run it: ONNX Runtime and its JSON."""

    def __init__(self, folder: Path, robot: str | None = None):
        folder = Path(folder)
        desc_file, onnx_file = folder / "policy.json", folder / "policy.onnx"
        if not desc_file.exists() and ((folder / "config.json").is_file() or (folder / "exported").is_dir()):
            folder = exported_run(folder)
            desc_file, onnx_file = folder / "policy.json", folder / "policy.onnx"
        if not desc_file.is_file() or not onnx_file.is_file():
            raise PolicyError(f"{folder}: no policy.json and policy.onnx there")
        try:
            self.desc = json.loads(desc_file.read_text())
            self.robot = self.desc["robot"]
            self.joint_order = tuple(self.desc["joint_order"])
        except (json.JSONDecodeError, KeyError, TypeError) as exc:
            raise PolicyError(f"{desc_file}: not a scheetah policy description ({exc})") from None
        if robot is not None and robot != self.robot:
            raise PolicyError(f"{folder} is a policy for --robot {self.robot}, not {robot}")
        if self.joint_order != spec.joint_names(self.robot):
            raise PolicyError(f"{desc_file}: joint order does not match the {self.robot} robot")
        expected = obs_layout.layout(self.joint_order)["policy"]
        if self.desc.get("observation", {}).get("size") != expected["size"]:
            raise PolicyError(
                f"{desc_file}: observation layout differs from this version's ({expected['size']})"
            )
        self.hip_action_scale = self._hip_action_scale(desc_file)
        self.physics = self._physics(desc_file)
        import onnxruntime as ort

        try:
            self.session = ort.InferenceSession(str(onnx_file), providers=["CPUExecutionProvider"])
        except Exception as exc:  # noqa: BLE001 - a corrupt file is the user's input
            raise PolicyError(f"{onnx_file}: cannot load ({type(exc).__name__})") from None
        self.folder = folder
        self.task = self.desc.get("task", "?")

    def _hip_action_scale(self, desc_file: Path) -> float:
        """The hips' action scale the policy was trained with; every other joint's must be the
        robot's (``spec.ACTION_SCALE``)."""
        scales = self.desc.get("action_scale")
        if not isinstance(scales, list) or len(scales) != len(self.joint_order):
            raise PolicyError(f"{desc_file}: action_scale must list one number per joint")
        pairs = list(zip(scales, self.joint_order, strict=True))
        hips = {float(s) for s, j in pairs if spec.joint_kind(j) == "hip"}
        if len(hips) != 1 or not 0.0 < next(iter(hips)) <= 1.0:
            raise PolicyError(f"{desc_file}: the hips need one action scale in (0, 1], got {sorted(hips)}")
        for s, j in pairs:
            if spec.joint_kind(j) != "hip" and abs(float(s) - spec.action_scale(j)) > 1e-6:
                raise PolicyError(f"{desc_file}: action scale of {j} is {s}, not {spec.action_scale(j)}")
        return next(iter(hips))

    def _physics(self, desc_file: Path) -> dict:
        """The physics the policy was trained on, as ``EnvConfig`` fields: every evaluation runs it
        there. Policies exported before the armature was recorded ran on the spec's."""
        from scheetah.envs.config import EnvConfig, physics_problem

        d, default = self.desc, EnvConfig()
        try:
            dt, decimation = (
                float(d.get("physics_dt", default.physics_dt)),
                int(d.get("decimation", default.decimation)),
            )
            armature = None if d.get("armature") is None else float(d["armature"])
            control = float(d.get("control_dt", dt * decimation))
        except (TypeError, ValueError):
            raise PolicyError(f"{desc_file}: physics_dt, decimation and armature must be numbers") from None
        if (bad := physics_problem(dt, armature)) is not None:
            raise PolicyError(f"{desc_file}: {bad}")
        if abs(dt * decimation - control) > 1e-9:
            raise PolicyError(f"{desc_file}: physics_dt x decimation must be control_dt")
        return {"physics_dt": dt, "decimation": decimation, "armature": armature}

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        return self.session.run(None, {"obs": np.asarray(obs, dtype=np.float32)})[0]
