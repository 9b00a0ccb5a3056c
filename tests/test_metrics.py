"""Tests of drake_wmr.metrics on synthetic signals with answers worked out by hand."""

import json
import math
import types

import numpy as np
import pytest

from drake_wmr import metrics

DT = 1e-3


def grid(n, dt=DT):
    """n samples from 0 at interval dt (exact multiples, no accumulated error)."""
    return np.arange(n) * dt


def terminal_error(t, k_reach, e0, l, alpha, beta):  # noqa: E741 (paper's l)
    """e0 until sample k_reach, then the exact solution of ė = -l e^(α/β).

    Solved by hand: d/dt |e|^(1-α/β) = -l (1-α/β), so
    |e|^(1-α/β)(τ) = |e0|^(1-α/β) - l (1-α/β) τ until it reaches 0, then e = 0.
    """
    g = 1.0 - alpha / beta
    tau = np.clip(t - t[k_reach], 0.0, None)
    base = np.clip(abs(e0) ** g - l * g * tau, 0.0, None)
    return math.copysign(1.0, e0) * base ** (1.0 / g)


def sliding_variable(t, k_reach):
    """Outside the band before k_reach (with one sample dipping in), small after."""
    s = np.ones_like(t)
    s[k_reach // 2] = 0.0  # enters the band once, leaves again: not "reached"
    s[k_reach:] = 0.01 * np.sin(2 * np.pi * 3 * t[k_reach:])
    return s


# --- position error, settling, RMS, IAE, final value ---------------------------


def test_position_error_is_planar_distance_ignoring_heading():
    t = grid(2)
    q = np.array([[0.0, 0.0, 0.3], [1.0, 1.0, -2.0]])
    q_r = np.array([[3.0, 4.0, 1.0], [1.0, -1.0, 2.0]])
    np.testing.assert_allclose(metrics.position_error(t, q, q_r), [5.0, 2.0])


@pytest.mark.parametrize(
    ("err", "band", "expected"),
    [
        # enters at t=2, leaves at t=3, stays from t=4
        ([0.5, 0.2, 0.005, 0.02, 0.009, 0.001], 0.01, 4.0),
        # a wider band: within from t=2 on
        ([0.5, 0.2, 0.005, 0.02, 0.009, 0.001], 0.1, 2.0),
        # within from the start
        ([0.009, 0.0, 0.01, 0.002, 0.0, 0.0], 0.01, 0.0),
        # the band edge counts as inside
        ([0.5, 0.01, 0.01, 0.01, 0.01, 0.01], 0.01, 1.0),
        # leaves the band at the last sample: never settles
        ([0.5, 0.0, 0.0, 0.0, 0.0, 0.02], 0.01, None),
        # a NaN counts as outside
        ([0.5, 0.0, math.nan, 0.0, 0.0, 0.0], 0.01, 3.0),
    ],
)
def test_settling_time(err, band, expected):
    assert metrics.settling_time(grid(6, 1.0), err, band) == expected


def test_settling_time_default_band_is_one_centimetre_and_columns_are_separate():
    t = grid(4, 0.5)
    err = np.array([[0.02, 0.2], [0.011, 0.2], [0.0099, 0.2], [0.0, 0.2]])
    assert metrics.settling_time(t, err) == [1.0, None]


def test_rms_iae_final_over_window_by_hand():
    t = np.array([0.0, 1.0, 2.0, 3.0])
    err = np.array([10.0, -3.0, 4.0, 0.0])
    assert metrics.rms_after(t, err, 1.0) == pytest.approx(math.sqrt(25.0 / 3.0))
    # trapezoids (3 + 4)/2 * 1 + (4 + 0)/2 * 1
    assert metrics.iae_after(t, err, 1.0) == pytest.approx(5.5)
    # a window start between samples begins at the next sample
    assert metrics.iae_after(t, err, 0.5) == pytest.approx(5.5)
    # whole run: (10+3)/2 + 5.5
    assert metrics.iae_after(t, err) == pytest.approx(12.0)
    assert metrics.rms_after(t, err) == pytest.approx(math.sqrt(125.0 / 4.0))
    assert metrics.final_value(err) == 0.0


def test_rms_iae_edge_windows():
    t = np.array([0.0, 1.0, 2.0])
    err = np.array([1.0, 2.0, -3.0])
    assert metrics.rms_after(t, err, 2.0) == 3.0
    assert metrics.iae_after(t, err, 2.0) == 0.0  # a single sample: zero length
    assert math.isnan(metrics.rms_after(t, err, 2.5))
    assert math.isnan(metrics.iae_after(t, err, 2.5))
    assert math.isnan(metrics.final_value(np.zeros(0)))


def test_rms_iae_per_column_on_nonuniform_time():
    t = np.array([0.0, 0.5, 2.0])
    err = np.array([[1.0, 2.0], [1.0, 0.0], [1.0, 2.0]])
    assert metrics.rms_after(t, err) == pytest.approx([1.0, math.sqrt(8.0 / 3.0)])
    # column 2: (2 + 0)/2 * 0.5 + (0 + 2)/2 * 1.5
    assert metrics.iae_after(t, err) == pytest.approx([2.0, 2.0])


# --- finite-time check -----------------------------------------------------------


def test_finite_time_check_on_exact_terminal_solution():
    t = grid(3001)
    k = 500
    # channel v: e0^(0.4) = 0.5, l = 5 -> t_s = 5/(5*2) * 0.5 = 0.25 s
    # channel w: e0 = -1, l = 2 -> t_s = 5/(2*2) * 1 = 1.25 s
    e0 = (0.5**2.5, -1.0)
    gains = (5.0, 2.0)
    e = np.column_stack(
        [terminal_error(t, k, e0[j], gains[j], 3.0, 5.0) for j in range(2)]
    )
    s = np.column_stack([sliding_variable(t, k)] * 2)
    tol = 1e-5  # tol^0.4 = 0.01
    v, w = metrics.finite_time_check(t, e, s, list(gains), 3, 5, 0.05, tol)

    assert v["t_reach_s"] == w["t_reach_s"] == 0.5
    assert v["e_at_reach"] == pytest.approx(e0[0])
    assert w["e_at_reach"] == -1.0
    assert v["predicted_s"] == pytest.approx(0.25)
    assert w["predicted_s"] == pytest.approx(1.25)
    # the solution reaches |e| = tol at 0.5 (0.5 - 0.01) and 1.25 (1 - 0.01)
    assert v["predicted_to_tol_s"] == pytest.approx(0.245)
    assert w["predicted_to_tol_s"] == pytest.approx(1.2375)
    for check, exact in ((v, 0.245), (w, 1.2375)):
        # sampled at 1 ms: the first sample at or after the exact time
        assert exact - 1e-9 <= check["measured_s"] <= exact + DT + 1e-9
        assert check["t_zero_s"] == pytest.approx(0.5 + check["measured_s"])
        assert check["difference_s"] == pytest.approx(
            check["measured_s"] - check["predicted_s"]
        )
        assert check["ratio"] == pytest.approx(
            check["measured_s"] / check["predicted_s"]
        )
    assert -0.005 - 1e-9 <= v["difference_s"] <= -0.004 + 1e-9


def test_finite_time_check_never_reached_never_converged_already_zero():
    t = grid(100)
    s_outside = np.ones(100)
    result = metrics.finite_time_check(t, np.zeros(100), s_outside, 5, 3, 5, 0.05, 1e-3)
    assert result == dict.fromkeys(metrics.FINITE_TIME_KEYS)

    s_on = np.zeros(100)
    stuck = metrics.finite_time_check(t, np.full(100, 0.3), s_on, 5, 3, 5, 0.05, 1e-3)
    assert stuck["t_reach_s"] == 0.0
    assert stuck["predicted_s"] == pytest.approx(0.5 * 0.3**0.4)
    assert stuck["t_zero_s"] is None
    assert stuck["measured_s"] is None and stuck["ratio"] is None

    zero = metrics.finite_time_check(t, np.zeros(100), s_on, 5, 3, 5, 0.05, 1e-3)
    assert zero["measured_s"] == 0.0 and zero["predicted_s"] == 0.0
    assert zero["difference_s"] == 0.0
    assert math.isnan(zero["ratio"])


def test_finite_time_check_counts_convergence_only_after_reaching():
    # |e| is within the tolerance before s reaches its band, then leaves it
    t = grid(10, 0.1)
    e = np.array([0.0, 0.0, 0.0, 0.5, 0.2, 0.1, 0.0, 0.0, 0.0, 0.0])
    s = np.array([1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    check = metrics.finite_time_check(t, e, s, 5, 3, 5, 0.05, 1e-3)
    assert check["t_reach_s"] == pytest.approx(0.4)
    assert check["t_zero_s"] == pytest.approx(0.6)
    assert check["measured_s"] == pytest.approx(0.2)
    # |e| within the tolerance all along: converged the moment s is reached
    settled = metrics.finite_time_check(t, np.zeros(10), s, 5, 3, 5, 0.05, 1e-3)
    assert settled["t_zero_s"] == settled["t_reach_s"] == pytest.approx(0.4)
    assert settled["measured_s"] == 0.0


def test_high_frequency_share_counts_nyquist_component_once():
    t = grid(1000)
    # cos(pi k) at Nyquist (500 Hz) has power a2^2, a sine of amplitude a1 a1^2/2
    a1, a2 = 2.0, 0.5
    u = a1 * np.sin(2 * np.pi * 5 * t) + a2 * np.cos(np.pi * np.arange(1000))
    share = metrics.high_frequency_power_share(t, u)
    assert share == pytest.approx(a2**2 / (a1**2 / 2 + a2**2), abs=1e-12)


# --- chattering --------------------------------------------------------------------


def test_total_variation_of_sine_is_four_amplitude_frequency():
    t = grid(1001)  # [0, 1] s: five periods of 5 Hz, peaks on samples
    u = np.column_stack(
        [1.5 * np.sin(2 * np.pi * 5 * t), -0.2 * np.cos(2 * np.pi * 250 * t)]
    )
    assert metrics.total_variation_rate(t, u) == pytest.approx(
        [4 * 1.5 * 5, 4 * 0.2 * 250]
    )


def test_total_variation_of_square_wave_and_window():
    t = grid(1001)
    # 10 Hz square wave between 0 and 3: switches at samples 50, 100, ..., 1000
    u = 3.0 * ((np.arange(1001) // 50) % 2 == 0)
    assert metrics.total_variation_rate(t, u) == pytest.approx(20 * 3.0 / 1.0)
    # from t = 0.5: switches at 550, ..., 1000 (10 of them) over 0.5 s
    assert metrics.total_variation_rate(t, u, 0.5) == pytest.approx(10 * 3.0 / 0.5)
    assert math.isnan(metrics.total_variation_rate(t, u, 1.0))


@pytest.mark.parametrize(("a1", "a2"), [(2.0, 0.5), (1.0, 1.0), (0.3, 0.0)])
def test_high_frequency_share_of_two_sinusoids(a1, a2):
    t = grid(1000)
    u = 0.7 + a1 * np.sin(2 * np.pi * 5 * t) + a2 * np.sin(2 * np.pi * 200 * t)
    share = metrics.high_frequency_power_share(t, u, cutoff_hz=50.0)
    assert share == pytest.approx(a2**2 / (a1**2 + a2**2), abs=1e-12)


def test_high_frequency_share_over_steady_part_per_column():
    t = grid(1000)
    steady = t >= 0.4  # 600 samples: 5 Hz and 200 Hz fall on FFT bins
    right = np.where(
        steady, np.sin(2 * np.pi * 5 * t), 50 * np.sin(2 * np.pi * 300 * t)
    )
    left = 3 * np.cos(2 * np.pi * 5 * t) + 1 * np.sin(2 * np.pi * 200 * t + 0.3)
    share = metrics.high_frequency_power_share(
        t, np.column_stack([right, left]), 0.4, 50.0
    )
    assert share == pytest.approx([0.0, 1.0 / 10.0], abs=1e-12)


def test_high_frequency_share_cutoff_is_exclusive():
    t = grid(1000)
    u = np.sin(2 * np.pi * 50 * t)
    assert metrics.high_frequency_power_share(t, u, cutoff_hz=50.0) == pytest.approx(
        0.0, abs=1e-12
    )
    assert metrics.high_frequency_power_share(t, u, cutoff_hz=49.0) == pytest.approx(
        1.0
    )


def test_high_frequency_share_undefined_cases():
    t = grid(10)
    assert math.isnan(metrics.high_frequency_power_share(t, np.full(10, 2.0)))
    assert math.isnan(metrics.high_frequency_power_share(t, np.arange(10.0), 0.009))


def test_high_frequency_share_requires_uniform_sampling():
    t = grid(10)
    t[5] += 2e-4
    with pytest.raises(ValueError, match=r"t must be uniformly sampled.*0\.0008"):
        metrics.high_frequency_power_share(t, np.arange(10.0))
    # only the window counts
    share = metrics.high_frequency_power_share(t, np.arange(10.0), t[6])
    assert 0.0 <= share <= 1.0


# --- peaks, saturation, slip, BEL approximation error ---------------------------


def test_peak_abs_and_peak_slip():
    u = np.array([[1.0, -2.0], [-3.0, 0.5]])
    assert metrics.peak_abs(u) == [3.0, 2.0]
    assert metrics.peak_abs(np.array([-0.25, 0.1])) == 0.25
    assert metrics.peak_wheel_slip(np.array([[0.0, -0.4], [0.2, 0.1]])) == [0.2, 0.4]
    assert all(math.isnan(v) for v in metrics.peak_abs(np.zeros((0, 2))))


def test_time_in_saturation_holds_each_flag_to_the_next_sample():
    t = np.array([0.0, 0.1, 0.3, 0.6, 1.0])
    flag = np.array([False, True, True, False, True])  # the last adds nothing
    assert metrics.time_in_saturation(t, flag) == pytest.approx(0.2 + 0.3)
    both = np.column_stack([flag, [1, 0, 0, 0.4, 0]])
    assert metrics.time_in_saturation(t, both) == pytest.approx([0.5, 0.1])
    assert metrics.time_in_saturation(t[:1], flag[:1]) == 0.0


def test_first_time_above():
    t = grid(5, 0.5)
    assert metrics.first_time_above(t, [0.0, 0.05, 0.06, 0.0, 1.0], 0.05) == 1.0
    assert metrics.first_time_above(t, np.zeros(5), 0.05) is None


def test_approximation_error_norm_and_rms():
    t = np.array([0.0, 1.0, 2.0])
    ec = np.array([[3.0, 4.0], [1.0, 1.0], [2.0, -1.0]])
    mo = np.array([[0.0, 0.0], [1.0, 1.0], [1.0, 0.0]])
    norm, rms = metrics.approximation_error(t, ec, mo)
    np.testing.assert_allclose(norm, [5.0, 0.0, math.sqrt(2.0)])
    assert rms == pytest.approx(math.sqrt(27.0 / 3.0))
    _, rms_late = metrics.approximation_error(t, ec, mo, 1.0)
    assert rms_late == pytest.approx(1.0)


# --- compute_metrics -----------------------------------------------------------------


def synthetic_run(n=4001):
    """A run with every answer known: see the comments."""
    t = grid(n)
    after = np.arange(n) >= 1000  # settles at t = 1 s
    err = np.where(after, 0.004, 0.3)
    q_r = np.column_stack([2 * np.cos(t), 2 * np.sin(t), t + np.pi / 2])
    q = q_r - np.column_stack([err * np.cos(0.7), err * np.sin(0.7), 0.1 * err])
    right = 1.0 + 0.1 * np.sin(2 * np.pi * 5 * t)  # TV 2 N·m/s, no power > 50 Hz
    left = -2.0 + 0.02 * np.sin(2 * np.pi * 250 * t)  # TV 20 N·m/s, all > 50 Hz
    left[0] = -5.0  # first command: the peak, outside the steady part
    saturated = np.zeros((n, 2))
    saturated[:100, 0] = 1.0
    saturated[50:200, 1] = 1.0  # any wheel: samples 0..199, 0.2 s
    slip = np.zeros((n, 2))
    slip[100:111, 0] = 0.3  # traction lost at t = 0.1 s
    slip[300, 1] = -0.5
    ec = np.tile([3.0, 4.0], (n, 1))
    mo = np.where(after[:, None], [2.4, 3.2], [0.0, 0.0])  # ||EC - MO|| 5, then 1
    e = np.column_stack(
        [
            terminal_error(t, 500, 0.5**2.5, 5.0, 3.0, 5.0),
            terminal_error(t, 500, -1.0, 5.0, 3.0, 5.0),
        ]
    )
    s = np.column_stack([sliding_variable(t, 500)] * 2)
    return {
        "t": t,
        "q": q,
        "q_r": q_r,
        "e": e,
        "s": s,
        "wheel_torque": np.column_stack([right, left]),
        "saturated": saturated,
        "wheel_slip": slip,
        "mo": mo,
        "ec": ec,
    }


def test_compute_metrics_on_synthetic_run():
    m = metrics.compute_metrics(synthetic_run())
    assert m["n_samples"] == 4001 and m["duration_s"] == pytest.approx(4.0)
    assert m["nonfinite_from_s"] is None
    assert m["settling_time_s"] == pytest.approx(1.0)
    assert m["steady_from_s"] == m["settling_time_s"]
    assert m["steady_from_source"] == "settled"
    assert m["rms_error_m"] == pytest.approx(0.004)
    assert m["iae_m_s"] == pytest.approx(0.004 * 3.0)
    assert m["final_error_m"] == pytest.approx(0.004)
    assert m["peak_torque_Nm"] == pytest.approx([1.1, 5.0])
    assert m["tv_rate_Nm_per_s"] == pytest.approx([2.0, 20.0])
    assert m["hf_power_share"] == pytest.approx([0.0, 1.0], abs=1e-4)
    assert m["time_saturated_s"] == pytest.approx(0.2)
    assert m["peak_slip_m_s"] == [0.3, 0.5]
    assert m["slip_onset_s"] == pytest.approx(0.1)
    assert m["bel_rms_approx_error"] == pytest.approx(1.0)
    assert m["bel_rms_approx_error_full"] == pytest.approx(
        math.sqrt((1000 * 25.0 + 3001 * 1.0) / 4001)
    )
    v, w = m["finite_time"]
    assert v["predicted_s"] == pytest.approx(0.25)
    assert w["predicted_s"] == pytest.approx(0.5)  # 0.5 |-1|^0.4
    # |e| <= 1e-3 (default e_tol): 0.5 (0.5 - 1e-3^0.4) after reaching
    assert v["measured_s"] == pytest.approx(0.5 * (0.5 - 1e-3**0.4), abs=DT)
    json.dumps(m)


def test_compute_metrics_given_steady_part_and_never_settling():
    run = synthetic_run()
    m = metrics.compute_metrics(run, steady_from=2.0)
    assert m["steady_from_s"] == 2.0 and m["steady_from_source"] == "given"
    assert m["iae_m_s"] == pytest.approx(0.004 * 2.0)
    assert m["tv_rate_Nm_per_s"] == pytest.approx([2.0, 20.0])

    m = metrics.compute_metrics(run, band=0.001)
    assert m["settling_time_s"] is None
    assert m["steady_from_source"] == "second_half"
    assert m["steady_from_s"] == pytest.approx(2.0)
    assert m["rms_error_m"] == pytest.approx(0.004)


def test_compute_metrics_without_optional_signals_and_from_attributes():
    run = synthetic_run()
    for name in ("saturated", "wheel_slip", "mo"):
        del run[name]
    run["ec"] = None
    m = metrics.compute_metrics(types.SimpleNamespace(**run))
    for name in (
        "time_saturated_s",
        "peak_slip_m_s",
        "slip_onset_s",
        "bel_rms_approx_error",
        "bel_rms_approx_error_full",
    ):
        assert m[name] is None
    assert m["settling_time_s"] == pytest.approx(1.0)


def test_compute_metrics_reads_npz(tmp_path):
    path = tmp_path / "run.npz"
    np.savez(path, **synthetic_run())
    with np.load(path) as loaded:
        m = metrics.compute_metrics(loaded)
    assert m["time_saturated_s"] == pytest.approx(0.2)


def test_compute_metrics_uses_the_finite_prefix_of_a_failed_run():
    run = synthetic_run()
    run["mo"][2500:] = np.nan  # BEL weights overflowed at 2.5 s
    run["wheel_torque"][2700:] = np.inf
    m = metrics.compute_metrics(run)
    assert m["n_samples"] == 2500
    assert m["nonfinite_from_s"] == pytest.approx(2.5)
    assert m["duration_s"] == pytest.approx(2.499)
    assert m["final_error_m"] == pytest.approx(0.004)
    assert m["bel_rms_approx_error"] == pytest.approx(1.0)
    json.dumps(m)


@pytest.mark.parametrize("n", [0, 1, 2, 3])
def test_compute_metrics_on_very_short_runs(n):
    m = metrics.compute_metrics({k: v[:n] for k, v in synthetic_run().items()})
    assert m["n_samples"] == n
    assert m["settling_time_s"] is None  # 0.3 m off: never within 1 cm
    if n == 0:
        assert math.isnan(m["duration_s"]) and math.isnan(m["rms_error_m"])
        assert math.isnan(m["final_error_m"]) and math.isnan(m["steady_from_s"])
        assert all(math.isnan(x) for x in m["peak_torque_Nm"])
        assert m["finite_time"] == [dict.fromkeys(metrics.FINITE_TIME_KEYS)] * 2
    else:
        assert m["final_error_m"] == pytest.approx(0.3)
        assert m["rms_error_m"] == pytest.approx(0.3)
        assert m["peak_torque_Nm"] == pytest.approx(
            [1.0 + 0.1 * np.sin(2 * np.pi * 5 * DT * (n - 1)), 5.0]
        )
    if n < 3:  # the second half of one or two samples is a single sample
        assert all(math.isnan(x) for x in m["tv_rate_Nm_per_s"])
        assert all(math.isnan(x) for x in m["hf_power_share"])
    json.dumps(m)


# --- bad input ----------------------------------------------------------------------


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (
            lambda: metrics.settling_time([0.0, 1.0, 2.0], [0.1, 0.2]),
            r"err must have as many rows as t has samples \(3\), got err.shape=\(2,\)",
        ),
        (
            lambda: metrics.rms_after([0.0, 1.0, 1.0], [0.1, 0.2, 0.3]),
            r"t must be strictly increasing, got t\[2\]=1.0 after t\[1\]=1.0",
        ),
        (
            lambda: metrics.settling_time([0.0, 1.0], [0.1, 0.2], -0.1),
            r"band must be a finite number >= 0, got band=-0.1",
        ),
        (
            lambda: metrics.iae_after([0.0, math.nan], [0.1, 0.2]),
            r"t must be finite, got t\[1\]=nan",
        ),
        (
            lambda: metrics.iae_after([[0.0, 1.0]], [0.1, 0.2]),
            r"t must be one-dimensional",
        ),
        (
            lambda: metrics.rms_after([0.0, 1.0], [0.1, 0.2], math.nan),
            r"t0 must be a finite number, got t0=nan",
        ),
        (
            lambda: metrics.high_frequency_power_share(
                [0.0, 1.0], [0.1, 0.2], cutoff_hz=0
            ),
            r"cutoff_hz must be a finite number > 0, got cutoff_hz=0",
        ),
        (
            lambda: metrics.position_error([0.0], [[1.0]], [[1.0, 2.0]]),
            r"q must have at least 2 columns, got q.shape=\(1, 1\)",
        ),
        (
            lambda: metrics.approximation_error([0.0], [[1.0, 2.0]], [[1.0]]),
            r"mo must have the shape of ec \(1, 2\), got mo.shape=\(1, 1\)",
        ),
        (
            lambda: metrics.finite_time_check(
                [0.0], [[0.0, 0.0]], [[0.0, 0.0]], 5, 5, 3, 0.1, 0.1
            ),
            r"alpha must be smaller than beta, got alpha=5.0, beta=3.0",
        ),
        (
            lambda: metrics.finite_time_check(
                [0.0], [[0.0, 0.0]], [[0.0, 0.0]], [5, 5, 5], 3, 5, 0.1, 0.1
            ),
            r"l must be a number or have one entry per channel \(2\), "
            r"got l=\[5, 5, 5\]",
        ),
        (
            lambda: metrics.finite_time_check([0.0], [0.0], [0.0], -1, 3, 5, 0.1, 0.1),
            r"l must be positive and finite, got l=-1",
        ),
        (
            lambda: metrics.finite_time_check([0.0], [0.0], [0.0], 5, 3, 5, 0.1, -1),
            r"e_tol must be a finite number >= 0, got e_tol=-1",
        ),
        (
            lambda: metrics.compute_metrics({"t": [0.0]}),
            r"result_like must contain the signal 'q'",
        ),
        (
            lambda: metrics.compute_metrics(synthetic_run(), steady_from="soon"),
            r"steady_from must be a finite number, got steady_from='soon'",
        ),
        (
            lambda: metrics.compute_metrics(
                {**synthetic_run(), "wheel_slip": np.zeros((3, 2))}
            ),
            r"wheel_slip must have as many rows as t has samples \(4001\)",
        ),
        (
            lambda: metrics.time_in_saturation([0.0, 1.0], ["yes", "no"]),
            r"saturated_flag must be an array of numbers",
        ),
    ],
)
def test_bad_input_names_argument_value_and_rule(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_side_slip_is_the_velocity_across_the_heading():
    # Along a circle of radius 2 at 1 rad/s (heading tangent): no side-slip,
    # exactly, whatever the sample period.
    t = np.linspace(0.0, 3.0, 301)
    circle = np.stack([2 * np.sin(t), 2 - 2 * np.cos(t), t], axis=1)
    assert metrics.peak_side_slip(t, circle) == pytest.approx(0.0, abs=1e-12)
    # Crabbing: heading 0 while moving in +y at 0.3 m/s and in x at 1 m/s,
    # then at heading π/2 moving in -x at 0.4 m/s (a lateral 0.4 m/s).
    crab = np.stack([t, 0.3 * t, np.zeros_like(t)], axis=1)
    assert metrics.peak_side_slip(t, crab) == pytest.approx(0.3)
    turned = np.stack([-0.4 * t, np.zeros_like(t), np.full_like(t, np.pi / 2)], 1)
    assert metrics.peak_side_slip(t, turned) == pytest.approx(0.4)


def test_time_slipping_and_side_slip_in_the_metrics():
    t = np.linspace(0.0, 2.0, 2001)  # 1 ms
    n = len(t)
    slip = np.zeros((n, 2))
    slip[(t >= 0.5) & (t < 0.75), 1] = 0.2  # 250 samples above 0.05 m/s
    q = np.stack([t, 0.1 * t, np.zeros(n)], axis=1)  # 0.1 m/s sideways
    run = {
        "t": t,
        "q": q,
        "q_r": q,
        "e": np.zeros((n, 2)),
        "s": np.zeros((n, 2)),
        "wheel_torque": np.zeros((n, 2)),
        "wheel_slip": slip,
    }
    m = metrics.compute_metrics(run, slip_threshold=0.05)
    assert m["time_slipping_s"] == pytest.approx(0.25)
    assert m["peak_side_slip_m_s"] == pytest.approx(0.1)
    assert m["peak_slip_m_s"] == [0.0, 0.2]
    del run["wheel_slip"]
    absent = metrics.compute_metrics(run)
    assert absent["time_slipping_s"] is None and absent["peak_side_slip_m_s"] is None
