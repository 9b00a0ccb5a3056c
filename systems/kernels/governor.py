# cython: infer_types=True
"""What a reference asks of the nominal robot, and the governor that slows it.

:mod:`drake_wmr.systems.governor` documents both (the law, its reasons);
here are their per-sample laws, on doubles:

- :class:`NominalDemand`: the wheel torques the nominal model needs to follow
  V_r, V̇_r (eq. 8-9 with C̄ = 0, the centre of mass on the axle),

      τ̄ = M̄0 V̇_r,   τ = [τ_R, τ_L] = B̄⁻¹ τ̄,

  and the share of the friction circle each wheel uses, with the weight
  m g on the two wheels (N = m g / 2 each) and the centripetal force m v_r w_r
  shared alike:

      u_i = sqrt((τ_i / (r N))² + (v_r w_r / g)²) / μ      [μ g]

  ``ratio`` is the largest of |τ_i| / limit and u_i: above 1 the reference
  asks for more than the motors (or the traction-aware limit) give, or more
  than the floor holds.
- :class:`GovernedReference`: a reference kernel run on a time τ(t) that
  advances at a rate ṡ ∈ (0, 1] (the module named above gives the law).
"""

import cython
from cython.cimports.drake_wmr.systems.kernels.reference import ReferenceKernel
from cython.cimports.libc.math import fabs, floor, sqrt

COMPILED = cython.compiled

#: The slowest the governor goes: ṡ ≥ MIN_RATE.
MIN_RATE = cython.declare(cython.double, 0.05)

#: How many reference times ahead :meth:`GovernedReference.ahead` looks at,
#: and how far: HORIZON / recovery seconds, time for 1/ṡ to grow by HORIZON
#: (enough to slow from 1 to 1/(1 + HORIZON)).
LOOKAHEAD = cython.declare(cython.Py_ssize_t, 24)
HORIZON = cython.declare(cython.double, 3.0)


class NominalDemand:
    """The nominal robot's demand of a reference sample (module docstring).

    Args:
        M0: M̄0, four floats row-major [kg, kg m²].
        B_inverse: B̄⁻¹, four floats row-major.
        wheel_radius: r [m].
        mass: m, the robot's mass carried by the wheels [kg].
        gravity: g [m/s²].
        friction: μ, the floor the controllers are told.
        torque_limit: the per-wheel limit [N m] (0: none).
    """

    def __init__(self, M0, B_inverse, wheel_radius, mass, gravity, friction,
                 torque_limit):  # fmt: skip
        self.m00, self.m01, self.m10, self.m11 = (float(x) for x in M0)
        self.i00, self.i01, self.i10, self.i11 = (float(x) for x in B_inverse)
        self.r = float(wheel_radius)
        self.mass = float(mass)
        self.g = float(gravity)
        self.mu = float(friction)
        self.limit = float(torque_limit)
        self.load = 0.5 * self.mass * self.g  # N of one wheel

    def wheel_torques(self, v_dot, w_dot):
        """τ = B̄⁻¹ M̄0 V̇_r: ``(τ_R, τ_L)`` [N m].

        Args:
            v_dot, w_dot: V̇_r [m/s², rad/s²].
        """
        F = self.m00 * v_dot + self.m01 * w_dot
        M = self.m10 * v_dot + self.m11 * w_dot
        return self.i00 * F + self.i01 * M, self.i10 * F + self.i11 * M

    def friction_use(self, tau, v, w):
        """u of one wheel [μ g]: its longitudinal and lateral force in the circle.

        Args:
            tau: the wheel's torque [N m].
            v, w: V_r [m/s, rad/s].
        """
        longitudinal = tau / (self.r * self.load)
        lateral = v * w / self.g
        return sqrt(longitudinal * longitudinal + lateral * lateral) / self.mu

    def ratio(self, v, w, v_dot, w_dot, accel):
        """The largest of |τ_i| / limit (with a limit) and u_i [-], for
        V̇_r = V̇ + s̈ V with any |s̈| ≤ ``accel``: each |τ_i| taken as
        |τ_i(V̇)| + accel |τ_i(V)| (τ(a) = B̄⁻¹ M̄0 a); ``accel`` = 0: the
        sample's own demand.

        Args:
            v, w: V_r [m/s, rad/s].
            v_dot, w_dot: V̇_r [m/s², rad/s²].
            accel: the reserve for s̈ [1/s] (0: none).
        """
        t0, t1 = self.wheel_torques(v_dot, w_dot)
        if accel > 0.0:
            b0, b1 = self.wheel_torques(v, w)
            t0 = fabs(t0) + accel * fabs(b0)
            t1 = fabs(t1) + accel * fabs(b1)
        use = self.friction_use(t0, v, w)
        other = self.friction_use(t1, v, w)
        peak = use if use > other else other
        if self.limit > 0.0:
            torque = (fabs(t0) if fabs(t0) > fabs(t1) else fabs(t1)) / self.limit
            if torque > peak:
                peak = torque
        return peak


