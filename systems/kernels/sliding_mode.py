# cython: infer_types=True
"""The sliding-mode laws and the SMC and TSMC samples (eq. 18-21, 30, 41).

The equations, one function each, on pairs of doubles (channels [v, w]);
:mod:`drake_wmr.systems.sliding_mode` documents them in full (surfaces, the
bounded singular term, the digital integrator, anti-windup) and re-exports
them. :class:`SlidingModeKernel` is the sample every integrated-error
controller shares: forward-Euler integration of e (skipped while saturated
with anti-windup), ė = V_d − V, then the law's ``control``;
:class:`SmcKernel` and :class:`TsmcKernel` are its two laws.
"""

import cython
from cython.cimports.drake_wmr.systems.kernels.controller import ControllerKernel
from cython.cimports.libc.math import copysign, fabs, pow, sqrt

COMPILED = cython.compiled

INFINITY = cython.declare(cython.double, float("inf"))


def odd_power(x, alpha, beta):
    """Real odd power ``sign(x) |x|^(α/β)`` (NOTES item 4).

    Args:
        x: the base.
        alpha: numerator α of the exponent.
        beta: denominator β of the exponent.
    """
    return copysign(pow(fabs(x), alpha / beta), x)


def linear_surface(e, e_dot, l):  # noqa: E741
    """SMC's surface ``s = ė + l e``.

    Args:
        e: integrated velocity error, pair [m, rad].
        e_dot: its rate ė = V_d − V, pair [m/s, rad/s].
        l: surface slope, pair [1/s].

    Returns:
        s, pair [m/s, rad/s].
    """
    return (e_dot[0] + l[0] * e[0], e_dot[1] + l[1] * e[1])


def terminal_surface(e, e_dot, l, alpha, beta):  # noqa: E741
    """Eq. (18): ``s = ė + l e^(α/β)``.

    Args:
        e: integrated velocity error, pair [m, rad].
        e_dot: its rate ė = V_d − V, pair [m/s, rad/s].
        l: surface gain, pair (l e^(α/β) is a velocity).
        alpha: numerator α (odd).
        beta: denominator β (odd, > α).

    Returns:
        s, pair [m/s, rad/s].
    """
    return (
        e_dot[0] + l[0] * odd_power(e[0], alpha, beta),
        e_dot[1] + l[1] * odd_power(e[1], alpha, beta),
    )


def nonsingular_surface(e, e_dot, l, alpha, beta):  # noqa: E741
    """``s = e + (1/γ) ė^(β/α)``, γ = l^(β/α) (Feng, Yu, Man 2002).

    Args:
        e: integrated velocity error, pair [m, rad].
        e_dot: its rate ė = V_d − V, pair [m/s, rad/s].
        l: surface gain, pair.
        alpha: numerator α (odd).
        beta: denominator β (odd, α < β < 2α).

    Returns:
        s, pair [m, rad].
    """
    p = beta / alpha
    return (
        e[0] + odd_power(e_dot[0], beta, alpha) / pow(l[0], p),
        e[1] + odd_power(e_dot[1], beta, alpha) / pow(l[1], p),
    )


def terminal_singular_term(e, e_dot, l, alpha, beta, epsilon, limit):  # noqa: E741
    """``(α/β) l e^(α/β−1) ė`` with |e| floored at ε, clipped to ±limit (inf: none).

    Args:
        e: integrated velocity error, pair [m, rad].
        e_dot: its rate ė = V_d − V, pair [m/s, rad/s].
        l: surface gain, pair.
        alpha: numerator α (odd).
        beta: denominator β (odd, > α).
        epsilon: floor ε on |e| [m, rad] (> 0).
        limit: cap per channel [m/s², rad/s²], or infinity for no cap.

    Returns:
        The term, pair [m/s², rad/s²].
    """
    p = alpha / beta
    q = p - 1.0
    r0 = fabs(e[0])
    r1 = fabs(e[1])
    t0 = p * l[0] * pow(r0 if r0 > epsilon else epsilon, q) * e_dot[0]
    t1 = p * l[1] * pow(r1 if r1 > epsilon else epsilon, q) * e_dot[1]
    if limit != INFINITY:
        t0 = limit if t0 > limit else (-limit if t0 < -limit else t0)
        t1 = limit if t1 > limit else (-limit if t1 < -limit else t1)
    return (t0, t1)


