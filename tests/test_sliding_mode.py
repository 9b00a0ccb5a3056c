"""Tests of drake_wmr.systems.sliding_mode: laws, LeafSystems, finite time."""

import math

import numpy as np
import pytest
from pydrake.common.yaml import yaml_load_typed
from pydrake.systems.analysis import ResetIntegratorFromFlags, Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import (
    ConstantVectorSource,
    LinearSystem,
    LogVectorOutput,
)

from drake_wmr.systems.sliding_mode import (
    SlidingModeController,
    SmcGains,
    TerminalSlidingModeController,
    TsmcGains,
    linear_surface,
    nominal_dynamics,
    nonsingular_equivalent_control,
    nonsingular_surface,
    nonsingular_term,
    odd_power,
    sign_switching,
    sliding_mode_control,
    smoothed_switching,
    terminal_convergence_time,
    terminal_equivalent_control,
    terminal_singular_term,
    terminal_sliding_mode_control,
    terminal_surface,
)
from drake_wmr.systems.validation import ConfigError, validate_tree

M0_PAPER = np.diag([10.0, 5.0])  # m = 10 kg, I = 5 kg m^2
M0_COUPLED = np.array([[10.0, 1.5], [1.5, 5.0]])
RHO0 = (50.0, 50.0)


# ---------------------------------------------------------------------------
# Pure laws against hand-computed values
# ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    "x, alpha, beta, expected",
    [
        (32.0, 3, 5, 8.0),
        (-32.0, 3, 5, -8.0),
        (0.0, 3, 5, 0.0),
        (1.0, 3, 5, 1.0),
        (-1.0, 3, 5, -1.0),
        (243.0, 1, 5, 3.0),
        (-27.0, 1, 3, -3.0),
        (-8.0, 5, 3, -32.0),
    ],
)
def test_odd_power_hand_values(x, alpha, beta, expected):
    assert odd_power(x, alpha, beta) == pytest.approx(expected, rel=1e-12, abs=0)


def test_odd_power_is_odd_and_inverted_by_reciprocal_power():
    for x in (-7.5, -1.0, -0.3, -1e-6, 1e-6, 0.3, 1.0, 7.5):
        y = odd_power(x, 3, 5)
        assert odd_power(-x, 3, 5) == -y
        assert odd_power(y, 5, 3) == pytest.approx(x, rel=1e-12)
        assert math.copysign(1.0, y) == math.copysign(1.0, x)


def test_linear_surface_hand_values():
    s = linear_surface([1.0, -2.0], [0.5, 0.5], [5.0, 5.0])
    np.testing.assert_allclose(s, [5.5, -9.5])


def test_terminal_surface_hand_values():
    # s = ė + l e^(3/5): 1 + 5 * 8 = 41 and 2 + 5 * (-8) = -38.
    s = terminal_surface([32.0, -32.0], [1.0, 2.0], [5.0, 5.0], 3, 5)
    np.testing.assert_allclose(s, [41.0, -38.0])


@pytest.mark.parametrize(
    "e, e_dot, epsilon, limit, expected",
    [
        # (3/5) 5 32^(-2/5) 2 = 3 * (1/4) * 2
        (32.0, 2.0, 1e-3, None, 1.5),
        # even power: the sign of e does not matter
        (-32.0, 2.0, 1e-3, None, 1.5),
        # |e| floored at eps = 2^-5: 3 * (2^-5)^(-2/5) = 3 * 4 = 12
        (0.0, 1.0, 2.0**-5, None, 12.0),
        (0.01, 1.0, 2.0**-5, None, 12.0),
        (-0.01, -1.0, 2.0**-5, None, -12.0),
        # and capped per channel
        (0.0, 1.0, 2.0**-5, 10.0, 10.0),
        (0.0, -1.0, 2.0**-5, 10.0, -10.0),
        (32.0, 2.0, 1e-3, 10.0, 1.5),
    ],
)
def test_singular_term_bounded_hand_values(e, e_dot, epsilon, limit, expected):
    # The same case in both channels, and each channel on its own.
    term = terminal_singular_term(
        (e, e), (e_dot, e_dot), (5.0, 5.0), 3, 5, epsilon, limit
    )
    assert term == pytest.approx((expected, expected), rel=1e-12)
    term = terminal_singular_term(
        (e, 0.0), (e_dot, 0.0), (5.0, 1.0), 3, 5, epsilon, limit
    )
    assert term == pytest.approx((expected, 0.0), rel=1e-12)


