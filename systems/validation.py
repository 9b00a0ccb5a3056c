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
from typing import Any


class ConfigError(ValueError):
    """A configuration value breaks a rule; the message names field, value, rule."""


def fail(field: str, value: Any, rule: str) -> None:
    """Raise ConfigError("<field> must <rule>, got <field>=<value>").

    Args:
        field: name of the offending field, as the user writes it (e.g.
            ``"tsmc.alpha"``); the caller's path is prefixed later by
            :func:`validate_tree`.
        value: the value the field holds; shown with ``repr``.
        rule: what the value must satisfy, phrased to follow "must"
            (e.g. ``"be positive"``).
    """
    raise ConfigError(f"{field} must {rule}, got {field}={value!r}")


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
    """An int or float that is neither inf nor NaN.

    Args:
        field: name of the field checked, as in :func:`fail`.
        value: the value checked.
    """
    require(
        isinstance(value, (int, float)) and math.isfinite(value),
        field,
        value,
        "be a finite number",
    )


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
    """A sequence of ``size`` finite numbers.

    Args:
        field: name of the field checked, as in :func:`fail`.
        value: the value checked; any iterable.
        size: the number of entries required.
    """
    try:
        items = list(value)
    except TypeError:
        fail(field, value, f"be a list of {size} numbers")
    require(len(items) == size, field, value, f"have {size} entries")
    for item in items:
        require(
            isinstance(item, (int, float)) and math.isfinite(item),
            field,
            value,
            "contain only finite numbers",
        )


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
