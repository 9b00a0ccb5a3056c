"""Tests of drake_wmr.systems.bel_tsmc: SI (32), EC (33) and BEL-TSMC (28-33)."""

from __future__ import annotations

import itertools
import re

import numpy as np
import pytest
from pydrake.common.yaml import yaml_load_typed
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import BasicVector, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from drake_wmr.systems.actuation import WheelTorqueMap, input_matrix
from drake_wmr.systems.bel import BrainEmotionalLearner
from drake_wmr.systems.bel_tsmc import (
    BelConfig,
    BelSignals,
    BelTsmcController,
    BelTsmcGains,
    BelTsmcKernel,
    emotional_cue,
    sensory_input,
    sensory_rows,
    uncertainty_inputs,
)
from drake_wmr.systems.sliding_mode import TerminalSlidingModeController, TsmcGains
from drake_wmr.systems.validation import ConfigError, validate_tree

GAMMA = 0.15
UPSILON = 0.03


def sample(system, context):
    """Apply the system's periodic discrete update to ``context``."""
    context.SetDiscreteState(system.EvalUniquePeriodicDiscreteUpdate(context))


# -- the laws ----------------------------------------------------------------


def test_sensory_input_and_emotional_cue_by_hand():
    np.testing.assert_allclose(
        sensory_input([1.0, -2.0], [3.0, 5.0], 0.3, 0.4),
        [[0.3, 1.2], [-0.6, 2.0]],
    )
    # [4, 1] - [[10, 1], [0, 5]] @ [0.5, -2] = [4 - 3, 1 + 10].
    np.testing.assert_allclose(
        emotional_cue([4.0, 1.0], [[10.0, 1.0], [0.0, 5.0]], [0.5, -2.0]), [1.0, 11.0]
    )


# -- SI and EC ---------------------------------------------------------------

M0 = [[10.0, 0.0], [0.0, 5.0]]


def make_signals(force_delay=0):
    signals = BelSignals(M0, mu1=0.3, mu2=0.4, period=1e-3, force_delay=force_delay)
    context = signals.CreateDefaultContext()
    signals.get_e_input_port().FixValue(context, [1.0, -2.0])
    signals.get_e_dot_input_port().FixValue(context, [3.0, 5.0])
    signals.get_V_input_port().FixValue(context, [0.5, 0.5])
    signals.get_tau_bar_input_port().FixValue(context, [4.0, -1.0])
    return signals, context


def test_signals_si_channel_major():
    signals, context = make_signals()
    np.testing.assert_allclose(
        signals.get_si_output_port().Eval(context), [0.3, 1.2, -0.6, 2.0]
    )


def test_signals_ec_backward_difference_and_fallback():
    signals, context = make_signals(force_delay=0)
    # No previous V yet: V_dot taken as zero, EC = the (fallback) tau_bar.
    np.testing.assert_allclose(signals.get_ec_output_port().Eval(context), [4.0, -1.0])
    sample(signals, context)
    np.testing.assert_allclose(
        context.get_discrete_state_vector().get_value(), [0.5, 0.5, 0.0, 0.0, 1.0]
    )
    # V moves by [0.002, -0.001] over one 1 ms sample: V_dot = [2, -1].
    signals.get_V_input_port().FixValue(context, [0.502, 0.499])
    # EC = [4 - 10 * 2, -1 - 5 * -1].
    np.testing.assert_allclose(
        signals.get_ec_output_port().Eval(context), [-16.0, 4.0], rtol=1e-9
    )
    # A connected tau_applied takes over from tau_bar.
    signals.get_tau_applied_input_port().FixValue(context, [1.0, 2.0])
    np.testing.assert_allclose(
        signals.get_ec_output_port().Eval(context), [1.0 - 20.0, 2.0 + 5.0], rtol=1e-9
    )


