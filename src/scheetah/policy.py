"""Load an exported policy folder (``policy.onnx`` + ``policy.json``) and run it on observations."""

from __future__ import annotations

import json
import math
import re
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


def resolve(policy: str, robot: str, task: str, policies: str = "policies", backend=None) -> Policy:
    """The policy an experiment runs: ``policy`` (a folder or run directory) checked against
    ``robot`` when both are given, else the shipped ``policies/<task>-<robot>/`` (robot default
    spine). ``backend`` (a ``sim.base.BackendOptions``) picks the engine its envs simulate on."""
    if robot and robot not in spec.VARIANTS:
        raise PolicyError(f"--robot {robot!r}: choose one of {', '.join(spec.VARIANTS)}")
    found = (
        Policy(Path(policy), robot=robot or None)
        if policy
        else Policy(Path(policies) / f"{task}-{robot or 'spine'}")
    )
    if backend is not None:
        found.simulator = {"backend": backend.backend, "device": backend.device}
    return found


class Policy:
    """A policy as a program outside this project would run it: ONNX Runtime and its JSON."""

    def __init__(self, folder: Path, robot: str | None = None):
        folder = Path(folder)
        desc_file = folder / "policy.json"
        if not desc_file.exists() and ((folder / "config.json").is_file() or (folder / "exported").is_dir()):
            folder = exported_run(folder)
            desc_file = folder / "policy.json"
        if not desc_file.is_file():
            raise PolicyError(f"{folder}: no policy.json and policy.onnx there")
        self.desc = _read_description(desc_file)
        try:
            self.robot = self.desc["robot"]
            self.joint_order = tuple(self.desc["joint_order"])
        except KeyError as exc:
            raise PolicyError(f"{desc_file}: not a scheetah policy description (no {exc})") from None
        except TypeError:
            raise PolicyError(f"{desc_file}: joint_order must list the joint names") from None
        if self.robot not in spec.VARIANTS:
            raise PolicyError(f"{desc_file}: robot {self.robot!r} is not one of {', '.join(spec.VARIANTS)}")
        if robot is not None and robot != self.robot:
            raise PolicyError(f"{folder} is a policy for --robot {self.robot}, not {robot}")
        if self.joint_order != spec.joint_names(self.robot):
            raise PolicyError(f"{desc_file}: joint order does not match the {self.robot} robot")
        observations = self._observation_size(desc_file)
        self.hip_action_scale = self._hip_action_scale(desc_file)
        self.physics = self._physics(desc_file)
        self.simulator = {"backend": "mujoco", "device": "cpu"}
        """``EnvConfig`` fields of the engine the evaluations run it on (``resolve``'s ``backend``)."""
        self._check_drive(desc_file)
        onnx_file = self._onnx_file(folder, desc_file)
        self.session, self._input = _session(onnx_file, desc_file, observations, len(self.joint_order))
        self.folder = folder
        self.task = self.desc.get("task", "?")

    def _observation_size(self, desc_file: Path) -> int:
        """The observation size, once ``policy.json``'s layout is this version's term for term (the
        MuJoCo evaluations build this version's observation, PyBullet the one the JSON describes)."""
        expected = obs_layout.layout(self.joint_order)["policy"]
        given = self.desc.get("observation")
        terms = given.get("terms") if isinstance(given, dict) else None

        def key(term) -> tuple:
            fields = ("name", "start", "size", "scale")
            return tuple(term.get(k) for k in fields) if isinstance(term, dict) else ()

        if (
            not isinstance(terms, list)
            or given.get("size") != expected["size"]
            or [key(t) for t in terms] != [key(t) for t in expected["terms"]]
        ):
            raise PolicyError(
                f"{desc_file}: observation layout differs from this version's ({expected['size']})"
            )
        return expected["size"]

    def _onnx_file(self, folder: Path, desc_file: Path) -> Path:
        """The model ``policy.json``'s ``onnx.file`` names (default ``policy.onnx``): a plain file
        name in the folder, so a folder from elsewhere cannot point the loader at other files."""
        onnx = self.desc.get("onnx", {})
        if not isinstance(onnx, dict):
            raise PolicyError(f"{desc_file}: onnx must be an object (its file: the model's file name)")
        name = onnx.get("file", "policy.onnx")
        plain = isinstance(name, str) and name not in ("", ".", "..") and not any(c in name for c in "/\\\0")
        if not plain:
            raise PolicyError(f"{desc_file}: onnx.file must be a plain file name in the folder, got {name!r}")
        path = folder / name
        if not path.is_file():
            named = " (policy.json's onnx.file)" if name != "policy.onnx" else ""
            raise PolicyError(f"{folder}: no {name} there{named}")
        return path

    def _hip_action_scale(self, desc_file: Path) -> float:
        """The hips' action scale the policy was trained with; every other joint's must be the
        robot's (``spec.ACTION_SCALE``)."""
        scales = self.desc.get("action_scale")
        if not isinstance(scales, list) or len(scales) != len(self.joint_order):
            raise PolicyError(f"{desc_file}: action_scale must list one number per joint")
        try:
            scales = [float(s) for s in scales]
        except (TypeError, ValueError):
            raise PolicyError(f"{desc_file}: action_scale must list one number per joint") from None
        pairs = list(zip(scales, self.joint_order, strict=True))
        hips = {s for s, j in pairs if spec.joint_kind(j) == "hip"}
        if len(hips) != 1 or not 0.0 < next(iter(hips)) <= 1.0:
            raise PolicyError(f"{desc_file}: the hips need one action scale in (0, 1], got {sorted(hips)}")
        for s, j in pairs:
            if spec.joint_kind(j) != "hip" and not abs(s - spec.action_scale(j)) <= 1e-6:  # NaN fails
                raise PolicyError(f"{desc_file}: action scale of {j} is {s}, not {spec.action_scale(j)}")
        return next(iter(hips))

    def _check_drive(self, desc_file: Path) -> None:
        """What a program outside this project (PyBullet here) drives the joints with: the default
        pose, the action clip and the motors' gains and limits, each a finite number."""

        def number(value, what: str, positive: bool = False) -> None:
            ok = isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)
            if not ok or (positive and value <= 0):
                raise PolicyError(f"{desc_file}: {what} must be a {'positive ' if positive else ''}number")

        pose = self.desc.get("default_joint_pos")
        if not isinstance(pose, list) or len(pose) != len(self.joint_order):
            raise PolicyError(f"{desc_file}: default_joint_pos must list one angle per joint")
        for angle in pose:
            number(angle, "default_joint_pos")
        number(self.desc.get("action_clip"), "action_clip", positive=True)
        motors = self.desc.get("motors")
        groups = ["legs"] + (["spine"] if any(j.endswith("_spine") for j in self.joint_order) else [])
        for group in groups:
            motor = motors.get(group) if isinstance(motors, dict) else None
            if not isinstance(motor, dict):
                raise PolicyError(f"{desc_file}: motors.{group} is missing")
            for key in ("kp", "kd", "stall_torque", "no_load_speed"):
                number(motor.get(key), f"motors.{group}.{key}", positive=True)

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
        except (TypeError, ValueError, OverflowError):  # JSON's Infinity overflows int()
            raise PolicyError(f"{desc_file}: physics_dt, decimation and armature must be numbers") from None
        if (bad := physics_problem(dt, armature)) is not None:
            raise PolicyError(f"{desc_file}: {bad}")
        if abs(dt * decimation - control) > 1e-9:
            raise PolicyError(f"{desc_file}: physics_dt x decimation must be control_dt")
        d["control_dt"] = control  # the experiments read it; older files may leave it out
        return {"physics_dt": dt, "decimation": decimation, "armature": armature}

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        return self.session.run(None, {self._input: np.asarray(obs, dtype=np.float32)})[0]


