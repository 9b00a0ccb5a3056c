"""Registries: the open sets of configuration types a scenario picks by YAML tag.

A scenario's controllers, trajectory, disturbance and plant are each one of
a set of dataclasses (``!Tsmc``, ``!FigureEightTrajectory``, ...). Each set is
a :class:`Registry`: its types register themselves with a decorator, and the
modules that may define more are found by name, so a new type is a new module
and nothing else changes. The union YAML reads (``typing.Union`` of the
types) and the default (the first type, what an untagged entry is) come from
the registry.
"""

import importlib
import pkgutil
import typing


class Registry:
    """Types registered by :meth:`register`, plus those of modules found by name.

    The types are ordered by their class attribute ``order`` (default 100),
    then by registration; the first is the default.

    Args:
        kind: what the types are, for messages ("trajectory").
        package: the package whose modules are searched (a module name).
        prefix: the name a module of this registry starts with ("" for every
            module of the package not starting with "_").
    """

    def __init__(self, kind: str, package: str, prefix: str = ""):
        self.kind = kind
        self.package = package
        self.prefix = prefix
        self._types: list[type] = []

    def register(self, cls: type) -> type:
        """Class decorator: add ``cls`` to this registry (once).

        Args:
            cls: the type (a dataclass).
        """
        if not isinstance(cls, type):
            raise TypeError(f"a {self.kind} type must be a class, got {cls!r}")
        if cls not in self._types:
            self._types.append(cls)
        return cls

    def types(self) -> tuple[type, ...]:
        """Every type, in order (imports the modules found by name first)."""
        package = importlib.import_module(self.package)
        for module in pkgutil.iter_modules(getattr(package, "__path__", [])):
            name = module.name
            if name.startswith("_") or not name.startswith(self.prefix):
                continue
            importlib.import_module(f"{self.package}.{name}")
        ranked = sorted(
            enumerate(self._types),
            key=lambda item: (getattr(item[1], "order", 100), item[0]),
        )
        return tuple(cls for _, cls in ranked)

    def union(self):
        """``typing.Union`` of :meth:`types` (what pydrake's YAML loads by tag)."""
        return typing.Union[self.types()]  # noqa: UP007 (pydrake's YAML reads Union)


__all__ = ["Registry"]
