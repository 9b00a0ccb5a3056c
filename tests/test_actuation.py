"""Tests of drake_wmr.systems.actuation: B̄, wheel torques, limits, WheelTorqueMap."""

import math

import numpy as np
import pytest
from pydrake.common.yaml import yaml_load_typed

from drake_wmr.systems.actuation import (
    TorqueLimitConfig,
    WheelTorqueMap,
    input_matrix,
    inverse_input_matrix,
    saturate,
    wheel_torques,
)
from drake_wmr.systems.validation import ConfigError, validate_tree

r, R = 0.05, 0.25  # the paper's wheel radius and half track, m
B_PAPER = np.array([[20.0, 20.0], [5.0, -5.0]])  # (1/r) [[1, 1], [R, -R]]
INV = inverse_input_matrix(B_PAPER)


def torques(tau_bar):
    """τ = B̄⁻¹ τ̄ of the paper's robot, row by row, as an array."""
    rows = np.atleast_2d(tau_bar)
    return np.array([wheel_torques(row.tolist(), INV) for row in rows]).reshape(
        np.shape(tau_bar)
    )


def limited(tau, limit, mode):
    """The applied torques of :func:`saturate`, row by row, as an array."""
    rows = np.atleast_2d(tau)
    return np.array([saturate(row.tolist(), limit, mode)[:2] for row in rows]).reshape(
        np.shape(tau)
    )


def test_input_matrix_hand_values():
    np.testing.assert_allclose(input_matrix(r, R), B_PAPER, rtol=1e-15)
    # B̄⁻¹ = [[r/2, r/(2R)], [r/2, −r/(2R)]] = [[0.025, 0.1], [0.025, −0.1]].
    np.testing.assert_allclose(INV, [0.025, 0.1, 0.025, -0.1], rtol=1e-15)


@pytest.mark.parametrize(
    "tau_bar, expected",
    [
        # τ_R = 0.025 (10 + 2 / 0.25) = 0.45, τ_L = 0.025 (10 - 8) = 0.05
        ([10.0, 2.0], [0.45, 0.05]),
        ([0.0, 1.0], [0.1, -0.1]),
        ([-40.0, 0.0], [-1.0, -1.0]),
    ],
)
def test_wheel_torques_hand_values(tau_bar, expected):
    np.testing.assert_allclose(wheel_torques(tau_bar, INV), expected, rtol=1e-12)


def test_wheel_torques_invert_the_input_matrix():
    rng = np.random.default_rng(3)
    tau_bar = rng.normal(scale=50.0, size=(20, 2))
    tau = torques(tau_bar)
    # B̄ τ = τ̄ row by row
    np.testing.assert_allclose(tau @ input_matrix(r, R).T, tau_bar, rtol=1e-12)
    np.testing.assert_allclose(
        wheel_torques((np.array([2.0, 3.0]) @ B_PAPER.T).tolist(), INV), [2.0, 3.0]
    )


@pytest.mark.parametrize(
    "mode, expected",
    [("clip", [2.0, 1.0]), ("scale", [2.0, 2.0 / 3.0])],
)
def test_saturate_hand_values(mode, expected):
    assert saturate([3.0, 1.0], 2.0, mode) == pytest.approx((*expected, True))
    assert saturate([-3.0, -1.0], 2.0, mode)[:2] == pytest.approx(
        [-x for x in expected]
    )


@pytest.mark.parametrize("mode", ["clip", "scale"])
def test_saturate_inside_the_limit_or_unlimited_is_identity(mode):
    assert saturate([1.5, -2.0], 2.0, mode) == (1.5, -2.0, False)
    assert saturate([150.0, -2.0], None, mode) == (150.0, -2.0, False)


def test_saturate_each_sample_on_its_own():
    tau = np.array([[3.0, 1.0], [0.5, -0.5], [-4.0, 8.0]])
    np.testing.assert_allclose(
        limited(tau, 2.0, "scale"), [[2.0, 2.0 / 3.0], [0.5, -0.5], [-1.0, 2.0]]
    )
    np.testing.assert_allclose(
        limited(tau, 2.0, "clip"), [[2.0, 1.0], [0.5, -0.5], [-2.0, 2.0]]
    )


def _direction(tau_bar):
    return math.atan2(tau_bar[1], tau_bar[0])


def test_scale_keeps_the_direction_clip_turns_a_forward_command():
    # Forward and turning left: τ_R = 0.025 (100 + 40) = 3.5, τ_L = 1.5.
    tau_bar = np.array([100.0, 10.0])
    tau = torques(tau_bar)
    np.testing.assert_allclose(tau, [3.5, 1.5])
    scaled = limited(tau, 2.0, "scale")
    clipped = limited(tau, 2.0, "clip")
    assert scaled[0] / scaled[1] == pytest.approx(3.5 / 1.5)
    np.testing.assert_allclose(clipped, [2.0, 1.5])
    # scale: same τ̄ direction; clip: B̄ [2, 1.5] = [70, 2.5], M/F from 0.1 to 0.036
    assert _direction(B_PAPER @ scaled) == pytest.approx(_direction(tau_bar))
    np.testing.assert_allclose(B_PAPER @ clipped, [70.0, 2.5])
    assert abs(_direction(B_PAPER @ clipped) - _direction(tau_bar)) > 0.05