@pytest.mark.parametrize(
    "C0, expected",
    [
        (None, [1652.5, -757.5]),
        # + C0 V = [[0, 1], [2, 0]] [3, 4] = [4, 6]
        (np.array([[0.0, 1.0], [2.0, 0.0]]), [1656.5, -751.5]),
    ],
)
def test_terminal_equivalent_control_hand_values(C0, expected):
    # s = [41, -38], singular term [0.75, 1.5],
    # acceleration = V̇_d + 4 s + term = [165.25, -151.5], times diag(10, 5).
    e, e_dot = [32.0, -32.0], [1.0, 2.0]
    s = terminal_surface(e, e_dot, [5.0, 5.0], 3, 5)
    np.testing.assert_allclose(s, [41.0, -38.0], rtol=1e-12)
    tau0 = terminal_equivalent_control(
        s=s,
        e=e,
        e_dot=e_dot,
        V_d_dot=[0.5, -1.0],
        V=[3.0, 4.0],
        model=nominal_dynamics(M0_PAPER, C0),
        gains=TsmcGains(),  # l = 5, K_p = 4, alpha = 3, beta = 5
    )
    np.testing.assert_allclose(tau0, expected, rtol=1e-12)


def test_terminal_sliding_mode_control_hand_values():
    # The case above with the sign switching term: + 60 sgn([41, -38]).
    s, tau = terminal_sliding_mode_control(
        [32.0, -32.0],
        [1.0, 2.0],
        [0.5, -1.0],
        [3.0, 4.0],
        nominal_dynamics(M0_PAPER),
        TsmcGains(),
    )
    np.testing.assert_allclose(s, [41.0, -38.0], rtol=1e-12)
    np.testing.assert_allclose(tau, [1712.5, -817.5], rtol=1e-12)


def test_sign_switching_hand_values():
    np.testing.assert_array_equal(
        sign_switching([2.0, -0.1], [60.0, 50.0]), [60.0, -50.0]
    )
    np.testing.assert_array_equal(sign_switching([0.0, 3.0], [60.0, 50.0]), [0, 50])


def test_smoothed_switching_hand_value_above_eta_diagonal():
    # u = M0^-T s = [0.1, 0.2], |u|^2 = 0.05 (|u| > eta), |s| = sqrt(2),
    # |M0^-1| = 0.2: tau_s = 50 u sqrt(2) 0.2 / 0.05 = [20 sqrt 2, 40 sqrt 2].
    tau_s = smoothed_switching([1.0, 1.0], nominal_dynamics(M0_PAPER), RHO0, 0.01)
    np.testing.assert_allclose(tau_s, [20 * math.sqrt(2), 40 * math.sqrt(2)])


def test_smoothed_switching_hand_value_above_eta_coupled():
    # M0 = [[2, 1], [1, 2]]: eigenvalues 1 and 3, so |M0^-1| = 1, and
    # M0^-1 = [[2, -1], [-1, 2]] / 3. s = [3, 0]: u = [2, -1], |u|^2 = 5,
    # tau_s = u * 3 * 1 / 5 = [1.2, -0.6].
    model = nominal_dynamics([[2.0, 1.0], [1.0, 2.0]])
    assert model.M0_inverse_norm == pytest.approx(1.0, rel=1e-12)
    tau_s = smoothed_switching([3.0, 0.0], model, (1.0, 1.0), 0.01)
    np.testing.assert_allclose(tau_s, [1.2, -0.6], rtol=1e-12)


def test_smoothed_switching_hand_value_below_eta():
    # s = [1e-3, 0]: u = [1e-4, 0] < eta, tau_s = 50 u 1e-3 0.2 / 0.01^2.
    tau_s = smoothed_switching([1e-3, 0.0], nominal_dynamics(M0_PAPER), RHO0, 0.01)
    np.testing.assert_allclose(tau_s, [0.01, 0.0], rtol=1e-12)


@pytest.mark.parametrize("M0", [M0_PAPER, M0_COUPLED])
@pytest.mark.parametrize("direction", [(1.0, 0.0), (0.6, -0.8), (-1.0, 2.0)])
def test_smoothed_switching_continuous_across_eta(M0, direction):
    eta = 0.01
    model = nominal_dynamics(M0)
    d = np.asarray(direction)
    u_of_d = np.linalg.norm(np.linalg.solve(M0.T, d))
    at_eta = d * eta / u_of_d  # ||M0^-T s|| = eta exactly

    def term(scale):
        return np.asarray(smoothed_switching(at_eta * scale, model, RHO0, eta))

    above = term(1 + 1e-9)
    assert np.linalg.norm(above) > 1e-3
    np.testing.assert_allclose(term(1 - 1e-9), above, rtol=1e-7, atol=0)
    # Outside, the term is homogeneous of degree 0 in s; inside, of degree 2.
    np.testing.assert_allclose(term(1.1), above, rtol=1e-7)
    np.testing.assert_allclose(term(0.9), 0.81 * above, rtol=1e-7)


def test_sliding_mode_control_hand_values():
    # s = [5.5, -9.5]; M0 (V̇_d + l ė) = diag(10, 5) [3.5, 3.5] = [35, 17.5];
    # plus 60 sgn(s).
    s, tau = sliding_mode_control(
        e=[1.0, -2.0],
        e_dot=[0.5, 0.5],
        V_d_dot=[1.0, 1.0],
        V=[0.0, 0.0],
        model=nominal_dynamics(M0_PAPER),
        gains=SmcGains(),  # l = 5, K_r = 60
    )
    np.testing.assert_allclose(s, [5.5, -9.5])
    np.testing.assert_allclose(tau, [95.0, -42.5])


