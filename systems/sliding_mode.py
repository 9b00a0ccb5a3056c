"""Sliding-mode velocity controllers: the SMC baseline and the TSMC of eq. (18)-(21).

Both controllers act on the integrated velocity error of NOTES item 3,

    e = ∫ (V_d − V) dt,   ė = V_d − V,   ë = V̇_d − V̇,

per channel [v, w] (e in [m, rad], ė in [m/s, rad/s]), and output the
generalized force τ̄ = [F, M] in [N, N·m] for the nominal model
M̄0 V̇ + C̄0 V = τ̄ (eq. 13 without κ). All gains are diagonal matrices, given
as their two diagonal entries [v channel, w channel].

Laws (pure functions below, one per equation, on plain floats: two channels
as a pair, so the LeafSystems call them at every sample):

* Odd real power (NOTES item 4): ``odd_power(x, a, b) = sign(x) |x|^(a/b)``.
* SMC (the paper's baseline; it prints the surface, not the law):
  ``s = ė + l e`` and ``τ̄ = M̄0 (V̇_d + l ė) + C̄0 V + K_r sgn(s)``.
* TSMC, eq. (18)-(21): ``s = ė + l e^(α/β)``, ``τ̄ = τ̄0 + τ̄_s`` with
  ``τ̄0 = M̄0 (V̇_d + K_p s + (α/β) l |e|^(α/β−1) ė) + C̄0 V`` (eq. 20; eq. 29
  of BEL-TSMC is the same with C̄0 = 0) and ``τ̄_s = ρ sgn(s)`` (eq. 21/30) or
  the smoothed eq. (41).
* Optional nonsingular surface (Feng, Yu, Man 2002), not in the paper:
  ``s = e + l^(−β/α) ė^(β/α)``, see :func:`nonsingular_surface`.

The singular term. ``(α/β) l e^(α/β−1) ė`` is the time derivative of
``l e^(α/β)``; with α, β odd, ``e^(α/β−1) = |e|^(α/β−1)`` (α − β is even), which
is infinite at e = 0, and e(0) = 0 while ė(0) ≠ 0. It is bounded in two ways
(:func:`terminal_singular_term`):

1. ``|e|`` is floored at ``singularity_epsilon`` (default 1e-3 m or rad), so
   the term is at most ``(α/β) l ε^(α/β−1) |ė|`` = 47.5 |ė| 1/s with the
   paper's l = 5, α = 3, β = 5. The floor also keeps the sampled loop stable:
   this term is a feedback gain on ė, and with period h it must stay well
   below 2/h (at the default, 47.5 · 1e-3 = 0.05).
2. Optionally the whole term is saturated per channel at
   ``singular_term_limit`` (acceleration units, m/s² and rad/s²). The default
   is None (no cap): the floor alone is the smallest change to the paper's law
   (the paper-exact term is unbounded), so the ``paper`` scenario keeps it. A
   physically feasible scenario should set a cap (e.g. 50): the floored term
   alone still asks for a first command of about −180 N·m per wheel
   (NOTES, last section).

On the sliding surface s = 0 the term is the exact derivative and |e| > ε for
all but the last instants, so the finite-time result of eq. (34)/(40) is kept:
each channel reaches e = 0 at ``t_s = β / (l (β − α)) |e(t0)|^(1 − α/β)``
(:func:`terminal_convergence_time`).

Digital implementation. Each controller is a LeafSystem with a periodic
discrete update every ``control_period`` s (a constructor argument, default
1 ms; ``ControllerConfig.control_period`` in a TrackingController): a
:class:`~drake_wmr.systems.kernel_controller.KernelController` running the
law's kernel, the sample the fused loop runs. Discrete state (one group
``[τ̄_k, e_k, ė_k, s_k]``, held outputs, zero-order hold). At the sample
t_{k+1} the integrator first advances by forward Euler,
``e_{k+1} = e_k + h ė_k`` (h the period), then ``ė_{k+1} = V_d − V`` from the
sampled inputs, ``s_{k+1}`` and ``τ̄_{k+1}`` from the law. This is the same
sequence as "at t_k use e_k, then integrate", with the integration step done
at the start of the next sample so that the held output ``e`` is the one used
in ``s`` and ``τ̄``. At the first sample e = ``initial_e`` (the integrator
state starts at ``initial_e`` and ė at 0).

Anti-windup (not in the paper, off by default): conditional integration. When
``anti_windup`` is on and the optional input ``saturated`` (from
``WheelTorqueMap``) is above 0.5 at a sample, the integration step
``e_k → e_{k+1}`` is skipped. That input is read at t_{k+1} and reflects τ̄_k,
the command held over the step being integrated. Left unconnected it counts
as 0 (never saturated).
"""

