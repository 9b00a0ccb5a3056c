"""SplineCurve against independently computed geometry: lines, circles, knots."""

import ast
import math
import os

import numpy as np
import pytest

from drake_wmr.systems import spline
from drake_wmr.systems.spline import SplineCurve, velocity_along_curve
from drake_wmr.systems.validation import ConfigError


def circle_points(count, radius=2.0, center=(1.0, -1.0), phase=0.3):
    angles = phase + np.linspace(0.0, 2 * math.pi, count, endpoint=False)
    return np.column_stack(
        [center[0] + radius * np.cos(angles), center[1] + radius * np.sin(angles)]
    ).tolist()


def circle_errors(count, radius=2.0, center=(1.0, -1.0), phase=0.3):
    """Largest distance from the circle, and heading error, over one lap."""
    curve = SplineCurve(circle_points(count, radius, center, phase), closed=True)
    radial, heading = [], []
    for t in np.linspace(0.0, curve.length, 501):
        (x, y, theta), _, _ = curve.evaluate(t, 1.0)
        radial.append(abs(math.hypot(x - center[0], y - center[1]) - radius))
        # At arc length s the analytic circle is at angle phase + s/R, heading
        # a quarter turn further (counter-clockwise), unwrapped.
        heading.append(abs(theta - (phase + t / radius + math.pi / 2)))
    return max(radial), max(heading)


def test_two_points_are_a_straight_segment():
    curve = SplineCurve([[1.0, 1.0], [4.0, 5.0]])
    assert curve.length == pytest.approx(5.0)
    assert not curve.closed and curve.turn_per_lap == 0.0
    assert curve.segment_start_times(2.0) == [0.0]
    heading = math.atan2(4.0, 3.0)
    for t, distance in [(1.0, 2.0), (2.5, 5.0), (-1.0, -2.0), (3.5, 7.0)]:
        # Inside the segment and, past both ends, straight along it.
        q, V, V_dot = curve.evaluate(t, 2.0)
        expected = (1.0 + 0.6 * distance, 1.0 + 0.8 * distance, heading)
        assert q == pytest.approx(expected, abs=1e-12)
        assert V == pytest.approx((2.0, 0.0), abs=1e-12)
        assert V_dot == pytest.approx((0.0, 0.0), abs=1e-12)


def test_collinear_points_stay_on_their_line():
    # A natural spline through collinear points is the line itself; the
    # middle point (at 1 m of 4 m) is passed at 1 m / speed.
    points = [[0.0, 0.0], [0.6, 0.8], [2.4, 3.2]]
    curve = SplineCurve(points)
    assert curve.length == pytest.approx(4.0)
    assert curve.segment_start_times(0.5) == pytest.approx([0.0, 2.0])
    for t in np.linspace(0.0, 8.0, 41):
        (x, y, theta), (v, w), _ = curve.evaluate(t, 0.5)
        assert (x, y) == pytest.approx((0.3 * t, 0.4 * t), abs=1e-9)
        assert theta == pytest.approx(math.atan2(0.8, 0.6))
        assert (v, w) == pytest.approx((0.5, 0.0), abs=1e-9)


def test_closed_spline_through_a_circle_is_the_circle():
    radius = 2.0
    curve = SplineCurve(circle_points(16, radius), closed=True)
    assert curve.length == pytest.approx(2 * math.pi * radius, rel=1e-4)
    assert curve.turn_per_lap == pytest.approx(2 * math.pi)
    radial, heading = circle_errors(16, radius)
    assert radial < 2e-4 and heading < 1e-3
    for t in np.linspace(0.0, curve.length / 1.5, 97):
        _, (v, w), _ = curve.evaluate(t, 1.5)
        # Run at 1.5 m/s on a circle of 2 m: w = v/R.
        assert v == pytest.approx(1.5, rel=1e-6)
        assert w == pytest.approx(1.5 / radius, rel=2e-2)


def test_circle_error_falls_with_the_fourth_power_of_the_spacing():
    coarse, _ = circle_errors(12)
    fine, _ = circle_errors(24)
    assert 12.0 < coarse / fine < 20.0  # 2⁴ = 16


