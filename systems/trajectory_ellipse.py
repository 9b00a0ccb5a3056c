"""An ellipse run at a constant parameter rate (a shape added as its own module).

``!EllipseTrajectory {semi_axes: [a, b], period: T}``: x = a cos φ,
y = b sin φ with φ = 2π t / T, counter-clockwise, rotated by ``orientation``
and placed at ``center``; the reference starts at (a, 0) in its own frame,
heading along +y. Speed and yaw rate vary along it (v from b·2π/T at the
ends of the long axis to a·2π/T at the ends of the short one, for a > b);
with a = b it is a circle. It registers itself
(:data:`~drake_wmr.systems.trajectories.TRAJECTORIES`); its law is its own
kernel module, ``systems/kernels/trajectory_ellipse.py`` (compiled by its
``pyproject.toml`` entry). These two modules were all that adding it took,
with its test, that entry and its docs entry.
"""

import dataclasses
from dataclasses import field

from drake_wmr.systems.kernels.trajectory_ellipse import EllipseReference
from drake_wmr.systems.trajectories import TRAJECTORIES, _Shape
from drake_wmr.systems.validation import require, require_finite, require_vector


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

    def build_kernel(self) -> EllipseReference:
        """The ellipse's kernel (``kernels/trajectory_ellipse.py``)."""
        return EllipseReference(
            self.center, self.semi_axes, self.period, self.orientation
        )


__all__ = ["EllipseTrajectory"]