import dataclasses
import math
from dataclasses import field

import numpy as np

from drake_wmr.systems.kernel_controller import KernelController
from drake_wmr.systems.kernels import sliding_mode as _kernel
from drake_wmr.systems.validation import (
    fail,
    require,
    require_choice,
    require_positive,
    require_vector,
)

SWITCHING_LAWS = ("sign", "smoothed")
SLIDING_SURFACES = ("terminal", "nonsingular")


# ---------------------------------------------------------------------------
# Configuration
# ---------------------------------------------------------------------------


@dataclasses.dataclass
class SmcGains:
    """Gains of the SMC baseline (linear surface s = ė + l e), paper section 5."""

    # Surface slope l, diagonal entries [v, w], 1/s.
    l: list[float] = field(default_factory=lambda: [5.0, 5.0])  # noqa: E741
    # Switching gain K_r, diagonal entries [v, w], N and N·m.
    K_r: list[float] = field(default_factory=lambda: [60.0, 60.0])
    # Conditional integration of e while the applied torque is saturated (not
    # in the paper; needs the `saturated` input connected).
    anti_windup: bool = False
    # Integrated velocity error e at t = 0, [m, rad] (NOTES item 3: zero).
    initial_e: list[float] = field(default_factory=lambda: [0.0, 0.0])

    def __post_init__(self):
        self.validate()

    def validate(self):
        _require_positive_pair("l", self.l)
        _require_positive_pair("K_r", self.K_r)
        _require_bool("anti_windup", self.anti_windup)
        require_vector("initial_e", self.initial_e, 2)