def test_nonsingular_surface_hand_values():
    # l = 1: s = e + ė^(5/3): 1 + 8^(5/3) = 33.
    s = nonsingular_surface([1.0, -1.0], [8.0, -8.0], [1.0, 1.0], 3, 5)
    assert s == pytest.approx((33.0, -33.0))
    # On the terminal surface (ė = -l e^(3/5) = -40 for e = 32, l = 5) the
    # nonsingular surface is zero too: same sliding dynamics.
    on_surface = ([32.0, -32.0], [-40.0, 40.0], [5.0, 5.0], 3, 5)
    assert terminal_surface(*on_surface) == pytest.approx((0.0, 0.0), abs=1e-12)
    assert nonsingular_surface(*on_surface) == pytest.approx((0.0, 0.0), abs=1e-12)


def test_nonsingular_equivalent_control_hand_values():
    # l = 1 (gamma = 1): term = (3/5) 8^(1/3) = 1.2; s = 33;
    # acceleration = 4 * 33 + 1.2 = 133.2, times diag(10, 5).
    gains = TsmcGains(l=[1.0, 1.0], surface="nonsingular")
    assert nonsingular_term([8.0, -8.0], gains.l, 3, 5) == pytest.approx((1.2, -1.2))
    tau0 = nonsingular_equivalent_control(
        s=[33.0, 33.0],
        e_dot=[8.0, 8.0],
        V_d_dot=[0.0, 0.0],
        V=[0.0, 0.0],
        model=nominal_dynamics(M0_PAPER),
        gains=gains,
    )
    np.testing.assert_allclose(tau0, [1332.0, 666.0], rtol=1e-12)


def test_terminal_convergence_time_hand_values():
    # 5 / (5 * 2) * 32^(2/5) = 0.5 * 4
    assert terminal_convergence_time(32.0, 5.0, 3, 5) == pytest.approx(2.0)
    assert terminal_convergence_time(-32.0, 5.0, 3, 5) == pytest.approx(2.0)
    assert terminal_convergence_time(0.0, 5.0, 3, 5) == 0.0


# ---------------------------------------------------------------------------
# The finite-time claim, eq. (34): integrate ė = -l e^(α/β) numerically
# ---------------------------------------------------------------------------


def _time_to_level_rk4(e0, gain, alpha, beta, level, h, max_steps):
    """First time |e| <= level on ė = -l e^(α/β) from e0, fixed-step RK4.

    (Fixed-step RK4 on this non-Lipschitz field has a spurious fixed point
    very close to 0, so we time a small level instead of the zero itself.)
    """
    p = alpha / beta

    def rate(e):
        return -gain * math.copysign(abs(e) ** p, e)

    t, e = 0.0, e0
    for _ in range(max_steps):
        k1 = rate(e)
        k2 = rate(e + 0.5 * h * k1)
        k3 = rate(e + 0.5 * h * k2)
        k4 = rate(e + h * k3)
        e_next = e + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        if abs(e_next) <= level:
            return t + h * (abs(e) - level) / (abs(e) - abs(e_next))
        t, e = t + h, e_next
    raise AssertionError(f"|e| did not reach {level} within {max_steps} steps")


@pytest.mark.parametrize("e0", [2.0, -0.7, 0.05, -1e-3])
@pytest.mark.parametrize("gain, alpha, beta", [(5.0, 3, 5), (2.0, 1, 3), (8.0, 3, 7)])
def test_finite_time_on_the_sliding_surface(e0, gain, alpha, beta):
    def formula(e):
        return beta / (gain * (beta - alpha)) * abs(e) ** (1 - alpha / beta)

    t_s = formula(e0)
    assert terminal_convergence_time(e0, gain, alpha, beta) == pytest.approx(t_s)
    # The formula also says when a level is crossed: t_s(e0) - t_s(level); with
    # level = 1e-4 |e0| that is 97.5 % (α/β = 3/5) to 99.9 % of t_s.
    level = 1e-4 * abs(e0)
    measured = _time_to_level_rk4(
        e0, gain, alpha, beta, level, h=t_s / 20000, max_steps=40000
    )
    assert measured == pytest.approx(t_s - formula(level), rel=1e-4)
    assert measured < t_s


# ---------------------------------------------------------------------------
# LeafSystems in isolation
# ---------------------------------------------------------------------------

INPUTS = [("V_d", 2), ("V_d_dot", 2), ("V", 2), ("saturated", 1), ("tau_applied", 2)]
# The held state's slices, then the kernel's logged values and their slices
# (KernelController's ports).
OUTPUTS = [
    ("tau_bar", 2),
    ("e", 2),
    ("e_dot", 2),
    ("s", 2),
    ("logged", 18),
    ("mo", 2),
    ("ec", 2),
    ("G_A", 4),
    ("G_OC", 4),
]


