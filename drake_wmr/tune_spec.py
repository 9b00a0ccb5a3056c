"""Tuning specs: typed YAML that says which gains a tuning searches, and on what.

A :class:`TuningSpec` names a base scenario (built-in name or YAML file, with
``set`` overrides), the controller entry to tune, the entry's fields to tune
with their bounds (:class:`TunedParameter`), a ``training`` set and a
separate ``validation`` set of conditions (:class:`TuningSet`: sweep-spec
parts, grids and/or Monte Carlo, each set with its own seed) and the
:class:`Objective`'s weights::

    name: ideal_tsmc
    base: field
    set: [duration=2.0, "plant=!IdealPlant {}"]
    controller: TSMC
    parameters:
      TSMC:
        - {path: rho, min: 1.0, max: 30.0, scale: log}
        - {path: K_p, min: 0.5, max: 20.0, scale: log, per_channel: false}
    training:
      seed: 1
      parts:
        mc:
          monte_carlo:
            samples: 8
            parameters:
              robot.mass_scale: !Uniform {min: 0.8, max: 1.4}
    validation:
      seed: 2
      parts:
        mc:
          monte_carlo:
            samples: 16
            parameters:
              robot.mass_scale: !Uniform {min: 0.8, max: 1.4}

``parameters`` is keyed by controller entry, so one spec serves several
entries (``drake-wmr tune SPEC --controller NAME`` picks one). A parameter
whose field is a vector (``rho = [v, w]``) is tuned per channel (one value
each, named ``rho[0]``, ``rho[1]``) unless ``per_channel: false`` (one value
for every entry). Each tuned value ``x`` in ``[min, max]`` is searched as
its unit coordinate ``u``:

    linear: u = (x - min) / (max - min)
    log:    u = (ln x - ln min) / (ln max - ln min)

Every error names the dotted path, the value and the rule
(``tuning.parameters.TSMC[0].min must be > 0 for scale log, got min=0``).
"""

import dataclasses
import math
import os
import typing
from dataclasses import field

import numpy as np
import pandas as pd
from pydrake.common.yaml import yaml_load_typed

from drake_wmr.catalog import BUILT_IN_TUNINGS
from drake_wmr.limits import read_input
from drake_wmr.scenario import BUILT_IN, Scenario, load_scenario, require_word
from drake_wmr.simulation import controller_entry
from drake_wmr.status import STATUSES
from drake_wmr.sweep_spec import (
    PART_SCHEMA,
    SweepPart,
    as_parts,
    check_parts_fit,
    validate_parts,
    values_as_text,
    yaml_text,
)
from drake_wmr.systems.validation import (
    ConfigError,
    fail,
    is_finite_number,
    require,
    require_choice,
    require_nonnegative,
    require_positive,
    validate_tree,
)
from drake_wmr.yaml_strict import check_types, check_unique_keys

TUNING_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "tunings")
#: How a parameter's range is searched.
SCALE_CHOICES = ("linear", "log")


@dataclasses.dataclass
class TunedParameter:
    """One field of the controller entry to tune, and its bounds."""

    # Dotted path into the controller entry (rho, K_p, bel.gamma,
    # observer.bandwidth); the field must hold a number or a list of numbers.
    path: str = ""
    # Lower bound of each tuned value (of every channel's).
    min: float = math.nan
    # Upper bound of each tuned value.
    max: float = math.nan
    # "linear": searched in the value; "log": in its logarithm (for a gain
    # whose useful range spans decades; needs min > 0).
    scale: str = "linear"
    # For a vector field: one tuned value per channel (true), or one value
    # set into every channel (false).
    per_channel: bool = True

    def __post_init__(self):
        self.validate()

    def validate(self):
        require(
            isinstance(self.path, str) and bool(self.path), "path", self.path, "be set"
        )
        for name in ("min", "max"):
            require(
                is_finite_number(getattr(self, name)),
                name,
                getattr(self, name),
                "be a finite number",
            )
        require(
            self.max > self.min,
            "max",
            self.max,
            f"be greater than min ({self.min})",
        )
        require_choice("scale", self.scale, SCALE_CHOICES)
        if self.scale == "log":
            require(self.min > 0, "min", self.min, "be > 0 for scale log")
        require(
            isinstance(self.per_channel, bool),
            "per_channel",
            self.per_channel,
            "be true or false",
        )

    def to_unit(self, value: float) -> float:
        """The unit coordinate u in [0, 1] of ``value`` (module docstring).

        Args:
            value: a tuned value within [min, max].
        """
        if self.scale == "log":
            return (math.log(value) - math.log(self.min)) / (
                math.log(self.max) - math.log(self.min)
            )
        return (value - self.min) / (self.max - self.min)

    def from_unit(self, u: float) -> float:
        """The value of unit coordinate ``u`` (clipped to [0, 1]).

        Args:
            u: the unit coordinate.
        """
        u = min(max(float(u), 0.0), 1.0)
        if self.scale == "log":
            return math.exp(
                math.log(self.min) + u * (math.log(self.max) - math.log(self.min))
            )
        return self.min + u * (self.max - self.min)


