"""Sweep specs: typed YAML that says which runs a sweep makes.

A :class:`SweepSpec` names a base scenario (built-in name or YAML file), the
overrides applied to it, the controllers to compare and one or more named
*parts*. A part is a grid (axes: dotted paths into the scenario, each with a
list of values; the runs are every combination), a Monte Carlo study
(``samples`` draws of Drake's schema distributions, ``!Uniform``,
``!Gaussian``, ``!UniformDiscrete``, ``!UniformVector``, one per dotted
path), or both (every grid point with every sample)::

    name: friction_and_mass
    base: field
    set: [duration=4.0]
    controllers: [TSMC, BEL-TSMC]
    parts:
      grid:
        grid:
          - {path: plant.friction, values: [0.3, 0.6, 1.0], harder: smaller}
          - {path: robot.mass_scale, values: [0.8, 1.4], harder: larger}
      monte_carlo:
        monte_carlo:
          samples: 50
          parameters:
            plant.friction: !Uniform {min: 0.3, max: 1.0}

Grid values are read with the type of the field their path names (as
``drake-wmr --set`` reads them), so a bad value is an error naming the axis,
the value and the rule before any run starts. Monte Carlo sample ``k`` of
part ``P`` draws from its own seed, derived from the base scenario's
``random_seed``, ``P`` and ``k`` (:func:`sample_seed`), which also becomes
the run's ``random_seed``: every sample is reproducible from its scenario
alone. :func:`expand` turns a spec into its list of :class:`RunTask`
(:func:`iter_tasks` one at a time, :func:`count_runs` counts them).
"""

import copy
import dataclasses
import hashlib
import itertools
import json
import math
import os
import typing
from collections.abc import Iterator
from dataclasses import field

import numpy as np
import yaml
from pydrake.common import RandomGenerator, schema
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed
from yaml.nodes import MappingNode, ScalarNode, SequenceNode

from drake_wmr.catalog import BUILT_IN_SPECS
from drake_wmr.limits import read_input
from drake_wmr.scenario import (
    BUILT_IN,
    Scenario,
    apply_overrides,
    load_scenario,
    require_word,
)
from drake_wmr.simulation import controller_entry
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

SPEC_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "sweeps")

#: Drake's schema distributions a Monte Carlo parameter may be (by YAML tag).
Distribution = typing.Union[  # noqa: UP007 (pydrake's YAML reads typing.Union)
    schema.Deterministic,
    schema.Gaussian,
    schema.Uniform,
    schema.UniformDiscrete,
    schema.UniformVectorX,
    schema.GaussianVectorX,
    schema.DeterministicVectorX,
]

#: Which runs keep their arrays (``arrays/<run_id>.npz``).
ARRAY_CHOICES = ("none", "failed", "not_ok", "all")
#: Directions of a margin along an axis.
HARDER_CHOICES = ("", "larger", "smaller")


@dataclasses.dataclass
class GridAxis:
    """One axis of a grid: a dotted path into the scenario and its values."""

    # Dotted path into the scenario, as for --set (plant.friction, initial.q).
    path: str = ""
    # The values, each read with the type of the field at ``path``.
    values: list = field(default_factory=list)
    # Its column in the table and its label in maps (default: the path).
    name: str = ""
    # One number per value placing it on the axis (maps, margins); default:
    # the values themselves, which must then be numbers.
    coordinates: list[float] = field(default_factory=list)
    # Which way the axis gets harder ("larger", "smaller"): its margin is
    # reported in that direction; "" for no margin.
    harder: str = ""
    # The coordinate the other axes' one-at-a-time margins hold this axis
    # at (default: the first value's).
    nominal: float | None = None

    def __post_init__(self):
        self.validate()

    def validate(self):
        require(
            isinstance(self.path, str) and bool(self.path), "path", self.path, "be set"
        )
        require(
            isinstance(self.values, list) and len(self.values) > 0,
            "values",
            self.values,
            "be a non-empty list",
        )
        require_choice("harder", self.harder, HARDER_CHOICES)
        if self.coordinates:
            require(
                len(self.coordinates) == len(self.values),
                "coordinates",
                self.coordinates,
                f"give one number per value ({len(self.values)})",
            )
        coordinates = self.axis_coordinates()
        if self.harder or self.nominal is not None:
            require(
                all(is_finite_number(c) for c in coordinates),
                "coordinates",
                coordinates,
                "be numbers (give coordinates for values that are not) to have "
                "a margin or a nominal",
            )
        if self.nominal is not None:
            require(
                self.nominal in coordinates,
                "nominal",
                self.nominal,
                f"be one of the axis' coordinates {coordinates}",
            )

    @property
    def label(self) -> str:
        """The axis' column name: ``name``, or the path."""
        return self.name or self.path

    def axis_coordinates(self) -> list:
        """The number (or, for a scalar value without coordinates, the value)
        that places each value on the axis; JSON text for other values."""
        if self.coordinates:
            return list(self.coordinates)
        return [_scalar_or_json(_plain(v)) for v in self.values]

    def nominal_coordinate(self):
        """The coordinate other margins hold this axis at."""
        return self.nominal if self.nominal is not None else self.axis_coordinates()[0]


