"""Tests of drake_wmr.systems.bel: the BEL laws (eq. 1-5) and the learner."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from drake_wmr.systems.bel import BrainEmotionalLearner, bel_output, bel_update
from drake_wmr.systems.validation import ConfigError

GAMMA = 0.15
UPSILON = 0.03

# A 2 x 2 example worked by hand (channel x input).
SI = [[1.0, 2.0], [-0.5, 4.0]]
EC = [3.0, -1.0]
G_A0 = [[0.5, -1.0], [0.2, 0.1]]
G_OC0 = [[0.1, 0.2], [0.0, -0.3]]
# Channel 0: sum A = 0.5 - 2 = -1.5, sum OC = 0.1 + 0.4 = 0.5, MO = -2.
#   EC - sum A = 4.5 > 0: dG_A = 0.15 * 4.5 * [1, 2] = [0.675, 1.35];
#   MO - EC = -5:         dG_OC = 0.03 * -5 * [1, 2] = [-0.15, -0.3].
# Channel 1: sum A = -0.1 + 0.4 = 0.3, sum OC = -1.2, MO = 1.5.
#   EC - sum A = -1.3 <= 0: dG_A = 0;
#   MO - EC = 2.5:          dG_OC = 0.03 * 2.5 * [-0.5, 4] = [-0.0375, 0.3].
MO_HAND = [-2.0, 1.5]
G_A1_HAND = [[1.175, 0.35], [0.2, 0.1]]
G_OC1_HAND = [[-0.05, -0.1], [-0.0375, 0.0]]
# Normalized: channel 0 divides by 1 + 1 + 4 = 6, channel 1 by 1 + 0.25 + 16.
G_A1_NORMALIZED = [[0.5 + 0.675 / 6, -1.0 + 1.35 / 6], [0.2, 0.1]]
G_OC1_NORMALIZED = [
    [0.1 - 0.15 / 6, 0.2 - 0.3 / 6],
    [0.0 - 0.0375 / 17.25, -0.3 + 0.3 / 17.25],
]


def make_learner(n_channels=2, n_inputs=2, **kwargs):
    learner = BrainEmotionalLearner(
        n_channels, n_inputs, gamma=GAMMA, upsilon=UPSILON, period=1e-3, **kwargs
    )
    return learner, learner.CreateDefaultContext()


def sample(system, context):
    """Apply the system's periodic discrete update to ``context``."""
    context.SetDiscreteState(system.EvalUniquePeriodicDiscreteUpdate(context))


# -- pure functions ----------------------------------------------------------


def test_bel_output_by_hand():
    np.testing.assert_allclose(bel_output(SI, G_A0, G_OC0), MO_HAND)


def test_bel_update_first_step_by_hand():
    G_A, G_OC = bel_update(SI, EC, G_A0, G_OC0, GAMMA, UPSILON)
    np.testing.assert_allclose(G_A, G_A1_HAND, rtol=0, atol=1e-15)
    np.testing.assert_allclose(G_OC, G_OC1_HAND, rtol=0, atol=1e-15)


def test_bel_update_normalized_by_hand():
    G_A, G_OC = bel_update(SI, EC, G_A0, G_OC0, GAMMA, UPSILON, normalized=True)
    np.testing.assert_allclose(G_A, G_A1_NORMALIZED, rtol=0, atol=1e-15)
    np.testing.assert_allclose(G_OC, G_OC1_NORMALIZED, rtol=0, atol=1e-15)


def test_bel_update_weight_bound_clips():
    G_A, G_OC = bel_update(SI, EC, G_A0, G_OC0, GAMMA, UPSILON, weight_bound=1.0)
    # Only G_A[0, 0] = 1.175 leaves [-1, 1].
    np.testing.assert_allclose(G_A, [[1.0, 0.35], [0.2, 0.1]], rtol=0, atol=1e-15)
    np.testing.assert_allclose(G_OC, G_OC1_HAND, rtol=0, atol=1e-15)