@dataclasses.dataclass
class TuningSet:
    """A set of conditions: sweep-spec parts run with one seed."""

    # The base scenario's random_seed for this set: its Monte Carlo sample k
    # of part P draws from sample_seed(seed, P, k) (drake_wmr.sweep_spec).
    seed: int = 0
    # Part name -> a grid and/or a Monte Carlo study, as in a sweep spec.
    parts: dict[str, SweepPart] = field(default_factory=dict)

    def __post_init__(self):
        self.validate()

    def validate(self):
        require(
            isinstance(self.seed, int)
            and not isinstance(self.seed, bool)
            and 0 <= self.seed < 2**32,
            "seed",
            self.seed,
            "be a whole number in [0, 2^32)",
        )
        require(
            isinstance(self.parts, dict) and len(self.parts) > 0,
            "parts",
            self.parts,
            "name at least one part (a grid or a Monte Carlo study)",
        )


@dataclasses.dataclass
class Objective:
    """Weights of the objective: the mean over a set's runs of each run's cost

        cost = failed                                    if the run failed,
        cost = not_converged [not converged]
             + settling_time T_s  + rms_error e_rms
             + torque_tv (TV_R + TV_L) / 2 + time_at_limit T_sat   otherwise,

    with T_s the settling time [s] (the run's duration when it never
    settles), e_rms the RMS position error after settling [m] (or, with
    ``rms_metric: rms_error_compared_m``, from the scenario's
    ``tracking.compare_from``), TV the
    torque's total-variation rate per wheel [N m/s] and T_sat the time held
    at the torque limit [s]. The defaults make a failed run cost most, a run
    that does not converge next, then the continuous terms (a 4 s run that
    converges costs a few units)."""

    # Cost of a failed run (the failure monitor stopped it, or it raised).
    failed: float = 100.0
    # Added for a run that finished without converging.
    not_converged: float = 20.0
    # Per second of settling time.
    settling_time: float = 1.0
    # Per metre of RMS position error.
    rms_error: float = 10.0
    # Per N m/s of the torque's total-variation rate (mean of the wheels).
    torque_tv: float = 0.001
    # Per second held at the torque limit.
    time_at_limit: float = 0.5
    # The run metric e_rms is: the RMS error after settling, or from the
    # scenario's tracking.compare_from (what an experiment declares after a
    # change of the reference, without the approach from the initial offset).
    rms_metric: str = "rms_error_m"

    def __post_init__(self):
        self.validate()

    def validate(self):
        for f in dataclasses.fields(self):
            if f.name in WEIGHTS:
                require_nonnegative(f.name, getattr(self, f.name))
        require(
            self.rms_metric in RMS_METRICS,
            "objective.rms_metric",
            self.rms_metric,
            f"be one of {', '.join(RMS_METRICS)}",
        )


#: The weights of :class:`Objective` (its fields other than ``rms_metric``).
WEIGHTS = (
    "failed",
    "not_converged",
    "settling_time",
    "rms_error",
    "torque_tv",
    "time_at_limit",
)
#: The run metrics ``Objective.rms_metric`` may name.
RMS_METRICS = ("rms_error_m", "rms_error_compared_m")


