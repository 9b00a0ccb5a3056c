"""Angles: the one wrap to (−π, π] that the kinematic law and the splines share.

Pure Python (no Drake), so geometry modules such as :mod:`spline` can use it.
"""

import math

_PI = math.pi
_TWO_PI = 2.0 * math.pi


def wrap_angle(angle):
    """Wrap an angle to (−π, π]: π stays π, −π maps to π.

    Args:
        angle: the angle [rad], a float.

    Returns:
        The wrapped angle [rad], a float.
    """
    return _PI - (_PI - angle) % _TWO_PI


__all__ = ["wrap_angle"]