def test_bel_update_generic_shape_by_hand():
    # One channel, three inputs, zero weights: sum A = MO = 0, EC = 2.
    G_A, G_OC = bel_update(
        [[1.0, -2.0, 0.5]], [2.0], np.zeros((1, 3)), np.zeros((1, 3)), 0.15, 0.03
    )
    np.testing.assert_allclose(G_A, [[0.3, -0.6, 0.15]], rtol=0, atol=1e-15)
    np.testing.assert_allclose(G_OC, [[-0.06, 0.12, -0.03]], rtol=0, atol=1e-15)


# -- the learner LeafSystem --------------------------------------------------


def test_learner_ports_and_state():
    learner, context = make_learner(2, 3)
    assert learner.get_si_input_port().get_name() == "si"
    assert learner.get_si_input_port().size() == 6
    assert learner.get_ec_input_port().get_name() == "ec"
    assert learner.get_ec_input_port().size() == 2
    assert learner.get_mo_output_port().get_name() == "mo"
    assert learner.get_mo_output_port().size() == 2
    assert learner.get_G_A_output_port().size() == 6
    assert learner.get_G_OC_output_port().size() == 6
    assert context.num_discrete_state_groups() == 1
    assert context.get_discrete_state_vector().size() == 12
    np.testing.assert_array_equal(context.get_discrete_state_vector().get_value(), 0)
    attribute = learner.GetUniquePeriodicDiscreteUpdateAttribute()
    assert attribute.period_sec() == 1e-3
    assert attribute.offset_sec() == 0.0


@pytest.mark.parametrize("n_channels, n_inputs", [(2, 2), (1, 3), (3, 2)])
def test_mo_depends_on_si_not_on_ec(n_channels, n_inputs):
    learner, _ = make_learner(n_channels, n_inputs)
    si = learner.get_si_input_port().get_index()
    ec = learner.get_ec_input_port().get_index()
    mo = learner.get_mo_output_port().get_index()
    assert learner.HasDirectFeedthrough(si, mo)
    assert not learner.HasDirectFeedthrough(ec, mo)
    for weights in (learner.get_G_A_output_port(), learner.get_G_OC_output_port()):
        assert not learner.HasDirectFeedthrough(si, weights.get_index())
        assert not learner.HasDirectFeedthrough(ec, weights.get_index())


@pytest.mark.parametrize(
    "options, G_A_expected, G_OC_expected",
    [
        ({}, G_A1_HAND, G_OC1_HAND),
        ({"normalized_step": True}, G_A1_NORMALIZED, G_OC1_NORMALIZED),
    ],
)
def test_learner_first_update_by_hand(options, G_A_expected, G_OC_expected):
    learner, context = make_learner(
        initial_G_A=G_A0, initial_G_OC=np.ravel(G_OC0), **options
    )
    learner.get_si_input_port().FixValue(context, np.ravel(SI))
    learner.get_ec_input_port().FixValue(context, EC)
    np.testing.assert_allclose(learner.get_mo_output_port().Eval(context), MO_HAND)
    np.testing.assert_allclose(
        learner.get_G_A_output_port().Eval(context), np.ravel(G_A0)
    )
    sample(learner, context)
    np.testing.assert_allclose(
        learner.amygdala_weights(context), G_A_expected, rtol=0, atol=1e-15
    )
    np.testing.assert_allclose(
        learner.orbitofrontal_weights(context), G_OC_expected, rtol=0, atol=1e-15
    )
    np.testing.assert_allclose(
        learner.get_G_OC_output_port().Eval(context),
        np.ravel(G_OC_expected),
        atol=1e-15,
    )


def test_learner_generic_path_by_hand():
    learner, context = make_learner(1, 3)
    learner.get_si_input_port().FixValue(context, [1.0, -2.0, 0.5])
    learner.get_ec_input_port().FixValue(context, [2.0])
    sample(learner, context)
    np.testing.assert_allclose(
        learner.get_G_A_output_port().Eval(context), [0.3, -0.6, 0.15], atol=1e-15
    )
    np.testing.assert_allclose(
        learner.get_G_OC_output_port().Eval(context), [-0.06, 0.12, -0.03], atol=1e-15
    )
    # MO = (0.3 + 0.06) * 1 + (-0.6 - 0.12) * -2 + (0.15 + 0.03) * 0.5
    np.testing.assert_allclose(
        learner.get_mo_output_port().Eval(context), [0.36 + 1.44 + 0.09]
    )


