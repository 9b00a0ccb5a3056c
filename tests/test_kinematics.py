"""Kinematic law (eq. 15-16), its analytic derivative, and the KinematicLaw system."""

import math

import numpy as np
import pytest
from pydrake.common.yaml import yaml_load_typed

from drake_wmr.systems.kinematics import (
    KinematicGains,
    KinematicLaw,
    kinematic_law,
    kinematic_law_derivative,
    pose_error,
    pose_error_rate,
    wrap_angle,
)
from drake_wmr.systems.trajectories import (
    CircleTrajectory,
    FigureEightTrajectory,
    WaypointTrajectory,
)
from drake_wmr.systems.validation import ConfigError

GAINS = KinematicGains()
UNIT_GAINS = KinematicGains(k1=1.0, k2=1.0, k3=1.0)


@pytest.mark.parametrize(
    "q_r, q, expected",
    [
        # Robot heading along x: the error is the plain difference.
        ([3.0, 4.0, 0.5], [1.0, 1.0, 0.0], [2.0, 3.0, 0.5]),
        # Robot heading along y: ahead is +y, left is −x.
        ([3.0, 4.0, math.pi / 2], [1.0, 1.0, math.pi / 2], [3.0, -2.0, 0.0]),
        # One metre along world x seen from a robot at 30°.
        (
            [1.0, 0.0, 0.0],
            [0.0, 0.0, math.pi / 6],
            [math.sqrt(3) / 2, -0.5, -math.pi / 6],
        ),
    ],
)
def test_pose_error_hand_values(q_r, q, expected):
    np.testing.assert_allclose(pose_error(q_r, q), expected, atol=1e-15)


@pytest.mark.parametrize(
    "theta_r, theta, expected",
    [
        (0.4 + 2 * math.pi + 0.1, 0.4, 0.1),
        (0.3, 0.3 + 2 * math.pi + 0.1, -0.1),
        (math.pi, 0.0, math.pi),  # exactly π stays π ...
        (-math.pi, 0.0, math.pi),  # ... and −π maps to π, not −π
        (0.0, math.pi, math.pi),
        (3 * math.pi, 0.0, math.pi),
        (math.pi + 1e-9, 0.0, -math.pi + 1e-9),
        (5.0, -40.0, 45.0 - 14 * math.pi),
    ],
)
def test_heading_error_is_wrapped_to_minus_pi_exclusive_pi_inclusive(
    theta_r, theta, expected
):
    e3 = pose_error([0.0, 0.0, theta_r], [0.0, 0.0, theta])[2]
    assert isinstance(e3, float)
    assert e3 == pytest.approx(expected, abs=1e-9)
    assert -math.pi < e3 <= math.pi
    assert wrap_angle(theta_r - theta) == pytest.approx(expected, abs=1e-9)


@pytest.mark.parametrize(
    "e_q, V_r, gains, expected",
    [
        ([1.0, 0.5, 0.0], [2.0, 1.0], GAINS, [8.0 + 2.0, 1.0 + 6.3 * 2.0 * 0.5]),
        # e3 = π/2: v_r cos e3 vanishes, k3 v_r sin e3 = 4.2·1.5 (erratum 2: v_r).
        (
            [0.2, -0.1, math.pi / 2],
            [1.5, -0.3],
            GAINS,
            [1.6, -0.3 - 0.945 + 6.3],
        ),
        ([0.0, 0.0, math.pi], [1.0, 0.2], UNIT_GAINS, [-1.0, 0.2]),
    ],
)
def test_kinematic_law_hand_values(e_q, V_r, gains, expected):
    np.testing.assert_allclose(kinematic_law(e_q, V_r, gains), expected, atol=1e-12)


@pytest.mark.parametrize(
    "e_q, V_r, V_r_dot, V, gains, expected",
    [
        # Only along-track error, robot at rest: ė1 = v_r = 1, so v̇_d = k1.
        ([1.0, 0.0, 0.0], [1.0, 0.0], [0.0, 0.0], [0.0, 0.0], GAINS, [8.0, 0.0]),
        # ė = [2, 0, −1]: v̇_d = 8·2 + 0.5, ẇ_d = 0.2 + 6.3·0.5 − 4.2·1.
        ([0.0, 1.0, 0.0], [1.0, 0.0], [0.5, 0.2], [0.0, 1.0], GAINS, [16.5, -0.85]),
        # e3 = π/2, ė = [−1, 2, 1]: v̇_d = −1 − 2, ẇ_d = 1·2·2.
        (
            [0.0, 0.0, math.pi / 2],
            [2.0, 1.0],
            [0.0, 0.0],
            [1.0, 0.0],
            UNIT_GAINS,
            [-3.0, 4.0],
        ),
    ],
)
def test_kinematic_law_derivative_hand_values(e_q, V_r, V_r_dot, V, gains, expected):
    np.testing.assert_allclose(
        kinematic_law_derivative(e_q, V_r, V_r_dot, V, gains), expected, atol=1e-12
    )