def test_signals_ec_with_one_sample_force_delay():
    signals, context = make_signals(force_delay=1)
    signals.get_tau_applied_input_port().FixValue(context, [1.0, 2.0])
    # Before any sample: no stored force, no difference.
    np.testing.assert_allclose(signals.get_ec_output_port().Eval(context), [0.0, 0.0])
    sample(signals, context)
    np.testing.assert_allclose(
        context.get_discrete_state_vector().get_value(), [0.5, 0.5, 1.0, 2.0, 1.0]
    )
    # The force read now ([7, 7]) is not used: EC pairs V_dot = [2, -1] with the
    # force stored at the previous sample, [1, 2].
    signals.get_tau_applied_input_port().FixValue(context, [7.0, 7.0])
    signals.get_V_input_port().FixValue(context, [0.502, 0.499])
    np.testing.assert_allclose(
        signals.get_ec_output_port().Eval(context), [1.0 - 20.0, 2.0 + 5.0], rtol=1e-9
    )


@pytest.mark.parametrize("force_delay", [0, 1])
def test_signals_feedthrough(force_delay):
    signals, _ = make_signals(force_delay)
    si = signals.get_si_output_port().get_index()
    ec = signals.get_ec_output_port().get_index()
    for port in ("e", "e_dot"):
        index = signals.GetInputPort(port).get_index()
        assert signals.HasDirectFeedthrough(index, si)
        assert not signals.HasDirectFeedthrough(index, ec)
    index = signals.GetInputPort("V").get_index()
    assert not signals.HasDirectFeedthrough(index, si)
    assert signals.HasDirectFeedthrough(index, ec)
    for port in ("tau_applied", "tau_bar"):
        index = signals.GetInputPort(port).get_index()
        assert not signals.HasDirectFeedthrough(index, si)
        assert signals.HasDirectFeedthrough(index, ec) == (force_delay == 0)


# -- BEL-TSMC ----------------------------------------------------------------


def test_bel_tsmc_ports_and_parts():
    controller = BelTsmcController(M0)
    inputs = [controller.get_input_port(i) for i in range(controller.num_input_ports())]
    outputs = [
        controller.get_output_port(i) for i in range(controller.num_output_ports())
    ]
    assert {port.get_name(): port.size() for port in inputs} == {
        "V_d": 2,
        "V_d_dot": 2,
        "V": 2,
        "saturated": 1,
        "tau_applied": 2,
    }
    assert {port.get_name(): port.size() for port in outputs} == {
        "tau_bar": 2,
        "s": 2,
        "e": 2,
        "e_dot": 2,
        "mo": 2,
        "ec": 2,
        "si": 4,
        "G_A": 4,
        "G_OC": 4,
    }
    for name in ("V_d", "V_d_dot", "V", "saturated", "tau_applied"):
        getter = getattr(controller, f"get_{name}_input_port")
        assert getter().get_name() == name
    for name in ("tau_bar", "s", "e", "e_dot", "mo", "ec", "si", "G_A", "G_OC"):
        getter = getattr(controller, f"get_{name}_output_port")
        assert getter().get_name() == name
    names = {system.get_name() for system in controller.GetSystems()}
    assert names == {"tsmc", "bel_signals", "learner"}
    attribute = controller.GetUniquePeriodicDiscreteUpdateAttribute()
    assert attribute.period_sec() == 1e-3


def test_bel_tsmc_feedthrough():
    controller = BelTsmcController(M0)

    def index(port):
        return port.get_index()

    mo = index(controller.get_mo_output_port())
    tau_bar = index(controller.get_tau_bar_output_port())
    ec = index(controller.get_ec_output_port())
    for port in (
        controller.get_V_input_port(),
        controller.get_tau_applied_input_port(),
    ):
        assert not controller.HasDirectFeedthrough(index(port), mo)
        assert not controller.HasDirectFeedthrough(index(port), tau_bar)
        assert controller.HasDirectFeedthrough(index(port), ec)
    for i in range(controller.num_input_ports()):
        assert not controller.HasDirectFeedthrough(i, mo)