def nonsingular_term(e_dot, l, alpha, beta):  # noqa: E741
    """``γ (α/β) ė^(2 − β/α)`` of the nonsingular equivalent control.

    Args:
        e_dot: velocity error ė = V_d − V, pair [m/s, rad/s].
        l: surface gain, pair (γ = l^(β/α)).
        alpha: numerator α (odd).
        beta: denominator β (odd, α < β < 2α).

    Returns:
        The term, pair [m/s², rad/s²].
    """
    p = beta / alpha
    c = alpha / beta
    k = 2 * alpha - beta
    return (
        pow(l[0], p) * c * odd_power(e_dot[0], k, alpha),
        pow(l[1], p) * c * odd_power(e_dot[1], k, alpha),
    )


def sign_switching(s, rho):
    """Eq. (21)/(30): ``τ̄_s = ρ sgn(s)`` (0 where s is exactly 0).

    Args:
        s: sliding variable, pair.
        rho: switching gain ρ, pair [N, N·m].

    Returns:
        τ̄_s, pair [N, N·m].
    """
    s0, s1 = s
    rho0, rho1 = rho
    return (
        rho0 if s0 > 0.0 else (-rho0 if s0 < 0.0 else 0.0),
        rho1 if s1 > 0.0 else (-rho1 if s1 < 0.0 else 0.0),
    )


class NominalModel:
    """The nominal model ``M̄0 V̇ + C̄0 V = τ̄`` as doubles (from a NominalDynamics).

    Args:
        model: a :class:`~drake_wmr.systems.sliding_mode.NominalDynamics`.
    """

    def __init__(self, model):
        (self.m00, self.m01), (self.m10, self.m11) = model.M0
        (self.i00, self.i01), (self.i10, self.i11) = model.M0_inverse
        self.inverse_norm = model.M0_inverse_norm
        self.has_C0 = model.C0 is not None
        C0 = model.C0 if model.C0 is not None else ((0.0, 0.0), (0.0, 0.0))
        (self.c00, self.c01), (self.c10, self.c11) = C0

    def force(self, acceleration, V):
        """``M̄0 a + C̄0 V`` (eq. 13), the C̄0 term only where there is one.

        Args:
            acceleration: a, pair [m/s², rad/s²].
            V: velocity [v, w], pair [m/s, rad/s] (used only with a C̄0).

        Returns:
            τ̄, pair [N, N·m].
        """
        a0, a1 = acceleration
        if not self.has_C0:
            return (self.m00 * a0 + self.m01 * a1, self.m10 * a0 + self.m11 * a1)
        v0, v1 = V
        return (
            self.m00 * a0 + self.m01 * a1 + self.c00 * v0 + self.c01 * v1,
            self.m10 * a0 + self.m11 * a1 + self.c10 * v0 + self.c11 * v1,
        )

    def smoothed_switching(self, s, rho0, eta):
        """Eq. (41) read as NOTES item 8: ``ρ0 u ‖s‖ ‖M̄0⁻¹‖ / max(‖u‖, η)²``.

        ``u = M̄0⁻ᵀ s``.

        Args:
            s: sliding variable, pair.
            rho0: switching gain ρ0, pair [N, N·m].
            eta: boundary η (> 0), in units of ‖u‖.

        Returns:
            τ̄_s, pair [N, N·m].
        """
        s0, s1 = s
        u0 = self.i00 * s0 + self.i10 * s1
        u1 = self.i01 * s0 + self.i11 * s1
        u_squared = u0 * u0 + u1 * u1
        if u_squared < eta * eta:
            u_squared = eta * eta
        gain = sqrt(s0 * s0 + s1 * s1) * self.inverse_norm / u_squared
        return (rho0[0] * u0 * gain, rho0[1] * u1 * gain)