def test_amygdala_never_learns_when_ec_not_above_its_output():
    # Channel 0: sum A = 0.5 * 2 + 1 * 1 = 2 > EC = 1.5; channel 1: sum A = 0 = EC.
    G_A = [[0.5, 1.0], [0.0, 0.0]]
    learner, context = make_learner(initial_G_A=G_A)
    learner.get_si_input_port().FixValue(context, [2.0, 1.0, -1.0, 3.0])
    learner.get_ec_input_port().FixValue(context, [1.5, 0.0])
    for _ in range(200):
        sample(learner, context)
        np.testing.assert_array_equal(learner.amygdala_weights(context), G_A)
    # Meanwhile the orbitofrontal weights learned: MO = 2 - OC -> 1.5.
    np.testing.assert_allclose(
        learner.get_mo_output_port().Eval(context), [1.5, 0.0], atol=1e-9
    )


def test_mo_converges_to_constant_ec():
    learner, context = make_learner()
    # Channel 0 learns through the amygdala (EC above sum A), channel 1 (EC < 0)
    # through the orbitofrontal weights only.
    learner.get_si_input_port().FixValue(context, [0.5, 1.0, 1.0, -0.5])
    ec = [2.0, -1.0]
    learner.get_ec_input_port().FixValue(context, ec)
    errors = []
    for _ in range(1000):
        errors.append(np.abs(learner.get_mo_output_port().Eval(context) - ec).max())
        sample(learner, context)
    mo = learner.get_mo_output_port().Eval(context)
    np.testing.assert_allclose(mo, ec, atol=1e-8)
    assert errors[0] == 2.0
    assert errors[100] < 0.1 * errors[0]
    np.testing.assert_array_equal(learner.amygdala_weights(context)[1], [0.0, 0.0])


def run_constant(si, ec, normalized_step, steps):
    learner, context = make_learner(1, 2, normalized_step=normalized_step)
    learner.get_si_input_port().FixValue(context, si)
    learner.get_ec_input_port().FixValue(context, [ec])
    for _ in range(steps):
        sample(learner, context)
    return learner, context


def test_raw_step_diverges_where_normalized_step_stays_bounded():
    # |SI|^2 = 100: Gamma |SI|^2 = 15 and Upsilon |SI|^2 = 3, both past 2.
    si = [6.0, 8.0]
    raw, raw_context = run_constant(si, 1.0, normalized_step=False, steps=200)
    normalized, normalized_context = run_constant(
        si, 1.0, normalized_step=True, steps=200
    )
    # The orbitofrontal error doubles every sample (|1 - 3| = 2).
    assert abs(raw.get_mo_output_port().Eval(raw_context)[0]) > 1e30
    assert np.all(
        np.abs(normalized_context.get_discrete_state_vector().get_value()) < 1
    )
    np.testing.assert_allclose(
        normalized.get_mo_output_port().Eval(normalized_context), [1.0], atol=1e-3
    )


@pytest.mark.parametrize("upsilon_si2, diverges", [(1.9, False), (2.1, True)])
def test_raw_step_stability_limit_is_upsilon_si_squared_two(upsilon_si2, diverges):
    # Fixed SI, constant EC: the amygdala overshoots once (Gamma |SI|^2 = 5 upsilon
    # |SI|^2 > 2 in both cases) and stops; the orbitofrontal LMS step multiplies
    # the error MO - EC by 1 - Upsilon |SI|^2 each sample.
    norm = math.sqrt(upsilon_si2 / UPSILON)
    learner, context = run_constant([0.6 * norm, 0.8 * norm], 1.0, False, steps=400)
    mo = learner.get_mo_output_port().Eval(context)[0]
    if diverges:
        assert abs(mo) > 1e6
    else:
        assert abs(mo - 1.0) < 1e-9


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"gamma": 1.0}, "gamma must lie in (0, 1)"),
        ({"upsilon": 0.0}, "upsilon must lie in (0, 1)"),
        ({"period": 0.0}, "period must be positive"),
        ({"n_channels": 0}, "n_channels must be a positive integer"),
        ({"initial_G_A": [1.0, 2.0]}, "initial_G_A must have shape (2, 2)"),
        ({"initial_G_OC": np.zeros((4, 1))}, "initial_G_OC must have shape (2, 2)"),
    ],
)
def test_learner_rejects_bad_arguments(kwargs, message):
    arguments = dict(n_channels=2, n_inputs=2, gamma=0.15, upsilon=0.03, period=1e-3)
    arguments.update(kwargs)
    with pytest.raises(ConfigError, match=re.escape(message)):
        BrainEmotionalLearner(**arguments)


