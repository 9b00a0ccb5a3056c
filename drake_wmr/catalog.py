"""What ships with drake-wmr, by name, and what it runs on: cheap to import.

The names of the built-in scenarios, sweep specs and tuning specs, the paper's
study and the formats a sweep stores are defined here, and only here, and
re-exported by :mod:`drake_wmr.scenario`, :mod:`drake_wmr.sweep_spec` and
:mod:`drake_wmr.sweep_store`. This module imports neither Drake nor numpy, so
the ``drake-wmr`` command lists them in its help, and prints its version,
without loading the library.
"""

import importlib.metadata
import platform

#: The built-in scenarios, ``drake_wmr/scenarios/<name>.yaml``.
BUILT_IN = (
    "paper",
    "field",
    "learning",
    "field_sensed",
    "arms",
    "speed_steps",
    "fast_disturbance",
    "figure_eight_arms",
    "payload",
)
#: The paper's study: what `drake-wmr paper` runs by default.
PAPER_STUDY = ("paper", "field")
#: The built-in sweep specs, ``drake_wmr/sweeps/<name>.yaml``.
BUILT_IN_SPECS = (
    "robustness",
    "robustness_sensed",
    "arms",
    "speed_steps",
    "fast_disturbance",
    "figure_eight_arms",
    "payload",
)
#: The built-in tuning specs, ``drake_wmr/tunings/<name>.yaml``.
BUILT_IN_TUNINGS = ("field_robust", "speed_steps_arms")
#: The file formats of a sweep's results store.
FORMATS = ("parquet", "csv")


def versions() -> dict:
    """The versions of drake-wmr, Drake, numpy and Python that run here."""
    found = {}
    for name in ("drake-wmr", "drake", "numpy"):
        try:
            found[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            found[name] = None
    found["python"] = platform.python_version()
    return found


__all__ = [
    "BUILT_IN",
    "BUILT_IN_SPECS",
    "BUILT_IN_TUNINGS",
    "FORMATS",
    "PAPER_STUDY",
    "versions",
]
