"""Reference trajectories: analytic V_r and V̇_r, shapes as typed configs, the system."""

import copy
import dataclasses
import inspect
import math
import pickle
import re
import typing
from dataclasses import field

import numpy as np
import pytest
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed

from drake_wmr.systems import disturbances, spline, trajectories
from drake_wmr.systems.kernels.reference import PythonReference
from drake_wmr.systems.trajectories import (
    TRAJECTORY_TYPES,
    CircleTrajectory,
    FigureEightTrajectory,
    LineTrajectory,
    ReferenceTrajectory,
    Trajectory,
    TrajectoryShape,
    WaypointTrajectory,
)
from drake_wmr.systems.validation import ConfigError, validate_tree

SQRT2 = math.sqrt(2.0)

SHAPES = {
    "paper_circle": CircleTrajectory(),
    "clockwise_circle": CircleTrajectory(v=0.8, w=-0.4, start=[1.0, -2.0, 3.0]),
    "figure_eight": FigureEightTrajectory(
        center=[1.0, -1.0], size=3.0, period=15.0, orientation=2.5
    ),
    "line": LineTrajectory(start=[1.0, 2.0, -2.0], speed=1.5),
    "line_ramp": LineTrajectory(start=[0.0, 0.0, 0.3], speed=1.2, acceleration=0.4),
    "open_waypoints": WaypointTrajectory(
        waypoints=[[0.0, 0.0], [2.0, 1.0], [3.0, 3.0], [1.0, 4.0], [-1.0, 3.5]],
        speed=0.8,
    ),
    "closed_waypoints": WaypointTrajectory(
        waypoints=[[0.0, 0.0], [3.0, 0.0], [4.0, 2.0], [1.0, 3.0], [-1.0, 1.5]],
        speed=1.3,
        closed=True,
    ),
}

# Sample times spanning several laps, negative times and the ends of the
# open curves and ramps (but not within a step h of a kink of V_r or V̇_r).
TIMES = np.arange(-1.3, 40.0, 0.2371)
H = 1e-5


def sample(shape, t):
    q, V, V_dot = shape.evaluate(t)
    return np.array(q), np.array(V), np.array(V_dot)


@pytest.mark.parametrize("name", SHAPES)
def test_velocity_is_the_derivative_of_the_pose(name):
    # Unicycle consistency: d/dt q_r = [v_r cos θ_r, v_r sin θ_r, w_r].
    shape = SHAPES[name]
    for t in TIMES:
        q, V, _ = sample(shape, t)
        q_plus, _, _ = sample(shape, t + H)
        q_minus, _, _ = sample(shape, t - H)
        rate = (q_plus - q_minus) / (2 * H)
        expected = [V[0] * math.cos(q[2]), V[0] * math.sin(q[2]), V[1]]
        np.testing.assert_allclose(rate, expected, atol=1e-8, err_msg=f"t={t}")


@pytest.mark.parametrize("name", SHAPES)
def test_acceleration_is_the_derivative_of_the_velocity(name):
    shape = SHAPES[name]
    for t in TIMES:
        _, _, V_dot = sample(shape, t)
        _, V_plus, _ = sample(shape, t + H)
        _, V_minus, _ = sample(shape, t - H)
        rate = (V_plus - V_minus) / (2 * H)
        np.testing.assert_allclose(rate, V_dot, atol=1e-7, err_msg=f"t={t}")


@pytest.mark.parametrize("name", SHAPES)
def test_heading_is_continuous_and_speed_positive(name):
    shape = SHAPES[name]
    times = np.arange(0.0, 40.0, 0.01)
    theta = np.array([shape.evaluate(t)[0][2] for t in times])
    speed = np.array([shape.evaluate(t)[1][0] for t in times])
    # No 2π jumps: the heading moves by at most |w_r| dt between samples.
    assert np.max(np.abs(np.diff(theta))) < 0.05
    assert np.all(speed >= 0.0)