class SlidingModeKernel(ControllerKernel):
    """The sample of a controller on the integrated error e (state ``[τ̄, e, ė, s]``).

    A subclass gives the law, :meth:`control`. Logged: e, s and τ̄ held
    before the sample; no learner.

    Args:
        model: the :class:`~drake_wmr.systems.sliding_mode.NominalDynamics`.
        gains: the law's gains (``anti_windup``, ``initial_e``; kept as
            ``gains``).
        control_period: the sample period h [s].
    """

    def __init__(self, model, gains, control_period):
        super().__init__(8, float(control_period))
        self.nominal = NominalModel(model)
        self.model = model
        self.gains = gains
        self.anti_windup = bool(gains.anti_windup)
        self.initial_e0, self.initial_e1 = (float(x) for x in gains.initial_e)
        # Whether the sample adds the input mo to τ̄ (BEL-TSMC's TSMC, eq. 28).
        self.compensated = False
        # The switching term fitted to the torque limit (fit_switching).
        self.fitted = False
        self.j00 = 0.0
        self.j01 = 0.0
        self.j10 = 0.0
        self.j11 = 0.0
        self.switching_limit = INFINITY
        self.mo0 = 0.0
        self.mo1 = 0.0

    def fit_switching(self, B_inverse, limit):
        """Keep the feedback's wheel torques within ``limit`` from now on.

        The law's feedback τ̄_fb (the part acting on s and ė: the switching
        term, the gain terms M̄0 l ė of SMC, M̄0 (K_p s + singular term) of
        TSMC, and a compensation ``mo`` added to τ̄: BEL's MO) is scaled by
        ``κ = min(1, limit / max_i |(B̄⁻¹ τ̄_fb)_i|)``, one factor for both
        channels (its direction kept); the feedforward M̄0 V̇_d + C̄0 V is
        left whole: see :meth:`fitted_switching`.

        Args:
            B_inverse: B̄⁻¹ as four floats, row-major.
            limit: the largest wheel torque the switching term may ask for
                [N m] (> 0).
        """
        self.j00, self.j01, self.j10, self.j11 = (float(x) for x in B_inverse)
        self.switching_limit = float(limit)
        self.fitted = True

    def fitted_switching(self, f_s, m_s):
        """The feedback ``(F, M)``, scaled to the limit if fitted.

        Args:
            f_s, m_s: the feedback τ̄_fb = [F, M] of the law [N, N m].
        """
        if not self.fitted:
            return f_s, m_s
        t0 = fabs(self.j00 * f_s + self.j01 * m_s)
        t1 = fabs(self.j10 * f_s + self.j11 * m_s)
        peak = t0 if t0 > t1 else t1
        if peak <= self.switching_limit:
            return f_s, m_s
        k = self.switching_limit / peak
        return f_s * k, m_s * k

    def initial_state(self) -> list[float]:
        """τ̄ = 0, e = ``gains.initial_e``, ė = 0, s = 0."""
        return [0.0, 0.0, self.initial_e0, self.initial_e1, 0.0, 0.0, 0.0, 0.0]

    def control(self, e, e_dot, V_d_dot, V):
        """The law: ``(s0, s1, F, M)`` (a subclass gives it).

        Args:
            e: integrated velocity error of this sample, pair [m, rad].
            e_dot: its rate ė = V_d − V, pair [m/s, rad/s].
            V_d_dot: V̇_d = Z̈_d, pair [m/s², rad/s²].
            V: measured velocity, pair [m/s, rad/s].

        Returns:
            ``(s0, s1, F, M)``: s and τ̄ = [F, M] [N, N·m].
        """
        raise NotImplementedError

    def update(self, e, e_dot, V_d, V_d_dot, V, saturated, has_mo, mo):
        """One sample of the integrator and the law, plus ``mo`` where given.

        Args:
            e: integrated velocity error held before the sample, pair [m, rad].
            e_dot: ė held before the sample, pair [m/s, rad/s].
            V_d: desired velocity now, pair [m/s, rad/s].
            V_d_dot: its derivative now, pair [m/s², rad/s²].
            V: measured velocity now, pair [m/s, rad/s].
            saturated: whether the torque held over the last period was
                limited (skips the integration with ``anti_windup``).
            has_mo: whether ``mo`` is added to τ̄.
            mo: the compensation added to τ̄ (BEL's MO, the observer's f̂),
                pair [N, N·m].

        Returns:
            ``(e0, e1, ė0, ė1, s0, s1, F, M)``, the new held values.
        """
        e0, e1 = e
        if not (saturated and self.anti_windup):
            e0 += self.period * e_dot[0]
            e1 += self.period * e_dot[1]
        d0 = V_d[0] - V[0]
        d1 = V_d[1] - V[1]
        # Fitted, the compensation is feedback too: fitted with the rest
        # (scratch for this call's control, not state).
        fit_mo = has_mo and self.fitted
        self.mo0 = mo[0] if fit_mo else 0.0
        self.mo1 = mo[1] if fit_mo else 0.0
        s0, s1, f, m = self.control((e0, e1), (d0, d1), V_d_dot, V)
        if has_mo and not fit_mo:
            f += mo[0]
            m += mo[1]
        return e0, e1, d0, d1, s0, s1, f, m

    def sample(self, x, u, xn, y):
        """One sample (see ``ControllerKernel.sample``).

        Args:
            x: the state before the sample, ``[τ̄, e, ė, s]``.
            u: the inputs.
            xn: where the state after the sample goes.
            y: where the logged values go.
        """
        e0, e1, d0, d1, s0, s1, f, m = self.update(
            (x[2], x[3]), (x[4], x[5]), (u[0], u[1]), (u[2], u[3]), (u[4], u[5]),
            u[6] > 0.5, self.compensated, (u[9], u[10]),
        )  # fmt: skip
        write_state(xn, f, m, e0, e1, d0, d1, s0, s1)
        if self.compensated:
            write_logged(y, x, u[9], u[10], 0.0, 0.0)
        else:
            write_logged(y, x, 0.0, 0.0, 0.0, 0.0)


