"""wrap_angle: (−π, π], the one wrap the kinematic law and the splines share."""

import ast
import math
from pathlib import Path

import pytest

from drake_wmr.systems import kernels, kinematics
from drake_wmr.systems.angles import wrap_angle


@pytest.mark.parametrize(
    "angle, expected",
    [
        (0.0, 0.0),
        (math.pi, math.pi),
        (-math.pi, math.pi),
        (3 * math.pi / 2, -math.pi / 2),
        (-3 * math.pi / 2, math.pi / 2),
        (7.0, 7.0 - 2 * math.pi),
        (-100.0, -100.0 + 32 * math.pi),
    ],
)
def test_wrap_hand_values(angle, expected):
    assert wrap_angle(angle) == pytest.approx(expected, abs=1e-12)
    assert -math.pi < wrap_angle(angle) <= math.pi


def test_one_wrap_serves_the_kinematic_law_and_the_splines():
    assert kinematics.wrap_angle is wrap_angle
    # The spline's evaluation (its reference kernel) cimports the same wrap.
    source = Path(kernels.__file__).with_name("reference.py")
    tree = ast.parse(source.read_text(encoding="utf-8"))
    cimports = {
        (node.module, alias.name)
        for node in ast.walk(tree)
        if isinstance(node, ast.ImportFrom)
        for alias in node.names
    }
    assert ("cython.cimports.drake_wmr.systems.kernels.kinematics", "wrap_angle") in (
        cimports
    )