def test_bel_tsmc_gains_defaults():
    gains = BelTsmcGains()
    tsmc = TsmcGains()
    assert gains.rho == [50.0, 50.0]
    assert gains.switching == "smoothed"
    assert gains.eta == 0.01
    for name in ("l", "K_p", "alpha", "beta", "surface"):
        assert getattr(gains, name) == getattr(tsmc, name)
    assert BelTsmcGains(switching="sign").switching == "sign"
    with pytest.raises(ConfigError, match="switching must be one of"):
        BelTsmcGains(switching="tanh")


def test_bel_tsmc_one_sample_by_hand():
    """One update of the whole diagram: the event ordering of the docstring."""
    controller = BelTsmcController(
        M0, BelTsmcGains(switching="sign"), BelConfig(ec_force_delay=0)
    )
    context = controller.CreateDefaultContext()
    tsmc = controller.tsmc()
    learner = controller.learner()
    signals = controller.bel_signals()
    tsmc_context = tsmc.GetMyMutableContextFromRoot(context)
    # Held TSMC state [τ̄, e, ė, s] from the previous sample: e_{k-1}, e_dot_{k-1}.
    held = [0.0, 0.0, 0.2, -0.1, 0.3, 0.4, 0.0, 0.0]
    tsmc_context.SetDiscreteState(held)
    G_A = [[0.5, -1.0], [0.2, 0.1]]
    G_OC = [[0.1, 0.2], [0.0, -0.3]]
    learner.set_weights(learner.GetMyMutableContextFromRoot(context), G_A, G_OC)
    # The previous sample saw V = [0.9, 0.2].
    signals.GetMyMutableContextFromRoot(context).SetDiscreteState(
        [0.9, 0.2, 0.0, 0.0, 1.0]
    )
    controller.get_V_d_input_port().FixValue(context, [1.0, 0.5])
    controller.get_V_d_dot_input_port().FixValue(context, [0.0, 0.0])
    controller.get_V_input_port().FixValue(context, [0.901, 0.198])
    controller.get_tau_applied_input_port().FixValue(context, [12.0, -3.0])

    # SI = [0.3 * 0.2, 0.4 * 0.3, 0.3 * -0.1, 0.4 * 0.4] = [0.06, 0.12, -0.03, 0.16]
    si = np.array([[0.06, 0.12], [-0.03, 0.16]])
    np.testing.assert_allclose(
        controller.get_si_output_port().Eval(context), si.ravel()
    )
    # MO_v = (0.5 - 0.1) 0.06 + (-1 - 0.2) 0.12 = 0.024 - 0.144 = -0.12
    # MO_w = (0.2 - 0) -0.03 + (0.1 + 0.3) 0.16 = -0.006 + 0.064 = 0.058
    mo = [-0.12, 0.058]
    np.testing.assert_allclose(controller.get_mo_output_port().Eval(context), mo)
    # V_dot = [0.001, -0.002] / 1e-3 = [1, -2]; EC = [12 - 10, -3 + 10] = [2, 7].
    ec = [2.0, 7.0]
    np.testing.assert_allclose(
        controller.get_ec_output_port().Eval(context), ec, rtol=1e-9
    )

    # The same TSMC on its own, fed the same MO, gives the reference tau_bar.
    reference = TerminalSlidingModeController(
        M0, BelTsmcGains(switching="sign"), use_compensation_input=True
    )
    reference_context = reference.CreateDefaultContext()
    reference_context.SetDiscreteState(held)
    reference.get_V_d_input_port().FixValue(reference_context, [1.0, 0.5])
    reference.get_V_d_dot_input_port().FixValue(reference_context, [0.0, 0.0])
    reference.get_V_input_port().FixValue(reference_context, [0.901, 0.198])
    reference.get_mo_input_port().FixValue(reference_context, mo)
    sample(reference, reference_context)

    sample(controller, context)
    np.testing.assert_allclose(
        controller.get_tau_bar_output_port().Eval(context),
        reference.get_tau_bar_output_port().Eval(reference_context),
        rtol=1e-12,
    )
    # The learner learned from SI_{k-1} and EC_k (hand-worked first update):
    # v: sum A = 0.03 - 0.12 = -0.09, EC - sum A = 2.09, MO - EC = -2.12;
    # w: sum A = -0.006 + 0.016 = 0.01, EC - sum A = 6.99, MO - EC = -6.942.
    learner_context = learner.GetMyContextFromRoot(context)
    np.testing.assert_allclose(
        learner.amygdala_weights(learner_context),
        np.array(G_A) + GAMMA * np.array([[2.09], [6.99]]) * si,
        rtol=1e-12,
    )
    np.testing.assert_allclose(
        learner.orbitofrontal_weights(learner_context),
        np.array(G_OC) + UPSILON * np.array([[-2.12], [-6.942]]) * si,
        rtol=1e-12,
    )
    # BelSignals stored this sample's V.
    np.testing.assert_allclose(
        signals.GetMyContextFromRoot(context).get_discrete_state_vector().get_value(),
        [0.901, 0.198, 0.0, 0.0, 1.0],
    )