@dataclasses.dataclass
class TsmcGains:
    """Gains of the terminal sliding mode controller, eq. (18)-(21), (41).

    The defaults are the paper's TSMC (section 5). BEL-TSMC uses the same
    class with ``rho = [50, 50]`` (its ρ0) and ``switching = "smoothed"``.
    """

    # Surface gain l, diagonal entries [v, w]; l e^(α/β) is a velocity.
    l: list[float] = field(default_factory=lambda: [5.0, 5.0])  # noqa: E741
    # Reaching gain K_p, diagonal entries [v, w], 1/s (eq. 20).
    K_p: list[float] = field(default_factory=lambda: [4.0, 4.0])
    # Switching gain ρ (ρ0 of eq. 30/41), per channel [v, w], N and N·m; the
    # smoothed term (41) is multiplied by it element-wise (the paper's scalar
    # ρ0 when both entries are equal).
    rho: list[float] = field(default_factory=lambda: [60.0, 60.0])
    # Numerator α of the surface exponent α/β: a positive odd integer < β.
    alpha: int = 3
    # Denominator β of the surface exponent α/β: a positive odd integer.
    beta: int = 5
    # Switching term: "sign" (eq. 21/30) or "smoothed" (eq. 41).
    switching: str = "sign"
    # Boundary η of the smoothed switching term (41), in units of ‖M̄0⁻ᵀ s‖
    # (s is a velocity on the terminal surface, [m, rad] on the nonsingular).
    eta: float = 0.01
    # Sliding surface: "terminal" (eq. 18, the paper) or "nonsingular"
    # (Feng, Yu, Man 2002; needs β < 2α; same sliding dynamics).
    surface: str = "terminal"
    # Floor ε on |e| in the singular term (α/β) l |e|^(α/β−1) ė, [m, rad].
    singularity_epsilon: float = 1e-3
    # Optional cap on that term per channel, m/s² and rad/s²; None = no cap.
    singular_term_limit: float | None = None
    # Conditional integration of e while the applied torque is saturated (not
    # in the paper; needs the `saturated` input connected).
    anti_windup: bool = False
    # Integrated velocity error e at t = 0, [m, rad] (NOTES item 3: zero).
    initial_e: list[float] = field(default_factory=lambda: [0.0, 0.0])

    def __post_init__(self):
        self.validate()

    def validate(self):
        _require_positive_pair("l", self.l)
        _require_positive_pair("K_p", self.K_p)
        _require_positive_pair("rho", self.rho)
        require(
            _is_int(self.beta) and self.beta > 0 and self.beta % 2 == 1,
            "beta",
            self.beta,
            "be a positive odd integer",
        )
        require(
            _is_int(self.alpha) and self.alpha > 0,
            "alpha",
            self.alpha,
            "be a positive integer",
        )
        require(
            self.alpha % 2 == 1 and self.alpha < self.beta,
            "alpha",
            self.alpha,
            "be odd and smaller than beta",
        )
        require_choice("switching", self.switching, SWITCHING_LAWS)
        require_positive("eta", self.eta)
        require_choice("surface", self.surface, SLIDING_SURFACES)
        if self.surface == "nonsingular":
            require(
                self.beta < 2 * self.alpha,
                "beta",
                self.beta,
                "be smaller than 2*alpha for the nonsingular surface "
                f"(1 < beta/alpha < 2, alpha={self.alpha})",
            )
        require_positive("singularity_epsilon", self.singularity_epsilon)
        if self.singular_term_limit is not None:
            require_positive("singular_term_limit", self.singular_term_limit)
        _require_bool("anti_windup", self.anti_windup)
        require_vector("initial_e", self.initial_e, 2)


# ---------------------------------------------------------------------------
# Laws: pure functions on floats. A "pair" is the two channels [v, w] as any
# sequence of two floats (tuple, list, array); functions return tuples. They
# use the math module only: the LeafSystems call them at every sample.
# ---------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True, slots=True)
class NominalDynamics:
    """The nominal model ``M̄0 V̇ + C̄0 V = τ̄`` as floats, derived terms computed once.

    Build it with :func:`nominal_dynamics` (which validates M̄0 and C̄0). Matrices
    are row-major nested tuples ``((a00, a01), (a10, a11))``.
    """

    # Nominal inertia M̄0, symmetric positive definite [kg, kg·m²].
    M0: tuple[tuple[float, float], tuple[float, float]]
    # Nominal C̄0 (τ̄ gets + C̄0 V), or None for zero.
    C0: tuple[tuple[float, float], tuple[float, float]] | None
    # M̄0⁻¹, for the smoothed switching term (41).
    M0_inverse: tuple[tuple[float, float], tuple[float, float]]
    # Spectral norm ‖M̄0⁻¹‖, for (41).
    M0_inverse_norm: float


def nominal_dynamics(M0, C0=None) -> NominalDynamics:
    """Validate M̄0 (and C̄0) and precompute what the laws need from them.

    Args:
        M0: nominal inertia M̄0, 2x2 symmetric positive definite [kg, kg·m²].
        C0: optional nominal 2x2 C̄0 (τ̄ gets + C̄0 V); None means zero.

    Returns:
        A :class:`NominalDynamics`.
    """
    M0 = _validated_inertia(M0)
    C0 = None if C0 is None else _validated_matrix("C0", C0)
    M0_inverse = np.linalg.inv(M0)
    return NominalDynamics(
        M0=_nested(M0),
        C0=None if C0 is None else _nested(C0),
        M0_inverse=_nested(M0_inverse),
        M0_inverse_norm=float(np.linalg.norm(M0_inverse, 2)),
    )


