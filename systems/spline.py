"""Planar curve geometry for reference trajectories: a C2 spline run at constant speed.

Pure numpy and ``math``, no Drake: :class:`SplineCurve` is a cubic spline
through points that a unicycle runs along at a constant speed, with its pose
q = [x, y, θ], velocity V = [v, w] and V̇ = [v̇, ẇ] in closed form;
:func:`velocity_along_curve` turns the first three time derivatives of any
curve x(t), y(t) into V and V̇. ``drake_wmr.systems.trajectories`` builds its
shapes on these. The geometry is built here; its evaluation at a time is the
reference kernel's (:class:`~drake_wmr.systems.kernels.reference.SplineReference`,
compiled where built), as is :func:`velocity_along_curve`.

The unicycle convention is that of the trajectories module: the heading θ is
the direction of travel (continuous, not wrapped), v > 0 the speed along the
curve and w = θ̇ the yaw rate.
"""

import math

import numpy as np

from drake_wmr.systems.kernels.reference import SplineReference, velocity_along_curve
from drake_wmr.systems.validation import fail, require, require_vector

#: One sample of a unicycle reference: (q = (x, y, θ), V = (v, w), V̇ = (v̇, ẇ)).
TrajectorySample = tuple[
    tuple[float, float, float], tuple[float, float], tuple[float, float]
]

_TWO_PI = 2.0 * math.pi


