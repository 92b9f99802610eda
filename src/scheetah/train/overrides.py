"""``--set key=value``: any field of a task config, by its dotted path, from the command line."""

from __future__ import annotations

import dataclasses
import inspect
from collections.abc import Callable

from scheetah import checks
from scheetah.errors import InputError
from scheetah.mdp.rewards import RewardTerm


class SetError(InputError, ValueError):
    """A ``--set`` that names no field or gives a value of the wrong kind."""


class SetRefused(SetError, checks.ConfigError):
    """A ``--set`` whose value the field's check refuses: ``--set KEY=VALUE: <why>``."""

    def __init__(self, assignment: str, value, why: str):
        self.field, self.value, self.why = assignment, value, why
        InputError.__init__(self, f"--set {assignment}: {why}")


def set_field(obj, name: str, value, flag: str) -> None:
    """Set one field of a config dataclass from a command-line option, checked as construction
    checks it; a refused value leaves the old one in place and names ``flag``."""
    old = getattr(obj, name)
    setattr(obj, name, value)
    try:
        checks.check_field(obj, name)
    except checks.ConfigError as exc:
        setattr(obj, name, old)
        raise checks.ConfigError(flag, value, exc.why) from None


def _parse(text: str, like):
    if like is None:  # an optional number left unset
        return float(text)
    if isinstance(like, bool):
        if text.lower() in ("1", "true", "yes", "on"):
            return True
        if text.lower() in ("0", "false", "no", "off"):
            return False
        raise ValueError(f"expected true or false, got {text!r}")
    if isinstance(like, tuple):
        items = [x.strip() for x in text.split(",") if x.strip()]
        if not like:  # an empty default says nothing of its kind: numbers if they all are, else names
            try:
                return tuple(float(x) for x in items)
            except ValueError:
                return tuple(items)
        kind = type(like[0])
        return tuple(_parse(x, kind(0) if kind in (int, float) else "") for x in items)
    if isinstance(like, int):
        return int(text)
    if isinstance(like, float):
        return float(text)
    return text


def _keywords(func) -> dict:
    """A reward function's keyword parameters and their defaults: the params a term may set."""
    params = inspect.signature(func).parameters.values()
    return {p.name: p.default for p in params if p.default is not inspect.Parameter.empty}


def _set(obj, last: str, text: str, key: str, term: RewardTerm | None) -> Callable[[], None]:
    """Set ``obj``'s ``last`` from ``text``; returns what puts the old value back."""
    if isinstance(obj, dict):
        known = obj if term is None else {**_keywords(term.func), **obj}
        if last not in known:
            raise SetError(f"--set {key}: no {last!r} ({', '.join(known) or 'empty'})")
        had, old = last in obj, obj.get(last)
        obj[last] = _parse(text, known[last])
        return lambda: obj.__setitem__(last, old) if had else obj.pop(last)
    if isinstance(obj, RewardTerm):
        if last != "weight":
            raise SetError(f"--set {key}: a reward term has 'weight' and 'params.<name>'")
        old = obj.weight
        object.__setattr__(obj, "weight", float(text))  # a frozen term, shared by nothing else
        return lambda: object.__setattr__(obj, "weight", old)
    if dataclasses.is_dataclass(obj) and hasattr(obj, last):
        old = getattr(obj, last)
        types = {f.name: str(f.type) for f in dataclasses.fields(obj)}
        if "None" in types.get(last, "") and text.strip().lower() == "none":  # an optional field
            setattr(obj, last, None)
        else:
            setattr(obj, last, _parse(text, old))
        return lambda: setattr(obj, last, old)
    raise SetError(f"--set {key}: no field {last!r}")


def apply(cfg, assignment: str) -> None:
    """Set one field: ``env.commands.lin_vel_x=0,4``, ``ppo.learning_rate=5e-4``,
    ``env.rewards.gallop_gait.weight=2``, ``env.rewards.feet_air_time.params.threshold=0.1``.
    The value is checked as construction checks it; a refused one leaves the old one in place."""
    if "=" not in assignment:
        raise SetError(f"--set {assignment!r}: expected KEY=VALUE")
    key, text = assignment.split("=", 1)
    parts = key.strip().split(".")
    obj = cfg
    term = None  # the reward term whose params are being set: its function's keywords are valid
    owner, through = None, ""  # the nearest checked config above the value, and its field towards it
    for i, part in enumerate(parts[:-1]):
        if isinstance(obj, dict):
            if part not in obj:
                raise SetError(
                    f"--set {key}: no {part!r} in {'.'.join(parts[:i]) or 'config'} ({', '.join(obj)})"
                )
            obj = obj[part]
        elif dataclasses.is_dataclass(obj) or isinstance(obj, RewardTerm):
            if not hasattr(obj, part):
                raise SetError(f"--set {key}: no field {part!r} in {'.'.join(parts[:i]) or 'config'}")
            term = obj if isinstance(obj, RewardTerm) and part == "params" else None
            if isinstance(obj, checks.Checked):
                owner, through = obj, part
            obj = getattr(obj, part)
        else:
            raise SetError(f"--set {key}: {'.'.join(parts[: i + 1])} has no fields")
    last = parts[-1]
    if isinstance(obj, checks.Checked):
        owner, through = obj, last
    try:
        undo = _set(obj, last, text, key, term)
    except ValueError as exc:
        if str(exc).startswith("--set"):
            raise
        raise SetError(f"--set {key}: {exc}") from None
    if owner is not None:
        try:
            checks.check_field(owner, through)
        except checks.ConfigError as exc:
            undo()
            raise SetRefused(assignment.strip(), exc.value, exc.why) from None


def run_options(cfg, threads=None, compile=None, backend=None, device=None) -> None:
    """Options that change where and how fast a run computes, not what it learns, so a resumed run
    may change them: physics threads, compiled networks, the physics engine and the device (the
    networks', and the warp backend's physics). None leaves a setting as it is."""
    if threads is not None:
        set_field(cfg.env, "threads", threads, "--threads")
    if compile is not None:
        cfg.ppo.compile = compile
    if backend is not None:
        set_field(cfg.env, "backend", backend, "--backend")
    if device is not None:
        set_field(cfg.ppo, "device", device, "--device")
        cfg.env.device = device
    if cfg.env.backend == "mujoco":  # C MuJoCo simulates on the CPU whatever device the networks use
        cfg.env.device = "cpu"
