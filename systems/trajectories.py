"""Reference trajectories: the pose q_r(t), velocity V_r(t) and V̇_r(t) to track.

A reference is a unicycle moving along a planar curve: q_r = [x_r, y_r, θ_r]
(m, m, rad) in the world frame and V_r = [v_r, w_r] (m/s, rad/s), forward speed
and yaw rate, with

    ẋ_r = v_r cos θ_r,   ẏ_r = v_r sin θ_r,   θ̇_r = w_r.

The kinematic law (eq. 15-16) and its analytic derivative V̇_d rely on this
(see ``drake_wmr.systems.kinematics``). Everything here is analytic: V_r and
V̇_r come from the curve's derivatives, never from differencing, and θ_r is
continuous (not wrapped), so it grows by 2π per lap of a circle.

Shapes (configuration dataclasses, validated, loadable from YAML):

- :class:`CircleTrajectory`: the paper's circle (section 5), V_r = [2, 1],
  q_r(0) = [0, 0, π/4], radius v/|w| = 2 m.
- :class:`FigureEightTrajectory`: a lemniscate of Gerono traversed at a
  constant parameter rate (speed and yaw rate vary along it).
- :class:`LineTrajectory`: a straight line, optionally starting at rest and
  accelerating to its cruise speed.
- :class:`WaypointTrajectory`: a cubic spline (C2) through user waypoints at
  a constant speed, open or closed.

:class:`TrajectoryConfig` picks one shape by name (``kind``) for scenario files;
:func:`make_trajectory_shape` validates it and returns the chosen shape.
:class:`ReferenceTrajectory` is the LeafSystem that outputs a shape's q_r, V_r
and V̇_r at the context time.

Adding a shape of your own: write a class (best a dataclass with a
``validate()`` method, like the ones here) whose ``evaluate(t)`` returns
``(q_r, V_r, V_r_dot)`` as three tuples of floats, analytic, consistent with
the unicycle equations above (the heading is the direction of travel and
v_r > 0) and with θ_r continuous in t. :func:`velocity_along_curve` turns the
first three time derivatives of a curve x(t), y(t) into V_r and V̇_r. Pass an
instance to ``ReferenceTrajectory(shape)``; it satisfies
:class:`TrajectoryShape` by having that method, no registration needed.
"""

import bisect
import copy
import dataclasses
import math
from dataclasses import field
from typing import Protocol, runtime_checkable

import numpy as np
from pydrake.systems.framework import LeafSystem

from drake_wmr.systems.validation import (
    fail,
    require,
    require_choice,
    require_finite,
    require_nonnegative,
    require_positive,
    require_vector,
    validate_tree,
)

#: One sample of a reference: (q_r = (x, y, θ), V_r = (v, w), V̇_r = (v̇, ẇ)).
TrajectorySample = tuple[
    tuple[float, float, float], tuple[float, float], tuple[float, float]
]

_TWO_PI = 2.0 * math.pi


@runtime_checkable
class TrajectoryShape(Protocol):
    """Anything with an analytic ``evaluate(t)``; see the module docstring."""

    def evaluate(self, t: float) -> TrajectorySample:
        """Return (q_r [m, m, rad], V_r [m/s, rad/s], V̇_r [m/s², rad/s²]) at t [s]."""
        ...