def write_state(xn, f, m, e0, e1, d0, d1, s0, s1):
    """The first eight entries of a new state: ``[τ̄, e, ė, s]``.

    Args:
        xn: the new state (at least eight doubles).
        f, m: τ̄ = [F, M] [N, N·m].
        e0, e1: integrated velocity error e [m, rad].
        d0, d1: its rate ė [m/s, rad/s].
        s0, s1: sliding variable s.
    """
    xn[0] = f
    xn[1] = m
    xn[2] = e0
    xn[3] = e1
    xn[4] = d0
    xn[5] = d1
    xn[6] = s0
    xn[7] = s1


def write_logged(y, x, mo0, mo1, ec0, ec1):
    """The logged e, s, τ̄ (held in ``x``), mo and ec; the weights zero.

    Args:
        y: where the logged values go (18 doubles).
        x: the state before the sample, starting ``[τ̄, e, ė, s]``.
        mo0, mo1: the estimate of the lumped uncertainty (MO, f̂) [N, N·m].
        ec0, ec1: what it estimates (EC) [N, N·m].
    """
    y[0] = x[2]
    y[1] = x[3]
    y[2] = x[6]
    y[3] = x[7]
    y[4] = x[0]
    y[5] = x[1]
    y[6] = mo0
    y[7] = mo1
    y[8] = ec0
    y[9] = ec1
    for i in range(10, 18):
        y[i] = 0.0


class SmcKernel(SlidingModeKernel):
    """SMC: ``s = ė + l e``, ``τ̄ = M̄0 (V̇_d + l ė) + C̄0 V + K_r sgn(s)``.

    Args:
        model: the nominal dynamics.
        gains: :class:`~drake_wmr.systems.sliding_mode.SmcGains`.
        control_period: the sample period h [s].
    """

    def __init__(self, model, gains, control_period):
        super().__init__(model, gains, control_period)
        self.l0, self.l1 = (float(x) for x in gains.l)
        self.K_r0, self.K_r1 = (float(x) for x in gains.K_r)

    def control(self, e, e_dot, V_d_dot, V):
        """SMC's law: ``(s0, s1, F, M)``.

        Args:
            e: integrated velocity error, pair [m, rad].
            e_dot: its rate ė = V_d − V, pair [m/s, rad/s].
            V_d_dot: V̇_d = Z̈_d, pair [m/s², rad/s²].
            V: measured velocity, pair [m/s, rad/s].

        Returns:
            ``(s0, s1, F, M)``: s [m/s, rad/s] and τ̄ = [F, M] [N, N·m].
        """
        l = (self.l0, self.l1)  # noqa: E741
        s = linear_surface(e, e_dot, l)
        f_s, m_s = sign_switching(s, (self.K_r0, self.K_r1))
        if self.fitted:  # feedforward whole, feedback fitted to the limit
            nominal = self.nominal
            a0 = l[0] * e_dot[0]
            a1 = l[1] * e_dot[1]
            fb0, fb1 = self.fitted_switching(
                nominal.m00 * a0 + nominal.m01 * a1 + f_s + self.mo0,
                nominal.m10 * a0 + nominal.m11 * a1 + m_s + self.mo1,
            )
            f, m = nominal.force(V_d_dot, V)
            return s[0], s[1], f + fb0, m + fb1
        f, m = self.nominal.force(
            (V_d_dot[0] + l[0] * e_dot[0], V_d_dot[1] + l[1] * e_dot[1]), V
        )
        return s[0], s[1], f + f_s, m + m_s