def _ports(system):
    inputs = [
        (system.get_input_port(i).get_name(), system.get_input_port(i).size())
        for i in range(system.num_input_ports())
    ]
    outputs = [
        (system.get_output_port(i).get_name(), system.get_output_port(i).size())
        for i in range(system.num_output_ports())
    ]
    return inputs, outputs


@pytest.mark.parametrize(
    "make, extra_inputs",
    [
        (lambda: SlidingModeController(M0_PAPER, SmcGains()), []),
        (lambda: TerminalSlidingModeController(M0_PAPER, TsmcGains()), []),
        (
            lambda: TerminalSlidingModeController(
                M0_PAPER, TsmcGains(), use_compensation_input=True
            ),
            [("mo", 2)],
        ),
    ],
)
def test_ports_state_and_no_feedthrough(make, extra_inputs):
    system = make()
    assert _ports(system) == (INPUTS + extra_inputs, OUTPUTS)
    assert system.get_V_d_input_port().get_name() == "V_d"
    assert system.get_V_d_dot_input_port().get_name() == "V_d_dot"
    assert system.get_V_input_port().get_name() == "V"
    assert system.get_saturated_input_port().get_name() == "saturated"
    assert system.get_tau_bar_output_port().get_name() == "tau_bar"
    assert system.get_s_output_port().get_name() == "s"
    assert system.get_e_output_port().get_name() == "e"
    assert system.get_e_dot_output_port().get_name() == "e_dot"
    context = system.CreateDefaultContext()
    # One group [τ̄, e, ė, s]: τ̄ and ė zero, e the initial e, s zero.
    assert context.num_discrete_state_groups() == 1
    np.testing.assert_array_equal(
        context.get_discrete_state_vector().get_value(),
        [0.0, 0.0, *system.gains().initial_e, 0.0, 0.0, 0.0, 0.0],
    )
    assert context.num_continuous_states() == 0
    # The held outputs do not feed through (the loop closes through them);
    # the logged values of the instant are the sample's, on the inputs.
    for i in range(system.num_input_ports()):
        for j in range(4):
            assert not system.HasDirectFeedthrough(i, j)
        assert system.HasDirectFeedthrough(i, 4)


def test_mo_port_only_with_compensation():
    with pytest.raises(RuntimeError, match="use_compensation_input=True"):
        TerminalSlidingModeController(M0_PAPER, TsmcGains()).get_mo_input_port()
    system = TerminalSlidingModeController(
        M0_PAPER, TsmcGains(), use_compensation_input=True
    )
    assert system.get_mo_input_port().get_name() == "mo"


V_D = np.array([1.2, 0.4])
V_D_DOT = np.array([0.3, -0.6])
V_MEAS = np.array([0.5, 0.9])


def _fixed_context(system, V_d=V_D, V_d_dot=V_D_DOT, V=V_MEAS):
    context = system.CreateDefaultContext()
    system.get_V_d_input_port().FixValue(context, V_d)
    system.get_V_d_dot_input_port().FixValue(context, V_d_dot)
    system.get_V_input_port().FixValue(context, V)
    return context


def _state(discrete_values):
    """``[e, ė, s, τ̄]`` of a controller's state ``[τ̄, e, ė, s]``."""
    x = discrete_values.get_vector().CopyToVector()
    return [x[2:4], x[4:6], x[6:8], x[0:2]]


def _expected_tsmc(gains, e, e_dot, M0, C0, V=V_MEAS, V_d_dot=V_D_DOT):
    """s and τ̄ of the law for the sampled e, ė (the system's wiring is tested)."""
    return terminal_sliding_mode_control(
        e, e_dot, V_d_dot, V, nominal_dynamics(M0, C0), gains
    )


TSMC_CASES = [
    (TsmcGains(), M0_PAPER, None),
    (TsmcGains(initial_e=[0.02, -0.3]), M0_PAPER, None),
    (TsmcGains(initial_e=[0.02, -0.3], singular_term_limit=5.0), M0_PAPER, None),
    (
        TsmcGains(initial_e=[0.5, -0.2], switching="smoothed", rho=[50.0, 40.0]),
        M0_COUPLED,
        np.array([[0.1, -0.2], [0.3, 0.05]]),
    ),
    # |u| = |M0^-T s| below eta: the inner branch of (41)
    (
        TsmcGains(initial_e=[0.0, 0.0], switching="smoothed", eta=100.0),
        M0_COUPLED,
        None,
    ),
    (TsmcGains(initial_e=[0.5, -0.2], surface="nonsingular"), M0_COUPLED, None),
    (
        TsmcGains(
            initial_e=[-1.0, 0.7],
            surface="nonsingular",
            switching="smoothed",
            l=[3.0, 7.0],
            K_p=[2.0, 6.0],
        ),
        M0_PAPER,
        np.eye(2),
    ),
    (TsmcGains(alpha=1, beta=3, initial_e=[0.3, 1e-5]), M0_PAPER, None),
]