@dataclasses.dataclass
class TuningSpec:
    """Everything a tuning searches: base, entry, parameters, sets, objective."""

    # Short name (letters, digits, '_' and '-'), shown in the report.
    name: str = "tuning"
    # One paragraph: what the tuning asks.
    description: str = ""
    # Base scenario: a built-in name or a YAML file (relative to the spec).
    base: str = "field"
    # Overrides applied to the base first, as for --set ("duration=4.0").
    set: list[str] = field(default_factory=list)
    # Another scenario (built-in or file) whose controller entries may be
    # tuned on the base too ("" for none); an entry of the base comes first.
    entries: str = ""
    # The controller entry to tune (default: the first of ``parameters``).
    controller: str = ""
    # Controller entry name -> the fields of that entry to tune.
    parameters: dict[str, list[TunedParameter]] = field(default_factory=dict)
    # The conditions the objective is computed on while searching.
    training: TuningSet = field(default_factory=TuningSet)
    # Separate conditions the report compares the start and the tuned
    # gains on (never seen by the search).
    validation: TuningSet = field(default_factory=TuningSet)
    # The objective's weights.
    objective: Objective = field(default_factory=Objective)
    # Candidates evaluated (the start point is the first), each a batch of
    # runs of the training set.
    budget: int = 48
    # Seed of the search (CMA-ES's samples).
    seed: int = 1
    # CMA-ES's initial step, in unit coordinates (the bounds are [0, 1]).
    sigma0: float = 0.2
    # Candidates per CMA-ES generation (0: CMA-ES's default 4 + 3 ln n).
    population: int = 0
    # The one-at-a-time step of the sensitivity, in unit coordinates.
    sensitivity_step: float = 0.1
    # Bootstrap resamples of the medians' 95 % intervals in the report.
    bootstrap: int = 2000
    # Wall time after which a run is stopped and reported failed [s];
    # default: the sweep engine's (the scenario's own limit + 30 s).
    wall_time_limit: float | None = None

    def __post_init__(self):
        self.validate()

    def validate(self):
        require_word("name", self.name)
        require(
            isinstance(self.base, str) and bool(self.base), "base", self.base, "be set"
        )
        require(
            isinstance(self.parameters, dict) and len(self.parameters) > 0,
            "parameters",
            self.parameters,
            "name at least one controller entry and its parameters",
        )
        for name, parameters in self.parameters.items():
            require(
                isinstance(parameters, list) and len(parameters) > 0,
                f"parameters.{name}",
                parameters,
                "be a non-empty list of parameters",
            )
            paths = [p.path for p in parameters]
            repeated = sorted({p for p in paths if paths.count(p) > 1})
            require(not repeated, f"parameters.{name}", repeated, "not repeat paths")
        if self.controller:
            require(
                self.controller in self.parameters,
                "controller",
                self.controller,
                f"be one of the entries of parameters ({', '.join(self.parameters)})",
            )
        for name in ("budget", "bootstrap", "population"):
            value = getattr(self, name)
            require(
                isinstance(value, int) and not isinstance(value, bool),
                name,
                value,
                "be a whole number",
            )
        require(self.budget >= 1, "budget", self.budget, "be at least 1")
        require(self.bootstrap >= 100, "bootstrap", self.bootstrap, "be at least 100")
        require(
            self.population == 0 or self.population >= 2,
            "population",
            self.population,
            "be 0 (CMA-ES's default) or at least 2",
        )
        require(
            isinstance(self.seed, int)
            and not isinstance(self.seed, bool)
            and 0 <= self.seed < 2**31,
            "seed",
            self.seed,
            "be a whole number in [0, 2^31)",
        )
        require_positive("sigma0", self.sigma0)
        require(self.sigma0 <= 1.0, "sigma0", self.sigma0, "be at most 1")
        require_positive("sensitivity_step", self.sensitivity_step)
        require(
            self.sensitivity_step <= 0.5,
            "sensitivity_step",
            self.sensitivity_step,
            "be at most 0.5",
        )
        if self.wall_time_limit is not None:
            require_positive("wall_time_limit", self.wall_time_limit)


@dataclasses.dataclass
class Dimension:
    """One searched coordinate: a parameter, or one channel of it."""

    # Its column name: the path, with [i] for one channel of a vector.
    label: str
    # The parameter it belongs to.
    parameter: TunedParameter
    # The channel (None: a scalar field, or every channel at once).
    channel: int | None
    # The entry's starting value.
    start: float