class SplineCurve:
    """A cubic spline through planar points, run at a constant speed along its arc.

    The spline P(u) is natural (zero curvature at both ends) for an open curve
    and periodic for a closed one, so position, tangent and curvature are
    continuous (C2). Its knots are spaced by segment arc length (refitted a few
    times, the arc-length analogue of chord-length spacing), so unevenly spaced
    points do not make the curve loop.

    A unicycle runs along it at arc length s = speed·t. The map from s to the
    spline parameter is piecewise quintic: each segment is cut into
    ``_PIECES`` pieces whose arc lengths come from Gauss-Legendre quadrature,
    and on each piece a quintic matches u, du/ds = 1/|P'| and
    d²u/ds² = −(P'·P'')/|P'|⁴ at both ends. The map is therefore C2, V is
    continuous, and v equals the requested speed up to the interpolation error
    (a few 1e-4 relative at most, about 1e-5 for evenly spread points). V and V̇
    are analytic (chain rule through the map); ẇ jumps at the points, where the
    third derivative of a cubic spline does.

    Open curve: the point i is reached at ``segment_start_times(speed)[i]``
    (the last at ``length / speed``); before the first point and after the
    last the unicycle runs straight along the end tangent (V continuous there,
    since the natural spline ends with zero curvature). Closed curve: the loop
    through all points and back to the first repeats every ``length / speed``
    seconds, θ gaining ``turn_per_lap`` (2π for a simple counter-clockwise
    loop, −2π clockwise) per lap.

    The heading is unwrapped at construction on ``_HEADING_SAMPLES`` points per
    segment; at evaluation the nearest stored heading picks the branch of
    atan2, which keeps θ continuous.

    Args:
        points: the points the curve passes through, in order, an (n, 2)
            array-like of finite numbers [m]; at least 2 (3 when closed),
            consecutive points distinct (when closed, the last point must
            differ from the first: the loop closes itself).
        closed: True for a periodic loop back to the first point.
        name: what to call ``points`` in error messages (a configuration
            field such as ``"waypoints"``).

    Raises:
        ConfigError: (a ``ValueError``) naming ``name``, the value and the
            rule, for too few, malformed or repeated points, or points that
            make a cusp or a hairpin.

    Attributes:
        closed: whether the curve is a closed loop.
        length: arc length of the curve (one lap when closed) [m].
        turn_per_lap: heading gained per lap of a closed curve, a multiple of
            2π (0 for an open curve) [rad].
    """

    _REFITS = 4
    _PIECES = 8
    _HEADING_SAMPLES = 32
    # |dP/du| (average 1 over a segment) below this is a near-cusp: reject it.
    _MIN_PARAMETER_SPEED = 0.1

    def __init__(self, points, closed: bool = False, *, name: str = "points"):
        points = _checked_points(points, closed, name)
        self.closed = bool(closed)
        self._name = name
        ends = np.roll(points, -1, axis=0) if closed else points[1:]
        starts = points if closed else points[:-1]
        widths = np.linalg.norm(ends - starts, axis=1)
        for _ in range(self._REFITS):
            coefficients = _spline_coefficients(points, widths, closed)
            widths = _arc_lengths(coefficients, np.zeros_like(widths), widths)
        coefficients = _spline_coefficients(points, widths, closed)
        self._widths = widths.tolist()
        self._coefficients = coefficients.ravel().tolist()  # 8 per segment
        self._build_headings(coefficients, widths, points)
        self._build_arc_length_map(coefficients, widths)

    def segment_start_times(self, speed: float) -> list[float]:
        """Times at which the curve passes each of its points (first lap) [s].

        Args:
            speed: the speed along the curve [m/s] (> 0).

        Returns:
            One time per point, the first 0; for an open curve the last point
            is passed at ``length / speed``, which is not in the list.
        """
        return [s / speed for s in self._arc_knots[: -1 : self._PIECES]]

    def evaluate(self, t: float, speed: float) -> TrajectorySample:
        """Pose, velocity and acceleration of the unicycle at time t.

        Args:
            t: time [s]; at t = 0 the unicycle is at the first point. Any real
                t: a closed curve repeats, an open one continues straight.
            speed: the speed along the curve [m/s] (> 0).

        Returns:
            ((x, y, θ) [m, m, rad], (v, w) [m/s, rad/s], (v̇, ẇ) [m/s², rad/s²]),
            plain floats, θ continuous in t.
        """
        return self.kernel(speed).evaluate(t)

    def kernel(self, speed: float) -> SplineReference:
        """The unicycle at ``speed`` along this curve as a reference kernel.

        Args:
            speed: the speed along the curve [m/s] (> 0).
        """
        return SplineReference(
            self._arc_knots, self._quintics, self._coefficients, self._widths,
            self._headings, self._PIECES, self._HEADING_SAMPLES, self.closed,
            self.length, self.turn_per_lap,
            (*self._start_point, *self._start_direction),
            (*self._end_point, *self._end_direction), speed,
        )  # fmt: skip

    def _build_headings(self, coefficients, widths, points):
        m = self._HEADING_SAMPLES
        tau = np.linspace(0.0, 1.0, m + 1)[None, :] * widths[:, None]
        dx, dy, _, _ = _spline_derivatives(coefficients, tau)
        headings = np.unwrap(np.arctan2(dy, dx).ravel()).reshape(dx.shape)
        steps = np.abs(np.diff(headings, axis=1))
        if np.hypot(dx, dy).min() < self._MIN_PARAMETER_SPEED or steps.max() > 0.5:
            fail(
                self._name,
                points.tolist(),
                "define a curve without cusps or hairpins (spread the points "
                "more evenly or add points around sharp turns)",
            )
        self._headings = headings.ravel().tolist()  # m + 1 per segment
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
        self._arc_knots = [0.0, *np.cumsum(lengths.ravel()).tolist()]
        self.length = self._arc_knots[-1]
        self._quintics = quintics.ravel().tolist()  # 6 per piece
        first, last = self._coefficients[:8], self._coefficients[-8:]
        h = self._widths[-1]
        start_tangent = (first[1], first[5])
        end_tangent = (
            last[1] + h * (2.0 * last[2] + 3.0 * h * last[3]),
            last[5] + h * (2.0 * last[6] + 3.0 * h * last[7]),
        )
        self._start_point = (first[0], first[4])
        self._end_point = (
            last[0] + h * (last[1] + h * (last[2] + h * last[3])),
            last[4] + h * (last[5] + h * (last[6] + h * last[7])),
        )
        self._start_direction = _unit(start_tangent)
        self._end_direction = _unit(end_tangent)


def _checked_points(points, closed: bool, name: str) -> np.ndarray:
    """``points`` as an (n, 2) float array, or a ConfigError naming ``name``."""
    require(isinstance(closed, bool), "closed", closed, "be a bool")
    try:
        count = len(points)
    except TypeError:
        fail(name, points, "be a list of [x, y] points")
    minimum = 3 if closed else 2
    require(
        count >= minimum,
        name,
        points,
        f"have at least {minimum} points" + (" when closed" if closed else ""),
    )
    for index, point in enumerate(points):
        require_vector(f"{name}[{index}]", point, 2)
    array = np.array(points, dtype=float)
    pairs = [(i, i + 1) for i in range(count - 1)]
    if closed:
        pairs.append((count - 1, 0))
    for i, j in pairs:
        require(
            bool(np.any(array[i] != array[j])),
            name,
            points,
            f"have distinct consecutive points (points {i} and {j} are equal"
            + ("; a closed loop closes itself" if j == 0 else "")
            + ")",
        )
    return array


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

    Per segment i, with τ = u − u_i in [0, h_i]: P = a + b τ + c τ² + d τ³.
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


__all__ = ["SplineCurve", "TrajectorySample", "velocity_along_curve"]