class DoubleIntegrator(LeafSystem):
    """Test plant ``M0 V_dot + f = tau_bar`` (eq. 26 with a constant f).

    Continuous (``time_step=None``), or discrete with exact zero-order-hold
    steps of ``time_step`` (a discrete plant reads its input at the start of
    each step, like a discrete MultibodyPlant).
    """

    def __init__(self, f, V0, time_step=None):
        super().__init__()
        self._M0_inv = np.linalg.inv(M0)
        self._f = np.asarray(f, dtype=float)
        self._tau_bar = self.DeclareVectorInputPort("tau_bar", 2)
        if time_step is None:
            state = self.DeclareContinuousState(BasicVector(V0))
        else:
            self._h = time_step
            state = self.DeclareDiscreteState(BasicVector(V0))
            self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._step)
        self.DeclareStateOutputPort("V", state)

    def _acceleration(self, context):
        return self._M0_inv @ (self._tau_bar.Eval(context) - self._f)

    def DoCalcTimeDerivatives(self, context, derivatives):
        derivatives.get_mutable_vector().SetFromVector(self._acceleration(context))

    def _step(self, context, discrete_state):
        V = context.get_discrete_state_vector().get_value()
        discrete_state.set_value(V + self._h * self._acceleration(context))


F_CONSTANT = np.array([3.0, -1.0])


def simulate_closed_loop(duration, bel_config, time_step=None):
    """BEL-TSMC against the test plant, constant V_d; logs at every sample."""
    builder = DiagramBuilder()
    controller = builder.AddNamedSystem(
        "bel_tsmc", BelTsmcController(M0, BelTsmcGains(), bel_config)
    )
    plant = builder.AddNamedSystem(
        "plant", DoubleIntegrator(F_CONSTANT, [0.5, 0.0], time_step)
    )
    V_d = builder.AddSystem(ConstantVectorSource([1.0, 0.5]))
    V_d_dot = builder.AddSystem(ConstantVectorSource([0.0, 0.0]))
    builder.Connect(V_d.get_output_port(), controller.get_V_d_input_port())
    builder.Connect(V_d_dot.get_output_port(), controller.get_V_d_dot_input_port())
    builder.Connect(plant.GetOutputPort("V"), controller.get_V_input_port())
    builder.Connect(controller.get_tau_bar_output_port(), plant.GetInputPort("tau_bar"))
    builder.Connect(
        controller.get_tau_bar_output_port(), controller.get_tau_applied_input_port()
    )
    names = ("mo", "ec", "si", "e", "e_dot", "tau_bar")
    loggers = {
        name: LogVectorOutput(controller.GetOutputPort(name), builder, 1e-3)
        for name in names
    }
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(duration)
    context = simulator.get_context()
    return {name: logger.FindLog(context).data() for name, logger in loggers.items()}