@pytest.mark.parametrize("gains, M0, C0", TSMC_CASES)
def test_tsmc_first_update_feeds_the_law(gains, M0, C0):
    system = TerminalSlidingModeController(M0, gains, C0=C0)
    context = _fixed_context(system)
    e, e_dot, s, tau_bar = _state(system.EvalUniquePeriodicDiscreteUpdate(context))
    e_expected = np.array(gains.initial_e)
    s_expected, tau_expected = _expected_tsmc(gains, e_expected, V_D - V_MEAS, M0, C0)
    np.testing.assert_allclose(e, e_expected, rtol=0, atol=0)
    np.testing.assert_allclose(e_dot, V_D - V_MEAS, rtol=1e-15)
    np.testing.assert_allclose(s, s_expected, rtol=1e-12)
    np.testing.assert_allclose(tau_bar, tau_expected, rtol=1e-12)


@pytest.mark.parametrize("gains, M0, C0", TSMC_CASES[1:4])
def test_tsmc_second_update_integrates_by_forward_euler(gains, M0, C0):
    system = TerminalSlidingModeController(M0, gains, C0=C0)
    context = _fixed_context(system)
    context.SetDiscreteState(system.EvalUniquePeriodicDiscreteUpdate(context))
    V_new = np.array([0.7, 0.2])
    system.get_V_input_port().FixValue(context, V_new)
    e, e_dot, s, tau_bar = _state(system.EvalUniquePeriodicDiscreteUpdate(context))
    e_expected = np.array(gains.initial_e) + 1e-3 * (V_D - V_MEAS)
    s_expected, tau_expected = _expected_tsmc(
        gains, e_expected, V_D - V_new, M0, C0, V=V_new
    )
    np.testing.assert_allclose(e, e_expected, rtol=1e-15)
    np.testing.assert_allclose(e_dot, V_D - V_new, rtol=1e-15)
    np.testing.assert_allclose(s, s_expected, rtol=1e-12)
    np.testing.assert_allclose(tau_bar, tau_expected, rtol=1e-12)


@pytest.mark.parametrize(
    "gains, C0",
    [
        (SmcGains(), None),
        (
            SmcGains(l=[2.0, 3.0], K_r=[10.0, 20.0], initial_e=[-0.4, 0.1]),
            np.array([[0.0, 1.0], [-1.0, 0.5]]),
        ),
    ],
)
def test_smc_first_update_feeds_the_law(gains, C0):
    system = SlidingModeController(M0_COUPLED, gains, C0=C0)
    context = _fixed_context(system)
    e, e_dot, s, tau_bar = _state(system.EvalUniquePeriodicDiscreteUpdate(context))
    e_expected = np.array(gains.initial_e)
    e_dot_expected = V_D - V_MEAS
    np.testing.assert_allclose(e, e_expected)
    np.testing.assert_allclose(e_dot, e_dot_expected)
    s_expected, tau_expected = sliding_mode_control(
        e_expected,
        e_dot_expected,
        V_D_DOT,
        V_MEAS,
        nominal_dynamics(M0_COUPLED, C0),
        gains,
    )
    np.testing.assert_allclose(s, s_expected, rtol=1e-12)
    np.testing.assert_allclose(tau_bar, tau_expected, rtol=1e-12)


def test_compensation_input_is_added_to_tau_bar():
    gains = TsmcGains(initial_e=[0.1, -0.1])
    plain = TerminalSlidingModeController(M0_PAPER, gains)
    compensated = TerminalSlidingModeController(
        M0_PAPER, gains, use_compensation_input=True
    )
    context = _fixed_context(compensated)
    compensated.get_mo_input_port().FixValue(context, [3.5, -1.25])
    tau_with = _state(compensated.EvalUniquePeriodicDiscreteUpdate(context))[3]
    plain_context = _fixed_context(plain)
    tau_without = _state(plain.EvalUniquePeriodicDiscreteUpdate(plain_context))[3]
    np.testing.assert_allclose(tau_with - tau_without, [3.5, -1.25], rtol=1e-12)
    # The logged values of the instant carry the mo the sample added.
    np.testing.assert_array_equal(
        compensated.get_mo_output_port().Eval(context), [3.5, -1.25]
    )
    np.testing.assert_array_equal(plain.get_mo_output_port().Eval(plain_context), 0)


@pytest.mark.parametrize(
    "anti_windup, saturated, integrates",
    [
        (True, 1.0, False),
        (True, 0.0, True),
        (True, None, True),  # unconnected: never saturated
        (False, 1.0, True),
    ],
)
@pytest.mark.parametrize("kind", ["smc", "tsmc"])
def test_anti_windup_stops_integration_while_saturated(
    kind, anti_windup, saturated, integrates
):
    if kind == "smc":
        system = SlidingModeController(M0_PAPER, SmcGains(anti_windup=anti_windup))
    else:
        system = TerminalSlidingModeController(
            M0_PAPER, TsmcGains(anti_windup=anti_windup)
        )
    context = _fixed_context(system)
    # e = [0.3, -0.4] and ė = [2, -5] held from the previous sample
    context.SetDiscreteState([0.0, 0.0, 0.3, -0.4, 2.0, -5.0, 0.0, 0.0])
    if saturated is not None:
        system.get_saturated_input_port().FixValue(context, [saturated])
    e = _state(system.EvalUniquePeriodicDiscreteUpdate(context))[0]
    expected = np.array([0.3, -0.4])
    if integrates:
        expected = expected + 1e-3 * np.array([2.0, -5.0])
    np.testing.assert_allclose(e, expected, rtol=1e-15)


