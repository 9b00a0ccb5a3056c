# cython: infer_types=True
"""The kinematic law (eq. 15-16, and the bounded law) and its derivative V̇_d.

The equations as :mod:`drake_wmr.systems.kinematics` documents and derives
them (errata 1-3 of NOTES.md, the bounded law of docs/systems.md), on
doubles: a pose is a 3-tuple, a velocity a pair. :class:`KinematicLawKernel`
holds the gains as doubles (None limits as infinity) and gives the command
and its derivative; the LeafSystem and the fused loop both call it.
"""

import cython
from cython.cimports.libc.math import cos, fabs, sin, sqrt

COMPILED = cython.compiled

INFINITY = cython.declare(cython.double, float("inf"))
PI = cython.declare(cython.double, 3.141592653589793)
TWO_PI = cython.declare(cython.double, 2.0 * 3.141592653589793)


def wrap_angle(angle):
    """An angle wrapped to (−π, π]: π stays π, −π maps to π.

    Args:
        angle: the angle [rad], any real value.

    Returns:
        The wrapped angle [rad].
    """
    return PI - (PI - angle) % TWO_PI


def pose_error(q_r, q):
    """Eq. (15) read as e_q = T(θ)(q_r − q), e3 wrapped (erratum 1).

    Args:
        q_r: reference pose [x_r m, y_r m, θ_r rad], three floats.
        q: robot pose [x m, y m, θ rad], three floats (θ need not be wrapped).

    Returns:
        e_q = (e1, e2, e3) in the robot frame [m, m, rad], e3 in (−π, π].
    """
    x_r, y_r, theta_r = q_r
    x, y, theta = q
    c = cos(theta)
    s = sin(theta)
    dx = x_r - x
    dy = y_r - y
    return (c * dx + s * dy, c * dy - s * dx, wrap_angle(theta_r - theta))


def pose_error_rate(e_q, V_r, V):
    """ė_q of a robot and a reference that roll without slip (NOTES item 3).

    Args:
        e_q: pose error [e1 m, e2 m, e3 rad], three floats.
        V_r: reference velocity [v_r m/s, w_r rad/s], two floats.
        V: robot velocity [v m/s, w rad/s], two floats.

    Returns:
        (ė1, ė2, ė3) [m/s, m/s, rad/s].
    """
    e1, e2, e3 = e_q
    v_r, w_r = V_r
    v, w = V
    return (w * e2 - v + v_r * cos(e3), -w * e1 + v_r * sin(e3), w_r - w)


def shaped(x, k, a):
    """φ(x; k, a) and its slopes ``(φ, ∂φ/∂x, ∂φ/∂k)``; a = ∞: φ = k x.

    Args:
        x: the error.
        k: the gain at 0.
        a: the largest rate of φ along ẋ = −φ(x) (> 0), or infinity.
    """
    if a == INFINITY or k == 0.0 or fabs(x) * k * k <= a:
        return k * x, k, x
    root = sqrt(2.0 * a * fabs(x) - a * a / (k * k))
    k_abs = fabs(k)
    phi = root if (x > 0) == (k > 0) else -root
    return (
        phi,
        (a if k > 0 else -a) / root,
        (1.0 if x > 0 else -1.0) * a * a / (k_abs * k_abs * k_abs * root),
    )


def clip(x, limit):
    """x clipped to [−limit, limit].

    Args:
        x: the value.
        limit: the bound (>= 0), in the units of ``x``.
    """
    return limit if x > limit else (-limit if x < -limit else x)


