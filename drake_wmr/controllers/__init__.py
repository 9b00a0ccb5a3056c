"""Controller entries: typed configurations that build the dynamic controller.

A scenario compares a named list of controller entries (``controllers:`` in
YAML, ``{name: entry}``), each chosen by its YAML tag::

    controllers:
      SMC: !Smc {K_r: [6.0, 6.0]}
      TSMC: !Tsmc {rho: [6.0, 6.0]}
      BEL-TSMC: !BelTsmc {rho: [5.0, 5.0], bel: {normalized_step: true}}

An entry is a dataclass of the controller's gains (subclassing
:class:`ControllerEntry`) that knows its label and colour and builds its own
system (:meth:`ControllerEntry.build`). Every module of this package is
imported on first use and every entry class it defines is registered: adding
a controller is one new module here (plus its test and its docs entry), and
nothing else changes. The one registry of labels and colours is
:func:`controller_styles`; the table, the figures and the replays all use it.

The system an entry builds has the ports of the sliding-mode controllers of
:mod:`drake_wmr.systems.sliding_mode`:

    inputs  V_d (2), V_d_dot (2), V (2), saturated (1); tau_applied (2) if the
            controller uses the applied force (BEL-TSMC)
    outputs tau_bar (2), s (2), e (2), e_dot (2), plus any of its own
"""

import colorsys
from dataclasses import dataclass
from typing import ClassVar, NamedTuple

from pydrake.systems.framework import System

from drake_wmr.systems.registry import Registry

__all__ = [
    "ControllerEntry",
    "ControllerStyle",
    "EXTRA_COLORS",
    "controller_metadata",
    "controller_styles",
    "controller_types",
]

#: Colours for entries whose type's colour is already taken (colour-blind safe).
EXTRA_COLORS = ("#CC79A7", "#E69F00", "#56B4E9", "#F0E442", "#000000", "#999999")


@dataclass
class ControllerEntry:
    """Base of every controller entry (each subclass is a dataclass of gains).

    Field:
        description: one line on what this entry is or isolates (shown in the
            report's tables; empty by default).

    Class attributes a subclass sets:
        label: the controller's name in the paper's words ("TSMC").
        color: its colour in figures and replays (``#rrggbb``).
        order: position among the entry types (the first is the type YAML
            assumes when a ``controllers`` entry has no tag).
        paper_role: "smc", "tsmc" or "bel_tsmc" for the paper's three
            controllers (the default comparison, and whom the paper's claims
            are about); None for every other entry.
        learner: True if the controller has a learner with outputs ``mo``
            and ``ec`` (its BEL figure and metrics apply).
    """

    # What this entry is or isolates, in one line (shown in the report).
    description: str = ""

    label: ClassVar[str] = ""
    color: ClassVar[str] = "#000000"
    order: ClassVar[int] = 100
    paper_role: ClassVar[str | None] = None
    learner: ClassVar[bool] = False

    def build(self, M0, *, control_period: float) -> System:
        """The controller system, for nominal inertia ``M0``, sampled periodically.

        Args:
            M0: nominal inertia M̄0, 2x2 [kg, kg m²].
            control_period: sample period of the digital controller [s].
        """
        raise NotImplementedError

    def terminal_surface(self) -> dict | None:
        """``{"l", "alpha", "beta"}`` of a terminal sliding surface (eq. 18), for
        the finite-time check of eq. (34); None for a controller without one."""
        return None


class ControllerStyle(NamedTuple):
    """How a controller entry is shown: its label and its colour (``#rrggbb``)."""

    label: str
    color: str


#: The entry types: every ``ControllerEntry`` of this package's modules.
_REGISTRY = Registry("controller entry", __name__)


def register(cls: type) -> type:
    """Class decorator: register ``cls``, a ControllerEntry dataclass."""
    if not (isinstance(cls, type) and issubclass(cls, ControllerEntry)):
        raise TypeError(f"{cls!r} is not a ControllerEntry")
    return _REGISTRY.register(cls)


def controller_types() -> tuple[type, ...]:
    """Every registered entry type, in ``order`` (imports this package's modules)."""
    return _REGISTRY.types()


def controller_styles(entries: dict) -> dict[str, ControllerStyle]:
    """Label and colour of each named entry of ``{name: ControllerEntry}``.

    The label is the entry's name; the colour is its type's colour, or the
    next of :data:`EXTRA_COLORS` once that colour is taken by an earlier entry
    (so two entries of one type, e.g. an ablation variant, never share one).

    Args:
        entries: the named entries, in the order they are shown.
    """
    styles, used, extra = {}, set(), _more_colors()
    for name, entry in entries.items():
        color = type(entry).color
        while color in used:
            color = next(extra)
        used.add(color)
        styles[name] = ControllerStyle(name, color)
    return styles


def _more_colors():
    """:data:`EXTRA_COLORS`, then as many more distinct colours as asked for
    (hues a golden angle apart), so any number of entries gets one each."""
    yield from EXTRA_COLORS
    k = 0
    while True:
        k += 1
        r, g, b = colorsys.hsv_to_rgb((k * 0.618033988749895) % 1.0, 0.65, 0.8)
        yield f"#{round(r * 255):02X}{round(g * 255):02X}{round(b * 255):02X}"


def controller_metadata(entries: dict, name: str) -> dict:
    """What a result records of the entry ``name`` of ``entries``.

    ``controller_type`` (the type's name), ``paper_role``, ``learner`` and
    ``color`` (from :func:`controller_styles`): what the table, the figures,
    the replays and the claims read off a result.

    Args:
        entries: the named entries of a scenario (controllers and ablation).
        name: one of their names.
    """
    kind = type(entries[name])
    return {
        "controller_type": kind.__name__,
        "paper_role": kind.paper_role,
        "learner": kind.learner,
        "color": controller_styles(entries)[name].color,
    }