def test_outputs_are_the_held_state():
    system = TerminalSlidingModeController(M0_PAPER, TsmcGains(initial_e=[0.1, 0.2]))
    context = _fixed_context(system)
    updated = _state(system.EvalUniquePeriodicDiscreteUpdate(context))
    context.SetDiscreteState(system.EvalUniquePeriodicDiscreteUpdate(context))
    system.get_V_input_port().FixValue(context, [-3.0, 4.0])  # no feedthrough
    ports = [
        system.get_e_output_port(),
        system.get_e_dot_output_port(),
        system.get_s_output_port(),
        system.get_tau_bar_output_port(),
    ]
    for port, value in zip(ports, updated, strict=True):
        np.testing.assert_array_equal(port.Eval(context), value)


def test_first_command_is_bounded_by_the_singular_term_floor():
    # e = 0 and ė != 0: the paper's term is infinite; with the floor it is
    # (3/5) 5 eps^(-2/5) ė, and with a cap it is the cap.
    gains = TsmcGains(singular_term_limit=50.0)
    system = TerminalSlidingModeController(M0_PAPER, gains)
    tau = _state(system.EvalUniquePeriodicDiscreteUpdate(_fixed_context(system)))[3]
    e_dot = V_D - V_MEAS  # [0.7, -0.5]: floored terms 33.3 and -23.8, no cap
    floored = 3.0 * 1e-3**-0.4 * e_dot
    s = e_dot
    expected = M0_PAPER @ (V_D_DOT + 4.0 * s + floored) + 60.0 * np.sign(s)
    np.testing.assert_allclose(tau, expected, rtol=1e-12)
    system = TerminalSlidingModeController(
        M0_PAPER, TsmcGains(singular_term_limit=10.0)
    )
    tau = _state(system.EvalUniquePeriodicDiscreteUpdate(_fixed_context(system)))[3]
    expected = M0_PAPER @ (V_D_DOT + 4.0 * s + [10.0, -10.0]) + 60.0 * np.sign(s)
    np.testing.assert_allclose(tau, expected, rtol=1e-12)


# ---------------------------------------------------------------------------
# Closed loop with a double integrator M0 V̇ = τ̄
# ---------------------------------------------------------------------------


def _simulate_double_integrator(gains, V0, V_d, duration):
    builder = DiagramBuilder()
    plant = builder.AddSystem(
        LinearSystem(
            A=np.zeros((2, 2)),
            B=np.linalg.inv(M0_PAPER),
            C=np.eye(2),
            D=np.zeros((2, 2)),
        )
    )
    controller = builder.AddSystem(TerminalSlidingModeController(M0_PAPER, gains))
    V_d_source = builder.AddSystem(ConstantVectorSource(list(V_d)))
    V_d_dot_source = builder.AddSystem(ConstantVectorSource([0.0, 0.0]))
    builder.Connect(V_d_source.get_output_port(), controller.get_V_d_input_port())
    builder.Connect(
        V_d_dot_source.get_output_port(), controller.get_V_d_dot_input_port()
    )
    builder.Connect(plant.get_output_port(), controller.get_V_input_port())
    builder.Connect(controller.get_tau_bar_output_port(), plant.get_input_port())
    e_log = LogVectorOutput(controller.get_e_output_port(), builder, 1e-3)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    plant.GetMyMutableContextFromRoot(context).SetContinuousState(list(V0))
    # RK2 is exact for V̇ constant over a step (zero-order-held τ̄).
    ResetIntegratorFromFlags(simulator, "runge_kutta2", 1e-3)
    simulator.AdvanceTo(duration)
    log = e_log.FindLog(context)
    # drop the sample at t = 0, taken before the first update
    return log.sample_times()[1:], log.data()[:, 1:]


TOLERANCE = 1e-3


@pytest.mark.parametrize(
    "switching, surface",
    [("sign", "terminal"), ("smoothed", "terminal"), ("sign", "nonsingular")],
)
@pytest.mark.parametrize("e0", [[0.5, -0.2], [-2.0, 1.0]])
def test_closed_loop_from_the_surface_converges_at_t_s(switching, surface, e0):
    e0 = np.array(e0)
    V_d = np.array([1.0, 0.5])
    gains = TsmcGains(initial_e=list(e0), switching=switching, surface=surface)
    e_dot0 = -5.0 * np.sign(e0) * np.abs(e0) ** 0.6  # on s = 0
    t_s = 0.5 * np.abs(e0) ** 0.4
    times, e = _simulate_double_integrator(gains, V_d - e_dot0, V_d, t_s.max() + 0.1)
    # On the surface, the time from e0 to |e| = tol is t_s(e0) - t_s(tol).
    predicted = t_s - 0.5 * TOLERANCE**0.4
    for channel in range(2):
        reached = np.abs(e[channel]) < TOLERANCE
        measured = times[np.argmax(reached)]
        assert measured == pytest.approx(predicted[channel], abs=5e-3)
        assert np.all(reached[times > t_s[channel] + 0.01])


