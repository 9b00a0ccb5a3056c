# cython: infer_types=True
"""The reference trajectories' per-sample laws: each shape's evaluation once.

:mod:`drake_wmr.systems.trajectories` documents the shapes (its config
dataclasses build these kernels and delegate ``evaluate`` to them) and
:mod:`drake_wmr.systems.spline` the spline's geometry (built there, in numpy;
evaluated here). Every kernel has a C-level ``sample(t, out)`` writing

    out = [x_r, y_r, θ_r, v_r, w_r, v̇_r, ẇ_r]

(7 doubles, θ_r continuous), which the fused loop calls, and ``evaluate(t)``
giving the same as ``(q_r, V_r, V̇_r)`` tuples, for Python callers.
:class:`PythonReference` runs a shape of your own (any ``evaluate(t)``) through
the same interface.
"""

import array

import cython
from cython.cimports.drake_wmr.systems.kernels.kinematics import wrap_angle
from cython.cimports.libc.math import atan2, cos, floor, sin, sqrt

COMPILED = cython.compiled

HALF_PI = cython.declare(cython.double, 0.5 * 3.141592653589793)
TWO_PI = cython.declare(cython.double, 2.0 * 3.141592653589793)


def velocity_along_curve(dx, dy, ddx, ddy, dddx, dddy):
    """V and V̇ of a unicycle running along a planar curve x(t), y(t).

    From the first three time derivatives of the curve (the velocity must not
    vanish), with s² = ẋ² + ẏ², N = ẋÿ − ẏẍ, P = ẋẍ + ẏÿ:

        v = s,  w = N/s² (curvature·v),  v̇ = P/s,
        ẇ = (ẋ y⃛ − ẏ x⃛)/s² − 2 N P / s⁴

    (the ẍÿ terms of Ṅ cancel).

    Args:
        dx: ẋ [m/s].
        dy: ẏ [m/s].
        ddx: ẍ [m/s²].
        ddy: ÿ [m/s²].
        dddx: x⃛ [m/s³].
        dddy: y⃛ [m/s³].

    Returns:
        (v, w, v̇, ẇ) [m/s, rad/s, m/s², rad/s²].
    """
    s2 = dx * dx + dy * dy
    speed = sqrt(s2)
    turn = dx * ddy - dy * ddx
    stretch = dx * ddx + dy * ddy
    return (
        speed,
        turn / s2,
        stretch / speed,
        (dx * dddy - dy * dddx) / s2 - 2.0 * turn * stretch / (s2 * s2),
    )


def write_sample(out, x, y, theta, v, w, v_dot, w_dot):
    """One sample into ``out``: [x_r, y_r, θ_r, v_r, w_r, v̇_r, ẇ_r].

    Args:
        out: 7 doubles.
        x, y, theta: q_r [m, m, rad].
        v, w: V_r [m/s, rad/s].
        v_dot, w_dot: V̇_r [m/s², rad/s²].
    """
    out[0] = x
    out[1] = y
    out[2] = theta
    out[3] = v
    out[4] = w
    out[5] = v_dot
    out[6] = w_dot


class ReferenceKernel:
    """The interface of every reference kernel (a subclass gives ``sample``)."""

    def sample(self, t, out):
        """The reference at ``t`` into ``out`` (module docstring).

        Args:
            t: time [s].
            out: 7 doubles: [x_r, y_r, θ_r, v_r, w_r, v̇_r, ẇ_r].
        """
        raise NotImplementedError

    def evaluate(self, t):
        """(q_r [m, m, rad], V_r [m/s, rad/s], V̇_r [m/s², rad/s²]) at ``t``.

        Args:
            t: time [s].
        """
        if cython.compiled:
            out = cython.declare(cython.double[7])
            self.sample(t, out)
        else:
            out = [0.0] * 7
            self.sample(t, out)
        return (out[0], out[1], out[2]), (out[3], out[4]), (out[5], out[6])


class CircleReference(ReferenceKernel):
    """A circle at constant V_r = [v, w] from q_r(0) = ``start``.

    Args:
        v: forward speed [m/s].
        w: yaw rate [rad/s] (non-zero).
        start: [x m, y m, θ rad] at t = 0.
    """

    def __init__(self, v, w, start):
        self.v = float(v)
        self.w = float(w)
        self.x0 = float(start[0])
        self.y0 = float(start[1])
        self.theta0 = float(start[2])
        self.rho = self.v / self.w
        self.sin0 = sin(self.theta0)
        self.cos0 = cos(self.theta0)

    def sample(self, t, out):
        """The reference at ``t`` into ``out`` (module docstring).

        Args:
            t: time [s].
            out: 7 doubles.
        """
        theta = self.theta0 + self.w * t
        write_sample(
            out,
            self.x0 + self.rho * (sin(theta) - self.sin0),
            self.y0 - self.rho * (cos(theta) - self.cos0),
            theta,
            self.v,
            self.w,
            0.0,
            0.0,
        )