def test_paper_circle_hand_values():
    circle = CircleTrajectory()
    assert circle.radius == pytest.approx(2.0)
    assert circle.center == pytest.approx((-SQRT2, SQRT2))
    q, V, V_dot = circle.evaluate(0.0)
    assert q == pytest.approx((0.0, 0.0, math.pi / 4))
    assert V == (2.0, 1.0) and V_dot == (0.0, 0.0)
    # Half a lap (w = 1 rad/s): the diametrically opposite point, heading + π.
    q, _, _ = circle.evaluate(math.pi)
    assert q == pytest.approx((-2 * SQRT2, 2 * SQRT2, math.pi / 4 + math.pi))
    # A quarter lap: centre + radius·(cos, sin)(θ − π/2) with θ = 3π/4.
    q, _, _ = circle.evaluate(math.pi / 2)
    assert q == pytest.approx((-SQRT2 + SQRT2, SQRT2 + SQRT2, 3 * math.pi / 4))


@pytest.mark.parametrize("name", ["paper_circle", "clockwise_circle"])
def test_circle_radius_is_v_over_w(name):
    circle = SHAPES[name]
    x0, y0, theta0 = circle.start
    radius = circle.v / abs(circle.w)
    # Centre to the left of the start heading for w > 0, to the right for w < 0.
    side = math.copysign(1.0, circle.w)
    cx = x0 - side * radius * math.sin(theta0)
    cy = y0 + side * radius * math.cos(theta0)
    lap = 2 * math.pi / abs(circle.w)
    for t in np.linspace(0.0, 2.5 * lap, 57):
        (x, y, theta), _, _ = circle.evaluate(t)
        assert math.hypot(x - cx, y - cy) == pytest.approx(radius, rel=1e-12)
        # Continuous heading, past ±π: θ0 + w t exactly, not wrapped.
        assert theta == pytest.approx(theta0 + circle.w * t, rel=1e-12, abs=1e-12)


def test_figure_eight_hand_values():
    a, period = 2.0, 8.0
    shape = FigureEightTrajectory(center=[1.0, 2.0], size=a, period=period)
    rate = 2 * math.pi / period
    q, V, _ = shape.evaluate(0.0)
    # Centre crossing: local velocity a·rate·(1, 1), no curvature there.
    assert q == pytest.approx((1.0, 2.0, math.pi / 4))
    assert V[0] == pytest.approx(a * rate * SQRT2)
    assert V[1] == pytest.approx(0.0, abs=1e-12)
    # Tip of the first lobe: (a, 0) moving in −y at a·rate; curvature of
    # x = a sin φ, y = (a/2) sin 2φ there is |ẍ|/ẏ² = 1/a, clockwise.
    q, V, _ = shape.evaluate(period / 4)
    assert q == pytest.approx((1.0 + a, 2.0, -math.pi / 2))
    assert V == pytest.approx((a * rate, -rate))
    # Half a period: back at the centre, heading up-left (3π/4, unwrapped to
    # −5π/4 after the clockwise lobe).
    q, _, _ = shape.evaluate(period / 2)
    assert q == pytest.approx((1.0, 2.0, -5 * math.pi / 4))
    # A full period later everything repeats, heading included.
    np.testing.assert_allclose(
        np.concatenate(sample(shape, 0.3 + period)),
        np.concatenate(sample(shape, 0.3)),
        atol=1e-9,
    )


def test_figure_eight_orientation_rotates_the_curve():
    base = FigureEightTrajectory()
    turned = FigureEightTrajectory(orientation=math.pi / 2)
    for t in (0.7, 3.1, 8.9):
        (x, y, theta), V, V_dot = base.evaluate(t)
        (xt, yt, thetat), Vt, V_dott = turned.evaluate(t)
        assert (xt, yt) == pytest.approx((-y, x))
        assert thetat == pytest.approx(theta + math.pi / 2)
        assert Vt == pytest.approx(V) and V_dott == pytest.approx(V_dot)


def test_line_hand_values():
    line = LineTrajectory(start=[1.0, 2.0, math.pi / 6], speed=1.5)
    q, V, V_dot = line.evaluate(2.0)
    assert q == pytest.approx((1.0 + 3.0 * math.sqrt(3) / 2, 2.0 + 1.5, math.pi / 6))
    assert V == (1.5, 0.0) and V_dot == (0.0, 0.0)