@dataclasses.dataclass
class Problem:
    """A tuning spec resolved: the start scenario, the entry and the dimensions."""

    # The spec (with the chosen controller).
    spec: TuningSpec
    # The controller entry's name.
    controller: str
    # The base with ``set`` applied and only this entry (its start values).
    start: Scenario
    # The searched coordinates, in order.
    dimensions: list[Dimension]

    def overrides(self, values) -> list[str]:
        """The ``--set`` overrides that put ``values`` (one per dimension) into
        the entry, one per parameter (``controllers.TSMC.rho=[5.0, 7.5]``).

        Args:
            values: the tuned values, in the order of :attr:`dimensions`.
        """
        entry = self.start.controllers[self.controller]
        by_path: dict[str, object] = {}
        for dimension, value in zip(self.dimensions, values, strict=True):
            path = dimension.parameter.path
            current = by_path.get(path, _get(entry, path))
            if isinstance(current, list):
                current = list(current)
                if dimension.channel is None:
                    current = [float(value)] * len(current)
                else:
                    current[dimension.channel] = float(value)
            else:
                current = float(value)
            by_path[path] = current
        return [
            f"controllers.{self.controller}.{path}={yaml_text(value)}"
            for path, value in by_path.items()
        ]

    def values(self, units) -> list[float]:
        """The tuned values of unit coordinates ``units``.

        Args:
            units: one unit coordinate per dimension.
        """
        return [
            d.parameter.from_unit(u)
            for d, u in zip(self.dimensions, units, strict=True)
        ]

    def units(self, values) -> list[float]:
        """The unit coordinates of tuned ``values``.

        Args:
            values: one tuned value per dimension.
        """
        return [
            d.parameter.to_unit(v) for d, v in zip(self.dimensions, values, strict=True)
        ]


def candidate_cost(table: pd.DataFrame, objective: Objective) -> dict:
    """The objective of one candidate's runs and its parts (means over runs).

    Each run's cost is :class:`Objective`'s: ``failed`` for a failed run;
    otherwise ``not_converged`` if it did not converge, plus the weighted
    settling time (the run's duration if it never settled), RMS error,
    mean torque TV rate of the two wheels and time at the limit. A metric a
    finished run lacks (NaN) adds nothing, except the settling time.

    Args:
        table: the candidate's rows (the sweep's table).
        objective: the weights.

    Returns:
        ``objective`` and ``cost_<part>`` for each part of
        :data:`COST_PARTS`, and ``n_<status>`` for each status.
    """
    n = len(table)
    require(n > 0, "candidate", n, "have at least one run")
    status = table["status"].to_numpy()
    failed = status == "failed"
    finished = ~failed

    def column(name, fill=0.0):
        if name not in table:
            return np.full(n, fill)
        values = pd.to_numeric(table[name], errors="coerce").to_numpy(dtype=float)
        return np.where(np.isnan(values), fill, values)

    duration = column("duration_s", math.nan)
    settle = pd.to_numeric(
        table.get("settling_time_s", pd.Series([math.nan] * n)), errors="coerce"
    ).to_numpy(dtype=float)
    settle = np.where(np.isnan(settle), duration, settle)
    tv = (column("tv_rate_Nm_per_s_R") + column("tv_rate_Nm_per_s_L")) / 2
    terms = {
        "failed": failed * objective.failed,
        "not_converged": (status == "not_converged") * objective.not_converged,
        "settling_time": finished * np.nan_to_num(settle) * objective.settling_time,
        "rms_error": finished * column(objective.rms_metric) * objective.rms_error,
        "torque_tv": finished * tv * objective.torque_tv,
        "time_at_limit": finished
        * column("time_saturated_s")
        * objective.time_at_limit,
    }
    parts = {f"cost_{k}": float(np.mean(v)) for k, v in terms.items()}
    result = {"objective": float(sum(parts.values())), **parts}
    for name in STATUSES:
        result[f"n_{name}"] = int((status == name).sum())
    return result