@dataclasses.dataclass
class MonteCarlo:
    """Random draws of scenario values from Drake's schema distributions."""

    # Number of samples (0: no Monte Carlo in this part).
    samples: int = 0
    # Dotted path -> distribution (!Uniform, !Gaussian, !UniformDiscrete,
    # !UniformVector, ...), drawn in this order for each sample.
    parameters: dict[str, Distribution] = field(default_factory=dict)

    def __post_init__(self):
        self.validate()

    def validate(self):
        require(
            isinstance(self.samples, int)
            and not isinstance(self.samples, bool)
            and self.samples >= 0,
            "samples",
            self.samples,
            "be a whole number >= 0",
        )
        require(
            not (self.samples and not self.parameters),
            "parameters",
            self.parameters,
            "name at least one dotted path to draw when samples > 0",
        )
        for path, distribution in self.parameters.items():
            check_distribution(f"parameters.{path}", distribution)


def check_distribution(name: str, distribution) -> None:
    """Raise a ConfigError unless ``distribution`` can be drawn from as written.

    Drake samples whatever it is given: a ``!Uniform`` with min > max draws
    from [max, min], a ``!Gaussian`` with a negative stddev from the
    Gaussian of |stddev|. So: every number finite, min <= max (each entry of
    a vector), stddev >= 0, a vector's min and max (or mean and stddev, one
    stddev for all entries allowed) of one length, a discrete choice of at
    least one value.

    Args:
        name: the field's name, for the message (``parameters.plant.friction``).
        distribution: one of :data:`Distribution`'s types.
    """

    def numbers(field_name):
        value = getattr(distribution, field_name)
        values = np.atleast_1d(np.asarray(value, dtype=float)).tolist()
        for index, item in enumerate(values):
            if not math.isfinite(item):
                fail(
                    f"{name}.{field_name}",
                    _plain(value),
                    "contain only finite numbers",
                    where=f"entry {index}" if np.ndim(value) else "",
                )
        return values

    if isinstance(distribution, (schema.Deterministic, schema.DeterministicVectorX)):
        numbers("value")
    elif isinstance(distribution, (schema.Gaussian, schema.GaussianVectorX)):
        mean, stddev = numbers("mean"), numbers("stddev")
        for index, value in enumerate(stddev):
            if value < 0:
                fail(
                    f"{name}.stddev",
                    _plain(distribution.stddev),
                    "be >= 0",
                    where=f"entry {index}" if len(stddev) > 1 else "",
                )
        if isinstance(distribution, schema.GaussianVectorX):
            require(
                len(stddev) in (1, len(mean)),
                f"{name}.stddev",
                stddev,
                f"have one entry or one per entry of mean ({len(mean)})",
            )
    elif isinstance(distribution, (schema.Uniform, schema.UniformVectorX)):
        low, high = numbers("min"), numbers("max")
        require(
            len(low) == len(high),
            f"{name}.max",
            high,
            f"have as many entries as min ({len(low)})",
        )
        for index, (a, b) in enumerate(zip(low, high, strict=True)):
            if a > b:
                entry = f" (entry {index})" if len(low) > 1 else ""
                raise ConfigError(
                    f"{name} must have min <= max, got min={_plain(distribution.min)}"
                    f", max={_plain(distribution.max)}{entry}"
                )
    elif isinstance(distribution, schema.UniformDiscrete):
        values = numbers("values")
        require(bool(values), f"{name}.values", values, "hold at least one value")