def test_line_ramp_hand_values():
    line = LineTrajectory(start=[0.0, 0.0, 0.0], speed=2.0, acceleration=0.5)
    assert line.evaluate(-1.0) == ((0.0, 0.0, 0.0), (0.0, 0.0), (0.0, 0.0))
    # During the ramp (4 s long): s = a t²/2, v = a t.
    q, V, V_dot = line.evaluate(2.0)
    assert q == pytest.approx((1.0, 0.0, 0.0))
    assert V == pytest.approx((1.0, 0.0)) and V_dot == (0.5, 0.0)
    # After: 4 m covered during the ramp, then 2 m/s.
    q, V, V_dot = line.evaluate(6.0)
    assert q == pytest.approx((8.0, 0.0, 0.0))
    assert V == (2.0, 0.0) and V_dot == (0.0, 0.0)


@pytest.mark.parametrize("name", ["open_waypoints", "closed_waypoints"])
def test_waypoints_are_passed_at_constant_speed(name):
    shape = SHAPES[name]
    times = shape.waypoint_times
    assert len(times) == len(shape.waypoints)
    assert times[0] == 0.0 and np.all(np.diff(times) > 0)
    for t, point in zip(times, shape.waypoints, strict=True):
        (x, y, _), _, _ = shape.evaluate(t)
        assert (x, y) == pytest.approx(tuple(point), abs=1e-9)
    speeds = [shape.evaluate(t)[1][0] for t in np.linspace(0, shape.duration, 777)]
    np.testing.assert_allclose(speeds, shape.speed, rtol=1e-3)
    # Arc length covered = speed × time, measured on a fine polyline.
    xy = np.array([shape.evaluate(t)[0][:2] for t in np.linspace(0, 5.0, 5001)])
    length = np.sum(np.hypot(*np.diff(xy, axis=0).T))
    assert length == pytest.approx(5.0 * shape.speed, rel=1e-4)


def test_open_waypoints_continue_straight_past_the_ends():
    shape = SHAPES["open_waypoints"]
    end = shape.duration
    (x1, y1, theta1), V1, _ = shape.evaluate(end)
    (x2, y2, theta2), V2, V_dot2 = shape.evaluate(end + 2.0)
    assert (x1, y1) == pytest.approx((-1.0, 3.5), abs=1e-9)
    assert theta2 == theta1
    assert (x2, y2) == pytest.approx(
        (x1 + 2.0 * 0.8 * math.cos(theta1), y1 + 2.0 * 0.8 * math.sin(theta1))
    )
    # Natural spline: zero curvature at the end, so V_r is continuous there.
    assert V1 == pytest.approx((0.8, 0.0), abs=1e-6)
    assert V2 == (0.8, 0.0) and V_dot2 == (0.0, 0.0)
    (x0, y0, _), V0, _ = shape.evaluate(-1.0)
    assert math.hypot(x0, y0) == pytest.approx(0.8)


def test_closed_waypoints_repeat_with_heading_plus_two_pi():
    shape = SHAPES["closed_waypoints"]  # a counter-clockwise loop
    lap = shape.duration
    for t in (0.0, 1.7, 4.2):
        q, V, V_dot = sample(shape, t)
        q_next, V_next, V_dot_next = sample(shape, t + lap)
        np.testing.assert_allclose(q_next, q + [0.0, 0.0, 2 * math.pi], atol=1e-9)
        np.testing.assert_allclose(V_next, V, atol=1e-9)
        np.testing.assert_allclose(V_dot_next, V_dot, atol=1e-7)
    clockwise = WaypointTrajectory(waypoints=shape.waypoints[::-1], closed=True)
    theta0 = clockwise.evaluate(0.0)[0][2]
    theta1 = clockwise.evaluate(clockwise.duration)[0][2]
    assert theta1 - theta0 == pytest.approx(-2 * math.pi)


def test_two_waypoints_make_a_straight_segment():
    shape = WaypointTrajectory(waypoints=[[1.0, 1.0], [4.0, 5.0]], speed=2.0)
    assert shape.duration == pytest.approx(2.5)
    q, V, V_dot = shape.evaluate(1.0)
    assert q == pytest.approx((1.0 + 1.2, 1.0 + 1.6, math.atan2(4.0, 3.0)))
    assert V == pytest.approx((2.0, 0.0)) and V_dot == pytest.approx((0.0, 0.0))