def test_reversed_circle_turns_minus_two_pi_per_lap():
    curve = SplineCurve(circle_points(12)[::-1], closed=True)
    assert curve.turn_per_lap == pytest.approx(-2 * math.pi)
    q0, V0, _ = curve.evaluate(0.3, 1.0)
    q1, V1, _ = curve.evaluate(0.3 + curve.length, 1.0)
    np.testing.assert_allclose(q1, np.add(q0, [0.0, 0.0, -2 * math.pi]), atol=1e-9)
    np.testing.assert_allclose(V1, V0, atol=1e-9)
    assert V0[1] < 0.0  # clockwise


@pytest.mark.parametrize("closed", [False, True])
def test_pose_and_velocity_are_continuous_at_the_points(closed):
    # C2 geometry run at constant speed: q and V have no jump at the knots.
    points = [[0.0, 0.0], [2.0, 1.0], [3.0, 3.0], [1.0, 4.0], [-1.0, 3.5]]
    speed, eps = 0.8, 1e-7
    curve = SplineCurve(points, closed)
    times = curve.segment_start_times(speed)
    # The segments start at the points; an open curve ends at the last one.
    ends = times if closed else [*times, curve.length / speed]
    for t, point in zip(ends, points, strict=True):
        q, _, _ = curve.evaluate(t, speed)
        assert q[:2] == pytest.approx(tuple(point), abs=1e-9)
    for t in times[1:]:
        q_before, V_before, _ = curve.evaluate(t - eps, speed)
        q_after, V_after, _ = curve.evaluate(t + eps, speed)
        step = np.subtract(q_after, q_before)
        # Across 2ε the unicycle moves 2ε v along its heading; nothing jumps.
        np.testing.assert_allclose(
            step[:2],
            2 * eps * speed * np.array([math.cos(q_after[2]), math.sin(q_after[2])]),
            atol=1e-12,
        )
        assert abs(step[2]) < 1e-5
        np.testing.assert_allclose(V_after, V_before, atol=1e-5)


def test_velocity_along_curve_on_a_circle():
    # x = ρ cos(Ωt), y = ρ sin(Ωt) at t = 0: v = ρΩ, w = Ω, constant.
    rho, rate = 1.5, 0.4
    v, w, v_dot, w_dot = velocity_along_curve(
        0.0, rho * rate, -rho * rate**2, 0.0, 0.0, -rho * rate**3
    )
    assert (v, w, v_dot, w_dot) == pytest.approx((rho * rate, rate, 0.0, 0.0))


def test_velocity_along_curve_on_an_accelerating_line():
    # x = t³ along (3, 4)/5 at t = 1: v = 3, v̇ = 6, no turning.
    v, w, v_dot, w_dot = velocity_along_curve(1.8, 2.4, 3.6, 4.8, 3.6, 4.8)
    assert (v, w, v_dot, w_dot) == pytest.approx((3.0, 0.0, 6.0, 0.0))


@pytest.mark.parametrize(
    "points, closed, message",
    [
        ([[1.0, 2.0]], False, "path must have at least 2 points"),
        ([[0, 0], [1, 0]], True, "path must have at least 3 points when closed"),
        ([[0, 0], [1, 1], [1, 1]], False, "points 1 and 2 are equal"),
        ([[0, 0], [1, 0], [1, 1], [0, 0]], True, "a closed loop closes itself"),
        ([[0, 0], [1]], False, r"path\[1\] must have 2 entries"),
        (3.0, False, "path must be a list of"),
        ([[0, 0], [1, 0], [0.05, 0]], False, "without cusps or hairpins"),
    ],
)
def test_bad_points_raise_an_error_naming_them(points, closed, message):
    with pytest.raises(ConfigError, match=message):
        SplineCurve(points, closed, name="path")


def test_the_module_is_plain_numpy():
    with open(spline.__file__, encoding="utf-8") as handle:
        tree = ast.parse(handle.read())
    imported = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            imported.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            imported.add(node.module)
    # Pure modules only: validation and the reference kernel (its evaluation)
    # import no Drake either.
    assert imported == {
        "math",
        "numpy",
        "drake_wmr.systems.kernels.reference",
        "drake_wmr.systems.validation",
    }
    assert os.path.basename(spline.__file__) == "spline.py"
