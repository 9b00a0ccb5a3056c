# cython: infer_types=True
"""The ellipse's per-sample law (the kernel of ``trajectory_ellipse.py``'s shape).

:mod:`drake_wmr.systems.trajectory_ellipse` documents the shape; this is its
:class:`~drake_wmr.systems.kernels.reference.ReferenceKernel`, the module an
added shape brings along with its config (and its ``pyproject.toml`` entry,
to be compiled).
"""

import cython
from cython.cimports.drake_wmr.systems.kernels.reference import (
    ReferenceKernel,
    velocity_along_curve,
    write_sample,
)
from cython.cimports.libc.math import atan2, cos, remainder, sin

COMPILED = cython.compiled

HALF_PI = cython.declare(cython.double, 0.5 * 3.141592653589793)
TWO_PI = cython.declare(cython.double, 2.0 * 3.141592653589793)


class EllipseReference(ReferenceKernel):
    """x = a cos φ, y = b sin φ at φ = 2π t / period, rotated and placed.

    Args:
        center: [x m, y m] of the centre.
        semi_axes: [a, b] [m].
        period: time for one lap [s].
        orientation: angle of the ellipse's x axis [rad].
    """

    def __init__(self, center, semi_axes, period, orientation):
        self.a = float(semi_axes[0])
        self.b = float(semi_axes[1])
        self.rate = TWO_PI / float(period)
        self.psi = float(orientation)
        self.cos_psi = cos(self.psi)
        self.sin_psi = sin(self.psi)
        self.x0 = float(center[0])
        self.y0 = float(center[1])

    def sample(self, t, out):
        """The reference at ``t`` into ``out`` (see ``ReferenceKernel``).

        Args:
            t: time [s].
            out: 7 doubles: [x_r, y_r, θ_r, v_r, w_r, v̇_r, ẇ_r].
        """
        a = self.a
        b = self.b
        rate = self.rate
        phi = rate * t
        s = sin(phi)
        c = cos(phi)
        r1 = rate
        r2 = rate * rate
        r3 = rate * rate * rate
        dx = -a * r1 * s
        dy = b * r1 * c
        v, w, v_dot, w_dot = velocity_along_curve(
            dx, dy, -a * r2 * c, -b * r2 * s, a * r3 * s, -b * r3 * c
        )
        # The tangent turns with φ and stays within a quarter turn of the
        # circle's (φ + π/2): measured from it, the heading is continuous.
        circle = phi + HALF_PI
        theta_local = circle + remainder(atan2(dy, dx) - circle, TWO_PI)
        cp = self.cos_psi
        sp = self.sin_psi
        x = a * c
        y = b * s
        write_sample(
            out,
            self.x0 + cp * x - sp * y,
            self.y0 + sp * x + cp * y,
            theta_local + self.psi,
            v,
            w,
            v_dot,
            w_dot,
        )


__all__ = ["EllipseReference"]
