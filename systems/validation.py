"""Validation of configuration dataclasses.

Every configuration dataclass of the project defines ``validate(self)`` and
calls it from ``__post_init__``. ``yaml_load_typed`` sets fields *after*
``__init__`` (so ``__post_init__`` sees only the defaults), hence
:func:`validate_tree` walks a loaded tree and validates every node again,
prefixing each error with the path of the offending field
(``"scenario.tsmc.alpha must be ..."``).
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Sequence
from typing import Any

import numpy as np


class ConfigError(ValueError):
    """A configuration value breaks a rule; the message names field, value, rule."""


def fail(field: str, value: Any, rule: str, *, where: str = "") -> None:
    """Raise ConfigError("<field> must <rule>, got <field>=<value>[ (<where>)]").

    Args:
        field: name of the offending field, as the user writes it (e.g.
            ``"tsmc.alpha"``); the caller's path is prefixed later by
            :func:`validate_tree`.
        value: the value the field holds; shown with ``repr``.
        rule: what the value must satisfy, phrased to follow "must"
            (e.g. ``"be positive"``).
        where: which part of ``value`` breaks the rule (e.g. ``"entry 1"``),
            appended in parentheses; empty for the whole value.
    """
    suffix = f" ({where})" if where else ""
    raise ConfigError(f"{field} must {rule}, got {field}={shown(value)}{suffix}")


#: The longest ``repr`` an error message shows of a value; a longer one is
#: cut (a 5000-character name, a whole file read as one value).
MAX_SHOWN = 160


def shown(value: Any) -> str:
    """``repr(value)`` for an error message, cut to :data:`MAX_SHOWN` characters.

    A longer text shows its first characters and its length, e.g.
    ``'aaaa...' (5000 characters)``; so a message stays one readable line
    and never prints a whole file that was read as a value.

    Args:
        value: the value to show.
    """
    text = repr(value)
    if len(text) <= MAX_SHOWN:
        return text
    size = len(value) if isinstance(value, str) else len(text)
    return f"{text[:60]}... ({size} characters)"


def require(condition: bool, field: str, value: Any, rule: str) -> None:
    """Raise :func:`fail` unless ``condition`` holds.

    Args:
        condition: whether the rule holds for ``value``.
        field: name of the field checked, as in :func:`fail`.
        value: the value checked, shown in the message.
        rule: the rule, phrased to follow "must", as in :func:`fail`.
    """
    if not condition:
        fail(field, value, rule)


def require_finite(field: str, value: Any) -> None:
    """A real number that is neither inf nor NaN.

    Python and numpy ints and floats pass (``np.float32``, ``np.int64``, ...);
    a bool does not, although Python counts it as an int: ``true`` written for
    a gain in YAML is a mistake, not the gain 1.

    Args:
        field: name of the field checked, as in :func:`fail`.
        value: the value checked.
    """
    require(is_finite_number(value), field, value, "be a finite number")


def require_positive(field: str, value: Any) -> None:
    """Finite and > 0.

    Args:
        field: name of the field checked, as in :func:`fail`.
        value: the value checked.
    """
    require_finite(field, value)
    require(value > 0, field, value, "be positive")


def require_nonnegative(field: str, value: Any) -> None:
    """Finite and >= 0.

    Args:
        field: name of the field checked, as in :func:`fail`.
        value: the value checked.
    """
    require_finite(field, value)
    require(value >= 0, field, value, "be non-negative")


def require_in_open_interval(field: str, value: Any, low: float, high: float) -> None:
    """Finite and low < value < high.

    Args:
        field: name of the field checked, as in :func:`fail`.
        value: the value checked.
        low: lower bound, excluded; same unit as ``value``.
        high: upper bound, excluded; same unit as ``value``.
    """
    require_finite(field, value)
    require(low < value < high, field, value, f"lie in ({low:g}, {high:g})")


def require_choice(field: str, value: Any, choices: tuple[str, ...]) -> None:
    """One of the allowed names.

    Args:
        field: name of the field checked, as in :func:`fail`.
        value: the value checked.
        choices: the allowed values, listed in the message in this order.
    """
    require(value in choices, field, value, f"be one of {', '.join(choices)}")


def require_vector(field: str, value: Any, size: int) -> None:
    """A list, tuple or 1-D array of ``size`` finite numbers.

    Entries follow :func:`require_finite` (no bools). Mappings, strings, sets
    and one-shot iterators such as generators are refused: their entries are
    keys, characters, unordered, or gone once checked.

    Args:
        field: name of the field checked, as in :func:`fail`.
        value: the value checked.
        size: the number of entries required.
    """
    is_list = (
        isinstance(value, Sequence) and not isinstance(value, (str, bytes, bytearray))
    ) or (isinstance(value, np.ndarray) and value.ndim == 1)
    require(is_list, field, value, f"be a list of {size} numbers")
    require(len(value) == size, field, value, f"have {size} entries")
    for index, item in enumerate(value):
        if not is_finite_number(item):
            fail(field, value, "contain only finite numbers", where=f"entry {index}")


def validate_tree(config: Any, name: str = "config") -> Any:
    """Validate ``config`` and every dataclass nested in it; return ``config``.

    Errors are re-raised with the dotted path of the field, e.g.
    ``scenario.plant.friction must be positive, got friction=-1``.

    Args:
        config: the root of the tree; anything that is not a dataclass is
            returned unchecked. Dataclasses in its fields, and in list or
            tuple fields, are validated first (depth first).
        name: the dotted path of ``config`` itself, prefixed to every error
            message.
    """
    if not dataclasses.is_dataclass(config):
        return config
    for field in dataclasses.fields(config):
        value = getattr(config, field.name)
        if dataclasses.is_dataclass(value):
            validate_tree(value, f"{name}.{field.name}")
        elif isinstance(value, (list, tuple)):
            for index, item in enumerate(value):
                if dataclasses.is_dataclass(item):
                    validate_tree(item, f"{name}.{field.name}[{index}]")
    validate = getattr(config, "validate", None)
    if validate is not None:
        try:
            validate()
        except ConfigError as error:
            raise ConfigError(f"{name}.{error}") from None
    return config


def is_finite_number(value: Any) -> bool:
    """Whether ``value`` is a finite real number and not a bool.

    Args:
        value: anything; Python and numpy bools give False.
    """
    return (
        isinstance(value, numbers.Real)
        and not isinstance(value, (bool, np.bool_))
        and math.isfinite(value)
    )