def range_ends(distribution) -> list:
    """The values that bound ``distribution``'s draws (min and max, each
    discrete value, the one value); a Gaussian has no bound: its mean.

    Args:
        distribution: one of :data:`Distribution`'s types.
    """
    if isinstance(distribution, (schema.Uniform, schema.UniformVectorX)):
        return [_plain(distribution.min), _plain(distribution.max)]
    if isinstance(distribution, schema.UniformDiscrete):
        return list(_plain(distribution.values))
    if isinstance(distribution, (schema.Gaussian, schema.GaussianVectorX)):
        return [_plain(distribution.mean)]
    return [_plain(distribution.value)]


@dataclasses.dataclass
class SweepPart:
    """A grid, a Monte Carlo study, or both (every grid point with every sample)."""

    # Axes; the runs are every combination of their values (last fastest).
    grid: list[GridAxis] = field(default_factory=list)
    # Random draws (samples: 0 for none).
    monte_carlo: MonteCarlo = field(default_factory=MonteCarlo)

    def __post_init__(self):
        self.validate()

    def validate(self):
        require(
            bool(self.grid) or self.monte_carlo.samples > 0,
            "grid",
            self.grid,
            "have at least one axis, or monte_carlo.samples be > 0",
        )
        labels = [axis.label for axis in self.grid]
        paths = [axis.path for axis in self.grid]
        paths += list(self.monte_carlo.parameters)
        for names, what in ((labels, "axis names"), (paths, "paths")):
            repeated = sorted({n for n in names if names.count(n) > 1})
            require(not repeated, "grid", repeated, f"not repeat {what}")


@dataclasses.dataclass
class SweepSpec:
    """Everything a sweep runs: base scenario, controllers, parts, what to keep."""

    # Short name (letters, digits, '_' and '-'), shown in the report.
    name: str = "sweep"
    # One paragraph: what the sweep asks.
    description: str = ""
    # Base scenario: a built-in name (paper, field) or a YAML file (a relative
    # path is relative to the spec file).
    base: str = "field"
    # Overrides applied to the base first, as for --set ("duration=4.0").
    set: list[str] = field(default_factory=list)
    # Controller entries of the base to compare (default: all its controllers).
    controllers: list[str] = field(default_factory=list)
    # The sweep's parts by name (the table's ``part`` column).
    parts: dict[str, SweepPart] = field(default_factory=dict)
    # Which runs keep their arrays as npz: none, failed, not_ok (failed or
    # not converged) or all.
    arrays: str = "none"
    # Also keep the arrays of every n-th run (0: none).
    array_sample: int = 0
    # Wall time after which a run is stopped (its worker restarted) and
    # reported failed [s]; default: the scenario's own wall-time limit
    # (failure.wall_time_grace + failure.max_wall_time_rate x duration) + 30 s.
    wall_time_limit: float | None = None
    # The metrics declared before running (table columns, e.g. rms_error_m,
    # tv_rate_Nm_per_s_R): the report gives each controller's median of each
    # with its 95 % interval, per part (drake_wmr.sweep_report.metric_medians).
    metrics: list[str] = field(default_factory=list)
    # A controller of `controllers` the others are compared with run by run
    # (the same sample: a paired difference, its median and 95 % interval);
    # "" for none.
    reference_controller: str = ""

    def __post_init__(self):
        self.validate()

    def validate(self):
        require_word("name", self.name)
        for i, metric in enumerate(self.metrics):
            require(
                isinstance(metric, str) and metric.isidentifier(),
                f"metrics[{i}]",
                metric,
                "be the name of a metric column (letters, digits, '_')",
            )
        require(
            isinstance(self.reference_controller, str),
            "reference_controller",
            self.reference_controller,
            "be a controller's name or empty",
        )
        if self.reference_controller and self.controllers:
            require(
                self.reference_controller.lower()
                in [c.lower() for c in self.controllers],
                "reference_controller",
                self.reference_controller,
                f"be one of controllers {self.controllers}",
            )
        require(
            isinstance(self.base, str) and bool(self.base), "base", self.base, "be set"
        )
        require(
            isinstance(self.parts, dict) and len(self.parts) > 0,
            "parts",
            self.parts,
            "name at least one part (a grid or a Monte Carlo study)",
        )
        for name in self.parts:
            require_word("parts", name)
        require_choice("arrays", self.arrays, ARRAY_CHOICES)
        require(
            isinstance(self.array_sample, int)
            and not isinstance(self.array_sample, bool),
            "array_sample",
            self.array_sample,
            "be a whole number",
        )
        require_nonnegative("array_sample", self.array_sample)
        if self.wall_time_limit is not None:
            require_positive("wall_time_limit", self.wall_time_limit)