# The equations on pairs are the kernels' (compiled from the same source where
# built): one implementation, re-exported here under the paper's names.
odd_power = _kernel.odd_power
linear_surface = _kernel.linear_surface
terminal_surface = _kernel.terminal_surface
nonsingular_surface = _kernel.nonsingular_surface
nonsingular_term = _kernel.nonsingular_term
sign_switching = _kernel.sign_switching


def terminal_singular_term(e, e_dot, l, alpha, beta, epsilon=1e-3, limit=None):  # noqa: E741
    """The singular term ``(α/β) l e^(α/β−1) ė`` of eq. (20)/(29), bounded.

    ``e^(α/β−1)`` is ``|e|^(α/β−1)`` (α − β is even), evaluated with ``|e|``
    floored at ``epsilon``; the result is then clipped to ``[−limit, limit]``
    per channel unless ``limit`` is None.

    Args:
        e: integrated velocity error, pair [m, rad].
        e_dot: its rate, pair [m/s, rad/s].
        l: surface gain, pair.
        alpha: numerator α (odd).
        beta: denominator β (odd, > α).
        epsilon: floor on |e| [m, rad] (> 0).
        limit: cap per channel [m/s², rad/s²], or None for no cap.

    Returns:
        The term, pair [m/s², rad/s²].
    """
    return _kernel.terminal_singular_term(
        e, e_dot, l, alpha, beta, epsilon, math.inf if limit is None else limit
    )


def nominal_force(acceleration, V, model: NominalDynamics):
    """``M̄0 a + C̄0 V``: the nominal model's force for an acceleration a (eq. 13).

    Args:
        acceleration: a, pair [m/s², rad/s²].
        V: velocity [v, w], pair [m/s, rad/s] (used only with a C̄0).
        model: the :class:`NominalDynamics`.

    Returns:
        τ̄, pair [N, N·m].
    """
    return _kernel.NominalModel(model).force(acceleration, V)


def smoothed_switching(s, model: NominalDynamics, rho0, eta):
    """Smoothed switching term, eq. (41), read as NOTES item 8.

    ``u = M̄0⁻ᵀ s``, ``τ̄_s = ρ0 u ‖s‖ ‖M̄0⁻¹‖ / max(‖u‖, η)²`` with ‖M̄0⁻¹‖ the
    spectral norm; ``rho0`` multiplies per channel (diag(ρ0); the paper's
    scalar ρ0 when both entries are equal). Continuous in s, including across
    ‖u‖ = η; for ‖u‖ ≥ η its size is ρ0 ‖s‖ ‖M̄0⁻¹‖ / ‖u‖.

    Args:
        s: sliding variable, pair.
        model: the :class:`NominalDynamics` (M̄0⁻¹ and its norm).
        rho0: switching gain ρ0, pair [N, N·m].
        eta: boundary η (> 0), in units of ‖u‖.

    Returns:
        τ̄_s, pair [N, N·m].
    """
    return _kernel.NominalModel(model).smoothed_switching(s, rho0, eta)


def sliding_mode_control(e, e_dot, V_d_dot, V, model: NominalDynamics, gains: SmcGains):
    """SMC law ``τ̄ = M̄0 (V̇_d + l ė) + C̄0 V + K_r sgn(s)``, s = ė + l e.

    The paper names this baseline (K_r = 60 I, l = 5 I) but does not print its
    law; this is our reading, derived like eq. (20): with s = ė + l e,
    ṡ = ë + l ė = V̇_d − V̇ + l ė. Substituting the nominal model
    V̇ = M̄0⁻¹ (τ̄ − C̄0 V) and this τ̄ gives ṡ = −M̄0⁻¹ K_r sgn(s), so s reaches
    zero in finite time, after which e decays as e^(−l t).
    (:class:`~drake_wmr.systems.kernels.sliding_mode.SmcKernel`'s ``control``.)

    Args:
        e: integrated velocity error, pair [m, rad].
        e_dot: its rate ė = V_d − V, pair [m/s, rad/s].
        V_d_dot: V̇_d = Z̈_d, pair [m/s², rad/s²].
        V: measured velocity, pair [m/s, rad/s].
        model: the :class:`NominalDynamics`.
        gains: :class:`SmcGains` (l, K_r).

    Returns:
        ``(s, τ̄)``: two pairs, [m/s, rad/s] and [N, N·m].
    """
    s0, s1, f, m = _kernel.SmcKernel(model, gains, 1.0).control(e, e_dot, V_d_dot, V)
    return (s0, s1), (f, m)