class TsmcKernel(SlidingModeKernel):
    """TSMC, eq. (18)-(21): ``τ̄ = τ̄0 + τ̄_s`` on the terminal or nonsingular surface.

    Args:
        model: the nominal dynamics.
        gains: :class:`~drake_wmr.systems.sliding_mode.TsmcGains`.
        control_period: the sample period h [s].
    """

    def __init__(self, model, gains, control_period):
        super().__init__(model, gains, control_period)
        self.l0, self.l1 = (float(x) for x in gains.l)
        self.K_p0, self.K_p1 = (float(x) for x in gains.K_p)
        self.rho0, self.rho1 = (float(x) for x in gains.rho)
        self.alpha = float(gains.alpha)
        self.beta = float(gains.beta)
        self.eta = float(gains.eta)
        self.epsilon = float(gains.singularity_epsilon)
        limit = gains.singular_term_limit
        self.term_limit = INFINITY if limit is None else float(limit)
        self.terminal = gains.surface == "terminal"
        self.sign = gains.switching == "sign"

    def equivalent_control(self, s, e, e_dot, V_d_dot, V):
        """τ̄0 of eq. (20)/(29) (terminal surface) or of the nonsingular one.

        ``M̄0 (V̇_d + K_p s + t) + C̄0 V`` with t the bounded singular term
        ``(α/β) l e^(α/β−1) ė`` or the nonsingular ``γ (α/β) ė^(2 − β/α)``.

        Args:
            s: sliding variable at (e, ė), pair [m/s, rad/s] ([m, rad] if
                nonsingular).
            e: integrated velocity error, pair [m, rad].
            e_dot: its rate ė = V_d − V, pair [m/s, rad/s].
            V_d_dot: V̇_d = Z̈_d, pair [m/s², rad/s²].
            V: measured velocity, pair [m/s, rad/s].

        Returns:
            τ̄0, pair [N, N·m].
        """
        t0, t1 = self.singular_term(e, e_dot)
        return self.nominal.force(
            (V_d_dot[0] + self.K_p0 * s[0] + t0, V_d_dot[1] + self.K_p1 * s[1] + t1),
            V,
        )

    def singular_term(self, e, e_dot):
        """The bounded ``(α/β) l e^(α/β−1) ė`` (terminal surface) or the
        nonsingular ``γ (α/β) ė^(2 − β/α)``, pair [m/s², rad/s²].

        Args:
            e: integrated velocity error, pair [m, rad].
            e_dot: its rate ė = V_d − V, pair [m/s, rad/s].
        """
        l = (self.l0, self.l1)  # noqa: E741
        if self.terminal:
            return terminal_singular_term(
                e, e_dot, l, self.alpha, self.beta, self.epsilon, self.term_limit
            )
        return nonsingular_term(e_dot, l, self.alpha, self.beta)

    def control(self, e, e_dot, V_d_dot, V):
        """TSMC's law, ``τ̄ = τ̄0 + τ̄_s``: ``(s0, s1, F, M)``.

        Args:
            e: integrated velocity error, pair [m, rad].
            e_dot: its rate ė = V_d − V, pair [m/s, rad/s].
            V_d_dot: V̇_d = Z̈_d, pair [m/s², rad/s²].
            V: measured velocity, pair [m/s, rad/s].

        Returns:
            ``(s0, s1, F, M)``: s [m/s, rad/s] ([m, rad] if nonsingular) and
            τ̄ = [F, M] [N, N·m].
        """
        l = (self.l0, self.l1)  # noqa: E741
        if self.terminal:
            s = terminal_surface(e, e_dot, l, self.alpha, self.beta)
        else:
            s = nonsingular_surface(e, e_dot, l, self.alpha, self.beta)
        if self.sign:
            f_s, m_s = sign_switching(s, (self.rho0, self.rho1))
        else:
            f_s, m_s = self.nominal.smoothed_switching(
                s, (self.rho0, self.rho1), self.eta
            )
        if self.fitted:  # feedforward whole, feedback fitted to the limit
            nominal = self.nominal
            t0, t1 = self.singular_term(e, e_dot)
            a0 = self.K_p0 * s[0] + t0
            a1 = self.K_p1 * s[1] + t1
            fb0, fb1 = self.fitted_switching(
                nominal.m00 * a0 + nominal.m01 * a1 + f_s + self.mo0,
                nominal.m10 * a0 + nominal.m11 * a1 + m_s + self.mo1,
            )
            f, m = nominal.force(V_d_dot, V)
            return s[0], s[1], f + fb0, m + fb1
        f, m = self.equivalent_control(s, e, e_dot, V_d_dot, V)
        return s[0], s[1], f + f_s, m + m_s


__all__ = [
    "NominalModel",
    "SlidingModeKernel",
    "SmcKernel",
    "TsmcKernel",
    "linear_surface",
    "nonsingular_surface",
    "nonsingular_term",
    "odd_power",
    "sign_switching",
    "terminal_singular_term",
    "terminal_surface",
    "write_logged",
    "write_state",
]
