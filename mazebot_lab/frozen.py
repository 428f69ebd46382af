"""Frozen dataclasses made without their generated ``__init__``, where a control tick makes
several.

A frozen dataclass's ``__init__`` sets each field through ``object.__setattr__``, a Python
call a field: about 2.5 us for the 16 fields of a telemetry message, and a tick makes a few
such messages. ``maker(cls)`` is a constructor that sets the same fields in the same order
from C (``_kernels.new_frozen``): every field given, positionally, in field order; then
the class's ``__post_init__``, if it has one, as its ``__init__`` would call it. The object
is the one ``cls(*values)`` makes: equal, with the same hash and repr, and as frozen.
``field_names(cls)``: a dataclass's field names, which those and the log's encoders read.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable
from typing import Any, TypeVar

from mazebot_lab.sim import _kernels

T = TypeVar("T")


@functools.cache
def field_names(cls: type) -> tuple[str, ...]:
    """The dataclass ``cls``'s field names, in order (looked up once a class)."""
    return tuple(field.name for field in dataclasses.fields(cls))


def maker(cls: type[T]) -> Callable[..., T]:
    """A constructor of the frozen dataclass ``cls`` taking every field, in order."""
    if not dataclasses.is_dataclass(cls) or not cls.__dataclass_params__.frozen:  # type: ignore[attr-defined]
        raise TypeError(f"{cls.__name__} is not a frozen dataclass")
    names = field_names(cls)
    new: Callable[..., T] = functools.partial(_kernels.new_frozen, cls, names)
    post_init = getattr(cls, "__post_init__", None)
    if post_init is None:
        return new

    def checked(*values: Any) -> T:
        made = new(*values)
        post_init(made)
        return made

    return checked
