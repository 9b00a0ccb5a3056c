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
    """Raise ConfigError("<field> must <rule>, got <field>=<value>")."""
    raise ConfigError(f"{field} must {rule}, got {field}={value!r}")


def require(condition: bool, field: str, value: Any, rule: str) -> None:
    """Raise :func:`fail` unless ``condition`` holds."""
    if not condition:
        fail(field, value, rule)


def require_finite(field: str, value: Any) -> None:
    require(
        isinstance(value, (int, float)) and math.isfinite(value),
        field,
        value,
        "be a finite number",
    )


def require_positive(field: str, value: Any) -> None:
    """Finite and > 0."""
    require_finite(field, value)
    require(value > 0, field, value, "be positive")


def require_nonnegative(field: str, value: Any) -> None:
    """Finite and >= 0."""
    require_finite(field, value)
    require(value >= 0, field, value, "be non-negative")


def require_in_open_interval(field: str, value: Any, low: float, high: float) -> None:
    """Finite and low < value < high."""
    require_finite(field, value)
    require(low < value < high, field, value, f"lie in ({low:g}, {high:g})")


def require_choice(field: str, value: Any, choices: tuple[str, ...]) -> None:
    require(value in choices, field, value, f"be one of {', '.join(choices)}")


def require_vector(field: str, value: Any, size: int) -> None:
    """A sequence of ``size`` finite numbers."""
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