class ReferenceTrajectory(LeafSystem):
    """Outputs the reference pose and velocity of a trajectory shape over time.

    Input ports: none.

    Output ports (functions of the context time only):

    - ``q_r`` (3): reference pose [x_r m, y_r m, θ_r rad], θ_r continuous.
    - ``V_r`` (2): reference velocity [v_r m/s, w_r rad/s].
    - ``V_r_dot`` (2): its time derivative [v̇_r m/s², ẇ_r rad/s²].

    State: none.

    Parameters:
        shape: a :class:`TrajectoryShape` (for example :class:`CircleTrajectory`
            or a shape from :func:`make_trajectory_shape`). The system keeps a
            validated deep copy, so changing ``shape`` afterwards does not
            change the system.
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
        time_only = {self.time_ticket()}
        calc_q_r, calc_V_r, calc_V_r_dot = _make_calcs(self._shape.evaluate)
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


@dataclasses.dataclass
class CircleTrajectory:
    """A circle at constant V_r = [v, w] (the paper's section 5 reference).

    q_r(t): θ_r = θ0 + w t, x_r = x0 + (v/w)(sin θ_r − sin θ0),
    y_r = y0 − (v/w)(cos θ_r − cos θ0). Radius v/|w|, centre
    (x0 − (v/w) sin θ0, y0 + (v/w) cos θ0); V̇_r = 0.
    """

    # Forward speed v_r along the circle, m/s (> 0).
    v: float = 2.0
    # Yaw rate w_r, rad/s (non-zero; > 0 turns left, counter-clockwise).
    w: float = 1.0
    # Initial reference pose q_r(0) = [x m, y m, θ rad].
    start: list[float] = field(default_factory=lambda: [0.0, 0.0, math.pi / 4])

    def __post_init__(self):
        self.validate()

    def validate(self):
        require_positive("v", self.v)
        require_finite("w", self.w)
        require(self.w != 0, "w", self.w, "be non-zero (use LineTrajectory)")
        require_vector("start", self.start, 3)

    @property
    def radius(self) -> float:
        """Radius v/|w|, m."""
        return self.v / abs(self.w)

    @property
    def center(self) -> tuple[float, float]:
        """Centre of the circle, m."""
        x0, y0, theta0 = self.start
        rho = self.v / self.w
        return (x0 - rho * math.sin(theta0), y0 + rho * math.cos(theta0))

    def evaluate(self, t: float) -> TrajectorySample:
        x0, y0, theta0 = self.start
        v = self.v
        w = self.w
        rho = v / w
        theta = theta0 + w * t
        x = x0 + rho * (math.sin(theta) - math.sin(theta0))
        y = y0 - rho * (math.cos(theta) - math.cos(theta0))
        return (x, y, theta), (v, w), (0.0, 0.0)


@dataclasses.dataclass
class FigureEightTrajectory:
    """A figure eight: the lemniscate of Gerono, at a constant parameter rate.

    In the figure's own frame, with φ = 2π t / period and a = ``size``:
    x = a sin φ, y = a sin φ cos φ. It spans 2a along its long axis and a
    across. At t = 0 it crosses its centre heading at +45° to the long axis
    into the x > 0 lobe, which it runs clockwise, then the other lobe
    counter-clockwise. The frame is rotated by ``orientation`` and placed at
    ``center``. v_r, w_r and
    their derivatives follow analytically from the curve's derivatives
    (:func:`velocity_along_curve`); v_r varies between about 0.66 and 1.41
    times a·2π/period. The heading is the direction of travel, continuous.
    """

    # Centre (crossing point) of the figure in the world, [x m, y m].
    center: list[float] = field(default_factory=lambda: [0.0, 0.0])
    # Half length a of the figure along its long axis, m (> 0).
    size: float = 2.0
    # Time for one full figure eight, s (> 0).
    period: float = 12.0
    # Angle of the long axis from the world x axis, rad.
    orientation: float = 0.0

    def __post_init__(self):
        self.validate()

    def validate(self):
        require_vector("center", self.center, 2)
        require_positive("size", self.size)
        require_positive("period", self.period)
        require_finite("orientation", self.orientation)

    def evaluate(self, t: float) -> TrajectorySample:
        a = self.size
        rate = _TWO_PI / self.period
        phi = rate * t
        s1 = math.sin(phi)
        c1 = math.cos(phi)
        s2 = math.sin(2.0 * phi)
        c2 = math.cos(2.0 * phi)
        # Local position and its first three time derivatives.
        x = a * s1
        y = 0.5 * a * s2
        a1 = a * rate
        a2 = a1 * rate
        a3 = a2 * rate
        dx, dy = a1 * c1, a1 * c2
        v, w, v_dot, w_dot = velocity_along_curve(
            dx, dy, -a2 * s1, -2.0 * a2 * s2, -a3 * c1, -4.0 * a3 * c2
        )
        # The tangent never points along local +y while moving (dx = 0 forces
        # dy = −a1), so measuring it from local −y keeps atan2 off its cut and
        # the heading continuous, within (−5π/4, π/4).
        theta_local = -0.5 * math.pi + math.atan2(dx, -dy)
        psi = self.orientation
        cp = math.cos(psi)
        sp = math.sin(psi)
        cx, cy = self.center
        q_r = (cx + cp * x - sp * y, cy + sp * x + cp * y, psi + theta_local)
        return q_r, (v, w), (v_dot, w_dot)


@dataclasses.dataclass
class LineTrajectory:
    """A straight line from ``start`` along its heading θ0.

    With ``acceleration`` = 0 the reference runs at ``speed`` from t = 0 (and
    before). With ``acceleration`` > 0 it rests at ``start`` until t = 0, then
    v_r = acceleration·t until it reaches ``speed`` at t = speed/acceleration,
    and cruises; V̇_r = [acceleration, 0] during the ramp, 0 otherwise (it jumps
    at both ends of the ramp). w_r = 0 and θ_r = θ0 throughout.
    """

    # Initial reference pose [x m, y m, θ rad]; θ is the direction of the line.
    start: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    # Cruise speed, m/s (> 0).
    speed: float = 1.0
    # Acceleration of the ramp from rest to ``speed``, m/s² (>= 0; 0 = no ramp).
    acceleration: float = 0.0

    def __post_init__(self):
        self.validate()

    def validate(self):
        require_vector("start", self.start, 3)
        require_positive("speed", self.speed)
        require_nonnegative("acceleration", self.acceleration)

    def evaluate(self, t: float) -> TrajectorySample:
        x0, y0, theta0 = self.start
        speed = self.speed
        accel = self.acceleration
        if accel == 0.0:
            distance, v, v_dot = speed * t, speed, 0.0
        elif t <= 0.0:
            distance, v, v_dot = 0.0, 0.0, 0.0
        else:
            ramp_time = speed / accel
            if t < ramp_time:
                distance, v, v_dot = 0.5 * accel * t * t, accel * t, accel
            else:
                distance = 0.5 * speed * ramp_time + speed * (t - ramp_time)
                v, v_dot = speed, 0.0
        q_r = (
            x0 + distance * math.cos(theta0),
            y0 + distance * math.sin(theta0),
            theta0,
        )
        return q_r, (v, 0.0), (v_dot, 0.0)


@dataclasses.dataclass
class WaypointTrajectory:
    """A smooth curve through waypoints, run at a constant speed.

    The curve is a cubic spline (natural: zero curvature at both ends, or
    periodic when ``closed``), so position, heading and curvature are
    continuous (C2); its knots are spaced by segment arc length. The reference
    runs along it at arc length s = speed·t, through a C2 map from arc length
    to the spline parameter (piecewise quintic, see ``_SplineCurve``), so
    v_r equals ``speed`` to a few 1e-4 relative (1e-5 for evenly spread
    points) and V_r, V̇_r are analytic (chain rule through the map). V_r is
    continuous; ẇ_r jumps at the waypoints, where the third derivative of a
    cubic spline does.

    Open curve: the reference passes waypoint i at ``waypoint_times[i]`` and,
    before the first and after the last, runs straight along the end tangent
    (continuous in V_r, since a natural spline ends with zero curvature).
    Closed curve: the loop through all waypoints and back to the first repeats
    every ``duration`` seconds, θ_r gaining 2π per lap of a simple
    counter-clockwise loop (−2π clockwise).

    The derived spline is built on validation and rebuilt whenever a field is
    assigned (as ``yaml_load_typed`` does); after changing the waypoint list
    in place, call ``validate()``.
    """

    # Points the curve passes through, in order: [[x m, y m], ...], at least 2
    # (3 when closed), consecutive points distinct.
    waypoints: list[list[float]] = field(
        default_factory=lambda: [[0.0, 0.0], [2.0, 1.0], [4.0, 0.0], [6.0, 1.0]]
    )
    # Speed along the curve, m/s (> 0).
    speed: float = 1.0
    # True: a periodic loop back to the first waypoint (do not repeat it).
    closed: bool = False

    def __post_init__(self):
        self.validate()

    def __setattr__(self, name, value):
        object.__setattr__(self, name, value)
        if name in _WAYPOINT_FIELDS:
            object.__setattr__(self, "_curve", None)

    def validate(self):
        require_positive("speed", self.speed)
        require(isinstance(self.closed, bool), "closed", self.closed, "be a bool")
        try:
            count = len(self.waypoints)
        except TypeError:
            fail("waypoints", self.waypoints, "be a list of [x, y] points")
        minimum = 3 if self.closed else 2
        require(
            count >= minimum,
            "waypoints",
            self.waypoints,
            f"have at least {minimum} points" + (" when closed" if self.closed else ""),
        )
        for index, point in enumerate(self.waypoints):
            require_vector(f"waypoints[{index}]", point, 2)
        points = np.array(self.waypoints, dtype=float)
        pairs = [(i, i + 1) for i in range(count - 1)]
        if self.closed:
            pairs.append((count - 1, 0))
        for i, j in pairs:
            require(
                bool(np.any(points[i] != points[j])),
                "waypoints",
                self.waypoints,
                f"have distinct consecutive points (points {i} and {j} are equal"
                + ("; a closed loop closes itself" if j == 0 else "")
                + ")",
            )
        object.__setattr__(self, "_curve", _SplineCurve(points, self.closed))

    @property
    def waypoint_times(self) -> list[float]:
        """Times at which the reference passes each waypoint (first lap), s."""
        times = self._spline().segment_start_times(self.speed)
        return times if self.closed else [*times, self.duration]

    @property
    def duration(self) -> float:
        """Time from the first waypoint to the last (one lap if closed), s."""
        return self._spline().length / self.speed

    def evaluate(self, t: float) -> TrajectorySample:
        return self._spline().evaluate(t, self.speed)

    def _spline(self) -> "_SplineCurve":
        if self._curve is None:
            self.validate()
        return self._curve


_WAYPOINT_FIELDS = frozenset(("waypoints", "speed", "closed"))

TRAJECTORY_KINDS = ("circle", "figure_eight", "line", "waypoints")


@dataclasses.dataclass
class TrajectoryConfig:
    """Chooses one reference shape by name, for scenario files.

    ``kind`` names the field holding the shape to use; the other shapes keep
    their defaults and are ignored. In YAML::

        kind: figure_eight
        figure_eight: {size: 3.0, period: 20.0}
    """

    # Which shape to use: one of circle, figure_eight, line, waypoints.
    kind: str = "circle"
    # Parameters of each kind (only the one named by ``kind`` is used).
    circle: CircleTrajectory = field(default_factory=CircleTrajectory)
    figure_eight: FigureEightTrajectory = field(default_factory=FigureEightTrajectory)
    line: LineTrajectory = field(default_factory=LineTrajectory)
    waypoints: WaypointTrajectory = field(default_factory=WaypointTrajectory)

    def __post_init__(self):
        self.validate()

    def validate(self):
        require_choice("kind", self.kind, TRAJECTORY_KINDS)


def make_trajectory_shape(
    config: TrajectoryConfig, name: str = "trajectory"
) -> TrajectoryShape:
    """Validate ``config`` (errors prefixed with ``name``); return its chosen shape."""
    validate_tree(config, name)
    return getattr(config, config.kind)


def velocity_along_curve(
    dx: float, dy: float, ddx: float, ddy: float, dddx: float, dddy: float
) -> tuple[float, float, float, float]:
    """V_r and V̇_r of a unicycle running along a planar curve x(t), y(t).

    From the first three time derivatives of the curve (the velocity must not
    vanish), with s² = ẋ² + ẏ², N = ẋÿ − ẏẍ, P = ẋẍ + ẏÿ:

        v_r = s,  w_r = N/s² (curvature·v_r),  v̇_r = P/s,
        ẇ_r = (ẋ y⃛ − ẏ x⃛)/s² − 2 N P / s⁴

    (the ẍÿ terms of Ṅ cancel). Returns (v_r, w_r, v̇_r, ẇ_r).
    """
    s2 = dx * dx + dy * dy
    speed = math.sqrt(s2)
    turn = dx * ddy - dy * ddx
    stretch = dx * ddx + dy * ddy
    return (
        speed,
        turn / s2,
        stretch / speed,
        (dx * dddy - dy * dddx) / s2 - 2.0 * turn * stretch / (s2 * s2),
    )


def _wrap(angle: float) -> float:
    return math.pi - (math.pi - angle) % _TWO_PI


class _SplineCurve:
    """Cubic spline P(u) through points, run at constant speed along its arc.

    Per segment i, with τ = u − knots[i] in [0, h_i]:
    P = a + b τ + c τ² + d τ³ (x and y), coefficients stored as floats for a
    cheap scalar evaluation. The knots are spaced by segment arc length
    (refitting a few times), the arc-length analogue of the usual chord-length
    spacing, so unevenly spaced waypoints do not make the curve loop.

    Arc length s to parameter: each segment is cut into ``_PIECES`` pieces;
    at their ends s is found by quadrature, and τ(s) is interpolated by a
    quintic matching τ, dτ/ds = 1/|P'| and d²τ/ds² = −(P'·P'')/|P'|⁴ at both
    ends (so τ(s) is C2 and V_r continuous). The speed then equals the
    requested one up to the interpolation error (a few 1e-4 relative at most).

    The heading is unwrapped at construction on ``_HEADING_SAMPLES`` points
    per segment; at evaluation the nearest stored heading picks the branch of
    atan2, which keeps θ continuous.
    """

    _REFITS = 4
    _PIECES = 8
    _HEADING_SAMPLES = 32
    # |dP/du| (average 1 over a segment) below this is a near-cusp: reject it.
    _MIN_PARAMETER_SPEED = 0.1

    def __init__(self, points: np.ndarray, closed: bool):
        self.closed = closed
        ends = np.roll(points, -1, axis=0) if closed else points[1:]
        starts = points if closed else points[:-1]
        widths = np.linalg.norm(ends - starts, axis=1)
        for _ in range(self._REFITS):
            coefficients = _spline_coefficients(points, widths, closed)
            widths = _arc_lengths(coefficients, np.zeros_like(widths), widths)
        coefficients = _spline_coefficients(points, widths, closed)
        self.widths = widths.tolist()
        self.coefficients = [tuple(row) for row in coefficients.tolist()]
        self._build_headings(coefficients, widths, points)
        self._build_arc_length_map(coefficients, widths)

    def _build_headings(self, coefficients, widths, points):
        m = self._HEADING_SAMPLES
        tau = np.linspace(0.0, 1.0, m + 1)[None, :] * widths[:, None]
        dx, dy, _, _ = _spline_derivatives(coefficients, tau)
        headings = np.unwrap(np.arctan2(dy, dx).ravel()).reshape(dx.shape)
        steps = np.abs(np.diff(headings, axis=1))
        if np.hypot(dx, dy).min() < self._MIN_PARAMETER_SPEED or steps.max() > 0.5:
            fail(
                "waypoints",
                points.tolist(),
                "define a curve without cusps or hairpins (spread the points "
                "more evenly or add points around sharp turns)",
            )
        self.headings = headings.tolist()
        total_turn = float(headings[-1, -1] - headings[0, 0])
        self.turn_per_lap = (
            _TWO_PI * round(total_turn / _TWO_PI) if self.closed else 0.0
        )

    def _build_arc_length_map(self, coefficients, widths):
        pieces = self._PIECES
        tau = np.linspace(0.0, 1.0, pieces + 1)[None, :] * widths[:, None]
        lengths = _arc_lengths(coefficients, tau[:, :-1], tau[:, 1:])
        dx, dy, ddx, ddy = _spline_derivatives(coefficients, tau)
        norm2 = dx * dx + dy * dy
        rate = 1.0 / np.sqrt(norm2)  # dτ/ds
        rate_dot = -(dx * ddx + dy * ddy) / (norm2 * norm2)  # d²τ/ds²
        delta = lengths
        a = tau[:, 1:] - (tau[:, :-1] + rate[:, :-1] * delta)
        a -= 0.5 * rate_dot[:, :-1] * delta**2
        b = rate[:, 1:] - (rate[:, :-1] + rate_dot[:, :-1] * delta)
        c = rate_dot[:, 1:] - rate_dot[:, :-1]
        c3 = (20.0 * a - 8.0 * b * delta + c * delta**2) / (2.0 * delta**3)
        c4 = (-30.0 * a + 14.0 * b * delta - 2.0 * c * delta**2) / (2.0 * delta**4)
        c5 = (12.0 * a - 6.0 * b * delta + c * delta**2) / (2.0 * delta**5)
        quintics = np.stack(
            [tau[:, :-1], rate[:, :-1], 0.5 * rate_dot[:, :-1], c3, c4, c5], axis=-1
        )
        self.arc_knots = [0.0, *np.cumsum(lengths.ravel()).tolist()]
        self.length = self.arc_knots[-1]
        self.quintics = [tuple(row) for row in quintics.reshape(-1, 6).tolist()]
        first, last = self.coefficients[0], self.coefficients[-1]
        h = self.widths[-1]
        start_tangent = (first[1], first[5])
        end_tangent = (
            last[1] + h * (2.0 * last[2] + 3.0 * h * last[3]),
            last[5] + h * (2.0 * last[6] + 3.0 * h * last[7]),
        )
        self.start_point = (first[0], first[4])
        self.end_point = (
            last[0] + h * (last[1] + h * (last[2] + h * last[3])),
            last[4] + h * (last[5] + h * (last[6] + h * last[7])),
        )
        self.start_direction = _unit(start_tangent)
        self.end_direction = _unit(end_tangent)

    def segment_start_times(self, speed: float) -> list[float]:
        """Times at which each segment starts (the waypoints, first lap), s."""
        return [s / speed for s in self.arc_knots[: -1 : self._PIECES]]

    def evaluate(self, t: float, speed: float) -> TrajectorySample:
        s = speed * t
        heading_offset = 0.0
        if self.closed:
            lap = math.floor(s / self.length)
            s -= lap * self.length
            heading_offset = lap * self.turn_per_lap
        elif s < 0.0:
            return self._straight(self.start_point, self.start_direction, s, speed, 0)
        elif s > self.length:
            return self._straight(
                self.end_point, self.end_direction, s - self.length, speed, -1
            )
        k = bisect.bisect_right(self.arc_knots, s) - 1
        k = min(max(k, 0), len(self.quintics) - 1)
        sigma = s - self.arc_knots[k]
        q0, q1, q2, q3, q4, q5 = self.quintics[k]
        tau = q0 + sigma * (
            q1 + sigma * (q2 + sigma * (q3 + sigma * (q4 + sigma * q5)))
        )
        tau_s = q1 + sigma * (
            2.0 * q2 + sigma * (3.0 * q3 + sigma * (4.0 * q4 + sigma * 5.0 * q5))
        )
        tau_ss = 2.0 * q2 + sigma * (6.0 * q3 + sigma * (12.0 * q4 + sigma * 20.0 * q5))
        i = k // self._PIECES
        ax, bx, cx, dx, ay, by, cy, dy = self.coefficients[i]
        x = ax + tau * (bx + tau * (cx + tau * dx))
        y = ay + tau * (by + tau * (cy + tau * dy))
        x1 = bx + tau * (2.0 * cx + 3.0 * tau * dx)
        y1 = by + tau * (2.0 * cy + 3.0 * tau * dy)
        x2 = 2.0 * cx + 6.0 * tau * dx
        y2 = 2.0 * cy + 6.0 * tau * dy
        x3 = 6.0 * dx
        y3 = 6.0 * dy
        # Chain rule for P(τ(s(t))), s = speed·t. The third derivative's term
        # P'·d³τ/dt³ is parallel to the velocity and drops out of ẇ_r (it
        # enters only through ẋ y⃛ − ẏ x⃛), so it is left out.
        r1 = speed * tau_s
        r2 = speed * speed * tau_ss
        r1_2 = r1 * r1
        r1_3 = r1_2 * r1
        v, w, v_dot, w_dot = velocity_along_curve(
            x1 * r1,
            y1 * r1,
            x2 * r1_2 + x1 * r2,
            y2 * r1_2 + y1 * r2,
            x3 * r1_3 + 3.0 * x2 * r1 * r2,
            y3 * r1_3 + 3.0 * y2 * r1 * r2,
        )
        j = int(tau / self.widths[i] * self._HEADING_SAMPLES + 0.5)
        reference = self.headings[i][min(max(j, 0), self._HEADING_SAMPLES)]
        theta = reference + _wrap(math.atan2(y1, x1) - reference) + heading_offset
        return (x, y, theta), (v, w), (v_dot, w_dot)

    def _straight(self, point, direction, distance, speed, end):
        theta = self.headings[end][end]
        return (
            (
                point[0] + distance * direction[0],
                point[1] + distance * direction[1],
                theta,
            ),
            (speed, 0.0),
            (0.0, 0.0),
        )


def _unit(vector: tuple[float, float]) -> tuple[float, float]:
    norm = math.hypot(*vector)
    return (vector[0] / norm, vector[1] / norm)


def _spline_derivatives(coefficients: np.ndarray, tau: np.ndarray):
    """dP/du and d²P/du² (x, y) of each segment (rows) at offsets tau (columns)."""
    b, c, d = coefficients[:, 1::4], coefficients[:, 2::4], coefficients[:, 3::4]
    dx = b[:, :1] + tau * (2.0 * c[:, :1] + 3.0 * d[:, :1] * tau)
    dy = b[:, 1:] + tau * (2.0 * c[:, 1:] + 3.0 * d[:, 1:] * tau)
    ddx = 2.0 * c[:, :1] + 6.0 * d[:, :1] * tau
    ddy = 2.0 * c[:, 1:] + 6.0 * d[:, 1:] * tau
    return dx, dy, ddx, ddy


def _spline_coefficients(
    points: np.ndarray, widths: np.ndarray, closed: bool
) -> np.ndarray:
    """Per segment [ax, bx, cx, dx, ay, by, cy, dy] of the cubic spline.

    Second derivatives M at the knots solve the usual tridiagonal system
    h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1}
    = 6 ((P_{i+1} − P_i)/h_i − (P_i − P_{i-1})/h_{i-1}),
    cyclic when closed, with M = 0 at both ends otherwise (natural spline).
    """
    n = len(points)
    segments = len(widths)
    ends = np.roll(points, -1, axis=0) if closed else points[1:]
    starts = points[:segments]
    slopes = (ends - starts) / widths[:, None]
    second = np.zeros((n, 2))
    if closed:
        matrix = np.zeros((n, n))
        rhs = np.zeros((n, 2))
        for i in range(n):
            before, after = widths[i - 1], widths[i]
            matrix[i, (i - 1) % n] += before
            matrix[i, i] += 2.0 * (before + after)
            matrix[i, (i + 1) % n] += after
            rhs[i] = 6.0 * (slopes[i] - slopes[i - 1])
        second = np.linalg.solve(matrix, rhs)
    elif n > 2:
        matrix = np.zeros((n - 2, n - 2))
        for k in range(n - 2):
            matrix[k, k] = 2.0 * (widths[k] + widths[k + 1])
            if k > 0:
                matrix[k, k - 1] = widths[k]
            if k < n - 3:
                matrix[k, k + 1] = widths[k + 1]
        rhs = 6.0 * (slopes[1:] - slopes[:-1])
        second[1:-1] = np.linalg.solve(matrix, rhs)
    m0 = second[:segments]
    m1 = np.roll(second, -1, axis=0)[:segments] if closed else second[1:]
    h = widths[:, None]
    b = slopes - h * (2.0 * m0 + m1) / 6.0
    c = 0.5 * m0
    d = (m1 - m0) / (6.0 * h)
    return np.column_stack(
        [
            starts[:, 0],
            b[:, 0],
            c[:, 0],
            d[:, 0],
            starts[:, 1],
            b[:, 1],
            c[:, 1],
            d[:, 1],
        ]
    )


def _arc_lengths(
    coefficients: np.ndarray, tau_from: np.ndarray, tau_to: np.ndarray
) -> np.ndarray:
    """Arc length of each segment (row) between offsets tau_from and tau_to.

    Gauss-Legendre quadrature, 8 nodes on each of 4 sub-intervals; the shapes
    of tau_from and tau_to give the shape of the result.
    """
    nodes, weights = np.polynomial.legendre.leggauss(8)
    pieces = 4
    fractions = (np.arange(pieces)[:, None] + 0.5 * (nodes[None, :] + 1.0)) / pieces
    tau_from = np.asarray(tau_from, dtype=float)
    span = np.asarray(tau_to, dtype=float) - tau_from
    flat_from = tau_from.reshape(len(coefficients), -1)
    flat_span = span.reshape(len(coefficients), -1)
    tau = flat_from[..., None] + flat_span[..., None] * fractions.ravel()
    rows = tau.reshape(len(coefficients), -1)
    dx, dy, _, _ = _spline_derivatives(coefficients, rows)
    speed = np.hypot(dx, dy).reshape(tau.shape)
    weight = np.tile(weights, pieces) * 0.5 / pieces
    return ((speed * weight).sum(axis=-1) * flat_span).reshape(span.shape)
