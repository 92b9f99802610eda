"""Dataclass configs whose fields carry their own docstrings, turned into command-line options."""

from __future__ import annotations

import argparse
import ast
import dataclasses
import functools
import inspect
import textwrap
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


def add_config_args(
    parser: argparse.ArgumentParser,
    cls: type,
    skip: tuple[str, ...] = (),
    choices: dict[str, tuple[str, ...]] | None = None,
) -> None:
    """One ``--field-name`` option per dataclass field, help from the field's docstring."""
    choices = choices or {}
    docs = field_docs(cls)
    for f in dataclasses.fields(cls):
        if f.name in skip:
            continue
        default = f.default
        kind = type(default)
        flag = "--" + f.name.replace("_", "-")
        help_text = f"{docs.get(f.name, '')} (default: {default})"
        if kind is bool:
            parser.add_argument(flag, action=argparse.BooleanOptionalAction, default=default, help=help_text)
        else:
            parser.add_argument(
                flag,
                type=kind,
                default=default,
                help=help_text,
                choices=choices.get(f.name),
                metavar=None if f.name in choices else kind.__name__.upper(),
            )


def config_from_args(cls: type, args: argparse.Namespace, **overrides: Any):
    """Build ``cls`` from parsed options (fields absent from ``args`` keep their defaults); a value
    its checks refuse raises a :class:`ConfigError` naming the option (``--seconds nan: ...``)."""
    values = {f.name: getattr(args, f.name) for f in dataclasses.fields(cls) if hasattr(args, f.name)}
    values.update(overrides)
    try:
        return cls(**values)
    except ConfigError as exc:
        if exc.field not in values or exc.field in overrides:  # not the user's option: its own name
            raise
        raise ConfigError("--" + exc.field.replace("_", "-"), exc.value, exc.why) from None