def test_assigning_a_waypoint_field_rebuilds_the_curve():
    shape = WaypointTrajectory(waypoints=[[0.0, 0.0], [2.0, 0.0]], speed=1.0)
    shape.waypoints = [[0.0, 0.0], [0.0, 2.0]]
    assert shape.evaluate(1.0)[0] == pytest.approx((0.0, 1.0, math.pi / 2))
    shape.speed = 0.5
    assert shape.evaluate(1.0)[0] == pytest.approx((0.0, 0.5, math.pi / 2))
    shape.waypoints = [[0.0, 0.0]]
    with pytest.raises(ConfigError, match="at least 2 points"):
        shape.evaluate(1.0)


def test_changing_the_waypoint_list_in_place_rebuilds_the_curve():
    shape = WaypointTrajectory(waypoints=[[0.0, 0.0], [2.0, 0.0]], speed=1.0)
    shape.waypoints[1] = [0.0, 2.0]
    assert shape.evaluate(1.0)[0] == pytest.approx((0.0, 1.0, math.pi / 2))
    shape.waypoints.append([0.0, 2.0])
    with pytest.raises(ConfigError, match="points 1 and 2 are equal"):
        shape.evaluate(1.0)


def test_assigning_a_field_rebuilds_the_kernel():
    shape = CircleTrajectory()
    before = shape.kernel()
    assert shape.kernel() is before  # built once while the fields stay
    shape.w = -1.0  # a clockwise circle, also radius 2, from the same pose
    (x, y, theta), V, _ = shape.evaluate(math.pi / 2)
    # Centre (√2, −√2); a quarter turn clockwise from the origin: (2√2, 0).
    assert (x, y, theta) == pytest.approx((2 * SQRT2, 0.0, -math.pi / 4))
    assert V == (2.0, -1.0) and shape.kernel() is not before
    shape.start[2] = 0.0  # edited in place
    assert shape.evaluate(0.0)[0] == (0.0, 0.0, 0.0)
    shape.w = 0.0
    with pytest.raises(ConfigError, match="w must be non-zero"):
        shape.evaluate(1.0)


@pytest.mark.parametrize("name", sorted(SHAPES))
def test_a_shape_copies_and_pickles_without_its_kernel(name):
    shape = SHAPES[name]
    expected = [shape.evaluate(t) for t in TIMES]
    for other in (copy.deepcopy(shape), pickle.loads(pickle.dumps(shape))):
        assert other == shape and "_kernel" not in vars(other)
        assert [other.evaluate(t) for t in TIMES] == expected


def test_reference_trajectory_ports_and_values():
    system = ReferenceTrajectory(CircleTrajectory())
    assert system.num_input_ports() == 0
    names = [system.get_output_port(i).get_name() for i in range(3)]
    assert names == ["q_r", "V_r", "V_r_dot"]
    assert system.get_q_r_output_port().size() == 3
    assert system.get_V_r_output_port().size() == 2
    assert system.get_V_r_dot_output_port().size() == 2
    context = system.CreateDefaultContext()
    context.SetTime(math.pi)
    np.testing.assert_allclose(
        system.get_q_r_output_port().Eval(context),
        [-2 * SQRT2, 2 * SQRT2, 5 * math.pi / 4],
    )
    V_r_dot = system.get_V_r_dot_output_port().Eval(context)
    np.testing.assert_array_equal(system.get_V_r_output_port().Eval(context), [2, 1])
    np.testing.assert_array_equal(V_r_dot, [0, 0])
    context.SetTime(math.pi / 2)
    np.testing.assert_allclose(
        system.get_q_r_output_port().Eval(context),
        [0.0, 2 * SQRT2, 3 * math.pi / 4],
        atol=1e-12,
    )


def test_reference_trajectory_keeps_its_own_copy_of_the_shape():
    shape = WaypointTrajectory(waypoints=[[0.0, 0.0], [2.0, 0.0]], speed=1.0)
    system = ReferenceTrajectory(shape)
    shape.waypoints = [[0.0, 0.0], [0.0, 2.0]]
    context = system.CreateDefaultContext()
    context.SetTime(1.0)
    np.testing.assert_allclose(system.get_q_r_output_port().Eval(context), [1, 0, 0])