def test_a_dead_zone_skips_a_channel_whose_error_is_inside_it():
    si = [[1.0, 2.0], [0.5, -1.0]]
    G_A = [[0.1, 0.2], [0.0, 0.3]]
    G_OC = [[0.0, 0.1], [0.2, 0.0]]
    mo = bel_output(si, G_A, G_OC)  # [0.5 - 0.2, -0.3 - 0.1] = [0.3, -0.4]
    assert mo == pytest.approx([0.3, -0.4])
    # Channel v: |MO - EC| = 0.05 inside the dead zone 0.1; channel w: 0.6.
    ec = [0.35, 0.2]
    new_A, new_OC = bel_update(si, ec, G_A, G_OC, 0.5, 0.25, dead_zone=0.1)
    assert new_A[0] == G_A[0] and new_OC[0] == G_OC[0]
    # Channel w learns as without a dead zone: A_w = -0.3, gain 0.5 (0.2 + 0.3).
    assert new_A[1] == pytest.approx([0.0 + 0.25 * 0.5, 0.3 + 0.25 * -1.0])
    assert new_OC[1] == pytest.approx(
        [0.2 + 0.25 * -0.6 * 0.5, 0.0 + 0.25 * -0.6 * -1.0]
    )


def test_leakage_shrinks_every_weight_by_its_share_after_the_step():
    si = [[1.0, 2.0]]
    G_A, G_OC = [[0.1, 0.2]], [[0.0, 0.1]]
    plain = bel_update(si, [1.0], G_A, G_OC, 0.5, 0.25)
    leaky = bel_update(si, [1.0], G_A, G_OC, 0.5, 0.25, leakage=0.01)
    for a, b in zip(plain, leaky, strict=True):
        assert b[0] == pytest.approx([x * 0.99 for x in a[0]], rel=1e-15)


def test_the_learner_leaks_and_has_a_dead_zone():
    """The hand-worked 2 x 2 step with σ-modification, then with a dead zone
    that holds channel 1 (|MO - EC| = 2.5) and not channel 0 (5)."""
    learner, context = make_learner(initial_G_A=G_A0, initial_G_OC=G_OC0, leakage=0.1)
    learner.get_si_input_port().FixValue(context, np.ravel(SI))
    learner.get_ec_input_port().FixValue(context, EC)
    sample(learner, context)
    # Each weight after the raw step loses a tenth of itself.
    np.testing.assert_allclose(
        learner.amygdala_weights(context), 0.9 * np.array(G_A1_HAND), atol=1e-15
    )
    np.testing.assert_allclose(
        learner.orbitofrontal_weights(context), 0.9 * np.array(G_OC1_HAND), atol=1e-15
    )
    learner, context = make_learner(initial_G_A=G_A0, initial_G_OC=G_OC0, dead_zone=3.0)
    learner.get_si_input_port().FixValue(context, np.ravel(SI))
    learner.get_ec_input_port().FixValue(context, EC)
    sample(learner, context)
    np.testing.assert_allclose(
        learner.amygdala_weights(context), [G_A1_HAND[0], G_A0[1]], atol=1e-15
    )
    np.testing.assert_allclose(
        learner.orbitofrontal_weights(context), [G_OC1_HAND[0], G_OC0[1]], atol=1e-15
    )