class FigureEightReference(ReferenceKernel):
    """The lemniscate of Gerono at a constant parameter rate.

    Args:
        center: [x m, y m] of the crossing point.
        size: half length a along the long axis [m].
        period: time for one figure eight [s].
        orientation: angle of the long axis [rad].
    """

    def __init__(self, center, size, period, orientation):
        self.a = float(size)
        self.rate = TWO_PI / float(period)
        self.a1 = self.a * self.rate
        self.a2 = self.a1 * self.rate
        self.a3 = self.a2 * self.rate
        self.psi = float(orientation)
        self.cos_psi = cos(self.psi)
        self.sin_psi = sin(self.psi)
        self.cx = float(center[0])
        self.cy = float(center[1])

    def sample(self, t, out):
        """The reference at ``t`` into ``out`` (module docstring).

        Args:
            t: time [s].
            out: 7 doubles.
        """
        a = self.a
        phi = self.rate * t
        s1 = sin(phi)
        c1 = cos(phi)
        s2 = sin(2.0 * phi)
        c2 = cos(2.0 * phi)
        # Local position and its first three time derivatives.
        x = a * s1
        y = 0.5 * a * s2
        a1 = self.a1
        a2 = self.a2
        a3 = self.a3
        dx = a1 * c1
        dy = a1 * c2
        v, w, v_dot, w_dot = velocity_along_curve(
            dx, dy, -a2 * s1, -2.0 * a2 * s2, -a3 * c1, -4.0 * a3 * c2
        )
        # The tangent never points along local +y while moving (dx = 0 forces
        # dy = −a1), so measuring it from local −y keeps atan2 off its cut and
        # the heading continuous, within (−5π/4, π/4).
        theta_local = -HALF_PI + atan2(dx, -dy)
        cp = self.cos_psi
        sp = self.sin_psi
        write_sample(
            out,
            self.cx + cp * x - sp * y,
            self.cy + sp * x + cp * y,
            self.psi + theta_local,
            v,
            w,
            v_dot,
            w_dot,
        )


class LineReference(ReferenceKernel):
    """A straight line from ``start``, with an optional ramp from rest at t = 0.

    Args:
        start: [x m, y m, θ rad]; θ is the line's direction.
        speed: cruise speed [m/s].
        acceleration: the ramp's acceleration [m/s²] (0: no ramp).
    """

    def __init__(self, start, speed, acceleration):
        self.x0 = float(start[0])
        self.y0 = float(start[1])
        self.theta0 = float(start[2])
        self.cos0 = cos(self.theta0)
        self.sin0 = sin(self.theta0)
        self.speed = float(speed)
        self.acceleration = float(acceleration)

    def sample(self, t, out):
        """The reference at ``t`` into ``out`` (module docstring).

        Args:
            t: time [s].
            out: 7 doubles.
        """
        speed = self.speed
        accel = self.acceleration
        if accel == 0.0:
            distance = speed * t
            v = speed
            v_dot = 0.0
        elif t <= 0.0:
            distance = 0.0
            v = 0.0
            v_dot = 0.0
        else:
            ramp_time = speed / accel
            if t < ramp_time:
                distance = 0.5 * accel * t * t
                v = accel * t
                v_dot = accel
            else:
                distance = 0.5 * speed * ramp_time + speed * (t - ramp_time)
                v = speed
                v_dot = 0.0
        write_sample(
            out,
            self.x0 + distance * self.cos0,
            self.y0 + distance * self.sin0,
            self.theta0,
            v,
            0.0,
            v_dot,
            0.0,
        )