@dataclasses.dataclass
class RunTask:
    """One run of a sweep, as plain data (what a worker receives)."""

    # Position in the spec's order of runs.
    index: int
    # Hash of the run's scenario (which holds only this controller).
    run_id: str
    # The part's name.
    part: str
    # The controller entry's name.
    controller: str
    # The run's scenario: the base with this run's values, this controller only.
    scenario: Scenario
    # Hash of the scenario the run shares with the other controllers.
    scenario_hash: str
    # Column -> swept value (axis coordinate, or the drawn value).
    swept: dict
    # Monte Carlo sample number, or None for a grid run.
    sample: int | None
    # The dotted-path overrides that make this run from the base, in order.
    overrides: list[str]
    # Keep this run's arrays whatever its status.
    keep_arrays: bool = False


def load_sweep_spec(source: str) -> tuple[SweepSpec, str]:
    """A built-in spec by name (``robustness``) or a YAML file; (spec, its path).

    Grid values are checked against the base scenario here, so every error
    names its place in the spec (``sweep.parts.grid.grid[0].values[2]``).

    Args:
        source: a built-in name or the path of a YAML file.
    """
    path = spec_path(source)
    text = read_input(path, "sweep", source)
    check_unique_keys(text, path)
    text = values_as_text(text, path)
    check_types(text, path, SweepSpec, name="sweep")
    try:
        spec = yaml_load_typed(
            schema=_LoadedSpec,
            data=text,
            defaults=_LoadedSpec(),
            retain_map_defaults=False,
        )
    except ConfigError:
        raise
    except (RuntimeError, KeyError, TypeError, ValueError, AssertionError) as error:
        raise ConfigError(f"sweep file {path}: {error}") from None
    spec = _as_spec(spec)
    if not os.path.isabs(spec.base) and spec.base not in BUILT_IN:
        spec.base = os.path.join(os.path.dirname(path), spec.base)
    validated_spec(spec)
    base_scenario(spec)  # the values fit the base (errors name the spec path)
    return spec, path


def spec_path(source: str) -> str:
    """The YAML file of a built-in spec name, or ``source`` if it is a file.

    Args:
        source: a built-in name or a YAML file path.
    """
    path = (
        os.path.join(SPEC_DIR, f"{source}.yaml") if source in BUILT_IN_SPECS else source
    )
    if not os.path.isfile(path):
        fail(
            "sweep",
            source,
            f"be a built-in spec ({', '.join(BUILT_IN_SPECS)}) or an existing "
            "YAML file",
        )
    return path


def validated_spec(spec: SweepSpec) -> SweepSpec:
    """Validate every field of ``spec`` (errors name the dotted path).

    Args:
        spec: the spec.
    """
    if not isinstance(spec, SweepSpec):
        fail("sweep", spec, "be a SweepSpec")
    validate_tree(spec, "sweep")
    validate_parts(spec.parts, "sweep.parts")
    return spec


def validate_parts(parts: dict, where: str) -> None:
    """Validate every part, axis and Monte Carlo study of ``parts``.

    Args:
        parts: part name -> :class:`SweepPart`.
        where: the dotted path of ``parts`` in the messages (``sweep.parts``).
    """
    for name, part in parts.items():
        require_word(where, name)
        if not isinstance(part, SweepPart):
            fail(f"{where}.{name}", part, "be a SweepPart")
        validate_tree(part, f"{where}.{name}")
        validate_tree(part.monte_carlo, f"{where}.{name}.monte_carlo")
        for index, axis in enumerate(part.grid):
            validate_tree(axis, f"{where}.{name}.grid[{index}]")


def base_scenario(spec: SweepSpec) -> Scenario:
    """The spec's base scenario with its ``set`` applied, every value checked.

    Each grid value and each Monte Carlo path is tried on it, so a bad one is
    reported with its place in the spec before any run starts.

    Args:
        spec: the spec.
    """
    validated_spec(spec)
    try:
        base = load_scenario(spec.base, spec.set)
    except ConfigError as error:
        raise ConfigError(f"sweep.base/set: {error}") from None
    for name in spec.controllers:
        try:
            controller_entry(base, name)
        except ConfigError as error:
            raise ConfigError(f"sweep.{error}") from None
    check_parts_fit(base, spec.parts, "sweep.parts")
    return base


