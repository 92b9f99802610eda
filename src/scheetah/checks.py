"""Checks on what the user gives: config values (on construction) and output paths (before work).

Every config dataclass checks itself in ``__post_init__`` through :func:`check`, so the command
line, ``--set``, a run's ``config.json`` and the Python API share one check. Output paths are
checked before any simulation starts, so a bad ``--out`` costs a second, not a finished experiment.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import numbers
import operator
import os
import tempfile
import types
import typing
from collections.abc import Callable
from pathlib import Path
from typing import Any, ClassVar

from scheetah.errors import InputError


class ConfigError(InputError, ValueError):
    """A config value out of its type or range: ``<field> <value>: <why>``."""

    def __init__(self, field: str, value, why: str):
        self.field, self.value, self.why = field, value, why
        super().__init__(f"{field} {value!r}: {why}")


class OutputError(InputError):
    """An output path that cannot be written."""


Rule = Callable[[Any, Any], str | None]
"""A field's rule: ``(value, config) -> why it is refused`` (None: accepted). The config is there for
the few rules that compare a field with an earlier one."""


class Checked:
    """Base of the config dataclasses: ``RULES`` names each field's rule, construction checks all."""

    RULES: ClassVar[dict[str, Rule]] = {}

    def __post_init__(self) -> None:
        check(self)


def that(ok: Callable[[Any], bool], why: str) -> Rule:
    """The rule refusing a value for which ``ok`` is false, with ``why``."""
    return lambda value, _cfg: None if ok(value) else why


def above(low: float) -> Rule:
    """Over ``low``."""
    return that(lambda v: v > low, "must be positive" if low == 0 else f"must be above {low}")


def at_least(low: float) -> Rule:
    """``low`` or over."""
    return that(lambda v: v >= low, f"must be at least {low}")


def between(low: float, high: float, open_low: bool = False) -> Rule:
    """``[low, high]``, or ``(low, high]`` with ``open_low``."""
    shown = f"{'(' if open_low else '['}{low:g}, {high:g}]"
    return that(lambda v: (low < v if open_low else low <= v) and v <= high, f"must be in {shown}")


def one_of(*choices: str) -> Rule:
    """One of ``choices``."""
    return that(lambda v: v in choices, f"must be one of: {', '.join(repr(c) for c in choices)}")


def span(rule: Rule | None = None) -> Rule:
    """A ``(low, high)`` pair with ``low <= high``, each end passing ``rule``."""

    def ok(value, cfg):
        if value[0] > value[1]:
            return "must be LOW,HIGH with LOW <= HIGH"
        return each(rule)(value, cfg) if rule else None

    return ok


def each(rule: Rule) -> Rule:
    """Every item of a tuple passes ``rule``."""

    def ok(value, cfg):
        return next((f"each item {why}" for v in value if (why := rule(v, cfg))), None)

    return ok


def all_of(*rules: Rule) -> Rule:
    """Every one of ``rules``, the first refusal reported."""
    return lambda value, cfg: next((why for rule in rules if (why := rule(value, cfg))), None)


def listed(kind: type, rule: Rule | None = None, choices: tuple[str, ...] = ()) -> Rule:
    """A comma-separated string of ``kind`` items (at least one), each passing ``rule`` or among
    ``choices``."""
    noun = {int: "whole numbers", float: "numbers"}.get(kind, "names")

    def ok(text, cfg):
        items = [x.strip() for x in text.split(",") if x.strip()]
        try:
            values = [kind(x) for x in items]
        except ValueError:
            values = []
        if not values or (kind is float and not all(map(math.isfinite, values))):
            return f"must be comma-separated {noun}"
        if choices and (bad := [v for v in values if v not in choices]):
            return f"unknown {', '.join(bad)}: choose from {', '.join(choices)}"
        return each(rule)(tuple(values), cfg) if rule else None

    return ok


_COMPARISONS = {"<": (operator.lt, "under"), "<=": (operator.le, "at most"), ">=": (operator.ge, "at least")}


def than_field(op: str, name: str) -> Rule:
    """``value <op> cfg.<name>``, an earlier field of the same config (``<``, ``<=`` or ``>=``)."""
    compare, words = _COMPARISONS[op]

    def ok(value, cfg):
        other = getattr(cfg, name)
        return None if compare(value, other) else f"must be {words} {name} ({other})"

    return ok