def load_tuning_spec(source: str) -> tuple[TuningSpec, str]:
    """A built-in tuning spec by name (``field_robust``) or a YAML file;
    (spec, its path). Every value is checked against the base scenario here,
    so each error names its place in the spec.

    Args:
        source: a built-in name or the path of a YAML file.
    """
    path = tuning_spec_path(source)
    text = read_input(path, "tuning", source)
    check_unique_keys(text, path)
    text = values_as_text(
        text, path, holders=(("training",), ("validation",)), what="tuning"
    )
    check_types(text, path, TuningSpec, name="tuning")
    try:
        loaded = yaml_load_typed(
            schema=_LoadedTuning,
            data=text,
            defaults=_LoadedTuning(training=_LoadedSet(), validation=_LoadedSet()),
            retain_map_defaults=False,
        )
    except ConfigError:
        raise
    except (RuntimeError, KeyError, TypeError, ValueError, AssertionError) as error:
        raise ConfigError(f"tuning file {path}: {error}") from None
    spec = _as(TuningSpec, loaded)
    spec.parameters = {
        name: [_as(TunedParameter, p) for p in parameters]
        for name, parameters in loaded.parameters.items()
    }
    for name in ("training", "validation"):
        tuning_set = _as(TuningSet, getattr(loaded, name))
        tuning_set.parts = as_parts(tuning_set.parts)
        setattr(spec, name, tuning_set)
    here = os.path.dirname(path)
    for name in ("base", "entries"):
        value = getattr(spec, name)
        if value and not os.path.isabs(value) and value not in BUILT_IN:
            setattr(spec, name, os.path.join(here, value))
    validated_tuning_spec(spec)
    return spec, path


def tuning_spec_path(source: str) -> str:
    """The YAML file of a built-in tuning spec name, or ``source`` if a file.

    Args:
        source: a built-in name or a YAML file path.
    """
    path = (
        os.path.join(TUNING_DIR, f"{source}.yaml")
        if source in BUILT_IN_TUNINGS
        else source
    )
    if not os.path.isfile(path):
        fail(
            "tuning",
            source,
            f"be a built-in tuning spec ({', '.join(BUILT_IN_TUNINGS)}) or an "
            "existing YAML file",
        )
    return path


def validated_tuning_spec(spec: TuningSpec) -> TuningSpec:
    """Validate every field of ``spec`` (errors name the dotted path).

    Args:
        spec: the spec.
    """
    if not isinstance(spec, TuningSpec):
        fail("tuning", spec, "be a TuningSpec")
    validate_tree(spec, "tuning")
    for name, parameters in spec.parameters.items():
        for index, parameter in enumerate(parameters):
            validate_tree(parameter, f"tuning.parameters.{name}[{index}]")
    for name in ("training", "validation"):
        validate_parts(getattr(spec, name).parts, f"tuning.{name}.parts")
    return spec


def resolve(spec: TuningSpec, controller: str | None = None) -> Problem:
    """The :class:`Problem` of ``spec`` for ``controller`` (default: the
    spec's ``controller``, or the first entry of its ``parameters``).

    The entry is looked up in the base (after ``set``), then in ``entries``;
    each parameter's path must name a number or list of numbers of that
    entry, and its start value must lie within its bounds.

    Args:
        spec: the spec.
        controller: a controller entry name (names match ignoring case and
            '-' against '_'), or None.
    """
    validated_tuning_spec(spec)
    try:
        base = load_scenario(spec.base, spec.set)
    except ConfigError as error:
        raise ConfigError(f"tuning.base/set: {error}") from None
    wanted = controller or spec.controller or next(iter(spec.parameters))
    name, entry = _find_entry(spec, base, wanted)
    keys = {k.lower().replace("-", "_"): k for k in spec.parameters}
    key = keys.get(name.lower().replace("-", "_"))
    if key is None:
        fail(
            "--controller",
            wanted,
            f"be an entry the spec gives parameters for ({', '.join(spec.parameters)})",
        )
    start = dataclasses.replace(base, controllers={name: entry}, ablation={})
    dimensions = []
    for index, parameter in enumerate(spec.parameters[key]):
        where = f"tuning.parameters.{key}[{index}]"
        dimensions.extend(_dimensions(parameter, entry, where))
    require(
        len(dimensions) >= 2,
        f"tuning.parameters.{key}",
        [d.label for d in dimensions],
        "give at least 2 tuned coordinates (CMA-ES searches 2 or more; a vector "
        "field per channel gives one per entry)",
    )
    for part_set in ("training", "validation"):
        with_seed = dataclasses.replace(start, random_seed=getattr(spec, part_set).seed)
        check_parts_fit(
            with_seed, getattr(spec, part_set).parts, f"tuning.{part_set}.parts"
        )
    return Problem(spec=spec, controller=name, start=start, dimensions=dimensions)