def test_reference_trajectory_accepts_a_user_shape():
    class Parked:
        def evaluate(self, t):
            return (3.0, 4.0, 0.5), (0.0, 0.0), (0.0, 0.0)

    assert isinstance(Parked(), TrajectoryShape)
    system = ReferenceTrajectory(Parked())
    assert isinstance(system.kernel, PythonReference)
    context = system.CreateDefaultContext()
    np.testing.assert_array_equal(
        system.get_q_r_output_port().Eval(context), [3.0, 4.0, 0.5]
    )
    with pytest.raises(TypeError, match="evaluate"):
        ReferenceTrajectory(object())


@dataclasses.dataclass
class Holder:
    """A scenario's trajectory field, as the scenario layer declares it."""

    trajectory: Trajectory = field(default_factory=CircleTrajectory)


def test_trajectory_union_is_the_types_with_the_circle_first():
    assert typing.get_origin(Trajectory) is typing.Union
    assert typing.get_args(Trajectory) == TRAJECTORY_TYPES
    assert TRAJECTORY_TYPES[0] is CircleTrajectory
    assert Holder().trajectory == CircleTrajectory()


@pytest.mark.parametrize(
    "text, expected",
    [
        ("trajectory: !CircleTrajectory {v: 1.5}", CircleTrajectory(v=1.5)),
        ("trajectory: {w: -0.5}", CircleTrajectory(w=-0.5)),
        ("trajectory: !FigureEightTrajectory {size: 3}", FigureEightTrajectory(size=3)),
        (
            "trajectory: !LineTrajectory {start: [1, 2, 0.5], acceleration: 0.2}",
            LineTrajectory(start=[1.0, 2.0, 0.5], acceleration=0.2),
        ),
        (
            "trajectory: !WaypointTrajectory {waypoints: [[0, 0], [1, 1], [2, 0]]}",
            WaypointTrajectory(waypoints=[[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]]),
        ),
    ],
)
def test_each_shape_loads_from_yaml_by_its_tag(text, expected):
    loaded = validate_tree(yaml_load_typed(schema=Holder, data=text), "holder")
    assert type(loaded.trajectory) is type(expected)
    assert loaded.trajectory == expected


def test_an_unknown_tag_is_an_error():
    with pytest.raises(RuntimeError, match="'SpiralTrajectory' did not match"):
        yaml_load_typed(schema=Holder, data="trajectory: !SpiralTrajectory {}")
    with pytest.raises(RuntimeError, match="size"):
        yaml_load_typed(schema=Holder, data="trajectory: !LineTrajectory {size: 3}")


@pytest.mark.parametrize("name", SHAPES)
def test_yaml_round_trip_gives_an_equal_shape(name):
    holder = Holder(trajectory=SHAPES[name])
    text = yaml_dump_typed(holder)
    loaded = validate_tree(yaml_load_typed(schema=Holder, data=text), "holder")
    assert type(loaded.trajectory) is type(holder.trajectory)
    assert loaded == holder
    for t in (0.0, 1.3, 7.7):
        np.testing.assert_allclose(
            np.concatenate(sample(loaded.trajectory, t)),
            np.concatenate(sample(holder.trajectory, t)),
            atol=1e-12,
        )


def test_waypoints_loaded_from_yaml_build_the_loaded_spline():
    # yaml_load_typed sets the fields after __init__: the spline must be the
    # one of the loaded points, not of the defaults __post_init__ saw.
    holder = yaml_load_typed(
        schema=Holder,
        data="""
trajectory: !WaypointTrajectory
  waypoints: [[0, 0], [1, 0], [1, 1]]
  speed: 0.5
""",
    )
    shape = holder.trajectory
    assert shape.waypoints == [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]
    (x, y, _), V, _ = shape.evaluate(shape.waypoint_times[2])
    assert (x, y) == pytest.approx((1.0, 1.0))
    assert V[0] == pytest.approx(0.5, rel=1e-3)