def terminal_equivalent_control(s, e, e_dot, V_d_dot, V, model, gains: TsmcGains):
    """Equivalent control τ̄0 of eq. (20) (eq. 29 when the model has no C̄0).

    ``τ̄0 = M̄0 (V̇_d + K_p s + (α/β) l e^(α/β−1) ė) + C̄0 V`` with s of eq. (18)
    and the singular term bounded by :func:`terminal_singular_term`
    (``gains.singularity_epsilon``, ``gains.singular_term_limit``).

    Args:
        s: sliding variable of eq. (18) at (e, ė), pair [m/s, rad/s].
        e: integrated velocity error, pair [m, rad].
        e_dot: its rate ė = V_d − V, pair [m/s, rad/s].
        V_d_dot: V̇_d = Z̈_d, pair [m/s², rad/s²].
        V: measured velocity, pair [m/s, rad/s].
        model: the :class:`NominalDynamics`.
        gains: :class:`TsmcGains` (l, K_p, alpha, beta and the bounds).

    Returns:
        τ̄0, pair [N, N·m].
    """
    kernel = _kernel.TsmcKernel(
        model, dataclasses.replace(gains, surface="terminal"), 1.0
    )
    return kernel.equivalent_control(s, e, e_dot, V_d_dot, V)


def nonsingular_equivalent_control(s, e_dot, V_d_dot, V, model, gains: TsmcGains):
    """Equivalent control of the nonsingular surface (Feng, Yu, Man 2002).

    ``τ̄0 = M̄0 (V̇_d + K_p s + γ (α/β) ė^(2 − β/α)) + C̄0 V``, γ = l^(β/α).
    Derivation: ṡ = ė + (β/(αγ)) |ė|^(β/α−1) ë; the nominal model with
    τ̄ = τ̄0 + τ̄_s gives ë = −γ (α/β) ė^(2−β/α) − K_p s − M̄0⁻¹ τ̄_s, and the
    first part cancels ė, leaving ṡ = (β/(αγ)) |ė|^(β/α−1) (−K_p s − M̄0⁻¹ τ̄_s).

    Args:
        s: sliding variable of :func:`nonsingular_surface`, pair [m, rad].
        e_dot: velocity error ė = V_d − V, pair [m/s, rad/s].
        V_d_dot: V̇_d = Z̈_d, pair [m/s², rad/s²].
        V: measured velocity, pair [m/s, rad/s].
        model: the :class:`NominalDynamics`.
        gains: :class:`TsmcGains` (l, K_p, alpha, beta).

    Returns:
        τ̄0, pair [N, N·m].
    """
    kernel = _kernel.TsmcKernel(
        model, dataclasses.replace(gains, surface="nonsingular"), 1.0
    )
    return kernel.equivalent_control(s, (0.0, 0.0), e_dot, V_d_dot, V)


