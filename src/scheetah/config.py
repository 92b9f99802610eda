"""Dataclass configs whose fields carry their own docstrings, turned into command-line options."""

from __future__ import annotations

import argparse
import ast
import dataclasses
import functools
import inspect
import textwrap
import types
import typing
from typing import Any

from scheetah.checks import ConfigError


@functools.cache
def field_docs(cls: type) -> dict[str, str]:
    """The docstring written under each field of a dataclass (the CleanRL/attrs habit)."""
    docs: dict[str, str] = {}
    for klass in reversed(cls.__mro__):
        if not dataclasses.is_dataclass(klass):
            continue
        tree = ast.parse(textwrap.dedent(inspect.getsource(klass)))
        body = tree.body[0].body  # type: ignore[attr-defined]
        for node, nxt in zip(body[:-1], body[1:], strict=True):
            if (
                isinstance(node, ast.AnnAssign)
                and isinstance(node.target, ast.Name)
                and isinstance(nxt, ast.Expr)
                and isinstance(nxt.value, ast.Constant)
                and isinstance(nxt.value.value, str)
            ):
                docs[node.target.id] = " ".join(nxt.value.value.split())
    return docs


def _option_type(hint: Any) -> tuple[type, bool]:
    """The type an option parses (``int`` for ``int | None``) and whether it repeats
    (``tuple[str, ...]``: the option may be given many times)."""
    args = [a for a in typing.get_args(hint) if a is not type(None)]
    if typing.get_origin(hint) is tuple and args[1:] == [Ellipsis]:
        return args[0], True
    if args and typing.get_origin(hint) in (types.UnionType, typing.Union):
        return args[0], False
    return hint, False


def add_config_args(
    parser: argparse.ArgumentParser,
    cls: type,
    skip: tuple[str, ...] = (),
    choices: dict[str, tuple[str, ...]] | None = None,
) -> None:
    """One ``--field-name`` option per dataclass field, help from the field's docstring.

    A field's ``metadata`` may name its ``choices``, its ``metavar``, ``required``, ``positional``
    (a positional argument: for a ``tuple[str, ...]`` one or more when required, any number
    otherwise; for one value exactly one when required, an optional one otherwise) and ``switch``
    (a bool given as ``--flag`` alone: an action, no ``--no-flag``); a ``tuple[str, ...]`` field
    is otherwise an option given once per item; a field whose default is None says its real
    default in its docstring (the task's, the run's)."""
    choices = choices or {}
    docs = field_docs(cls)
    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        if f.name in skip:
            continue
        kind, repeated = _option_type(hints[f.name])
        meta = f.metadata
        default = f.default if f.default is not dataclasses.MISSING else None
        # nothing to say of its default
        plain = default is None or repeated or meta.get("switch") or meta.get("required")
        kw: dict[str, Any] = {"help": docs.get(f.name, "") + ("" if plain else f" (default: {default})")}
        kw["default"] = default
        if kind is bool:
            kw["action"] = "store_true" if meta.get("switch") else argparse.BooleanOptionalAction
        else:
            kw["choices"] = meta.get("choices") or choices.get(f.name)
            kw["metavar"] = meta.get("metavar") or (None if kw["choices"] else kind.__name__.upper())
            kw["type"] = kind
        if repeated:
            kw["action"], kw["default"] = "append", None
        if meta.get("positional"):
            kw.pop("metavar")
            if repeated:
                kw["action"] = "store"
                nargs = "+" if meta.get("required") else "*"
            else:
                nargs = None if meta.get("required") else "?"
            parser.add_argument(f.name, nargs=nargs, **kw)
        else:
            parser.add_argument("--" + f.name.replace("_", "-"), required=bool(meta.get("required")), **kw)


def config_from_args(cls: type, args: argparse.Namespace, **overrides: Any):
    """Build ``cls`` from parsed options (fields absent from ``args`` keep their defaults); a value
    its checks refuse raises a :class:`ConfigError` naming the option (``--seconds nan: ...``)."""
    values = {f.name: getattr(args, f.name) for f in dataclasses.fields(cls) if hasattr(args, f.name)}
    hints = typing.get_type_hints(cls)
    repeated = {k for k in values if _option_type(hints[k])[1]}
    values = {k: (() if v is None else tuple(v)) if k in repeated else v for k, v in values.items()}
    values.update(overrides)
    try:
        return cls(**values)
    except ConfigError as exc:
        if exc.field not in values or exc.field in overrides:  # not the user's option: its own name
            raise
        raise ConfigError("--" + exc.field.replace("_", "-"), exc.value, exc.why) from None