def _reaching(s0, k, c, l, dt=1e-5):
    """Continuous reaching phase ṡ = -k s - c sgn(s) from s0 > 0 with e(0) = 0.

    Returns (t_r, e(t_r)): s(t) = (s0 + c/k) exp(-k t) - c/k, and
    ė = s - l e^(3/5) integrated by RK4.
    """
    t_r = math.log(1.0 + k * s0 / c) / k

    def rate(t, e):
        s = (s0 + c / k) * math.exp(-k * t) - c / k
        return s - l * math.copysign(abs(e) ** 0.6, e)

    steps = int(round(t_r / dt))
    h = t_r / steps
    t, e = 0.0, 0.0
    for _ in range(steps):
        k1 = rate(t, e)
        k2 = rate(t + h / 2, e + h / 2 * k1)
        k3 = rate(t + h / 2, e + h / 2 * k2)
        k4 = rate(t + h, e + h * k3)
        t, e = t + h, e + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return t_r, e


def test_closed_loop_reaches_then_converges_in_t_reach_plus_t_s():
    V_d = np.array([2.0, 1.5])
    times, e = _simulate_double_integrator(TsmcGains(), [0.0, 0.0], V_d, 0.6)
    for channel, mass in enumerate(np.diag(M0_PAPER)):
        t_r, e_r = _reaching(V_d[channel], 4.0, 60.0 / mass, 5.0)
        assert e_r > 5 * TOLERANCE
        predicted = t_r + 0.5 * e_r**0.4 - 0.5 * TOLERANCE**0.4
        after_reaching = times > t_r
        reached = after_reaching & (np.abs(e[channel]) < TOLERANCE)
        measured = times[np.argmax(reached)]
        assert measured == pytest.approx(predicted, abs=5e-3)
        assert np.all(np.abs(e[channel][times > predicted + 0.05]) < TOLERANCE)


# ---------------------------------------------------------------------------
# Configuration errors
# ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(alpha=4, beta=3), "alpha must be odd and smaller than beta, got alpha=4"),
        (dict(alpha=4), "alpha must be odd and smaller than beta, got alpha=4"),
        (dict(alpha=7, beta=5), "alpha must be odd and smaller than beta, got alpha=7"),
        (dict(beta=4), "beta must be a positive odd integer, got beta=4"),
        (dict(alpha=0), "alpha must be a positive integer, got alpha=0"),
        (dict(alpha=3.0), "alpha must be a positive integer"),
        (
            dict(l=[5.0, -5.0]),
            r"l must contain only positive gains, got l=\[5.0, -5.0\]",
        ),
        (dict(K_p=[4.0, 0.0]), "K_p must contain only positive gains"),
        (dict(rho=[-60.0, 60.0]), "rho must contain only positive gains"),
        (dict(rho=[60.0]), "rho must have 2 entries"),
        (dict(switching="tanh"), "switching must be one of sign, smoothed"),
        (dict(surface="fast"), "surface must be one of terminal, nonsingular"),
        (dict(eta=0.0), "eta must be positive"),
        (dict(singularity_epsilon=-1e-3), "singularity_epsilon must be positive"),
        (dict(singular_term_limit=0.0), "singular_term_limit must be positive"),
        (dict(surface="nonsingular", alpha=1, beta=3), "beta must be smaller than 2"),
        (dict(anti_windup=1), "anti_windup must be true or false"),
        (dict(initial_e=[0.0]), "initial_e must have 2 entries"),
    ],
)
def test_bad_tsmc_gains_raise_clear_errors(kwargs, message):
    with pytest.raises(ConfigError, match=message):
        TsmcGains(**kwargs)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(l=[0.0, 5.0]), "l must contain only positive gains"),
        (dict(K_r=[60.0, -1.0]), "K_r must contain only positive gains"),
    ],
)
def test_bad_smc_gains_raise_clear_errors(kwargs, message):
    with pytest.raises(ConfigError, match=message):
        SmcGains(**kwargs)


@pytest.mark.parametrize("period", [0.0, -1e-3])
def test_bad_control_period_raises(period):
    with pytest.raises(ConfigError, match="control_period must be positive"):
        SlidingModeController(M0_PAPER, SmcGains(), control_period=period)
    with pytest.raises(ConfigError, match="control_period must be positive"):
        TerminalSlidingModeController(M0_PAPER, TsmcGains(), control_period=period)


