"""Reference trajectories: the pose q_r(t), velocity V_r(t) and V̇_r(t) to track.

A reference is a unicycle moving along a planar curve: q_r = [x_r, y_r, θ_r]
(m, m, rad) in the world frame and V_r = [v_r, w_r] (m/s, rad/s), forward speed
and yaw rate, with

    ẋ_r = v_r cos θ_r,   ẏ_r = v_r sin θ_r,   θ̇_r = w_r.

The kinematic law (eq. 15-16) and its analytic derivative V̇_d rely on this
(see ``drake_wmr.systems.kinematics``). Everything here is analytic: V_r and
V̇_r come from the curve's derivatives, never from differencing, and θ_r is
continuous (not wrapped), so it grows by 2π per lap of a circle.

The shapes are the configuration: each is a dataclass, validated, loadable
from YAML, that builds its kernel (its law, once, in
:mod:`drake_wmr.systems.kernels.reference`, compiled where built), evaluates
itself through it and builds its own system:

- :class:`CircleTrajectory`: the paper's circle (section 5), V_r = [2, 1],
  q_r(0) = [0, 0, π/4], radius v/|w| = 2 m. The default.
- :class:`FigureEightTrajectory`: a lemniscate of Gerono traversed at a
  constant parameter rate (speed and yaw rate vary along it).
- :class:`LineTrajectory`: a straight line, optionally starting at rest and
  accelerating to its cruise speed.
- :class:`WaypointTrajectory`: a cubic spline (C2) through user waypoints at
  a constant speed, open or closed (geometry in ``drake_wmr.systems.spline``).

A scenario field ``trajectory: Trajectory`` (the union of
:data:`TRAJECTORY_TYPES`) picks one in YAML by its tag,
``trajectory: !FigureEightTrajectory {size: 3}``; untagged, it is a
:class:`CircleTrajectory`. ``shape.make_system()`` returns its
:class:`ReferenceTrajectory`, the LeafSystem that outputs q_r, V_r and V̇_r at
the context time.

Adding a shape of your own: write a class (best a dataclass with a
``validate()`` method, like the ones here) whose ``evaluate(t)`` returns
``(q_r, V_r, V_r_dot)`` as three tuples of floats, analytic, consistent with
the unicycle equations above (the heading is the direction of travel and
v_r > 0) and with θ_r continuous in t.
:func:`~drake_wmr.systems.spline.velocity_along_curve` turns the first three
time derivatives of a curve x(t), y(t) into V_r and V̇_r. Pass an instance to
``ReferenceTrajectory(shape)``; it satisfies :class:`TrajectoryShape` by
having that method and runs through a
:class:`~drake_wmr.systems.kernels.reference.PythonReference` (in Python at
every sample). To make it a scenario's ``trajectory:`` (a YAML tag), put it
in a module ``systems/trajectory_<name>.py`` decorated with
``@TRAJECTORIES.register``: the registry finds the module
(:mod:`drake_wmr.systems.registry`), nothing else changes. To compile its law
too, subclass ``_Shape`` with a ``build_kernel()`` returning a
``ReferenceKernel`` of a kernel module ``systems/kernels/trajectory_<name>.py``
(and its ``pyproject.toml`` entry): ``trajectory_ellipse.py`` is one.
"""

import copy
import dataclasses
import math
from dataclasses import field
from typing import Protocol, runtime_checkable

from pydrake.systems.framework import LeafSystem

from drake_wmr.systems.kernels import KernelConfig, kernel_of
from drake_wmr.systems.kernels.reference import (
    CircleReference,
    FigureEightReference,
    LineReference,
    PythonReference,
    ReferenceKernel,
)
from drake_wmr.systems.registry import Registry
from drake_wmr.systems.spline import SplineCurve, TrajectorySample
from drake_wmr.systems.validation import (
    require,
    require_finite,
    require_nonnegative,
    require_positive,
    require_vector,
    validate_tree,
)

#: The reference shapes: the built-in ones below, then those of any module
#: ``drake_wmr.systems.trajectory_<name>`` (a new shape is such a module).
TRAJECTORIES = Registry("trajectory", "drake_wmr.systems", prefix="trajectory_")


@runtime_checkable
class TrajectoryShape(Protocol):
    """Anything with an analytic ``evaluate(t)``; see the module docstring."""

    def evaluate(self, t: float) -> TrajectorySample:
        """Return (q_r [m, m, rad], V_r [m/s, rad/s], V̇_r [m/s², rad/s²]) at t [s].

        Args:
            t: time [s].
        """
        ...