@pytest.mark.parametrize(
    "time_step, ec_force_delay", [(None, 0), (1e-3, 1)], ids=["continuous", "discrete"]
)
def test_bel_tsmc_closed_loop_constant_disturbance(time_step, ec_force_delay):
    """What BEL-TSMC really does against a constant f (measured, not assumed).

    EC is exactly f at every sample once the plant's timing is matched. But SI is
    proportional to the errors, which the TSMC drives to zero: its integrated
    error e settles where the e-terms of eq. (29) carry f (integral action),
    SI shrinks to about 2e-5, and MO = (G_A - G_OC) SI stays near zero. The
    learner does not learn f; the TSMC rejects it alone.
    """
    logs = simulate_closed_loop(
        0.5, BelConfig(ec_force_delay=ec_force_delay), time_step
    )
    # Column k is the value at t_k = k ms (what the updates of t_k read); EC
    # describes the sample before, so it exists from k = 2 on (k = 1 uses V_dot 0).
    ec_error = np.abs(logs["ec"][:, 2:] - F_CONSTANT[:, None]).max()
    assert ec_error < 1e-9
    final = {name: data[:, -1] for name, data in logs.items()}
    assert np.abs(final["e_dot"]).max() < 1e-6  # tracking converged
    # The force that balances f comes from the TSMC terms, not from MO.
    np.testing.assert_allclose(final["tau_bar"], F_CONSTANT, atol=1e-3)
    assert np.abs(final["e"][0]) > 1e-5  # the integrated error holds f ...
    assert np.abs(final["si"]).max() < 1e-4  # ... and leaves SI tiny
    assert np.abs(final["mo"]).max() < 1e-5  # MO does not approach f
    assert np.abs(logs["mo"]).max() < 0.05 * np.abs(F_CONSTANT).max()


def test_ec_uses_the_applied_force_under_saturation():
    """A torque limit: EC from ``tau_applied`` is f, the fallback's is not."""
    results = {}
    for connect_applied in (True, False):
        builder = DiagramBuilder()
        gains = BelTsmcGains(anti_windup=True)
        controller = builder.AddSystem(BelTsmcController(M0, gains, BelConfig()))
        torque_map = builder.AddSystem(
            WheelTorqueMap(input_matrix(0.05, 0.25), limit=2.0, mode="scale")
        )
        plant = builder.AddSystem(DoubleIntegrator(F_CONSTANT, [0.5, 0.0]))
        V_d = builder.AddSystem(ConstantVectorSource([1.0, 0.5]))
        V_d_dot = builder.AddSystem(ConstantVectorSource([0.0, 0.0]))
        builder.Connect(V_d.get_output_port(), controller.get_V_d_input_port())
        builder.Connect(V_d_dot.get_output_port(), controller.get_V_d_dot_input_port())
        builder.Connect(plant.GetOutputPort("V"), controller.get_V_input_port())
        builder.Connect(
            controller.get_tau_bar_output_port(), torque_map.GetInputPort("tau_bar")
        )
        applied = torque_map.GetOutputPort("applied_tau_bar")
        builder.Connect(applied, plant.GetInputPort("tau_bar"))
        builder.Connect(
            torque_map.GetOutputPort("saturated"),
            controller.get_saturated_input_port(),
        )
        if connect_applied:
            builder.Connect(applied, controller.get_tau_applied_input_port())
        ec = LogVectorOutput(controller.get_ec_output_port(), builder, 1e-3)
        saturated = LogVectorOutput(
            torque_map.GetOutputPort("saturated"), builder, 1e-3
        )
        diagram = builder.Build()
        simulator = Simulator(diagram)
        simulator.AdvanceTo(0.05)
        context = simulator.get_context()
        assert saturated.FindLog(context).data()[0, 1:].min() == 1.0
        results[connect_applied] = ec.FindLog(context).data()[:, 2:]
    assert np.abs(results[True] - F_CONSTANT[:, None]).max() < 1e-9
    assert np.abs(results[False] - F_CONSTANT[:, None]).max() > 10.0