def reward_terms(terms, _cfg) -> None:
    """Reward terms by name: each weight and each numeric parameter a finite number."""
    for name, term in terms.items():
        if not (hasattr(term, "weight") and callable(getattr(term, "func", None))):
            raise ConfigError(name, term, "must be a reward term")
        if not _real(term.weight) or not math.isfinite(term.weight):
            raise ConfigError(f"{name}.weight", term.weight, "must be a finite number")
        for key, value in dict(getattr(term, "params", {})).items():
            if _real(value) and not math.isfinite(value):
                raise ConfigError(f"{name}.params.{key}", value, "must be a finite number")
    return None


positive = above(0)
non_negative = at_least(0)


def _real(value) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


_PLURALS = {bool: "true/false values", int: "whole numbers", float: "finite numbers", str: "strings"}


def _typed(value, kind):
    """``(value as stored, None)``, or ``(value, why)`` when it is not of the annotated ``kind``."""
    origin, args = typing.get_origin(kind), typing.get_args(kind)
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return value, None
        kind = next(a for a in args if a is not type(None))
        origin, args = typing.get_origin(kind), typing.get_args(kind)
    if kind is bool:
        return value, None if isinstance(value, bool) else "must be true or false"
    if kind is int:  # numpy's integers too, stored as Python's (config.json must take them)
        ok = isinstance(value, numbers.Integral) and not isinstance(value, bool)
        return (int(value), None) if ok else (value, "must be a whole number")
    if kind is float:
        if _real(value) and math.isfinite(value):
            return float(value), None
        return value, "must be a finite number"
    if kind is str:
        return value, None if isinstance(value, str) else "must be a string"
    if origin is tuple:
        return _typed_tuple(value, args)
    if origin is dict or kind is dict:
        return value, None if isinstance(value, dict) else "must be a dict"
    if isinstance(kind, type) and not isinstance(value, kind):
        return value, f"must be a {kind.__name__}"
    return value, None


def _typed_tuple(value, args: tuple):
    variadic = len(args) == 2 and args[1] is Ellipsis
    many = isinstance(value, tuple | list)
    kinds = [args[0]] * len(value) if variadic and many else list(args)
    plural = _PLURALS.get(args[0], "items")
    why = f"must be {plural}" if variadic else f"must be {len(args)} {plural}"
    if not many or len(value) != len(kinds):
        return value, why
    items = [_typed(v, k) for v, k in zip(value, kinds, strict=True)]
    if any(bad for _, bad in items):
        return value, why
    return tuple(v for v, _ in items), None


@functools.cache
def _hints(cls: type) -> dict[str, Any]:
    return typing.get_type_hints(cls)


def check(obj) -> None:
    """Check every field of a config dataclass (its types, finiteness and declared ranges)."""
    for f in dataclasses.fields(obj):
        check_field(obj, f.name)


def check_field(obj, name: str) -> None:
    """Check one field of a config dataclass, as :func:`check` does: its annotated type (an int
    given to a float field is stored as a float, a list to a tuple field as a tuple), every float
    finite, then the rule ``RULES`` names for it. Raises :class:`ConfigError` naming the field."""
    value, why = _typed(getattr(obj, name), _hints(type(obj))[name])
    if why is not None:
        raise ConfigError(name, value, why)
    object.__setattr__(obj, name, value)
    rule = getattr(obj, "RULES", {}).get(name)
    try:
        why = rule(value, obj) if rule is not None and value is not None else None
    except ConfigError as exc:  # a rule over a container names the item it refuses
        raise ConfigError(f"{name}.{exc.field}", exc.value, exc.why) from None
    if why is not None:
        raise ConfigError(name, value, why)


def _probe(folder: Path, flag: str, shown: Path) -> None:
    try:
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as exc:
        raise OutputError(f"{flag} {shown}: cannot write there ({exc.strerror or exc})") from None


def writable_dir(path: Path | str, flag: str = "--out") -> Path:
    """``path`` as a folder that can be written (made if missing), or a one-line :class:`OutputError`."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise OutputError(f"{flag} {path}: a file is there; give a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"{flag} {path}: cannot write there ({exc.strerror or exc})") from None
    _probe(path, flag, path)
    return path


def writable_file(path: Path | str, flag: str = "--out") -> Path:
    """``path`` as a file that can be written (its folder made if missing), or an :class:`OutputError`."""
    path = Path(path)
    if path.is_dir():
        raise OutputError(f"{flag} {path}: a folder is there; give a file name")
    if path.exists() and not os.access(path, os.W_OK):
        raise OutputError(f"{flag} {path}: cannot write there (permission denied)")
    parent = path.parent if str(path.parent) else Path(".")
    if parent.exists() and not parent.is_dir():
        raise OutputError(f"{flag} {path}: {parent} is a file, not a folder")
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"{flag} {path}: cannot write there ({exc.strerror or exc})") from None
    _probe(parent, flag, path)
    return path
