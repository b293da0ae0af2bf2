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
    tuple. Value checks live in each dataclass's ``__post_init__``.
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
        elif _is_tuple(hint) and isinstance(value, (list, tuple)):
            kwargs[name] = tuple(value)
        else:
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