def test_control_period_is_the_period_of_every_part():
    controller = BelTsmcController(M0, control_period=2e-3)
    attribute = controller.GetUniquePeriodicDiscreteUpdateAttribute()
    assert attribute.period_sec() == 2e-3
    assert controller.tsmc().control_period() == 2e-3
    assert controller.learner().period == 2e-3
    with pytest.raises(ConfigError, match="control_period must be positive"):
        BelTsmcController(M0, control_period=0.0)


def test_ec_wrong_force_pairing_is_not_f():
    """With a discrete plant, pairing V_dot with the force read now is wrong."""
    logs = simulate_closed_loop(0.05, BelConfig(ec_force_delay=0), time_step=1e-3)
    assert np.abs(logs["ec"][:, 2:] - F_CONSTANT[:, None]).max() > 1.0


# -- configuration -----------------------------------------------------------


def test_bel_config_defaults_are_the_papers():
    config = BelConfig()
    assert (config.mu1, config.mu2) == (0.3, 0.4)
    assert (config.gamma, config.upsilon) == (0.15, 0.03)
    assert not hasattr(config, "control_period")  # the controller's argument
    assert not config.normalized_step
    assert config.weight_bound is None


@pytest.mark.parametrize(
    "field, value, message",
    [
        ("mu1", 1.0, "mu1 must lie in (0, 1), got mu1=1.0"),
        ("mu2", 0.0, "mu2 must lie in (0, 1)"),
        ("mu1", 1.5, "mu1 must lie in (0, 1)"),
        ("gamma", 1.0, "gamma must lie in (0, 1), got gamma=1.0"),
        ("upsilon", -0.1, "upsilon must lie in (0, 1)"),
        ("weight_bound", 0.0, "weight_bound must be positive"),
        ("normalized_step", "yes", "normalized_step must be true or false"),
        ("ec_force_delay", 2, "ec_force_delay must be 0 or 1, got ec_force_delay=2"),
    ],
)
def test_bel_config_rejects_bad_values(field, value, message):
    with pytest.raises(ConfigError, match=re.escape(message)):
        BelConfig(**{field: value})


def test_configs_load_from_yaml_and_validate_after_loading():
    config = yaml_load_typed(
        schema=BelConfig,
        data="mu1: 0.5\nnormalized_step: true\nweight_bound: 20.0\nec_force_delay: 1\n",
    )
    assert (config.mu1, config.mu2) == (0.5, 0.4)
    assert config.normalized_step and config.weight_bound == 20.0
    assert config.ec_force_delay == 1
    gains = yaml_load_typed(schema=BelTsmcGains, data="switching: sign\n")
    assert gains.switching == "sign" and gains.rho == [50.0, 50.0]
    bad = yaml_load_typed(schema=BelConfig, data="gamma: 1.5\n")
    with pytest.raises(ConfigError, match=re.escape("bel.gamma must lie in (0, 1)")):
        validate_tree(bad, "bel")


def test_uncertainty_inputs_persist_at_zero_error():
    rows = uncertainty_inputs((0.8, -0.5), (0.3, 0.1))
    expected = [1.0, 0.8, -0.5, -0.4, 0.25, 0.3, 0.1]
    assert rows == [expected, expected]
    config = BelConfig(inputs="uncertainty")
    # The paper's SI vanishes with the error; these (from the command V_d)
    # do not.
    assert sensory_rows(config, (0.0, 0.0), (0.0, 0.0), (0.8, -0.5), (0.3, 0.1)) == [
        expected,
        expected,
    ]
    paper = BelConfig()
    assert sensory_rows(paper, (0.0, 0.0), (0.0, 0.0), (0.8, -0.5), (0.3, 0.1)) == [
        [0.0, 0.0],
        [0.0, 0.0],
    ]


def test_the_diagram_takes_every_bel_config_and_refuses_bad_ones():
    controller = BelTsmcController(
        np.diag([10.5, 5.03]), bel_config=BelConfig(inputs="uncertainty")
    )
    assert controller.learner().n_inputs == 7
    assert controller.get_si_output_port().size() == 14
    # The 2 x 7 weights are the learner's (not exported as the 2 x 2 G_A).
    assert not controller.HasOutputPort("G_A")
    with pytest.raises(ConfigError, match="inputs must be one of paper, uncertainty"):
        BelConfig(inputs="features")
    with pytest.raises(ConfigError, match="leakage"):
        BrainEmotionalLearner(2, 2, 0.1, 0.1, 1e-3, leakage=1.0)