def test_clip_turns_forward_with_a_small_turn_into_a_spin_direction():
    # τ = [10, -1]: clip gives [2, -1] (mostly turning), scale [2, -0.2].
    clipped_tau_bar = B_PAPER @ limited([10.0, -1.0], 2.0, "clip")
    scaled_tau_bar = B_PAPER @ limited([10.0, -1.0], 2.0, "scale")
    np.testing.assert_allclose(clipped_tau_bar, [20.0, 15.0])
    np.testing.assert_allclose(scaled_tau_bar, [36.0, 11.0])


# ---------------------------------------------------------------------------
# WheelTorqueMap
# ---------------------------------------------------------------------------


def _evaluate(system, tau_bar):
    context = system.CreateDefaultContext()
    system.get_tau_bar_input_port().FixValue(context, tau_bar)
    return (
        system.get_wheel_torque_output_port().Eval(context),
        system.get_saturated_output_port().Eval(context)[0],
        system.get_applied_tau_bar_output_port().Eval(context),
    )


def test_wheel_torque_map_ports_and_feedthrough():
    system = WheelTorqueMap(B_PAPER)
    assert system.num_input_ports() == 1
    assert system.get_input_port(0).get_name() == "tau_bar"
    assert system.get_input_port(0).size() == 2
    outputs = [
        (system.get_output_port(i).get_name(), system.get_output_port(i).size())
        for i in range(system.num_output_ports())
    ]
    assert outputs == [
        ("wheel_torque", 2),
        ("saturated", 1),
        ("applied_tau_bar", 2),
        ("wheel_torque_demand", 2),
    ]
    for j in range(3):
        assert system.HasDirectFeedthrough(0, j)
    context = system.CreateDefaultContext()
    assert context.num_total_states() == 0


def test_wheel_torque_map_unlimited_hand_values():
    tau, saturated, applied = _evaluate(WheelTorqueMap(B_PAPER), [10.0, 2.0])
    np.testing.assert_allclose(tau, [0.45, 0.05], rtol=1e-12)
    assert saturated == 0.0
    np.testing.assert_allclose(applied, [10.0, 2.0], rtol=1e-12)


def test_wheel_torque_map_general_B_round_trip():
    B = np.array([[3.0, 1.0], [-2.0, 4.0]])
    tau, saturated, applied = _evaluate(WheelTorqueMap(B), [5.0, -6.0])
    np.testing.assert_allclose(B @ tau, [5.0, -6.0], rtol=1e-12)
    # B⁻¹ = [[4, -1], [2, 3]] / 14: [26, -8] / 14
    np.testing.assert_allclose(tau, [26.0 / 14.0, -8.0 / 14.0], rtol=1e-12)
    np.testing.assert_allclose(applied, [5.0, -6.0], rtol=1e-12)


@pytest.mark.parametrize(
    "mode, tau_expected",
    [("clip", [2.0, 1.5]), ("scale", [2.0, 1.5 * 2.0 / 3.5])],
)
def test_wheel_torque_map_limits(mode, tau_expected):
    system = WheelTorqueMap(B_PAPER, limit=2.0, mode=mode)
    tau, saturated, applied = _evaluate(system, [100.0, 10.0])
    np.testing.assert_allclose(tau, tau_expected, rtol=1e-12)
    assert saturated == 1.0
    np.testing.assert_allclose(applied, B_PAPER @ np.array(tau_expected), rtol=1e-12)
    # below the limit nothing changes and the flag stays down
    tau, saturated, applied = _evaluate(system, [10.0, 2.0])
    np.testing.assert_allclose(tau, [0.45, 0.05], rtol=1e-12)
    assert saturated == 0.0
    np.testing.assert_allclose(applied, [10.0, 2.0], rtol=1e-12)


def test_wheel_torque_map_default_is_unlimited_scale():
    tau, saturated, _ = _evaluate(WheelTorqueMap(B_PAPER), [1e4, -1e3])
    np.testing.assert_allclose(tau, wheel_torques([1e4, -1e3], INV))
    assert saturated == 0.0
    assert TorqueLimitConfig() == TorqueLimitConfig(limit=None, mode="scale")


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(limit=0.0), "limit must be positive, got limit=0.0"),
        (dict(limit=-2.0), "limit must be positive"),
        (dict(limit=math.inf), "limit must be a finite number"),
        (dict(mode="wrap"), "mode must be one of clip, scale, got mode='wrap'"),
    ],
)
def test_bad_torque_limit_config_raises(kwargs, message):
    with pytest.raises(ConfigError, match=message):
        TorqueLimitConfig(**kwargs)
    with pytest.raises(ConfigError, match=message):
        WheelTorqueMap(B_PAPER, **kwargs)


@pytest.mark.parametrize(
    "B",
    [[[1.0, 1.0], [2.0, 2.0]], [[20.0, 20.0]], [[1.0, 0.0], [0.0, math.nan]]],
)
def test_bad_input_matrix_raises(B):
    with pytest.raises(ConfigError, match="B must be an invertible 2x2 matrix"):
        WheelTorqueMap(B)


def test_saturate_rejects_an_unknown_mode():
    with pytest.raises(ConfigError, match="mode must be one of clip, scale"):
        saturate([3.0, 1.0], 2.0, "wrap")


def test_yaml_loaded_limit_config_is_validated():
    config = yaml_load_typed(schema=TorqueLimitConfig, data="limit: 2.0\nmode: clip\n")
    assert config == TorqueLimitConfig(limit=2.0, mode="clip")
    bad = yaml_load_typed(schema=TorqueLimitConfig, data="limit: -1.0\n")
    with pytest.raises(ConfigError, match="torque_limit.limit must be positive"):
        validate_tree(bad, "torque_limit")