class GovernedReference(ReferenceKernel):
    """A reference kernel on the governed time τ(t); see the module named above.

    A pure function of t: the governor reads the reference and the nominal
    model only, never the robot, so ṡ at sample k follows from the samples
    before it alone. The kernel keeps the last sample it stepped to (a memo,
    as :class:`~drake_wmr.systems.trajectories.ReferenceTrajectory` keeps its
    last sample) and steps on from it, or from t = 0 for an earlier time.

    Args:
        inner: the reference's own kernel (a ReferenceKernel).
        demand: its :class:`NominalDemand`.
        h: the control period [s] (ṡ is chosen once per sample).
        margin: the share of the limits ṡ aims at, in (0, 1].
        recovery: a [1/s]: |s̈| ≤ a ṡ² (1/ṡ changes at most at a per second).
    """

    def __init__(self, inner, demand, h, margin, recovery):
        self.inner = inner
        self.demand = demand
        self.h = float(h)
        self.margin = float(margin)
        self.recovery = float(recovery)
        self.k = -1
        self.lag = 0.0
        self.rate = 1.0
        self.last_rate = 1.0
        self.min_rate = 1.0

    def target(self, tau):
        """ṡ* = min(1, sqrt(margin / ρ)) of the reference's own sample at τ,
        ρ its :meth:`NominalDemand.ratio` with the reserve ``recovery``.

        Args:
            tau: the reference time [s].
        """
        if cython.compiled:
            raw = cython.declare(cython.double[7])
        else:
            raw = [0.0] * 7
        self.inner.sample(tau, raw)
        ratio = self.demand.ratio(raw[3], raw[4], raw[5], raw[6], self.recovery)
        if ratio <= self.margin:
            return 1.0
        rate = sqrt(self.margin / ratio)
        return rate if rate > MIN_RATE else MIN_RATE

    def ahead(self, tau):
        """The highest ṡ from which ṡ can fall (1/ṡ rising at ``recovery``
        per second) to ṡ* at every reference time ahead: 1 over the largest
        of ``1/ṡ*(τ + Δ) − recovery·Δ`` over Δ = H (i/n)², i = 0..n,
        H = ``HORIZON``/recovery, n = ``LOOKAHEAD`` (denser near τ).

        Args:
            tau: the reference time [s].
        """
        horizon = HORIZON / self.recovery
        worst = 1.0 / self.target(tau)
        for i in range(1, LOOKAHEAD + 1):
            share = i / cython.cast(cython.double, LOOKAHEAD)
            delta = horizon * share * share
            bound = 1.0 / self.target(tau + delta) - self.recovery * delta
            if bound > worst:
                worst = bound
        return 1.0 / worst

    def advance(self, k):
        """Step the governor's memo to sample ``k`` (≥ 0).

        Args:
            k: the sample index.
        """
        if k < self.k or self.k < 0:
            self.k = 0
            self.lag = 0.0
            self.rate = self.ahead(0.0)
            self.last_rate = self.rate
            self.min_rate = self.rate
        h = self.h
        while self.k < k:
            # τ_{j+1} = τ_j + h ṡ_j, kept as the lag t − τ (0 while ṡ = 1).
            if self.rate != 1.0:
                self.lag = self.lag + h * (1.0 - self.rate)
            self.k = self.k + 1
            self.last_rate = self.rate
            cap = self.rate + h * self.recovery * self.rate * self.rate
            rate = self.ahead(self.k * h - self.lag)
            if rate > cap:
                rate = cap
            if rate > 1.0:
                rate = 1.0
            self.rate = rate
            if rate < self.min_rate:
                self.min_rate = rate

    def sample(self, t, out):
        """The governed reference at ``t`` into ``out`` (reference module docstring).

        q_r = q(τ), V_r = ṡ V(τ), V̇_r = ṡ² V'(τ) + s̈ V(τ), with s̈ the change
        of ṡ at this sample over h; at ṡ = 1 (and s̈ = 0) the reference's own
        sample, unchanged.

        Args:
            t: time [s] (before 0: the reference's own).
            out: 7 doubles.
        """
        if t < 0.0:
            self.inner.sample(t, out)
            return
        k = cython.cast(cython.Py_ssize_t, floor(t / self.h + 1e-6))
        if k != self.k:
            self.advance(k)
        rate = self.rate
        self.inner.sample(self.time_at(t, k), out)
        accel = (rate - self.last_rate) / self.h
        if rate == 1.0 and accel == 0.0:
            return
        v = out[3]
        w = out[4]
        out[3] = rate * v
        out[4] = rate * w
        out[5] = rate * rate * out[5] + accel * v
        out[6] = rate * rate * out[6] + accel * w

    def state(self, t):
        """``(τ, ṡ, lowest ṡ so far)`` at ``t`` ≥ 0 (after stepping there).

        Args:
            t: time [s].
        """
        k = cython.cast(cython.Py_ssize_t, floor(t / self.h + 1e-6))
        if k != self.k:
            self.advance(k)
        return self.time_at(t, k), self.rate, self.min_rate

    def time_at(self, t, k):
        """τ(t) within sample ``k`` (the memo stepped there): t while ṡ has
        stayed 1, else τ_k + (t − k h) ṡ_k.

        Args:
            t: time [s].
            k: its sample.
        """
        if self.lag == 0.0 and self.rate == 1.0:
            return t
        return (t - k * self.h) * self.rate + (k * self.h - self.lag)


