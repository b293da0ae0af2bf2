"""Typed, validated configuration dataclasses built from plain dicts (e.g. Hydra configs)."""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from collections.abc import Mapping
from typing import Any, TypeVar

__all__ = ["ConfigError", "check_positive", "from_dict", "to_dict"]

T = TypeVar("T")


class ConfigError(ValueError):
    """An unknown option or a value of the wrong type in a config; the message names it."""


def check_positive(section: str, obj, names: tuple[str, ...]) -> None:
    """Raise ``ValueError`` naming ``section.name`` unless each field is a finite number > 0."""
    for name in names:
        value = getattr(obj, name)
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise ValueError(f"{section}.{name} must be a finite number > 0, got {value!r}")


def from_dict(cls: type[T], data: Mapping[str, Any] | None, path: str = "") -> T:
    """Build dataclass ``cls`` from a (nested) mapping, rejecting unknown keys by name.

    Nested dataclass fields are built recursively; lists become tuples where the field is a
    tuple. Every value is checked against its field's type hint (a bool is true/false, not
    ``"no"``; an int is not ``2.5``; a float accepts ints), naming the option; value ranges
    are checked in each dataclass's ``__post_init__``.
    """
    data = {} if data is None else dict(data)
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - set(fields))
    if unknown:
        where = f"'{path}'" if path else cls.__name__
        raise ConfigError(f"unknown option(s) {unknown} in {where}; known: {sorted(fields)}")
    kwargs = {}
    for name, value in data.items():
        hint = hints[name]
        key = f"{path}.{name}" if path else name
        sub = _dataclass_in(hint)
        if sub is not None and (value is None or isinstance(value, Mapping)):
            kwargs[name] = from_dict(sub, value, key)
            continue
        if _is_tuple(hint) and isinstance(value, (list, tuple)):
            value = tuple(value)
        problem = _type_problem(hint, value)
        if problem:
            raise ConfigError(f"{key} must be {problem}, got {value!r}")
        kwargs[name] = value
    try:
        return cls(**kwargs)
    except (TypeError, ValueError) as err:
        raise ConfigError(f"{path or cls.__name__}: {err}") from None


def to_dict(obj: Any) -> dict[str, Any]:
    """Inverse of :func:`from_dict` (tuples become lists)."""

    def plain(v):
        if dataclasses.is_dataclass(v):
            return {f.name: plain(getattr(v, f.name)) for f in dataclasses.fields(v)}
        if isinstance(v, tuple):
            return [plain(x) for x in v]
        return v

    return plain(obj)


def _dataclass_in(hint) -> type | None:
    if dataclasses.is_dataclass(hint):
        return hint
    for arg in typing.get_args(hint):
        if dataclasses.is_dataclass(arg):
            return arg
    return None


def _is_tuple(hint) -> bool:
    origin = typing.get_origin(hint)
    if origin is tuple:
        return True
    if origin in (typing.Union, types.UnionType):
        return any(_is_tuple(a) for a in typing.get_args(hint))
    return False


_NAMES = {bool: "true or false", int: "an integer", float: "a number", str: "a string",
          type(None): "null"}


def _type_problem(hint, value) -> str | None:
    """What ``value`` should be for the type ``hint`` (None when it fits or the hint is not
    one this checks: Any, mappings, callables, ...)."""
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        problems = [_type_problem(a, value) for a in args]
        return None if any(p is None for p in problems) else " or ".join(
            p for p in problems if p)
    if origin is typing.Literal:
        return None if value in args else "one of " + ", ".join(repr(a) for a in args)
    if origin is tuple:
        if not isinstance(value, tuple):
            return "a list"
        items = args[:1] * len(value) if len(args) == 2 and args[1] is Ellipsis else args
        if len(items) != len(value):
            return f"a list of {len(items)}"
        for item_hint, item in zip(items, value, strict=True):
            problem = _type_problem(item_hint, item)
            if problem:
                return f"a list of {problem.removeprefix('a ').removeprefix('an ')}s"
        return None
    if hint is bool:
        return None if isinstance(value, bool) else _NAMES[bool]
    if hint is int:
        return None if isinstance(value, int) and not isinstance(value, bool) else _NAMES[int]
    if hint is float:
        ok = isinstance(value, (int, float)) and not isinstance(value, bool)
        return None if ok else _NAMES[float]
    if hint in (str, type(None)):
        return None if isinstance(value, hint) else _NAMES[hint]
    return None