def test_the_ec_filter_low_passes_what_bel_learns_from():
    M0 = np.diag([10.0, 5.0])
    config = BelConfig(inputs="uncertainty", normalized_step=True, ec_filter=0.01)
    tsmc = TerminalSlidingModeController(
        M0, TsmcGains(), control_period=1e-3, use_compensation_input=True
    ).kernel()
    kernel = BelTsmcKernel(tsmc, config, M0, ([0.0] * 14, [0.0] * 14))
    x = kernel.initial_state()
    stored = 8 + 4 * 7
    # A stored sample: V = [1, 0.5], force [3, 1], and a held filtered EC.
    x[stored : stored + 5] = [1.0, 0.5, 3.0, 1.0, 1.0]
    x[-2:] = [2.0, -1.0]
    V = (1.01, 0.49)
    _, logged = kernel.step(x, (1.0, 0.5), (0.0, 0.0), V, False, (4.0, 2.0))
    # EC of eq. (33) with the stored force (delay 0: the force read now):
    raw = (4.0 - 10.0 * (0.01 / 1e-3), 2.0 - 5.0 * (-0.01 / 1e-3))
    a = 1e-3 / 0.01
    expected = (2.0 + a * (raw[0] - 2.0), -1.0 + a * (raw[1] + 1.0))
    assert logged[8:10] == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize(
    "inputs, normalized, bound, extras, delay",
    list(
        itertools.product(
            ("paper", "uncertainty"),
            (False, True),
            (None, 0.5),
            ((0.0, 0.0, 0.0), (0.05, 1e-3, 0.02)),
            (0, 1),
        )
    ),
)
def test_the_diagram_and_its_kernel_give_the_same_samples(
    inputs, normalized, bound, extras, delay
):
    """Every BelConfig: the three-system diagram and its kernel() (the fused
    loop's sample), driven by the same random inputs for 30 samples, give the
    same doubles (MO, EC, τ̄ and the learner's weights)."""
    dead_zone, leakage, ec_filter = extras
    config = BelConfig(
        inputs=inputs,
        normalized_step=normalized,
        weight_bound=bound,
        dead_zone=dead_zone,
        leakage=leakage,
        ec_filter=ec_filter,
        ec_force_delay=delay,
    )
    controller = BelTsmcController(np.diag([10.5, 5.03]), BelTsmcGains(), config)
    kernel = controller.kernel()
    context = controller.CreateDefaultContext()
    learner = controller.learner()
    n = learner.n_inputs
    assert n == (2 if inputs == "paper" else 7)
    rng = np.random.default_rng(3)
    x = kernel.initial_state()
    for _ in range(30):
        V_d, V_d_dot, V, applied = (rng.uniform(-1, 1, 2) for _ in range(4))
        controller.get_V_d_input_port().FixValue(context, V_d)
        controller.get_V_d_dot_input_port().FixValue(context, V_d_dot)
        controller.get_V_input_port().FixValue(context, V)
        controller.get_tau_applied_input_port().FixValue(context, applied)
        x, logged = kernel.step(
            x, V_d.tolist(), V_d_dot.tolist(), V.tolist(), False, applied.tolist()
        )
        assert controller.get_mo_output_port().Eval(context).tolist() == logged[6:8]
        assert controller.get_ec_output_port().Eval(context).tolist() == logged[8:10]
        sample(controller, context)
        assert controller.get_tau_bar_output_port().Eval(context).tolist() == x[0:2]
        learner_context = learner.GetMyContextFromRoot(context)
        G_A, G_OC = kernel.weights(x)
        assert learner.amygdala_weights(learner_context).tolist() == G_A
        assert learner.orbitofrontal_weights(learner_context).tolist() == G_OC