def robot_on_a_spiral(t, start=(1.0, 1.0, math.pi / 6), a=0.5, b=0.3, w=0.7):
    """A unicycle with v = a + b t, constant w, from ``start``; pose in closed form.

    x = x0 + ∫ (a + b s) cos(θ0 + w s) ds, y likewise, integrated by parts.
    """
    x0, y0, theta0 = start
    theta = theta0 + w * t

    def position(time, angle):
        v = a + b * time
        return (
            v * math.sin(angle) / w + b * math.cos(angle) / w**2,
            -v * math.cos(angle) / w + b * math.sin(angle) / w**2,
        )

    px, py = position(t, theta)
    px0, py0 = position(0.0, theta0)
    return np.array([x0 + px - px0, y0 + py - py0, theta]), np.array([a + b * t, w])


REFERENCES = {
    "paper_circle": CircleTrajectory(),
    "figure_eight": FigureEightTrajectory(size=2.5, period=9.0, orientation=0.4),
    "waypoints": WaypointTrajectory(
        waypoints=[[0.0, 0.0], [2.0, 2.0], [4.0, 1.0], [5.0, 3.0]], speed=1.2
    ),
}


def V_d_along(reference, t, **robot):
    q_r, V_r, _ = reference.evaluate(t)
    q, _ = robot_on_a_spiral(t, **robot)
    return np.array(kinematic_law(pose_error(q_r, q), V_r, GAINS))


def test_spiral_robot_is_a_unicycle():
    # The test's own robot path must satisfy ẋ = v cos θ, ẏ = v sin θ.
    h = 1e-5
    for t in (0.0, 1.3, 4.0):
        q, V = robot_on_a_spiral(t)
        rate = (robot_on_a_spiral(t + h)[0] - robot_on_a_spiral(t - h)[0]) / (2 * h)
        np.testing.assert_allclose(
            rate, [V[0] * math.cos(q[2]), V[0] * math.sin(q[2]), V[1]], atol=1e-8
        )


@pytest.mark.parametrize("name", REFERENCES)
def test_V_d_dot_is_the_time_derivative_of_V_d(name):
    reference = REFERENCES[name]
    h = 1e-5
    for t in np.arange(0.05, 8.0, 0.39):
        q_r, V_r, V_r_dot = reference.evaluate(t)
        q, V = robot_on_a_spiral(t)
        analytic = kinematic_law_derivative(pose_error(q_r, q), V_r, V_r_dot, V, GAINS)
        numeric = (V_d_along(reference, t + h) - V_d_along(reference, t - h)) / (2 * h)
        np.testing.assert_allclose(analytic, numeric, rtol=1e-6, atol=1e-5)


def test_V_d_dot_across_the_heading_error_wrap():
    # A robot turning at 3 rad/s behind the paper circle (1 rad/s): θ_r − θ
    # falls through −π at t* and e3 jumps from −π to π; V_d does not.
    reference = CircleTrajectory()
    start = (0.5, -0.5, 0.0)
    t_star = (math.pi / 4 + math.pi) / 2.0
    robot = {"start": start, "a": 1.0, "b": 0.0, "w": 3.0}
    q_r, V_r, V_r_dot = reference.evaluate(t_star)
    q, V = robot_on_a_spiral(t_star, **robot)
    e_before = pose_error(
        reference.evaluate(t_star - 1e-6)[0],
        robot_on_a_spiral(t_star - 1e-6, **robot)[0],
    )
    e_after = pose_error(
        reference.evaluate(t_star + 1e-6)[0],
        robot_on_a_spiral(t_star + 1e-6, **robot)[0],
    )
    assert e_before[2] == pytest.approx(-math.pi, abs=1e-5)
    assert e_after[2] == pytest.approx(math.pi, abs=1e-5)
    h = 1e-5
    numeric = (
        V_d_along(reference, t_star + h, **robot)
        - V_d_along(reference, t_star - h, **robot)
    ) / (2 * h)
    analytic = kinematic_law_derivative(pose_error(q_r, q), V_r, V_r_dot, V, GAINS)
    np.testing.assert_allclose(analytic, numeric, rtol=1e-6, atol=1e-5)


def test_pose_error_rate_matches_a_finite_difference():
    reference = REFERENCES["figure_eight"]
    h = 1e-6
    t = 2.2
    q_r, V_r, _ = reference.evaluate(t)
    q, V = robot_on_a_spiral(t)

    def error(time):
        return np.array(
            pose_error(reference.evaluate(time)[0], robot_on_a_spiral(time)[0])
        )

    numeric = (error(t + h) - error(t - h)) / (2 * h)
    np.testing.assert_allclose(
        pose_error_rate(pose_error(q_r, q), V_r, V), numeric, atol=1e-7
    )