class _Shape(KernelConfig):
    """What the shapes share: a kernel (``build_kernel()``), evaluated and in a system.

    A shape's law is its :class:`~drake_wmr.systems.kernels.reference.ReferenceKernel`
    (:mod:`drake_wmr.systems.kernels.reference`), built once from its fields
    (:class:`~drake_wmr.systems.kernels.KernelConfig`); ``evaluate`` is the
    kernel's, and so is what :class:`ReferenceTrajectory` and the fused loop
    evaluate.
    """

    def evaluate(self, t: float) -> TrajectorySample:
        """(q_r [m, m, rad], V_r [m/s, rad/s], V̇_r [m/s², rad/s²]) at time t.

        Args:
            t: time [s].
        """
        return self.kernel().evaluate(t)

    def make_system(self) -> "ReferenceTrajectory":
        """A :class:`ReferenceTrajectory` of (a validated copy of) this shape."""
        return ReferenceTrajectory(self)


@TRAJECTORIES.register
@dataclasses.dataclass
class CircleTrajectory(_Shape):
    """A circle at constant V_r = [v, w] (the paper's section 5 reference).

    q_r(t): θ_r = θ0 + w t, x_r = x0 + (v/w)(sin θ_r − sin θ0),
    y_r = y0 − (v/w)(cos θ_r − cos θ0). Radius v/|w|, centre
    (x0 − (v/w) sin θ0, y0 + (v/w) cos θ0); V̇_r = 0.

    Args:
        v: forward speed v_r along the circle [m/s] (> 0).
        w: yaw rate w_r [rad/s] (non-zero; > 0 turns left, counter-clockwise).
        start: initial reference pose q_r(0) = [x m, y m, θ rad].
    """

    v: float = 2.0
    w: float = 1.0
    start: list[float] = field(default_factory=lambda: [0.0, 0.0, math.pi / 4])

    def __post_init__(self):
        self.validate()

    def validate(self) -> None:
        """Raise ConfigError naming the field, value and rule of a bad field."""
        require_positive("v", self.v)
        require_finite("w", self.w)
        require(self.w != 0, "w", self.w, "be non-zero (use LineTrajectory)")
        require_vector("start", self.start, 3)

    @property
    def radius(self) -> float:
        """Radius v/|w| [m]."""
        return self.v / abs(self.w)

    @property
    def center(self) -> tuple[float, float]:
        """Centre of the circle [m]."""
        x0, y0, theta0 = self.start
        rho = self.v / self.w
        return (x0 - rho * math.sin(theta0), y0 + rho * math.cos(theta0))

    def build_kernel(self) -> CircleReference:
        """The circle's kernel."""
        return CircleReference(self.v, self.w, self.start)


@TRAJECTORIES.register
@dataclasses.dataclass
class FigureEightTrajectory(_Shape):
    """A figure eight: the lemniscate of Gerono, at a constant parameter rate.

    In the figure's own frame, with φ = 2π t / period and a = ``size``:
    x = a sin φ, y = a sin φ cos φ. It spans 2a along its long axis and a
    across. At t = 0 it crosses its centre heading at +45° to the long axis
    into the x > 0 lobe, which it runs clockwise, then the other lobe
    counter-clockwise. The frame is rotated by ``orientation`` and placed at
    ``center``. v_r, w_r and their derivatives follow analytically from the
    curve's derivatives (:func:`velocity_along_curve`); v_r varies between
    about 0.66 and 1.41 times a·2π/period. The heading is the direction of
    travel, continuous.

    Args:
        center: centre (crossing point) of the figure in the world [x m, y m].
        size: half length a of the figure along its long axis [m] (> 0).
        period: time for one full figure eight [s] (> 0).
        orientation: angle of the long axis from the world x axis [rad].
    """

    center: list[float] = field(default_factory=lambda: [0.0, 0.0])
    size: float = 2.0
    period: float = 12.0
    orientation: float = 0.0

    def __post_init__(self):
        self.validate()

    def validate(self) -> None:
        """Raise ConfigError naming the field, value and rule of a bad field."""
        require_vector("center", self.center, 2)
        require_positive("size", self.size)
        require_positive("period", self.period)
        require_finite("orientation", self.orientation)

    def build_kernel(self) -> FigureEightReference:
        """The figure eight's kernel."""
        return FigureEightReference(
            self.center, self.size, self.period, self.orientation
        )


