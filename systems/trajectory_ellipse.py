"""An ellipse run at a constant parameter rate (a shape added as its own module).

``!EllipseTrajectory {semi_axes: [a, b], period: T}``: x = a cos φ,
y = b sin φ with φ = 2π t / T, counter-clockwise, rotated by ``orientation``
and placed at ``center``; the reference starts at (a, 0) in its own frame,
heading along +y. Speed and yaw rate vary along it (v from b·2π/T at the
ends of the long axis to a·2π/T at the ends of the short one, for a > b);
with a = b it is a circle. It registers itself
(:data:`~drake_wmr.systems.trajectories.TRAJECTORIES`): this module is all
that adding it took, with its test and its docs entry.
"""

import dataclasses
import math
from dataclasses import field

from drake_wmr.systems.spline import TrajectorySample, velocity_along_curve
from drake_wmr.systems.trajectories import TRAJECTORIES, _Shape
from drake_wmr.systems.validation import require, require_finite, require_vector

_TWO_PI = 2.0 * math.pi


@TRAJECTORIES.register
@dataclasses.dataclass
class EllipseTrajectory(_Shape):
    """An ellipse at a constant parameter rate (module docstring).

    Args:
        center: centre of the ellipse in the world [x m, y m].
        semi_axes: semi-axes [a along the ellipse's x, b along its y] [m] (> 0).
        period: time for one lap [s] (> 0).
        orientation: angle of the ellipse's x axis from the world x axis [rad].
    """

    center: list[float] = field(default_factory=lambda: [0.0, 0.0])
    semi_axes: list[float] = field(default_factory=lambda: [2.5, 1.5])
    period: float = 12.0
    orientation: float = 0.0

    def __post_init__(self):
        self.validate()

    def validate(self) -> None:
        """Raise ConfigError naming the field, value and rule of a bad field."""
        require_vector("center", self.center, 2)
        require_vector("semi_axes", self.semi_axes, 2)
        require(
            all(x > 0 for x in self.semi_axes),
            "semi_axes",
            self.semi_axes,
            "be positive",
        )
        require(self.period > 0, "period", self.period, "be positive")
        require_finite("orientation", self.orientation)

    def evaluate(self, t: float) -> TrajectorySample:
        """(q_r, V_r, V̇_r) at time t.

        Args:
            t: time [s].
        """
        a, b = (float(x) for x in self.semi_axes)
        rate = _TWO_PI / self.period
        phi = rate * t
        s = math.sin(phi)
        c = math.cos(phi)
        r1, r2, r3 = rate, rate * rate, rate * rate * rate
        dx, dy = -a * r1 * s, b * r1 * c
        v, w, v_dot, w_dot = velocity_along_curve(
            dx, dy, -a * r2 * c, -b * r2 * s, a * r3 * s, -b * r3 * c
        )
        # The tangent turns with φ and stays within a quarter turn of the
        # circle's (φ + π/2): measured from it, the heading is continuous.
        circle = phi + 0.5 * math.pi
        theta_local = circle + math.remainder(math.atan2(dy, dx) - circle, _TWO_PI)
        psi = float(self.orientation)
        cp, sp = math.cos(psi), math.sin(psi)
        x, y = a * c, b * s
        x0, y0 = (float(p) for p in self.center)
        q_r = (x0 + cp * x - sp * y, y0 + sp * x + cp * y, theta_local + psi)
        return q_r, (v, w), (v_dot, w_dot)


__all__ = ["EllipseTrajectory"]