def demand_peaks(reference, demand, h, samples):
    """The peaks of ``demand`` along ``reference`` at t = k h, k < ``samples``.

    Args:
        reference: a ReferenceKernel (a governed one included).
        demand: a :class:`NominalDemand`.
        h: the sample period [s].
        samples: how many samples, from t = 0.

    Returns:
        (max_i |τ_i| [N m], its first time [s], max_i u_i [μ g], its first
        time [s]); (−1, 0, −1, 0) for no samples.
    """
    if cython.compiled:
        out = cython.declare(cython.double[7])
    else:
        out = [0.0] * 7
    peak_torque = -1.0
    peak_use = -1.0
    torque_time = 0.0
    use_time = 0.0
    for k in range(samples):
        t = k * h
        reference.sample(t, out)
        t0, t1 = demand.wheel_torques(out[5], out[6])
        torque = fabs(t0) if fabs(t0) > fabs(t1) else fabs(t1)
        use = demand.friction_use(t0, out[3], out[4])
        other = demand.friction_use(t1, out[3], out[4])
        if other > use:
            use = other
        if torque > peak_torque:
            peak_torque = torque
            torque_time = t
        if use > peak_use:
            peak_use = use
            use_time = t
    return peak_torque, torque_time, peak_use, use_time


__all__ = ["GovernedReference", "NominalDemand", "demand_peaks"]
