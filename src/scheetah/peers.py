"""Throughput of peer simulators on this machine, for comparison with the engine the project uses.

Everything is imported lazily so that this module imports in an environment without the peers;
a peer that cannot run gives ``{"error": "one-line reason"}`` instead of raising.
"""

from __future__ import annotations

import re
import time

_MJWARP_PIP = "pip install 'scheetah[gpu]'"

_DCMOTOR = re.compile(r"<dcmotor\b(?P<attrs>[^>]*?)/>", re.DOTALL)
_ATTR = re.compile(r'(?P<key>[\w:-]+)\s*=\s*"(?P<value>[^"]*)"')
# Attributes a <position> actuator takes over from a <dcmotor> unchanged.
_KEEP = ("name", "class", "joint", "jointinparent", "tendon", "site", "ctrlrange", "ctrllimited", "gear")


def _position_from_dcmotor(match: re.Match[str]) -> str:
    """One ``<dcmotor input="pos" controller="kp ki kd ..." saturation="tau ...">`` as the equivalent
    ``<position kp kv forcerange>``: the same PD torque and torque clamp, without the motor's
    torque-speed line (back-EMF) and without the integral term."""
    attrs = {m["key"]: m["value"] for m in _ATTR.finditer(match["attrs"])}
    controller = [float(v) for v in attrs.get("controller", "").split()] + [0.0] * 3
    kp, kd = controller[0], controller[2]
    out = {k: attrs[k] for k in _KEEP if k in attrs}
    out["kp"] = repr(kp)
    if kd > 0.0:
        out["kv"] = repr(kd)
    saturation = attrs.get("saturation", "").split()
    if saturation and float(saturation[0]) > 0.0:
        tau = float(saturation[0])
        out["forcelimited"] = "true"
        out["forcerange"] = f"{-tau!r} {tau!r}"
    return "<position " + " ".join(f'{k}="{v}"' for k, v in out.items()) + " />"


def replace_dcmotor_actuators(xml: str) -> str:
    """The MJCF string with every ``<dcmotor .../>`` replaced by an equivalent ``<position .../>``."""
    return _DCMOTOR.sub(_position_from_dcmotor, xml)


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    return f"{type(exc).__name__}: {text}"[:300]


def measure_mujoco_warp(xml: str, nworld: int, seconds: float = 5.0, replace_dcmotor: bool = False) -> dict:
    """Physics steps per second of MuJoCo Warp on Warp's CPU device for nworld copies of the model,
    constant controls (the model's 'home' keyframe ctrl), or {"error": "one-line reason"} when it cannot run.

    Steps per second counts world-steps: ``nworld * calls / elapsed``. One ``mjwarp.step`` call
    first compiles the kernels (warm-up, timed separately as ``compile_s``); then one more call
    sizes the run so that the timed batch of calls lasts about ``seconds``.
    With ``replace_dcmotor`` the dcmotor actuators are first replaced by position actuators with
    the same PD gains and torque clamp, and the result carries a "note" saying so.
    Side effect: raises warp's log level to WARNING (no per-kernel load lines).
    """
    try:
        import mujoco
        import numpy as np
    except Exception as exc:
        return {"error": f"mujoco not importable: {_one_line(exc)}"}
    try:
        import warp as wp
    except ImportError:
        return {"error": f"mujoco_warp not installed (warp missing; {_MJWARP_PIP})"}
    except Exception as exc:
        return {"error": f"warp failed to import: {_one_line(exc)}"}
    try:
        import mujoco_warp as mjw
    except ImportError as exc:
        if "mujoco_warp" in str(exc):
            return {"error": f"mujoco_warp not installed ({_MJWARP_PIP})"}
        return {"error": f"mujoco_warp failed to import: {_one_line(exc)}"}
    except Exception as exc:
        return {"error": f"mujoco_warp failed to import: {_one_line(exc)}"}
    version = getattr(mjw, "__version__", "unknown")
    # No banner or per-kernel "Module ... load on device" lines (warp >= 1.19 logs them at INFO).
    wp.config.log_level = max(getattr(wp.config, "log_level", 0), getattr(wp, "LOG_WARNING", 30))
    wp.config.quiet = True  # the same for older warp

    try:
        nworld = int(nworld)
        if nworld < 1:
            return {"error": f"nworld must be >= 1, got {nworld}"}
        note = None
        if replace_dcmotor:
            replaced = replace_dcmotor_actuators(xml)
            if replaced != xml:
                note = "dcmotor replaced by position actuators"
            xml = replaced
        try:
            mjm = mujoco.MjModel.from_xml_string(xml)
        except Exception as exc:
            return {"error": f"MuJoCo {mujoco.__version__} cannot load the model: {_one_line(exc)}"}
        mjd = mujoco.MjData(mjm)
        key = mujoco.mj_name2id(mjm, mujoco.mjtObj.mjOBJ_KEY, "home")
        if key >= 0:
            mujoco.mj_resetDataKeyframe(mjm, mjd, key)
        mujoco.mj_forward(mjm, mjd)

        try:
            device = wp.get_device("cpu")
        except Exception as exc:
            return {"error": f"warp has no CPU device: {_one_line(exc)}"}

        with wp.ScopedDevice(device):
            try:
                model = mjw.put_model(mjm)
            except NotImplementedError as exc:
                reason = _one_line(exc)
                if "dcmotor" in reason.lower() or "DCMOTOR" in reason:
                    return {"error": f"mujoco_warp {version} does not support dcmotor actuators ({reason})"}
                return {"error": f"mujoco_warp {version} does not support the model: {reason}"}
            except Exception as exc:
                return {"error": f"mujoco_warp {version} put_model failed: {_one_line(exc)}"}
            data = mjw.put_data(mjm, mjd, nworld=nworld)
            if mjm.nu:
                data.ctrl.assign(np.tile(mjd.ctrl.astype(np.float32), (nworld, 1)))

            t0 = time.perf_counter()
            mjw.step(model, data)  # warm-up: compiles (or loads from the kernel cache) every kernel
            wp.synchronize()
            compile_s = time.perf_counter() - t0

            t0 = time.perf_counter()
            mjw.step(model, data)
            wp.synchronize()
            per_call = max(time.perf_counter() - t0, 1e-6)
            calls = max(1, min(100_000, round(seconds / per_call)))

            t0 = time.perf_counter()
            for _ in range(calls):
                mjw.step(model, data)
            wp.synchronize()
            elapsed = time.perf_counter() - t0

            qpos = data.qpos.numpy()
            nan_worlds = int(np.count_nonzero(~np.isfinite(qpos).all(axis=1)))

        result = {
            "steps_per_s": nworld * calls / elapsed,
            "nworld": nworld,
            "device": "cpu",
            "version": str(version),
            "calls": calls,
            "elapsed_s": elapsed,
            "compile_s": compile_s,
        }
        if nan_worlds:
            result["nan_worlds"] = nan_worlds
        if note:
            result["note"] = note
        return result
    except NotImplementedError as exc:
        reason = _one_line(exc)
        if "dcmotor" in reason.lower():
            return {"error": f"mujoco_warp {version} does not support dcmotor actuators ({reason})"}
        return {"error": f"mujoco_warp {version} does not support the model: {reason}"}
    except Exception as exc:
        return {"error": f"mujoco_warp {version} failed on the CPU device: {_one_line(exc)}"}