def terminal_sliding_mode_control(e, e_dot, V_d_dot, V, model, gains: TsmcGains):
    """The TSMC law, eq. (18)-(21): ``τ̄ = τ̄0 + τ̄_s`` (eq. 28-30, 41 for BEL-TSMC).

    The surface is eq. (18) (``gains.surface = "terminal"``, τ̄0 of
    :func:`terminal_equivalent_control`) or the nonsingular one (τ̄0 of
    :func:`nonsingular_equivalent_control`); τ̄_s is ``ρ sgn(s)``
    (``gains.switching = "sign"``) or eq. (41) (``"smoothed"``).
    (:class:`~drake_wmr.systems.kernels.sliding_mode.TsmcKernel`'s ``control``.)

    Args:
        e: integrated velocity error, pair [m, rad].
        e_dot: its rate ė = V_d − V, pair [m/s, rad/s].
        V_d_dot: V̇_d = Z̈_d, pair [m/s², rad/s²].
        V: measured velocity, pair [m/s, rad/s].
        model: the :class:`NominalDynamics`.
        gains: :class:`TsmcGains`.

    Returns:
        ``(s, τ̄)``: two pairs, s in [m/s, rad/s] ([m, rad] if nonsingular)
        and τ̄ in [N, N·m].
    """
    s0, s1, f, m = _kernel.TsmcKernel(model, gains, 1.0).control(e, e_dot, V_d_dot, V)
    return (s0, s1), (f, m)


def fit_switching(kernel, B_inverse, limit) -> bool:
    """Fit a controller kernel's feedback to the torque it may use.

    From then on the kernel's feedback τ̄_fb, the part of its law acting on
    s and ė, is scaled by one factor while the feedforward stays whole:

        SMC:   τ̄ = M̄0 V̇_d + C̄0 V + κ τ̄_fb,   τ̄_fb = M̄0 l ė + K_r sgn(s)
        TSMC:  τ̄ = M̄0 V̇_d + C̄0 V + κ τ̄_fb,
               τ̄_fb = M̄0 (K_p s + (α/β) l e^(α/β−1) ė) + τ̄_s
               (τ̄_s = ρ sgn(s), eq. 21/30, or eq. 41)
        BEL-TSMC, DOB-TSMC: their TSMC's τ̄_fb plus the compensation (MO,
               f̂) added to τ̄, fitted together
        κ = min(1, limit / max_i |(B̄⁻¹ τ̄_fb)_i|),

    so the feedback alone never asks a wheel for more than ``limit``, and
    neither the switching term nor the noise the gains amplify (ė of a noisy
    V, times the singular term's gain) turns into ±limit bang-bang. What it
    costs: the sliding condition s ṡ < 0 holds only against a lumped
    uncertainty the feedback can still dominate, |f| < κ ρ per channel for
    the switching part; in wheel torque, one that needs less than ``limit``
    per wheel beyond the feedforward (F up to 2 limit / r with both wheels
    alike, M up to 2 R limit / r turning). A larger uncertainty makes s
    settle at the boundary where the fitted feedback balances it, not zero.

    Args:
        kernel: a controller kernel (a sliding-mode one, or one holding its
            TSMC as ``tsmc``: BEL-TSMC, DOB-TSMC).
        B_inverse: B̄⁻¹ as four floats, row-major.
        limit: the wheel torque the switching term may ask for [N m].

    Returns:
        Whether the kernel has a switching term that was fitted (False for
        a law without one, e.g. super-twisting, computed torque's PD).
    """
    target = kernel
    if not isinstance(target, _kernel.SlidingModeKernel):
        target = getattr(kernel, "tsmc", None)
    if not isinstance(target, (_kernel.SmcKernel, _kernel.TsmcKernel)):
        return False
    require_positive("switching_limit", limit)
    target.fit_switching(B_inverse, limit)
    return True


def terminal_convergence_time(e0, l, alpha, beta):  # noqa: E741
    """Time to reach e = 0 from e0 on the sliding surface, eq. (34)/(40).

    ``t_s = β / (l (β − α)) |e0|^(1 − α/β)``, for one channel.

    Args:
        e0: integrated velocity error when the surface is reached, a float.
        l: surface gain of that channel (> 0).
        alpha: numerator α of the exponent.
        beta: denominator β of the exponent (> α).

    Returns:
        t_s [s], a float.
    """
    return beta / (l * (beta - alpha)) * abs(e0) ** (1.0 - alpha / beta)