class KinematicLawKernel:
    """The kinematic law with its gains as doubles.

    Args:
        gains: :class:`~drake_wmr.systems.kinematics.KinematicGains`
            (validated; ``bounded`` None counts as false; kept as ``gains``).
    """

    def __init__(self, gains):
        self.gains = gains
        self.k1 = float(gains.k1)
        self.k2 = float(gains.k2)
        self.k3 = float(gains.k3)
        self.bounded = bool(gains.bounded)
        self.length = float(gains.length)
        self.max_speed = float(gains.max_speed)
        self.max_turn_rate = float(gains.max_turn_rate)
        a = gains.max_acceleration
        alpha = gains.max_angular_acceleration
        self.max_acceleration = INFINITY if a is None else float(a)
        self.max_angular_acceleration = INFINITY if alpha is None else float(alpha)

    def command(self, e_q, V_r):
        """V_d of eq. (16) with the erratum k3 v_r, or of the bounded law.

        Args:
            e_q: pose error [e1 m, e2 m, e3 rad], three floats.
            V_r: reference velocity [v_r m/s, w_r rad/s], two floats.

        Returns:
            V_d = (v_d, w_d) [m/s, rad/s].
        """
        e1, e2, e3 = e_q
        v_r, w_r = V_r
        if not self.bounded:
            return (
                self.k1 * e1 + v_r * cos(e3),
                w_r + v_r * (self.k2 * e2 + self.k3 * sin(e3)),
            )
        t = self.bounded_terms(e_q, V_r)
        return clip(t[0], self.max_speed), clip(t[1], self.max_turn_rate)

    def bounded_terms(self, e_q, V_r):
        """The bounded law before its clips, and what its derivative needs.

        ``(v_d, w_d, ρ, cos e3, sin e3, ∂φ/∂x(e1), ∂φ/∂x(sin e3), ∂φ/∂k(sin e3))``.

        Args:
            e_q: pose error [e1 m, e2 m, e3 rad], three floats.
            V_r: reference velocity [v_r m/s, w_r rad/s], two floats.
        """
        e1, e2, e3 = e_q
        v_r, w_r = V_r
        rho = sqrt(1.0 + (e1 * e1 + e2 * e2) / (self.length * self.length))
        c3 = cos(e3)
        s3 = sin(e3)
        along = shaped(e1, self.k1, self.max_acceleration)
        heading = shaped(s3, self.k3 * v_r, self.max_angular_acceleration)
        v_d = v_r * c3 + along[0]
        w_d = w_r + self.k2 * v_r * e2 / rho + heading[0]
        return v_d, w_d, rho, c3, s3, along[1], heading[1], heading[2]

    def command_rate(self, e_q, V_r, V_r_dot, V):
        """V̇_d, analytic (``kinematic_law_derivative`` in systems/kinematics.py).

        Args:
            e_q: pose error [e1 m, e2 m, e3 rad], three floats.
            V_r: reference velocity [v_r m/s, w_r rad/s], two floats.
            V_r_dot: its derivative [v̇_r m/s², ẇ_r rad/s²], two floats.
            V: robot velocity [v m/s, w rad/s], two floats.

        Returns:
            V̇_d, a tuple [m/s², rad/s²].
        """
        if self.bounded:
            return self.bounded_command_rate(e_q, V_r, V_r_dot, V)
        e2 = e_q[1]
        e3 = e_q[2]
        v_r = V_r[0]
        v_r_dot, w_r_dot = V_r_dot
        e1_dot, e2_dot, e3_dot = pose_error_rate(e_q, V_r, V)
        c3 = cos(e3)
        s3 = sin(e3)
        return (
            self.k1 * e1_dot + v_r_dot * c3 - v_r * s3 * e3_dot,
            w_r_dot
            + self.k2 * (v_r_dot * e2 + v_r * e2_dot)
            + self.k3 * (v_r_dot * s3 + v_r * c3 * e3_dot),
        )

    def bounded_command_rate(self, e_q, V_r, V_r_dot, V):
        """V̇_d of the bounded law: the chain rule through ρ, 0 where clipped.

        Args:
            e_q: pose error [e1 m, e2 m, e3 rad], three floats.
            V_r: reference velocity [v_r m/s, w_r rad/s], two floats.
            V_r_dot: its derivative [v̇_r m/s², ẇ_r rad/s²], two floats.
            V: robot velocity [v m/s, w rad/s], two floats.

        Returns:
            V̇_d, a tuple [m/s², rad/s²].
        """
        e1 = e_q[0]
        e2 = e_q[1]
        v_r = V_r[0]
        v_r_dot, w_r_dot = V_r_dot
        e1_dot, e2_dot, e3_dot = pose_error_rate(e_q, V_r, V)
        v_d, w_d, rho, c3, s3, slope1, slope3, dphi_dk = self.bounded_terms(e_q, V_r)
        L2 = self.length * self.length
        rho_dot = (e1 * e1_dot + e2 * e2_dot) / (L2 * rho)
        n2 = e2 / rho
        n2_dot = (e2_dot - n2 * rho_dot) / rho
        v_d_dot = slope1 * e1_dot + v_r_dot * c3 - v_r * s3 * e3_dot
        w_d_dot = (
            w_r_dot
            + self.k2 * (v_r_dot * n2 + v_r * n2_dot)
            + slope3 * c3 * e3_dot
            + dphi_dk * self.k3 * v_r_dot
        )
        return (
            0.0 if fabs(v_d) > self.max_speed else v_d_dot,
            0.0 if fabs(w_d) > self.max_turn_rate else w_d_dot,
        )


__all__ = [
    "KinematicLawKernel",
    "clip",
    "pose_error",
    "pose_error_rate",
    "shaped",
    "wrap_angle",
]