@TRAJECTORIES.register
@dataclasses.dataclass
class LineTrajectory(_Shape):
    """A straight line from ``start`` along its heading θ0.

    With ``acceleration`` = 0 the reference runs at ``speed`` from t = 0 (and
    before). With ``acceleration`` > 0 it rests at ``start`` until t = 0, then
    v_r = acceleration·t until it reaches ``speed`` at t = speed/acceleration,
    and cruises; V̇_r = [acceleration, 0] during the ramp, 0 otherwise (it jumps
    at both ends of the ramp). w_r = 0 and θ_r = θ0 throughout.

    Args:
        start: initial reference pose [x m, y m, θ rad]; θ is the direction of
            the line.
        speed: cruise speed [m/s] (> 0).
        acceleration: acceleration of the ramp from rest to ``speed`` [m/s²]
            (>= 0; 0 = no ramp).
    """

    start: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    speed: float = 1.0
    acceleration: float = 0.0

    def __post_init__(self):
        self.validate()

    def validate(self) -> None:
        """Raise ConfigError naming the field, value and rule of a bad field."""
        require_vector("start", self.start, 3)
        require_positive("speed", self.speed)
        require_nonnegative("acceleration", self.acceleration)

    def build_kernel(self) -> LineReference:
        """The line's kernel."""
        return LineReference(self.start, self.speed, self.acceleration)


@TRAJECTORIES.register
@dataclasses.dataclass
class WaypointTrajectory(_Shape):
    """A smooth curve through waypoints, run at a constant speed.

    The curve is a :class:`drake_wmr.systems.spline.SplineCurve`: a cubic
    spline (natural, or periodic when ``closed``), so position, heading and
    curvature are continuous (C2), run at arc length s = speed·t through a C2
    map from arc length to the spline parameter, so v_r equals ``speed`` to a
    few 1e-4 relative (1e-5 for evenly spread points) and V_r, V̇_r are
    analytic. V_r is continuous; ẇ_r jumps at the waypoints.

    Open curve: the reference passes waypoint i at ``waypoint_times[i]`` and,
    before the first and after the last, runs straight along the end tangent.
    Closed curve: the loop through all waypoints and back to the first repeats
    every ``duration`` seconds, θ_r gaining 2π per lap of a simple
    counter-clockwise loop (−2π clockwise).

    The spline is derived state: built by ``validate()`` and rebuilt (after
    validating again) whenever the fields differ from those it was built
    from, whether they were assigned (as ``yaml_load_typed`` does after
    ``__init__``) or a waypoint list was changed in place.

    Args:
        waypoints: points the curve passes through, in order,
            [[x m, y m], ...]; at least 2 (3 when closed), consecutive points
            distinct.
        speed: speed along the curve [m/s] (> 0).
        closed: True for a periodic loop back to the first waypoint (do not
            repeat it).
    """

    waypoints: list[list[float]] = field(
        default_factory=lambda: [[0.0, 0.0], [2.0, 1.0], [4.0, 0.0], [6.0, 1.0]]
    )
    speed: float = 1.0
    closed: bool = False

    def __post_init__(self):
        self.validate()

    def validate(self) -> None:
        """Raise ConfigError naming the field, value and rule; build the spline."""
        require_positive("speed", self.speed)
        curve = SplineCurve(self.waypoints, self.closed, name="waypoints")
        self._curve = curve
        self._built_from = self._inputs()

    @property
    def waypoint_times(self) -> list[float]:
        """Times at which the reference passes each waypoint (first lap) [s]."""
        times = self._spline().segment_start_times(self.speed)
        return times if self.closed else [*times, self.duration]

    @property
    def duration(self) -> float:
        """Time from the first waypoint to the last (one lap if closed) [s]."""
        return self._spline().length / self.speed

    def build_kernel(self):
        """The spline's kernel at ``speed``."""
        return self._spline().kernel(self.speed)

    def _spline(self) -> SplineCurve:
        if getattr(self, "_built_from", None) != self._inputs():
            self.validate()
        return self._curve

    def _inputs(self):
        """The fields as an immutable value (None if malformed), to spot changes."""
        try:
            points = tuple(tuple(point) for point in self.waypoints)
        except TypeError:
            return None
        return points, self.speed, self.closed