def check_parts_fit(base: Scenario, parts: dict, where: str) -> None:
    """Try each grid value and each end of each Monte Carlo range on ``base``:
    a bad one is a ConfigError naming its place (``where.NAME.grid[0].values[2]``).

    Args:
        base: the scenario the parts vary.
        parts: part name -> :class:`SweepPart`.
        where: the dotted path of ``parts`` in the messages.
    """
    for name, part in parts.items():
        for a, axis in enumerate(part.grid):
            for v, value in enumerate(axis.values):
                here = f"{where}.{name}.grid[{a}].values[{v}]"
                _try(base, [f"{axis.path}={yaml_text(value)}"], here)
        for path, distribution in part.monte_carlo.parameters.items():
            here = f"{where}.{name}.monte_carlo.parameters.{path}"
            for end in range_ends(distribution):  # the range fits the field
                _try(base, [f"{path}={yaml_text(end)}"], here)


def expand(spec: SweepSpec, limit: int | None = None) -> list[RunTask]:
    """Every run of ``spec`` (or its first ``limit``), in order: part, grid
    point, sample, controller.

    Args:
        spec: the spec.
        limit: stop after this many runs (None: all); the runs after it are
            never made, so a quick look at a large spec starts at once.
    """
    return list(itertools.islice(iter_tasks(spec), limit))


def iter_tasks(spec: SweepSpec) -> Iterator[RunTask]:
    """The runs of ``spec`` one at a time, in the order of :func:`expand`.

    Args:
        spec: the spec.
    """
    base = base_scenario(spec)
    names = [controller_entry(base, n)[0] for n in spec.controllers] or list(
        base.controllers
    )
    entries = base.all_controllers()
    texts: dict = {}  # (field, repr of its value) -> its YAML, see _scenario_text
    index = 0
    for part_name, part in spec.parts.items():
        axes = part.grid
        coordinates = [axis.axis_coordinates() for axis in axes]
        points = itertools.product(*(range(len(axis.values)) for axis in axes))
        samples = (
            range(part.monte_carlo.samples) if part.monte_carlo.samples else [None]
        )
        for point in points:
            grid_overrides = [
                f"{axis.path}={yaml_text(axis.values[i])}"
                for axis, i in zip(axes, point, strict=True)
            ]
            swept = {
                axis.label: values[i]
                for axis, values, i in zip(axes, coordinates, point, strict=True)
            }
            for sample in samples:
                overrides, values = list(grid_overrides), dict(swept)
                if sample is not None:
                    seed = sample_seed(base.random_seed, part_name, sample)
                    generator = RandomGenerator(seed)
                    overrides.append(f"random_seed={seed}")
                    for path, distribution in part.monte_carlo.parameters.items():
                        drawn = _plain(distribution.Sample(generator))
                        overrides.append(f"{path}={yaml_text(drawn)}")
                        values[path] = _scalar_or_json(drawn)
                # A draw out of its field's range (a Gaussian's tail) is named
                # by its part and sample, before any run starts.
                where = f"sweep.parts.{part_name}.monte_carlo sample {sample}"
                scenario = _try(base, overrides, where)
                shared = _scenario_text(scenario, texts)
                for name in names:
                    single = _with_controller(scenario, name, entries[name])
                    yield RunTask(
                        index=index,
                        run_id=_digest(_scenario_text(single, texts)),
                        part=part_name,
                        controller=name,
                        scenario=single,
                        scenario_hash=_digest(shared),
                        swept=values,
                        sample=sample,
                        overrides=overrides,
                        keep_arrays=bool(spec.array_sample)
                        and index % spec.array_sample == 0,
                    )
                    index += 1


def count_runs(spec: SweepSpec) -> int:
    """The number of runs of ``spec``, without making them.

    Args:
        spec: a validated spec whose controllers are those of its base (or
            all of them when it names none).
    """
    controllers = len(spec.controllers) or len(base_scenario(spec).controllers)
    total = 0
    for part in spec.parts.values():
        total += math.prod(len(axis.values) for axis in part.grid) * max(
            part.monte_carlo.samples, 1
        )
    return total * controllers