# ---------------------------------------------------------------------------
# LeafSystems
# ---------------------------------------------------------------------------


class _SlidingModeSystem(KernelController):
    """A sliding-mode kernel as a LeafSystem, with the model and gains of it."""

    def __init__(self, model, gains, control_period, kernel_type):
        require_positive("control_period", control_period)
        self._model = model
        # A private copy of the gains, so that the law reads fixed values.
        self._gains = dataclasses.replace(gains)
        super().__init__(
            kernel_type(model, self._gains, float(control_period)), control_period
        )

    def nominal_inertia(self):
        """A copy of M̄0 (2x2 array)."""
        return np.array(self._model.M0)

    def nominal_dynamics(self) -> NominalDynamics:
        """The :class:`NominalDynamics` the law uses (immutable)."""
        return self._model

    def gains(self):
        """A copy of the gains."""
        return dataclasses.replace(self._gains)


class SlidingModeController(_SlidingModeSystem):
    """The paper's SMC baseline: s = ė + l e, τ̄ = M̄0 (V̇_d + l ė) + C̄0 V + K_r sgn(s).

    See :func:`sliding_mode_control` for the law and its derivation (our
    reading: the paper does not print it) and the module docstring for the
    sampling scheme. A :class:`~drake_wmr.systems.kernel_controller.KernelController`
    running :class:`~drake_wmr.systems.kernels.sliding_mode.SmcKernel` (the
    sample the fused loop runs), with its ports and its state
    ``[τ̄, e, ė, s]`` (one group of eight, updated every ``control_period``
    s from t = 0).

    Input ports:
        V_d (2): desired velocity [v, w] from the kinematic law, [m/s, rad/s].
        V_d_dot (2): its time derivative, [m/s², rad/s²].
        V (2): measured velocity [v, w], [m/s, rad/s].
        saturated (1, optional to connect): > 0.5 when the last applied torque
            was limited (``WheelTorqueMap``); read only if ``anti_windup``.
        tau_applied (2, optional, unused by this law).
    Output ports (held between samples):
        tau_bar (2): [F, M], [N, N·m].
        s (2): sliding variable, [m/s, rad/s].
        e (2): integrated velocity error used at this sample, [m, rad].
        e_dot (2): ė = V_d − V at this sample, [m/s, rad/s].
        logged (18) and its slices mo, ec, G_A, G_OC (zero for this law).

    Args:
        M0: nominal inertia M̄0, 2x2 symmetric positive definite [kg, kg·m²].
        gains: :class:`SmcGains`.
        control_period: sample period h of the digital controller [s].
        C0: optional nominal 2x2 C̄0 (τ̄ gets + C̄0 V); None means zero.
    """

    def __init__(self, M0, gains: SmcGains, *, control_period=1e-3, C0=None):
        gains.validate()
        super().__init__(
            nominal_dynamics(M0, C0), gains, control_period, _kernel.SmcKernel
        )