def _find_entry(spec: TuningSpec, base: Scenario, wanted: str):
    entries = dict(base.all_controllers())
    if spec.entries:
        try:
            other = load_scenario(spec.entries)
        except ConfigError as error:
            raise ConfigError(f"tuning.entries: {error}") from None
        for name, entry in other.all_controllers().items():
            entries.setdefault(name, entry)
    holder = dataclasses.replace(base, controllers=entries, ablation={})
    try:
        return controller_entry(holder, wanted)
    except ConfigError:
        fail("--controller", wanted, f"be one of {', '.join(entries)}")


def _dimensions(parameter: TunedParameter, entry, where: str) -> list[Dimension]:
    try:
        value = _get(entry, parameter.path)
    except (AttributeError, KeyError, TypeError):
        fail(
            f"{where}.path",
            parameter.path,
            f"name a field of the {type(entry).__name__} entry",
        )
    numbers = value if isinstance(value, list) else [value]
    if not numbers or not all(is_finite_number(v) for v in numbers):
        fail(f"{where}.path", parameter.path, "name a number or a list of numbers")
    if any(isinstance(v, int) for v in numbers):
        fail(
            f"{where}.path",
            parameter.path,
            f"name a real-valued field (it holds {value!r}, whole numbers)",
        )
    for index, v in enumerate(numbers):
        if not parameter.min <= v <= parameter.max:
            fail(
                f"{where}.min",
                parameter.min,
                f"and max ({parameter.max}) hold the start value {v}",
                where=f"entry {index}" if isinstance(value, list) else "",
            )
    if not isinstance(value, list):
        return [Dimension(parameter.path, parameter, None, float(value))]
    if not parameter.per_channel:
        require(
            len(set(numbers)) == 1,
            f"{where}.per_channel",
            parameter.per_channel,
            f"be true when the start values differ ({numbers})",
        )
        return [Dimension(parameter.path, parameter, None, float(numbers[0]))]
    return [
        Dimension(f"{parameter.path}[{i}]", parameter, i, float(v))
        for i, v in enumerate(numbers)
    ]


def _get(entry, path: str):
    node = entry
    for part in path.split("."):
        node = node[part] if isinstance(node, dict) else getattr(node, part)
    if isinstance(node, np.ndarray):
        node = node.tolist()
    return node


def _loader(cls, name: str, types: dict):
    """``cls`` as a plain dataclass (no validation on construction) for the
    YAML loader, with ``types`` changed."""
    hints = typing.get_type_hints(cls)
    fields = []
    for f in dataclasses.fields(cls):
        default = (
            field(default=f.default)
            if f.default is not dataclasses.MISSING
            else field(default_factory=f.default_factory)
        )
        fields.append((f.name, types.get(f.name, hints[f.name]), default))
    return dataclasses.make_dataclass(name, fields)


def _as(cls, loaded):
    """A ``cls`` with the fields of ``loaded`` (validated after, with paths)."""
    value = cls.__new__(cls)
    for f in dataclasses.fields(cls):
        setattr(value, f.name, getattr(loaded, f.name))
    return value


_LoadedParameter = _loader(TunedParameter, "_LoadedParameter", {})
_LoadedSet = _loader(TuningSet, "_LoadedSet", {"parts": dict[str, PART_SCHEMA]})
_LoadedTuning = _loader(
    TuningSpec,
    "_LoadedTuning",
    {
        "training": _LoadedSet,
        "validation": _LoadedSet,
        "parameters": dict[str, list[_LoadedParameter]],
    },
)


__all__ = [
    "SCALE_CHOICES",
    "Dimension",
    "Objective",
    "Problem",
    "candidate_cost",
    "TunedParameter",
    "TuningSet",
    "TuningSpec",
    "load_tuning_spec",
    "resolve",
    "tuning_spec_path",
    "validated_tuning_spec",
]