def sample_seed(seed: int, part: str, sample: int) -> int:
    """The seed of Monte Carlo sample ``sample`` of part ``part``.

    The first 4 bytes (big-endian) of SHA-256 of ``"<seed>/<part>/<sample>"``:
    independent of the number of samples and of the other parts, so a sample
    is the same whatever else the sweep holds.

    Args:
        seed: the base scenario's ``random_seed``.
        part: the part's name.
        sample: the sample number, from 0.
    """
    digest = hashlib.sha256(f"{seed}/{part}/{sample}".encode()).digest()
    return int.from_bytes(digest[:4], "big")


def run_wall_time_limit(spec: SweepSpec, scenario: Scenario) -> float:
    """The wall time after which a run of ``scenario`` is stopped [s].

    Args:
        spec: the spec (its ``wall_time_limit``, if set, is the answer).
        scenario: the run's scenario (its failure limits give the default).
    """
    if spec.wall_time_limit is not None:
        return float(spec.wall_time_limit)
    limits = scenario.failure
    return limits.wall_time_grace + limits.max_wall_time_rate * scenario.duration + 30


def yaml_text(value) -> str:
    """``value`` as a YAML value for :func:`drake_wmr.scenario.apply_overrides`.

    A string is taken as YAML already (``"!IdealPlant {}"``, ``"scale"``);
    numbers are written exactly (``repr``); lists and arrays as flow lists.

    Args:
        value: a string, number, bool or (nested) list or numpy array of them.
    """
    value = _plain(value)
    if isinstance(value, str):
        return value
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, list):
        return "[" + ", ".join(yaml_text(v) for v in value) + "]"
    fail("value", value, "be a YAML text, a number, a bool or a list of them")


# ---------------------------------------------------------------------------


def _loader_schema(cls, name: str, types: dict):
    """``cls`` as a plain dataclass for the YAML loader, with ``types`` changed."""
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


# The loader's schemas: each grid value as its YAML text (read path by path).
_LoadedAxis = _loader_schema(GridAxis, "_LoadedAxis", {"values": list[str]})
_LoadedPart = _loader_schema(SweepPart, "_LoadedPart", {"grid": list[_LoadedAxis]})
#: The loader's schema of a part (grid values as YAML text; :func:`as_parts`).
PART_SCHEMA = _LoadedPart
_LoadedSpec = _loader_schema(
    SweepSpec, "_LoadedSpec", {"parts": dict[str, _LoadedPart]}
)


def _as_spec(loaded: _LoadedSpec) -> SweepSpec:
    """The :class:`SweepSpec` of a loaded spec (validated after, with paths)."""
    spec = SweepSpec.__new__(SweepSpec)
    for f in dataclasses.fields(_LoadedSpec):
        setattr(spec, f.name, getattr(loaded, f.name))
    spec.parts = as_parts(loaded.parts)
    return spec


def as_parts(loaded: dict) -> dict:
    """The :class:`SweepPart` of each part read with the loader's schema
    (``_LoadedPart``: grid values as YAML text); validated after, with paths.

    Args:
        loaded: part name -> loaded part.
    """
    parts = {}
    for name, loaded_part in loaded.items():
        part = SweepPart.__new__(SweepPart)
        part.monte_carlo = loaded_part.monte_carlo
        part.grid = []
        for loaded_axis in loaded_part.grid:
            axis = GridAxis.__new__(GridAxis)
            for f in dataclasses.fields(_LoadedAxis):
                setattr(axis, f.name, getattr(loaded_axis, f.name))
            axis.values = [_Yaml(text) for text in loaded_axis.values]
            part.grid.append(axis)
        parts[name] = part
    return parts


class _Yaml(str):
    """A grid value read from a spec file: YAML text, shown as its value."""

    def __repr__(self) -> str:
        return str(self)