def test_control_period_sets_the_sample_period():
    for system in (
        SlidingModeController(M0_PAPER, SmcGains(), control_period=2e-3),
        TerminalSlidingModeController(M0_PAPER, TsmcGains(), control_period=2e-3),
    ):
        assert system.control_period() == 2e-3
        attribute = system.GetUniquePeriodicDiscreteUpdateAttribute()
        assert attribute.period_sec() == 2e-3
        assert attribute.offset_sec() == 0.0
    assert TerminalSlidingModeController(M0_PAPER, TsmcGains()).control_period() == 1e-3
    assert not hasattr(TsmcGains(), "control_period")
    assert not hasattr(SmcGains(), "control_period")


def test_yaml_loaded_gains_are_validated_by_the_tree_walk():
    gains = yaml_load_typed(
        schema=TsmcGains, data="alpha: 4\nbeta: 5\nsingular_term_limit: 50.0\n"
    )
    assert gains.singular_term_limit == 50.0
    with pytest.raises(ConfigError, match="tsmc.alpha must be odd and smaller"):
        validate_tree(gains, "tsmc")


def test_controllers_revalidate_gains_changed_after_construction():
    gains = TsmcGains()
    gains.beta = 2
    with pytest.raises(ConfigError, match="beta must be a positive odd integer"):
        TerminalSlidingModeController(M0_PAPER, gains)


@pytest.mark.parametrize(
    "M0, message",
    [
        ([[10.0, 1.0], [0.0, 5.0]], "M0 must be symmetric positive definite"),
        ([[10.0, 0.0], [0.0, -5.0]], "M0 must be symmetric positive definite"),
        ([[1.0, 2.0], [2.0, 1.0]], "M0 must be symmetric positive definite"),
        ([10.0, 5.0], "M0 must be a 2x2 matrix"),
        ([[10.0, 0.0], [0.0, math.nan]], "M0 must be a 2x2 matrix"),
    ],
)
def test_bad_inertia_raises(M0, message):
    with pytest.raises(ConfigError, match=message):
        TerminalSlidingModeController(M0, TsmcGains())
    with pytest.raises(ConfigError, match=message):
        SlidingModeController(M0, SmcGains())


def test_bad_C0_raises():
    with pytest.raises(ConfigError, match="C0 must be a 2x2 matrix"):
        TerminalSlidingModeController(M0_PAPER, TsmcGains(), C0=[1.0, 2.0])


def test_defaults_are_the_papers_section_5_values():
    tsmc = TsmcGains()
    assert (tsmc.l, tsmc.K_p, tsmc.rho) == ([5.0, 5.0], [4.0, 4.0], [60.0, 60.0])
    assert (tsmc.alpha, tsmc.beta, tsmc.eta) == (3, 5, 0.01)
    assert (tsmc.switching, tsmc.surface) == ("sign", "terminal")
    assert not tsmc.anti_windup
    smc = SmcGains()
    assert (smc.l, smc.K_r) == ([5.0, 5.0], [60.0, 60.0])


def test_fitted_feedback_keeps_the_feedforward_and_scales_the_rest():
    from drake_wmr.systems.actuation import input_matrix, inverse_input_matrix
    from drake_wmr.systems.kernels import sliding_mode as kernels
    from drake_wmr.systems.sliding_mode import fit_switching

    model = nominal_dynamics([[10.5, 0.0], [0.0, 5.03]])
    B_inverse = inverse_input_matrix(input_matrix(0.05, 0.25))  # r/2, r/(2R)
    smc = kernels.SmcKernel(model, SmcGains(l=[5.0, 5.0], K_r=[6.0, 6.0]), 1e-3)
    # ė = (0.1, 0), e = 0, V̇_d = (1, 0): s = (0.1, 0). Unfitted:
    # F = 10.5 (1 + 5 · 0.1) + 6 = 21.75 N, M = 0.
    args = ((0.0, 0.0), (0.1, 0.0), (1.0, 0.0), (0.0, 0.0))
    assert smc.control(*args) == pytest.approx((0.1, 0.0, 21.75, 0.0))
    assert fit_switching(smc, B_inverse, 0.1)
    # Feedback 10.5 · 0.5 + 6 = 11.25 N asks 0.025 · 11.25 = 0.28125 N m of
    # each wheel: scaled to 0.1 N m, 4 N. The feedforward 10.5 N stays.
    assert smc.control(*args) == pytest.approx((0.1, 0.0, 14.5, 0.0))
    # A feedback within the limit is left as it is: 0.025 F_fb ≤ 0.5 N m.
    fit_switching(smc, B_inverse, 0.5)
    assert smc.control(*args) == pytest.approx((0.1, 0.0, 21.75, 0.0))


def test_fit_switching_skips_laws_without_a_switching_term():
    from drake_wmr.systems.kernels import super_twisting
    from drake_wmr.systems.sliding_mode import fit_switching
    from drake_wmr.systems.super_twisting import SuperTwistingGains

    model = nominal_dynamics([[10.5, 0.0], [0.0, 5.03]])
    sta = super_twisting.SuperTwistingKernel(model, SuperTwistingGains(), 1e-3)
    assert not fit_switching(sta, (0.025, 0.1, 0.025, -0.1), 0.1)