def test_kinematic_law_alone_converges_on_the_paper_scenario():
    # With perfect velocity tracking (V = V_d) the unicycle settles onto the
    # circle from the paper's start q(0) = [1, 1, π/6] (Kanayama's result).
    reference = CircleTrajectory()
    q = np.array([1.0, 1.0, math.pi / 6])
    dt = 2e-2

    def rate(t, q):
        q_r, V_r, _ = reference.evaluate(t)
        v, w = kinematic_law(pose_error(q_r, q), V_r, GAINS)
        return np.array([v * math.cos(q[2]), v * math.sin(q[2]), w])

    for k in range(400):  # RK4 over 8 s
        t = k * dt
        k1 = rate(t, q)
        k2 = rate(t + dt / 2, q + dt / 2 * k1)
        k3 = rate(t + dt / 2, q + dt / 2 * k2)
        k4 = rate(t + dt, q + dt * k3)
        q = q + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    initial = np.linalg.norm(
        pose_error(reference.evaluate(0.0)[0], [1, 1, math.pi / 6])
    )
    final = np.linalg.norm(pose_error(reference.evaluate(8.0)[0], q))
    assert initial > 1.0
    assert final < 1e-5


def fix_inputs(system, context, q_r, V_r, V_r_dot, q, V):
    system.get_q_r_input_port().FixValue(context, q_r)
    system.get_V_r_input_port().FixValue(context, V_r)
    system.get_V_r_dot_input_port().FixValue(context, V_r_dot)
    system.get_q_input_port().FixValue(context, q)
    system.get_V_input_port().FixValue(context, V)


def test_kinematic_law_system_ports():
    system = KinematicLaw()
    inputs = [system.get_input_port(i) for i in range(system.num_input_ports())]
    outputs = [system.get_output_port(i) for i in range(system.num_output_ports())]
    assert [(p.get_name(), p.size()) for p in inputs] == [
        ("q_r", 3),
        ("V_r", 2),
        ("V_r_dot", 2),
        ("q", 3),
        ("V", 2),
    ]
    assert [(p.get_name(), p.size()) for p in outputs] == [
        ("V_d", 2),
        ("V_d_dot", 2),
        ("pose_error", 3),
    ]
    context = system.CreateDefaultContext()
    assert context.num_discrete_state_groups() == 0
    assert context.num_continuous_states() == 0
    assert system.gains == GAINS


def test_kinematic_law_system_hand_values():
    system = KinematicLaw()
    context = system.CreateDefaultContext()
    fix_inputs(
        system, context, [3.0, 4.0, 0.5], [2.0, 1.0], [0.0, 0.0], [1, 1, 0], [0, 0]
    )
    np.testing.assert_allclose(
        system.get_pose_error_output_port().Eval(context), [2.0, 3.0, 0.5]
    )
    np.testing.assert_allclose(
        system.get_V_d_output_port().Eval(context),
        [
            8.0 * 2.0 + 2.0 * math.cos(0.5),
            1.0 + 6.3 * 2.0 * 3.0 + 4.2 * 2.0 * math.sin(0.5),
        ],
    )
    # Hand case C of the derivative, through the system with unit gains.
    system = KinematicLaw(UNIT_GAINS)
    context = system.CreateDefaultContext()
    fix_inputs(
        system, context, [0, 0, math.pi / 2], [2.0, 1.0], [0.0, 0.0], [0, 0, 0], [1, 0]
    )
    np.testing.assert_allclose(
        system.get_V_d_dot_output_port().Eval(context), [-3.0, 4.0], atol=1e-12
    )


def test_kinematic_law_system_declares_its_feedthrough():
    system = KinematicLaw()
    index = {name: i for i, name in enumerate(["q_r", "V_r", "V_r_dot", "q", "V"])}
    V_d, V_d_dot, error = 0, 1, 2
    assert system.HasDirectFeedthrough(index["q"], V_d)
    assert system.HasDirectFeedthrough(index["V_r"], V_d)
    assert not system.HasDirectFeedthrough(index["V"], V_d)
    assert not system.HasDirectFeedthrough(index["V_r_dot"], V_d)
    assert system.HasDirectFeedthrough(index["V"], V_d_dot)
    assert system.HasDirectFeedthrough(index["V_r_dot"], V_d_dot)
    assert system.HasDirectFeedthrough(index["q_r"], error)
    assert not system.HasDirectFeedthrough(index["V_r"], error)
    assert not system.HasDirectFeedthrough(index["V"], error)


def test_gains_defaults_and_yaml():
    assert (GAINS.k1, GAINS.k2, GAINS.k3) == (8.0, 6.3, 4.2)
    loaded = yaml_load_typed(schema=KinematicGains, data="k2: 3.5\n")
    assert loaded == KinematicGains(k1=8.0, k2=3.5, k3=4.2)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"k1": -1.0}, "k1 must be positive, got k1=-1.0"),
        ({"k2": 0.0}, "k2 must be positive, got k2=0.0"),
        ({"k3": math.inf}, "k3 must be a finite number"),
    ],
)
def test_bad_gains_raise_a_clear_error(kwargs, message):
    with pytest.raises(ConfigError, match=message):
        KinematicGains(**kwargs)


def test_system_rejects_bad_gains_loaded_from_yaml():
    loaded = yaml_load_typed(schema=KinematicGains, data="k3: -4.2\n")
    with pytest.raises(ConfigError, match="k3 must be positive"):
        KinematicLaw(loaded)