def values_as_text(
    text: str, source: str, holders: tuple = ((),), what: str = "sweep"
) -> str:
    """``text`` with each grid value turned into a string holding its YAML.

    Grid values take the type of the field their path names, which the spec's
    schema cannot know: they are read later, path by path.

    Args:
        text: the spec's YAML.
        source: how messages name it.
        holders: the key paths from the root to each mapping that holds a
            ``parts`` key (``()``: the root; a tuning spec's
            ``("training",)`` and ``("validation",)``).
        what: the spec's kind, for the message when the root is no mapping.
    """
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as error:
        raise ConfigError(f"{source}: not valid YAML: {error}") from None
    if not isinstance(root, MappingNode):
        raise ConfigError(f"{source} must hold a mapping of {what} keys")
    done = set()  # a list shared through an alias is turned once
    mappings = []
    for holder in holders:
        nodes = [root]
        for key in holder:
            nodes = [v for node in nodes for v in _entries(node, key)]
        mappings.extend(node for node in nodes if isinstance(node, MappingNode))
    for key, parts in (item for mapping in mappings for item in mapping.value):
        if key.value != "parts" or not isinstance(parts, MappingNode):
            continue
        for _, part in parts.value:
            for axes in _entries(part, "grid"):
                if not isinstance(axes, SequenceNode):
                    continue
                for axis in axes.value:
                    for values in _entries(axis, "values"):
                        if isinstance(values, SequenceNode) and id(values) not in done:
                            done.add(id(values))
                            values.value = [_as_text_node(v) for v in values.value]
    return yaml.serialize(root)


def _entries(node, key: str):
    if isinstance(node, MappingNode):
        return [value for k, value in node.value if k.value == key]
    return []


def _as_text_node(node) -> ScalarNode:
    pending = [node]
    while pending:  # one line: every mapping and list in flow style
        item = pending.pop()
        if isinstance(item, (MappingNode, SequenceNode)):
            item.flow_style = True
            children = item.value if isinstance(item, SequenceNode) else item.value
            for child in children:
                pending.extend(child if isinstance(child, tuple) else [child])
    text = yaml.serialize(node, width=math.inf)
    text = text.strip()
    if text.endswith("..."):
        text = text[:-3].strip()
    return ScalarNode("tag:yaml.org,2002:str", text, style="'")


def _try(base: Scenario, overrides: list[str], where: str) -> Scenario:
    try:
        return apply_overrides(base, overrides)
    except ConfigError as error:
        message = str(error).removeprefix("--set: ").removeprefix("--set ")
        raise ConfigError(f"{where}: {message}") from None


def _with_controller(scenario: Scenario, name: str, entry) -> Scenario:
    single = copy.copy(scenario)
    single.controllers = {name: entry}
    single.ablation = {}
    return single


def _scenario_text(scenario: Scenario, cache: dict) -> str:
    """``dump_scenario(scenario)``, made field by field with each field's
    YAML kept in ``cache``: the same text (the root is a block mapping, each
    field one entry of it), at a fraction of the cost when many scenarios
    share most of their values. Tested equal to :func:`dump_scenario`.
    """
    pieces = []
    for name, kind in _SCENARIO_FIELDS:
        value = getattr(scenario, name)
        if value is None:  # an unset optional field: Drake writes nothing
            continue
        key = (name, type(value), repr(value))
        text = cache.get(key)
        if text is None:
            text = cache[key] = yaml_dump_typed(value, schema=kind, child_name=name)
        pieces.append(text)
    return "".join(pieces)


_SCENARIO_FIELDS = tuple(
    (f.name, typing.get_type_hints(Scenario)[f.name])
    for f in dataclasses.fields(Scenario)
)


def _digest(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _plain(value):
    """numpy arrays and scalars as Python lists and numbers."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def _scalar_or_json(value):
    """A number or string as it is; anything else as JSON text (a table cell)."""
    if isinstance(value, (str, int, float)) and not isinstance(value, bool):
        text = str(value)
        if isinstance(value, _Yaml):
            parsed = yaml.safe_load(text)
            if isinstance(parsed, (int, float)) and not isinstance(parsed, bool):
                return parsed
            return text if isinstance(parsed, str) else json.dumps(parsed)
        return value
    return json.dumps(value)


__all__ = [
    "ARRAY_CHOICES",
    "PART_SCHEMA",
    "BUILT_IN_SPECS",
    "Distribution",
    "GridAxis",
    "MonteCarlo",
    "RunTask",
    "SweepPart",
    "SweepSpec",
    "as_parts",
    "base_scenario",
    "check_distribution",
    "check_parts_fit",
    "range_ends",
    "count_runs",
    "expand",
    "iter_tasks",
    "load_sweep_spec",
    "run_wall_time_limit",
    "sample_seed",
    "spec_path",
    "validate_parts",
    "validated_spec",
    "values_as_text",
    "yaml_text",
]