class SplineReference(ReferenceKernel):
    """A unicycle at a constant speed along a spline built by ``SplineCurve``.

    The geometry is :class:`~drake_wmr.systems.spline.SplineCurve`'s (which
    documents it and builds this kernel with ``kernel(speed)``), flat:

    Args:
        knots: the arc length at the start of each piece, and the total.
        quintics: per piece, the 6 coefficients of τ(σ) on its arc length σ.
        coefficients: per segment, [ax, bx, cx, dx, ay, by, cy, dy].
        widths: per segment, its parameter width.
        headings: per segment, the unwrapped heading at ``samples + 1``
            evenly spaced parameters.
        pieces: pieces per segment.
        samples: heading samples per segment.
        closed: whether the curve is a loop.
        length: its arc length (one lap) [m].
        turn_per_lap: heading gained per lap [rad].
        start: (x, y, unit dx, unit dy) at the first point (an open curve's
            straight run before it).
        end: the same at the last point (its straight run after it).
        speed: the speed along the curve [m/s].
    """

    def __init__(self, knots, quintics, coefficients, widths, headings, pieces,
                 samples, closed, length, turn_per_lap, start, end, speed):  # fmt: skip
        self.knots = array.array("d", knots)
        self.quintics = array.array("d", quintics)
        self.coefficients = array.array("d", coefficients)
        self.widths = array.array("d", widths)
        self.headings = array.array("d", headings)
        self.pieces = int(pieces)
        self.samples = int(samples)
        self.closed = bool(closed)
        self.length = float(length)
        self.turn_per_lap = float(turn_per_lap)
        self.start_x, self.start_y, self.start_dx, self.start_dy = (
            float(v) for v in start
        )
        self.end_x, self.end_y, self.end_dx, self.end_dy = (float(v) for v in end)
        self.speed = float(speed)

    def sample(self, t, out):
        """The reference at ``t`` into ``out`` (module docstring).

        Args:
            t: time [s]; a closed curve repeats, an open one continues
                straight before its first point and after its last.
            out: 7 doubles.
        """
        speed = self.speed
        s = speed * t
        heading_offset = 0.0
        if self.closed:
            lap = floor(s / self.length)
            s -= lap * self.length
            heading_offset = lap * self.turn_per_lap
        elif s < 0.0:
            self.straight(
                self.start_x, self.start_y, self.start_dx, self.start_dy,
                self.headings[0], s, out,
            )  # fmt: skip
            return
        elif s > self.length:
            self.straight(
                self.end_x, self.end_y, self.end_dx, self.end_dy,
                self.headings[len(self.headings) - 1], s - self.length, out,
            )  # fmt: skip
            return
        k = self.piece(s)
        sigma = s - self.knots[k]
        at = 6 * k
        q0 = self.quintics[at]
        q1 = self.quintics[at + 1]
        q2 = self.quintics[at + 2]
        q3 = self.quintics[at + 3]
        q4 = self.quintics[at + 4]
        q5 = self.quintics[at + 5]
        tau = q0 + sigma * (
            q1 + sigma * (q2 + sigma * (q3 + sigma * (q4 + sigma * q5)))
        )
        tau_s = q1 + sigma * (
            2.0 * q2 + sigma * (3.0 * q3 + sigma * (4.0 * q4 + sigma * 5.0 * q5))
        )
        tau_ss = 2.0 * q2 + sigma * (6.0 * q3 + sigma * (12.0 * q4 + sigma * 20.0 * q5))
        i = k // self.pieces
        at = 8 * i
        ax = self.coefficients[at]
        bx = self.coefficients[at + 1]
        cx = self.coefficients[at + 2]
        dx = self.coefficients[at + 3]
        ay = self.coefficients[at + 4]
        by = self.coefficients[at + 5]
        cy = self.coefficients[at + 6]
        dy = self.coefficients[at + 7]
        x1 = bx + tau * (2.0 * cx + 3.0 * tau * dx)
        y1 = by + tau * (2.0 * cy + 3.0 * tau * dy)
        x2 = 2.0 * cx + 6.0 * tau * dx
        y2 = 2.0 * cy + 6.0 * tau * dy
        x3 = 6.0 * dx
        y3 = 6.0 * dy
        # Chain rule for P(τ(s(t))), s = speed·t. The third derivative's term
        # P'·d³τ/dt³ is parallel to the velocity and drops out of ẇ (it enters
        # only through ẋ y⃛ − ẏ x⃛), so it is left out.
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
        # The nearest stored heading picks the branch of atan2.
        samples = self.samples
        j = cython.cast(cython.Py_ssize_t, tau / self.widths[i] * samples + 0.5)
        reference = self.headings[i * (samples + 1) + min(max(j, 0), samples)]
        write_sample(
            out,
            ax + tau * (bx + tau * (cx + tau * dx)),
            ay + tau * (by + tau * (cy + tau * dy)),
            reference + wrap_angle(atan2(y1, x1) - reference) + heading_offset,
            v,
            w,
            v_dot,
            w_dot,
        )

    def piece(self, s):
        """The piece holding arc length ``s``: the last knot ≤ s, within range.

        Args:
            s: the arc length [m].
        """
        # Bisection as bisect.bisect_right: the first knot > s, then one back.
        low = 0
        high = len(self.knots)
        while low < high:
            middle = (low + high) // 2
            if s < self.knots[middle]:
                high = middle
            else:
                low = middle + 1
        return min(max(low - 1, 0), len(self.quintics) // 6 - 1)

    def straight(self, x, y, dx, dy, theta, distance, out):
        """The straight run beyond an end of an open curve into ``out``.

        Args:
            x, y: the end point [m].
            dx, dy: the unit tangent there.
            theta: the heading there [rad].
            distance: the arc length from the end point [m] (negative before
                the first point).
            out: 7 doubles.
        """
        write_sample(
            out,
            x + distance * dx,
            y + distance * dy,
            theta,
            self.speed,
            0.0,
            0.0,
            0.0,
        )


class ScheduledReference(ReferenceKernel):
    """A reference kernel run on a scheduled time τ(t): a speed schedule.

    The rate ṡ = dτ/dt is piecewise linear in t through the knots
    ``(times[i], rates[i])`` (``rates[0]`` before the first knot, the last
    rate after the last), τ(0) = 0, and

        q_r(t) = q(τ),   V_r(t) = ṡ V(τ),   V̇_r(t) = ṡ² V'(τ) + s̈ V(τ)

    (V' the base's V̇ at τ), exact between the knots: on a ramp s̈ is its
    slope, elsewhere 0. The path is the base's; only how fast it is run
    changes.

    Args:
        base: the reference kernel run on τ.
        times: the knots' times [s], strictly increasing.
        rates: ṡ at each knot [-], positive.
    """

    def __init__(self, base, times, rates):
        self.base = base
        self.times = array.array("d", (float(x) for x in times))
        self.rates = array.array("d", (float(x) for x in rates))
        self.knots = len(self.times)
        # τ at each knot: the rate's integral, a trapezoid per ramp.
        taus = [self.rates[0] * self.times[0]] if self.knots else []
        for i in range(1, self.knots):
            span = self.times[i] - self.times[i - 1]
            taus.append(taus[-1] + 0.5 * (self.rates[i - 1] + self.rates[i]) * span)
        self.taus = array.array("d", taus)

    def timing(self, t):
        """``(τ, ṡ, s̈)`` at ``t``.

        Args:
            t: time [s].
        """
        i: cython.Py_ssize_t
        n: cython.Py_ssize_t = self.knots
        if n == 0:
            return t, 1.0, 0.0
        if t <= self.times[0]:
            return self.rates[0] * t, self.rates[0], 0.0
        for i in range(1, n):
            if t < self.times[i]:
                dt = t - self.times[i - 1]
                slope = (self.rates[i] - self.rates[i - 1]) / (
                    self.times[i] - self.times[i - 1]
                )
                rate = self.rates[i - 1] + slope * dt
                return (
                    self.taus[i - 1] + self.rates[i - 1] * dt + 0.5 * slope * dt * dt,
                    rate,
                    slope,
                )
        return (
            self.taus[n - 1] + self.rates[n - 1] * (t - self.times[n - 1]),
            self.rates[n - 1],
            0.0,
        )

    def sample(self, t, out):
        """The reference at ``t`` into ``out`` (module docstring).

        Args:
            t: time [s].
            out: 7 doubles.
        """
        tau, rate, accel = self.timing(t)
        self.base.sample(tau, out)
        v = out[3]
        w = out[4]
        out[3] = rate * v
        out[4] = rate * w
        out[5] = rate * rate * out[5] + accel * v
        out[6] = rate * rate * out[6] + accel * w


class PythonReference(ReferenceKernel):
    """A shape written in Python (any ``evaluate(t)``), as a kernel.

    Args:
        shape: the shape (kept as ``shape``).
    """

    def __init__(self, shape):
        self.shape = shape

    def sample(self, t, out):
        """The shape's ``evaluate(t)`` into ``out`` (module docstring).

        Args:
            t: time [s].
            out: 7 doubles.
        """
        (x, y, theta), (v, w), (v_dot, w_dot) = self.shape.evaluate(t)
        write_sample(out, x, y, theta, v, w, v_dot, w_dot)

    def evaluate(self, t):
        """The shape's ``evaluate(t)``, as it gives it.

        Args:
            t: time [s].
        """
        return self.shape.evaluate(t)


__all__ = [
    "CircleReference",
    "FigureEightReference",
    "LineReference",
    "PythonReference",
    "ReferenceKernel",
    "ScheduledReference",
    "SplineReference",
    "velocity_along_curve",
    "write_sample",
]