def _read_description(desc_file: Path) -> dict:
    """``policy.json`` as a dict, or a one-line :class:`PolicyError`."""
    try:
        desc = json.loads(desc_file.read_text())
    except OSError as exc:
        raise PolicyError(f"{desc_file}: cannot read it ({exc.strerror or exc})") from None
    except (ValueError, RecursionError) as exc:  # bad JSON, not UTF-8, or nested past the parser
        raise PolicyError(f"{desc_file}: not JSON ({_first_line(exc)})") from None
    if not isinstance(desc, dict):
        raise PolicyError(f"{desc_file}: not a scheetah policy description (not a JSON object)")
    return desc


def _first_line(exc: BaseException, limit: int = 160) -> str:
    """An exception's message cut to one line: ONNX Runtime's come with a prefix and C++ sources."""
    text = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
    text = re.sub(r"^\[ONNXRuntimeError\] : \d+ : \w+ : ", "", text)
    text = re.sub(r"^Load model from .* failed:", "", text).strip() or type(exc).__name__
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _session(onnx_file: Path, desc_file: Path, observations: int, actions: int):
    """An ONNX Runtime session on ``onnx_file`` and its input's name, once the model takes
    ``(batch, observations)`` and gives ``(batch, actions)``; else a one-line :class:`PolicyError`."""
    import onnxruntime as ort

    options = ort.SessionOptions()
    options.log_severity_level = 4  # its own error logs would add lines to the one PolicyError reports
    try:
        session = ort.InferenceSession(str(onnx_file), options, providers=["CPUExecutionProvider"])
    except Exception as exc:  # noqa: BLE001 - a corrupt file is the user's input
        raise PolicyError(f"{onnx_file}: cannot load it as an ONNX model ({_first_line(exc)})") from None
    inputs, outputs = session.get_inputs(), session.get_outputs()
    if len(inputs) != 1 or not outputs:
        raise PolicyError(f"{onnx_file}: needs one input and an output, has {len(inputs)} and {len(outputs)}")

    def mismatch(given_in, given_out) -> PolicyError:
        return PolicyError(
            f"{onnx_file} takes {given_in} observations and gives {given_out} actions; "
            f"{desc_file.name}'s layout needs {observations} and {actions}"
        )

    def width(arg) -> int | str:
        shape = arg.shape or []
        return shape[-1] if len(shape) == 2 and isinstance(shape[-1], int) else "?"

    given_in, given_out = width(inputs[0]), width(outputs[0])
    if given_in not in (observations, "?") or given_out not in (actions, "?"):
        raise mismatch(given_in, given_out)
    # a trial batch of two: sizes the file leaves open, and a model that loads but cannot run
    try:
        probe = session.run(None, {inputs[0].name: np.zeros((2, observations), np.float32)})[0]
    except Exception as exc:  # noqa: BLE001 - the model is the user's input
        raise PolicyError(
            f"{onnx_file}: does not run on a batch of {observations} observations ({_first_line(exc)})"
        ) from None
    shape = getattr(probe, "shape", ())
    if tuple(shape) != (2, actions):
        raise mismatch(given_in, shape[-1] if len(shape) == 2 else "?")
    return session, inputs[0].name