@pytest.mark.parametrize("name", SHAPES)
def test_each_shape_makes_its_own_system(name):
    shape = SHAPES[name]
    system = shape.make_system()
    assert isinstance(system, ReferenceTrajectory)
    assert system.shape == shape and system.shape is not shape
    context = system.CreateDefaultContext()
    context.SetTime(2.1)
    q_r, V_r, V_r_dot = shape.evaluate(2.1)
    np.testing.assert_array_equal(system.get_q_r_output_port().Eval(context), q_r)
    np.testing.assert_array_equal(system.get_V_r_output_port().Eval(context), V_r)
    np.testing.assert_array_equal(
        system.get_V_r_dot_output_port().Eval(context), V_r_dot
    )


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda: CircleTrajectory(v=0.0), "v must be positive, got v=0.0"),
        (lambda: CircleTrajectory(w=0.0), "w must be non-zero"),
        (lambda: CircleTrajectory(start=[0.0, 0.0]), "start must have 3 entries"),
        (lambda: FigureEightTrajectory(size=-1.0), "size must be positive"),
        (lambda: FigureEightTrajectory(period=0.0), "period must be positive"),
        (lambda: LineTrajectory(speed=0.0), "speed must be positive, got speed=0.0"),
        (lambda: LineTrajectory(acceleration=-1.0), "acceleration must be non-neg"),
        (
            lambda: WaypointTrajectory(waypoints=[[1.0, 2.0]]),
            "waypoints must have at least 2 points",
        ),
        (
            lambda: WaypointTrajectory(waypoints=[[0, 0], [1, 0]], closed=True),
            "waypoints must have at least 3 points when closed",
        ),
        (
            lambda: WaypointTrajectory(waypoints=[[0, 0], [1, 1], [1, 1]]),
            "points 1 and 2 are equal",
        ),
        (
            lambda: WaypointTrajectory(
                waypoints=[[0, 0], [1, 0], [1, 1], [0, 0]], closed=True
            ),
            "a closed loop closes itself",
        ),
        (lambda: WaypointTrajectory(waypoints=[[0, 0], [1]]), r"waypoints\[1\] must"),
        (lambda: WaypointTrajectory(speed=0.0), "speed must be positive"),
    ],
)
def test_bad_configuration_raises_a_clear_error(make, message):
    with pytest.raises(ConfigError, match=message):
        make()


def test_bad_values_loaded_from_yaml_are_caught_with_their_path():
    holder = yaml_load_typed(
        schema=Holder, data="trajectory: !WaypointTrajectory {waypoints: [[0, 0]]}"
    )
    with pytest.raises(ConfigError, match="scenario.trajectory.waypoints must have"):
        validate_tree(holder, "scenario")
    holder = yaml_load_typed(schema=Holder, data="trajectory: {v: -2}\n")
    with pytest.raises(ConfigError, match="scenario.trajectory.v must be positive"):
        validate_tree(holder, "scenario")
    # A shape loaded with bad values also refuses to become a system.
    circle = yaml_load_typed(schema=CircleTrajectory, data="w: 0\n")
    with pytest.raises(ConfigError, match="w must be non-zero"):
        circle.make_system()
    with pytest.raises(ConfigError, match="w must be non-zero"):
        ReferenceTrajectory(circle)


def documented_arguments(obj) -> list[str]:
    """Names in the ``Args:`` section of a Google-style docstring."""
    doc = inspect.getdoc(obj) or ""
    match = re.search(r"^Args:\n((?:(?: {4}.*)?\n?)*)", doc, re.MULTILINE)
    if match is None:
        return []
    return re.findall(r"^ {4}(\w+):", match.group(1), re.MULTILINE)


def public_callables(module):
    """(name, callable, parameter names) of the module's own public API."""
    for name, obj in vars(module).items():
        if name.startswith("_") or getattr(obj, "__module__", None) != module.__name__:
            continue
        if inspect.isclass(obj):
            if dataclasses.is_dataclass(obj):
                yield name, obj, [f.name for f in dataclasses.fields(obj)]
            elif "__init__" in vars(obj) and not getattr(obj, "_is_protocol", False):
                init = obj.__init__
                yield name, obj, list(inspect.signature(init).parameters)[1:]
            for method_name, method in vars(obj).items():
                if method_name.startswith("_") or not inspect.isfunction(method):
                    continue
                parameters = list(inspect.signature(method).parameters)[1:]
                yield f"{name}.{method_name}", method, parameters
        elif inspect.isfunction(obj):
            yield name, obj, list(inspect.signature(obj).parameters)


@pytest.mark.parametrize("module", [trajectories, spline, disturbances])
def test_public_arguments_are_documented(module):
    # Every parameter of a public class, function or method, in order, under
    # Args: (a class documents its constructor there).
    for name, obj, parameters in public_callables(module):
        assert documented_arguments(obj) == parameters, name