#: Every shape, in the order of :data:`Trajectory` (the circle first).
TRAJECTORY_TYPES = TRAJECTORIES.types()

#: A reference shape as configuration: a scenario field ``trajectory:
#: Trajectory`` loads one with a YAML tag (``!LineTrajectory {speed: 2}``);
#: untagged it is a CircleTrajectory, the first (default) type.
Trajectory = TRAJECTORIES.union()


class ReferenceTrajectory(LeafSystem):
    """Outputs the reference pose and velocity of a trajectory shape over time.

    Input ports: none.

    Output ports (functions of the context time only):

    - ``q_r`` (3): reference pose [x_r m, y_r m, θ_r rad], θ_r continuous.
    - ``V_r`` (2): reference velocity [v_r m/s, w_r rad/s].
    - ``V_r_dot`` (2): its time derivative [v̇_r m/s², ẇ_r rad/s²].

    State: none.

    Args:
        shape: a :class:`TrajectoryShape`: one of :data:`TRAJECTORY_TYPES`
            (which also build this system with ``shape.make_system()``) or a
            shape of your own. The system keeps a validated deep copy, so
            changing ``shape`` afterwards does not change the system.
    """

    def __init__(self, shape: TrajectoryShape):
        super().__init__()
        if not callable(getattr(shape, "evaluate", None)):
            raise TypeError(
                "ReferenceTrajectory needs a shape with an evaluate(t) method, "
                f"got {type(shape).__name__}"
            )
        self._shape = copy.deepcopy(shape)
        if dataclasses.is_dataclass(self._shape):
            validate_tree(self._shape, type(self._shape).__name__)
        #: The shape's kernel (a shape of your own runs through PythonReference).
        self.kernel = reference_kernel(self._shape)
        time_only = {self.time_ticket()}
        calc_q_r, calc_V_r, calc_V_r_dot = _make_calcs(self.kernel.evaluate)
        self._q_r_port = self.DeclareVectorOutputPort(
            "q_r", 3, calc_q_r, prerequisites_of_calc=time_only
        )
        self._V_r_port = self.DeclareVectorOutputPort(
            "V_r", 2, calc_V_r, prerequisites_of_calc=time_only
        )
        self._V_r_dot_port = self.DeclareVectorOutputPort(
            "V_r_dot", 2, calc_V_r_dot, prerequisites_of_calc=time_only
        )

    @property
    def shape(self) -> TrajectoryShape:
        """The system's own copy of the shape (do not modify it)."""
        return self._shape

    def get_q_r_output_port(self):
        return self._q_r_port

    def get_V_r_output_port(self):
        return self._V_r_port

    def get_V_r_dot_output_port(self):
        return self._V_r_dot_port


def reference_kernel(shape) -> ReferenceKernel:
    """The kernel of a shape: its own, or a shape of yours through
    :class:`~drake_wmr.systems.kernels.reference.PythonReference`.

    Args:
        shape: one of :data:`TRAJECTORY_TYPES`, a kernel, or any
            :class:`TrajectoryShape`.
    """
    return kernel_of(shape, ReferenceKernel, PythonReference)


def _make_calcs(evaluate):
    """(q_r, V_r, V_r_dot) output callbacks of :class:`ReferenceTrajectory`.

    The three outputs are evaluated at the same time every control step, so
    the last sample of ``evaluate`` is kept and reused while the time is the
    same. That is a memo of a pure function of t (a shape's ``evaluate`` is
    analytic in t), not state: the outputs are the same with or without it.
    """
    last = [None, None]  # [t, evaluate(t)]

    def sample(t):
        if t != last[0]:
            last[1] = evaluate(t)
            last[0] = t
        return last[1]

    def calc_q_r(context, output):
        x, y, theta = sample(context.get_time())[0]
        value = output.get_mutable_value()
        value[0] = x
        value[1] = y
        value[2] = theta

    def calc_V_r(context, output):
        v, w = sample(context.get_time())[1]
        value = output.get_mutable_value()
        value[0] = v
        value[1] = w

    def calc_V_r_dot(context, output):
        v_dot, w_dot = sample(context.get_time())[2]
        value = output.get_mutable_value()
        value[0] = v_dot
        value[1] = w_dot

    return calc_q_r, calc_V_r, calc_V_r_dot
