"""Angles: the one wrap to (−π, π] that the kinematic law and the splines share.

The wrap is the kinematic kernel's (:mod:`drake_wmr.systems.kernels.kinematics`,
compiled from the same source where built); no Drake, so geometry modules
such as :mod:`spline` can use it.
"""

from drake_wmr.systems.kernels.kinematics import wrap_angle

__all__ = ["wrap_angle"]