class TerminalSlidingModeController(_SlidingModeSystem):
    """TSMC of eq. (18)-(21), the switching term of eq. (21) or smoothed (41).

    ``τ̄ = M̄0 (V̇_d + K_p s + (α/β) l |e|^(α/β−1) ė) + C̄0 V + τ̄_s`` with
    ``s = ė + l e^(α/β)`` and ``τ̄_s = ρ sgn(s)`` (``switching="sign"``) or
    eq. (41) (``"smoothed"``), see :func:`terminal_sliding_mode_control`. The
    singular term is bounded by ``gains.singularity_epsilon`` (floor on |e|)
    and, if set, ``gains.singular_term_limit`` (per-channel cap), see the
    module docstring. With ``gains.surface = "nonsingular"`` it uses
    :func:`nonsingular_surface` and :func:`nonsingular_equivalent_control`
    instead (no singular term). A
    :class:`~drake_wmr.systems.kernel_controller.KernelController` running
    :class:`~drake_wmr.systems.kernels.sliding_mode.TsmcKernel`, state
    ``[τ̄, e, ė, s]``.

    With ``use_compensation_input=True`` it has an extra input ``mo`` (2,
    [N, N·m]) whose sampled value is added to τ̄ (the held ``tau_bar``
    includes it; ``logged`` logs it as mo): this is BEL-TSMC's
    τ̄ = τ̄0 + τ̄_s + τ̄_p, eq. (28), (31).

    Input ports:
        V_d (2): desired velocity [v, w] from the kinematic law, [m/s, rad/s].
        V_d_dot (2): its time derivative, [m/s², rad/s²].
        V (2): measured velocity [v, w], [m/s, rad/s].
        saturated (1, optional to connect): > 0.5 when the last applied torque
            was limited (``WheelTorqueMap``); read only if ``anti_windup``.
        tau_applied (2, optional, unused by this law).
        mo (2, only with use_compensation_input): compensation τ̄_p [N, N·m].
    Output ports (held between samples):
        tau_bar (2): [F, M], [N, N·m].
        s (2): sliding variable, [m/s, rad/s] ([m, rad] if nonsingular).
        e (2): integrated velocity error used at this sample, [m, rad].
        e_dot (2): ė = V_d − V at this sample, [m/s, rad/s].
        logged (18) and its slices mo, ec, G_A, G_OC.

    Args:
        M0: nominal inertia M̄0, 2x2 symmetric positive definite [kg, kg·m²].
        gains: :class:`TsmcGains`.
        control_period: sample period h of the digital controller [s].
        C0: optional nominal 2x2 C̄0 (τ̄ gets + C̄0 V); None means zero
            (eq. 29 of BEL-TSMC has no C̄0 term).
        use_compensation_input: declare the ``mo`` input.
    """

    def __init__(
        self,
        M0,
        gains: TsmcGains,
        *,
        control_period=1e-3,
        C0=None,
        use_compensation_input: bool = False,
    ):
        gains.validate()
        _require_bool("use_compensation_input", use_compensation_input)
        self._compensated = use_compensation_input
        super().__init__(
            nominal_dynamics(M0, C0), gains, control_period, self._tsmc_kernel
        )

    def _tsmc_kernel(self, model, gains, control_period):
        kernel = _kernel.TsmcKernel(model, gains, control_period)
        kernel.compensated = self._compensated
        return kernel


# ---------------------------------------------------------------------------
# Helpers
# ---------------------------------------------------------------------------


def _nested(matrix):
    """A 2x2 array as row-major nested tuples of floats."""
    return tuple(tuple(float(x) for x in row) for row in matrix)


def _is_int(value):
    return isinstance(value, int) and not isinstance(value, bool)


def _require_bool(name, value):
    require(isinstance(value, bool), name, value, "be true or false")


def _require_positive_pair(name, value):
    require_vector(name, value, 2)
    require(all(x > 0 for x in value), name, value, "contain only positive gains")


def _validated_matrix(name, value):
    try:
        matrix = np.array(value, dtype=float)
    except (TypeError, ValueError):
        fail(name, value, "be a 2x2 matrix of finite numbers")
    require(
        matrix.shape == (2, 2) and bool(np.all(np.isfinite(matrix))),
        name,
        value,
        "be a 2x2 matrix of finite numbers",
    )
    return matrix


def _validated_inertia(value):
    matrix = _validated_matrix("M0", value)
    symmetric = abs(matrix[0, 1] - matrix[1, 0]) <= 1e-12 * max(
        1.0, float(np.max(np.abs(matrix)))
    )
    require(
        symmetric and bool(np.all(np.linalg.eigvalsh(matrix) > 0.0)),
        "M0",
        matrix.tolist(),
        "be symmetric positive definite",
    )
    return matrix
