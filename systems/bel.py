"""Brain emotional learning (BEL, eq. 1-5) and the BEL-TSMC controller (eq. 28-33).

The learner runs one independent BEL unit per control channel ``i`` (for the
robot: ``i`` in {v, w}) over that channel's sensory inputs ``j``
(``paper/NOTES.md`` item 6). With ``SI_ij`` the sensory input, ``EC_i`` the
emotional cue and ``G_A``, ``G_OC`` the amygdala and orbitofrontal weights
(channel x input):

    A_ij  = G_A,ij  SI_ij                                  (2)
    OC_ij = G_OC,ij SI_ij                                  (4)
    MO_i  = sum_j A_ij - sum_j OC_ij                       (1)
    dG_A,ij  = Gamma   SI_ij max(0, EC_i - sum_j A_ij)     (3)
    dG_OC,ij = Upsilon SI_ij (MO_i - EC_i)                 (5)

``dG`` is an increment per control sample, so the learning rates Gamma and
Upsilon are per-sample rates: they go with the sample period they were tuned
at (the paper's 0.15 and 0.03 with a 1 ms period here).

Stability of the step (``paper/NOTES.md``, last section). Both updates are
least-mean-squares steps: on a fixed SI each multiplies its own error by
``1 - rate |SI_i|^2``. Measured on a fixed SI and constant EC (the tests):
the orbitofrontal step (5) diverges once ``Upsilon |SI_i|^2 > 2``; the
amygdala step (3) overshoots EC once ``Gamma |SI_i|^2 > 2`` and then stops
(``max(0, .)``), leaving the orbitofrontal weights to cancel the overshoot.
With SI changing from sample to sample the overshoots need not cancel, so
``Gamma |SI_i|^2 < 2`` is the safe condition. Two options make the step
safe for any SI, next to the paper's raw step (the default):

- ``normalized_step``: divide channel i's increments by ``1 + |SI_i|^2``
  (normalized LMS: the effective rates stay below Gamma and Upsilon);
- ``weight_bound``: clip every weight to ``[-weight_bound, weight_bound]``.

The amygdala only learns while ``EC_i > sum_j A_ij``; from zero weights a
negative EC_i is learned by the orbitofrontal weights alone, at the slower
rate Upsilon.

BEL-TSMC (eq. 28-33) is :class:`BelTsmcController`: the terminal sliding mode
law of :mod:`drake_wmr.systems.sliding_mode` with the switching gain rho0, plus
the compensation ``tau_p = MO`` (31) of a 2 x 2 learner fed with

    SI = [mu1 e, mu2 e_dot]          (32), per channel
    EC = tau_bar - M0 Zddot          (33)

where ``Zddot = V_dot`` is the backward difference of the measured V over one
sample and ``tau_bar`` is the generalized force applied over that sample
(:class:`BelSignals`; the event ordering is in :class:`BelTsmcController`).

What the learner learns in closed loop (measured in ``tests/test_bel.py``).
With SI proportional to e and e_dot, ``MO = sum_j (G_A - G_OC)_ij SI_ij``
vanishes with the errors. Against a constant f (a double integrator with the
exact M0) EC equals f to 1e-12 at every sample, yet the TSMC's integrated
error e settles where the e-terms of (29) carry f (integral action), SI
shrinks to about 2e-5 and MO stays below 4 % of f during the transient and
near 1e-6 after it: the learner does not learn a persistent f, the TSMC
rejects it on its own. Learning f needs sensory inputs that do not vanish on
the sliding surface (DESIGN.md, "Where this is going").
"""

import dataclasses
from dataclasses import field

import numpy as np
from pydrake.systems.framework import (
    BasicVector,
    Context,
    Diagram,
    DiagramBuilder,
    LeafSystem,
)

from drake_wmr.systems.sliding_mode import TerminalSlidingModeController, TsmcGains
from drake_wmr.systems.validation import (
    fail,
    require,
    require_in_open_interval,
    require_positive,
)

__all__ = [
    "BelConfig",
    "BelSignals",
    "BelTsmcController",
    "BelTsmcGains",
    "BrainEmotionalLearner",
    "bel_output",
    "bel_update",
    "emotional_cue",
    "sensory_input",
]


# ----------------------------------------------------------------------------
# The laws (pure functions)
# ----------------------------------------------------------------------------


def bel_output(si, G_A, G_OC) -> np.ndarray:
    """Model output MO of eq. (1), (2), (4), per channel.

    ``A_ij = G_A,ij SI_ij`` (2), ``OC_ij = G_OC,ij SI_ij`` (4) and
    ``MO_i = sum_j A_ij - sum_j OC_ij`` (1).

    Args:
        si: sensory input ``SI``, shape ``(..., n_channels, n_inputs)``.
        G_A: amygdala weights, same shape as ``si``.
        G_OC: orbitofrontal weights, same shape as ``si``.

    Returns:
        ``MO``, shape ``(..., n_channels)``.
    """
    si = np.asarray(si, dtype=float)
    return np.sum((np.asarray(G_A) - np.asarray(G_OC)) * si, axis=-1)


def bel_update(
    si,
    ec,
    G_A,
    G_OC,
    gamma: float,
    upsilon: float,
    normalized: bool = False,
    weight_bound: float | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """One learning sample of eq. (3) and (5); returns the new ``(G_A, G_OC)``.

    Per channel i and input j, with A and MO evaluated at the current weights:

        dG_A,ij  = Gamma   SI_ij max(0, EC_i - sum_j A_ij)     (3)
        dG_OC,ij = Upsilon SI_ij (MO_i - EC_i)                 (5)

    The increments are per sample (``gamma``, ``upsilon`` are per-sample
    rates). With ``normalized`` the increments of channel i are divided by
    ``1 + |SI_i|^2`` (normalized LMS, stable for any SI); with
    ``weight_bound`` the new weights are clipped to ``[-bound, bound]``.

    Args:
        si: ``SI``, shape ``(..., n_channels, n_inputs)``.
        ec: emotional cue ``EC``, shape ``(..., n_channels)``.
        G_A, G_OC: current weights, shape of ``si``.
        gamma: amygdala learning rate Gamma (per sample).
        upsilon: orbitofrontal learning rate Upsilon (per sample).
        normalized: divide by ``1 + |SI_i|^2`` (not in the paper).
        weight_bound: clip bound on the weights, or None (not in the paper).
    """
    si = np.asarray(si, dtype=float)
    ec = np.asarray(ec, dtype=float)
    G_A = np.asarray(G_A, dtype=float)
    G_OC = np.asarray(G_OC, dtype=float)
    amygdala_sum = np.sum(G_A * si, axis=-1)
    mo = amygdala_sum - np.sum(G_OC * si, axis=-1)
    amygdala_gain = gamma * np.maximum(0.0, ec - amygdala_sum)
    orbitofrontal_gain = upsilon * (mo - ec)
    if normalized:
        scale = 1.0 / (1.0 + np.sum(si * si, axis=-1))
        amygdala_gain = amygdala_gain * scale
        orbitofrontal_gain = orbitofrontal_gain * scale
    new_G_A = G_A + amygdala_gain[..., np.newaxis] * si
    new_G_OC = G_OC + orbitofrontal_gain[..., np.newaxis] * si
    if weight_bound is not None:
        new_G_A = np.clip(new_G_A, -weight_bound, weight_bound)
        new_G_OC = np.clip(new_G_OC, -weight_bound, weight_bound)
    return new_G_A, new_G_OC


def sensory_input(e, e_dot, mu1: float, mu2: float) -> np.ndarray:
    """Sensory input of eq. (32), channel-major: ``[mu1 e_i, mu2 e_dot_i]`` per i.

    Args:
        e: integrated velocity error, shape ``(..., n_channels)``.
        e_dot: its rate ``V_d - V``, same shape.
        mu1, mu2: the weights of eq. (32), in (0, 1).

    Returns:
        ``SI``, shape ``(..., n_channels, 2)``; flatten it (channel-major) for
        the learner's ``si`` port.
    """
    return np.stack(
        (mu1 * np.asarray(e, dtype=float), mu2 * np.asarray(e_dot, dtype=float)),
        axis=-1,
    )


def emotional_cue(tau_bar, M0, V_dot) -> np.ndarray:
    """Emotional cue of eq. (33): ``EC = tau_bar - M0 Zddot`` with ``Zddot = V_dot``.

    With the model (26) ``M0 Zddot + f = tau_bar``, EC is the lumped
    uncertainty f seen through the measured acceleration.

    Args:
        tau_bar: applied generalized force ``[F, M]`` (N, N m), shape ``(..., 2)``.
        M0: nominal inertia, 2 x 2 (kg, kg m^2).
        V_dot: acceleration ``[v_dot, w_dot]`` (m/s^2, rad/s^2), shape ``(..., 2)``.
    """
    return np.asarray(tau_bar, dtype=float) - np.asarray(V_dot, dtype=float) @ (
        np.asarray(M0, dtype=float).T
    )


# ----------------------------------------------------------------------------
# Configuration
# ----------------------------------------------------------------------------


@dataclasses.dataclass
class BelConfig:
    """The BEL part of BEL-TSMC (eq. 1-5, 31-33); defaults are the paper's section 5.

    The learning rates are per-sample (``paper/NOTES.md`` item 6): Gamma and
    Upsilon go with ``control_period``. Changing the period without retuning
    the rates changes the learning speed per second.
    """

    # Weight of the integrated velocity error e in SI, eq. (32); in (0, 1).
    mu1: float = 0.3
    # Weight of the velocity error e_dot = V_d - V in SI, eq. (32); in (0, 1).
    mu2: float = 0.4
    # Amygdala learning rate Gamma, eq. (3), per sample; in (0, 1).
    gamma: float = 0.15
    # Orbitofrontal learning rate Upsilon, eq. (5), per sample; in (0, 1).
    upsilon: float = 0.03
    # Divide the increments by 1 + |SI_i|^2 (normalized LMS step; not in the paper).
    normalized_step: bool = False
    # Clip every weight to [-weight_bound, weight_bound], or None (not in the paper).
    weight_bound: float | None = None
    # Sample period of the learning update, s; Gamma and Upsilon go with it.
    control_period: float = 1e-3
    # Samples between the held force and the velocity change it causes, for EC
    # (33): 0 for a continuous plant (the ideal model), 1 for a discrete plant
    # stepping at the controller's instants (see BelSignals).
    ec_force_delay: int = 0

    def __post_init__(self):
        self.validate()

    def validate(self):
        require_in_open_interval("mu1", self.mu1, 0.0, 1.0)
        require_in_open_interval("mu2", self.mu2, 0.0, 1.0)
        require_in_open_interval("gamma", self.gamma, 0.0, 1.0)
        require_in_open_interval("upsilon", self.upsilon, 0.0, 1.0)
        require(
            isinstance(self.normalized_step, bool),
            "normalized_step",
            self.normalized_step,
            "be true or false",
        )
        if self.weight_bound is not None:
            require_positive("weight_bound", self.weight_bound)
        require_positive("control_period", self.control_period)
        require(
            self.ec_force_delay in (0, 1) and not isinstance(self.ec_force_delay, bool),
            "ec_force_delay",
            self.ec_force_delay,
            "be 0 or 1",
        )


# ----------------------------------------------------------------------------
# The learner
# ----------------------------------------------------------------------------


class BrainEmotionalLearner(LeafSystem):
    """A sampled brain emotional learner, eq. (1)-(5), ``n_channels x n_inputs``.

    Input ports:
        si: sensory input SI, size ``n_channels * n_inputs``, channel-major
            (``[SI_00, SI_01, ..., SI_10, ...]``), units of the user's signals.
        ec: emotional cue EC, size ``n_channels`` (for BEL-TSMC: N, N m).

    Output ports:
        mo: model output MO (1), size ``n_channels``, computed from the ``si``
            input and the weights in the state. It does NOT depend on ``ec``
            (declared prerequisites), so EC may be fed back from the applied
            force without an algebraic loop.
        G_A: amygdala weights, ``n_channels * n_inputs``, channel-major.
        G_OC: orbitofrontal weights, ``n_channels * n_inputs``, channel-major.

    State:
        One discrete group ``[G_A, G_OC]`` (each channel-major), initial value
        ``initial_G_A``, ``initial_G_OC`` (default zero). A periodic discrete
        update at ``period`` (first at t = 0) applies eq. (3) and (5) to the
        values of ``si`` and ``ec`` read at the sample instant.

    Parameters:
        n_channels, n_inputs: sizes (positive integers).
        gamma, upsilon: learning rates Gamma, Upsilon, per sample, in (0, 1).
        period: sample period, s.
        initial_G_A, initial_G_OC: initial weights, shape
            ``(n_channels, n_inputs)`` or flat channel-major; default zero.
        normalized_step: divide the increments by ``1 + |SI_i|^2``.
        weight_bound: clip the weights to ``[-weight_bound, weight_bound]``.

    The 2 x 2 case (the robot) runs a scalar per-step path; other sizes call
    :func:`bel_update`. Both give the same numbers.
    """

    def __init__(
        self,
        n_channels: int,
        n_inputs: int,
        gamma: float,
        upsilon: float,
        period: float,
        initial_G_A=None,
        initial_G_OC=None,
        normalized_step: bool = False,
        weight_bound: float | None = None,
    ):
        super().__init__()
        for name, value in (("n_channels", n_channels), ("n_inputs", n_inputs)):
            require(
                isinstance(value, (int, np.integer)) and value > 0,
                name,
                value,
                "be a positive integer",
            )
        require_in_open_interval("gamma", gamma, 0.0, 1.0)
        require_in_open_interval("upsilon", upsilon, 0.0, 1.0)
        require_positive("period", period)
        if weight_bound is not None:
            require_positive("weight_bound", weight_bound)
        self._n_channels = int(n_channels)
        self._n_inputs = int(n_inputs)
        self._size = self._n_channels * self._n_inputs
        self._gamma = float(gamma)
        self._upsilon = float(upsilon)
        self._period = float(period)
        self._normalized = bool(normalized_step)
        self._bound = None if weight_bound is None else float(weight_bound)

        initial = np.concatenate(
            (
                self._initial_weights("initial_G_A", initial_G_A),
                self._initial_weights("initial_G_OC", initial_G_OC),
            )
        )
        self._si = self.DeclareVectorInputPort(name="si", size=self._size)
        self._ec = self.DeclareVectorInputPort(name="ec", size=self._n_channels)
        self._weights = self.DeclareDiscreteState(BasicVector(initial))
        if self._n_channels == 2 and self._n_inputs == 2:
            calc_mo = _make_mo_2x2(self._si)
            update = _make_update_2x2(
                self._si,
                self._ec,
                self._gamma,
                self._upsilon,
                self._normalized,
                self._bound,
            )
        else:
            calc_mo, update = self._calc_mo, self._update
        self._mo = self.DeclareVectorOutputPort(
            name="mo",
            size=self._n_channels,
            calc=calc_mo,
            prerequisites_of_calc={
                self.input_port_ticket(self._si.get_index()),
                self.discrete_state_ticket(self._weights),
            },
        )
        self._G_A = self.DeclareVectorOutputPort(
            name="G_A",
            size=self._size,
            calc=self._calc_amygdala_weights,
            prerequisites_of_calc={self.discrete_state_ticket(self._weights)},
        )
        self._G_OC = self.DeclareVectorOutputPort(
            name="G_OC",
            size=self._size,
            calc=self._calc_orbitofrontal_weights,
            prerequisites_of_calc={self.discrete_state_ticket(self._weights)},
        )
        self.DeclarePeriodicDiscreteUpdateEvent(
            period_sec=self._period,
            offset_sec=0.0,
            update=update,
        )

    # -- ports ---------------------------------------------------------------

    def get_si_input_port(self):
        return self._si

    def get_ec_input_port(self):
        return self._ec

    def get_mo_output_port(self):
        return self._mo

    def get_G_A_output_port(self):
        return self._G_A

    def get_G_OC_output_port(self):
        return self._G_OC

    # -- parameters and state ------------------------------------------------

    @property
    def n_channels(self) -> int:
        return self._n_channels

    @property
    def n_inputs(self) -> int:
        return self._n_inputs

    @property
    def period(self) -> float:
        """Sample period of the learning update, s."""
        return self._period

    def amygdala_weights(self, context: Context) -> np.ndarray:
        """G_A in ``context``, shape ``(n_channels, n_inputs)`` (a copy)."""
        value = context.get_discrete_state(self._weights).get_value()
        return value[: self._size].reshape(self._n_channels, self._n_inputs).copy()

    def orbitofrontal_weights(self, context: Context) -> np.ndarray:
        """G_OC in ``context``, shape ``(n_channels, n_inputs)`` (a copy)."""
        value = context.get_discrete_state(self._weights).get_value()
        return value[self._size :].reshape(self._n_channels, self._n_inputs).copy()

    def set_weights(self, context: Context, G_A, G_OC) -> None:
        """Set G_A and G_OC in ``context``: shape ``(n_channels, n_inputs)`` or flat."""
        context.SetDiscreteState(
            self._weights,
            np.concatenate(
                (
                    self._initial_weights("G_A", G_A),
                    self._initial_weights("G_OC", G_OC),
                )
            ),
        )

    # -- helpers -------------------------------------------------------------

    def _initial_weights(self, name: str, value) -> np.ndarray:
        if value is None:
            return np.zeros(self._size)
        array = np.asarray(value, dtype=float)
        if array.size != self._size or array.ndim not in (1, 2):
            fail(
                name,
                value,
                f"have shape ({self._n_channels}, {self._n_inputs}) or "
                f"{self._size} entries",
            )
        if array.ndim == 2 and array.shape != (self._n_channels, self._n_inputs):
            fail(name, value, f"have shape ({self._n_channels}, {self._n_inputs})")
        if not np.all(np.isfinite(array)):
            fail(name, value, "contain only finite numbers")
        return array.reshape(-1)

    def _calc_amygdala_weights(self, context, output):
        value = context.get_discrete_state(self._weights).get_value()
        output.SetFromVector(value[: self._size])

    def _calc_orbitofrontal_weights(self, context, output):
        value = context.get_discrete_state(self._weights).get_value()
        output.SetFromVector(value[self._size :])

    # Generic path: any size, through the pure functions.

    def _calc_mo(self, context, output):
        shape = (self._n_channels, self._n_inputs)
        weights = context.get_discrete_state(self._weights).get_value()
        si = self._si.Eval(context).reshape(shape)
        output.SetFromVector(
            bel_output(
                si,
                weights[: self._size].reshape(shape),
                weights[self._size :].reshape(shape),
            )
        )

    def _update(self, context, discrete_state):
        shape = (self._n_channels, self._n_inputs)
        weights = context.get_discrete_state(self._weights).get_value()
        G_A, G_OC = bel_update(
            self._si.Eval(context).reshape(shape),
            self._ec.Eval(context),
            weights[: self._size].reshape(shape),
            weights[self._size :].reshape(shape),
            self._gamma,
            self._upsilon,
            normalized=self._normalized,
            weight_bound=self._bound,
        )
        discrete_state.get_mutable_vector(self._weights).SetFromVector(
            np.concatenate((G_A.reshape(-1), G_OC.reshape(-1)))
        )


# ----------------------------------------------------------------------------
# SI and EC of BEL-TSMC
# ----------------------------------------------------------------------------


class BelSignals(LeafSystem):
    """Sensory input (32) and emotional cue (33) of BEL-TSMC, two channels [v, w].

    Input ports:
        e (2): integrated velocity error ``[e_v, e_w]`` [m, rad] (TSMC output).
        e_dot (2): velocity error ``V_d - V`` [m/s, rad/s] (TSMC output).
        V (2): measured velocity ``[v, w]`` [m/s, rad/s].
        tau_applied (2, optional to connect): the generalized force ``[F, M]``
            [N, N m] the robot receives, e.g. ``WheelTorqueMap``'s
            ``applied_tau_bar`` (which accounts for saturation). When it is
            not connected, ``tau_bar`` is used.
        tau_bar (2): the controller's own held command [N, N m], the fallback.

    Output ports:
        si (4): ``SI = [mu1 e_v, mu2 e_dot_v, mu1 e_w, mu2 e_dot_w]`` (32),
            channel-major; depends on ``e`` and ``e_dot`` only.
        ec (2): ``EC = tau - M0 V_dot`` (33) [N, N m], with V_dot the backward
            difference ``(V_k - V_{k-1}) / h`` of the sampled velocity and tau
            the force that produced that change (see Timing).

    State:
        One discrete group ``[v_prev, w_prev, F_prev, M_prev, has_previous]``:
        V and the applied force sampled at the last sample instant, and 1 once
        there is one. A periodic update at ``period`` (first at t = 0) stores
        them. Before the first sample V_dot is taken as zero.

    Timing. Everything is read at a sample instant t_k before the updates of
    t_k (which is when the learner reads ``ec``). The controller's force
    computed at t_{k-1} is held over (t_{k-1}, t_k], so at t_k the applied
    force input still shows it. Which force moved V from V_{k-1} to V_k depends
    on the plant (``force_delay``):

    - ``force_delay = 0``: a continuous plant (the ideal reduced model) applies
      the held force over (t_{k-1}, t_k]: EC uses the force read now.
    - ``force_delay = 1``: a discrete plant stepping at the same instants (the
      MultibodyPlant with ``time_step = period``) reads the held force at
      t_{k-1} and uses it for its step to t_k, so V_k - V_{k-1} was produced by
      the force read one sample earlier: EC uses the stored ``F_prev, M_prev``.

    Paired this way, EC is the mean of the lumped uncertainty f of (26) over
    the last sample: an estimate of f delayed by about half a sample, and as
    noisy as the difference of V is. Between sample instants ``ec`` follows
    V(t) and is not meaningful.

    Parameters:
        M0: nominal inertia M0, 2 x 2 [kg, kg m^2].
        mu1, mu2: SI weights of (32), in (0, 1).
        period: sample period h [s].
        force_delay: 0 or 1, see Timing.
    """

    def __init__(self, M0, mu1: float, mu2: float, period: float, force_delay=0):
        super().__init__()
        M0 = np.asarray(M0, dtype=float)
        require(
            M0.shape == (2, 2) and bool(np.all(np.isfinite(M0))),
            "M0",
            M0.tolist(),
            "be a finite 2 x 2 matrix",
        )
        require_in_open_interval("mu1", mu1, 0.0, 1.0)
        require_in_open_interval("mu2", mu2, 0.0, 1.0)
        require_positive("period", period)
        require(force_delay in (0, 1), "force_delay", force_delay, "be 0 or 1")
        self._m = M0.ravel().tolist()  # m00, m01, m10, m11
        self._mu1 = float(mu1)
        self._mu2 = float(mu2)
        self._period = float(period)
        self._force_delay = int(force_delay)

        self._e = self.DeclareVectorInputPort(name="e", size=2)
        self._e_dot = self.DeclareVectorInputPort(name="e_dot", size=2)
        self._V = self.DeclareVectorInputPort(name="V", size=2)
        self._tau_applied = self.DeclareVectorInputPort(name="tau_applied", size=2)
        self._tau_bar = self.DeclareVectorInputPort(name="tau_bar", size=2)
        self._previous = self.DeclareDiscreteState(BasicVector(np.zeros(5)))
        self._si = self.DeclareVectorOutputPort(
            name="si",
            size=4,
            calc=_make_sensory_input(self._e, self._e_dot, self._mu1, self._mu2),
            prerequisites_of_calc={
                self.input_port_ticket(self._e.get_index()),
                self.input_port_ticket(self._e_dot.get_index()),
            },
        )
        ec_prerequisites = {
            self.input_port_ticket(self._V.get_index()),
            self.discrete_state_ticket(self._previous),
        }
        if self._force_delay == 0:
            ec_prerequisites |= {
                self.input_port_ticket(self._tau_applied.get_index()),
                self.input_port_ticket(self._tau_bar.get_index()),
            }
        self._ec = self.DeclareVectorOutputPort(
            name="ec",
            size=2,
            calc=_make_emotional_cue(
                self._V,
                self._tau_applied,
                self._tau_bar,
                self._m,
                self._period,
                self._force_delay,
            ),
            prerequisites_of_calc=ec_prerequisites,
        )
        self.DeclarePeriodicDiscreteUpdateEvent(
            period_sec=self._period,
            offset_sec=0.0,
            update=_make_store_sample(
                self._V, self._tau_applied, self._tau_bar, self._force_delay
            ),
        )

    def get_e_input_port(self):
        return self._e

    def get_e_dot_input_port(self):
        return self._e_dot

    def get_V_input_port(self):
        return self._V

    def get_tau_applied_input_port(self):
        return self._tau_applied

    def get_tau_bar_input_port(self):
        return self._tau_bar

    def get_si_output_port(self):
        return self._si

    def get_ec_output_port(self):
        return self._ec

    @property
    def force_delay(self) -> int:
        return self._force_delay


# ----------------------------------------------------------------------------
# BEL-TSMC
# ----------------------------------------------------------------------------


@dataclasses.dataclass
class BelTsmcGains(TsmcGains):
    """The TSMC part of BEL-TSMC, eq. (28)-(30), (41); paper section 5.

    The same fields as :class:`~drake_wmr.systems.sliding_mode.TsmcGains`
    (surface l, K_p, alpha, beta as the TSMC: "the parameters of the
    equivalent control input are chosen as the same as TSMC"), with two
    defaults changed: the switching gain is rho0 = 50 (``rho``) and the
    switching term is the smoothed eq. (41) with eta = 0.01 (the paper's
    Remark 4.3). ``switching = "sign"`` gives eq. (30), ``rho0 sgn(s)``.
    """

    # Switching gain rho0 of eq. (30)/(41), per channel [v, w], N and N m.
    rho: list[float] = field(default_factory=lambda: [50.0, 50.0])
    # Switching term: "smoothed" (eq. 41, the paper's BEL-TSMC) or "sign" (eq. 30).
    switching: str = "smoothed"


class BelTsmcController(Diagram):
    """BEL-TSMC, eq. (28)-(33): the TSMC law plus the learned compensation MO.

    ``tau_bar = tau_0 + tau_s + tau_p`` (28) with tau_0 of eq. (29) (eq. 20;
    C0 V is added only if ``C0`` is given), tau_s = rho0 sgn(s) (30) or the
    smoothed eq. (41), and ``tau_p = MO`` (31) of a 2 x 2 brain emotional
    learner with SI = [mu1 e, mu2 e_dot] (32) and EC = tau - M0 V_dot (33).

    Parts (each named in the diagram):
        ``tsmc``: :class:`TerminalSlidingModeController` with the ``mo`` input;
        ``bel_signals``: :class:`BelSignals`, SI and EC;
        ``learner``: :class:`BrainEmotionalLearner` (2 channels x 2 inputs),
        its ``mo`` output wired to the TSMC's ``mo`` input.

    Input ports:
        V_d (2): desired velocity [v, w] [m/s, rad/s].
        V_d_dot (2): its derivative [m/s^2, rad/s^2].
        V (2): measured velocity [m/s, rad/s] (to the TSMC and to EC).
        saturated (1, optional to connect): > 0.5 while the applied torque is
            limited; read by the TSMC only with ``anti_windup``.
        tau_applied (2, optional to connect): the generalized force the robot
            receives [N, N m] (``WheelTorqueMap``'s ``applied_tau_bar``); EC
            uses it. Left unconnected, EC uses this controller's own
            ``tau_bar``, which is right only while nothing limits the torque.

    Output ports:
        tau_bar (2): [F, M] [N, N m], held; includes MO.
        s, e, e_dot (2 each): the TSMC's sliding variable and errors, held.
        mo (2): MO of the learner [N, N m], from the held e, e_dot and weights.
        ec (2): EC [N, N m] (meaningful at the sample instants).
        si (4): SI, channel-major.
        G_A, G_OC (4 each): the learner's weights, channel-major.

    Event ordering. All three parts update at the same instants t_k = k h
    (h = ``control_period``, first at t = 0), and every update reads the
    values before the updates of t_k. Writing ``e_k, e_dot_k, tau_k`` for what
    the TSMC computes at t_k and ``G_k`` for the weights after the learning at
    t_k:

    - the TSMC at t_k adds ``MO(SI(e_{k-1}, e_dot_{k-1}), G_{k-1})``: the
      compensation lags the errors by one sample and uses the weights before
      this sample's learning;
    - the learner at t_k pairs ``SI(e_{k-1}, e_dot_{k-1})`` with
      ``EC_k = tau - M0 (V_k - V_{k-1}) / h``, the mean of f over
      (t_{k-1}, t_k] (``BelSignals``, ``bel_config.ec_force_delay``), so it
      learns from the errors at the start of the interval EC describes.

    A logger publishing at the sample instants records these pre-update values
    (what the updates of t_k read).

    ``mo`` depends on no input of this diagram (only on the TSMC's and the
    learner's state), so
    the loop EC <- applied force <- tau_bar <- MO has no algebraic loop; ``ec``
    has direct feedthrough from ``V`` and ``tau_applied`` (with
    ``ec_force_delay = 0``) but nothing depends on it within the sample.

    Parameters:
        M0: nominal inertia M0, 2 x 2 symmetric positive definite [kg, kg m^2].
        tsmc_gains: :class:`BelTsmcGains` (or ``TsmcGains``); default
            ``BelTsmcGains()``.
        bel_config: :class:`BelConfig`; default ``BelConfig()``. Its
            ``control_period`` must equal ``tsmc_gains.control_period``.
        C0: optional nominal 2 x 2 C0 (eq. 29 of the paper has none).
    """

    def __init__(
        self,
        M0,
        tsmc_gains: TsmcGains | None = None,
        bel_config: BelConfig | None = None,
        C0=None,
    ):
        super().__init__()
        tsmc_gains = BelTsmcGains() if tsmc_gains is None else tsmc_gains
        bel_config = BelConfig() if bel_config is None else bel_config
        tsmc_gains.validate()
        bel_config.validate()
        require(
            bel_config.control_period == tsmc_gains.control_period,
            "bel_config.control_period",
            bel_config.control_period,
            f"equal tsmc_gains.control_period ({tsmc_gains.control_period!r}): "
            "the learner runs at the controller's samples",
        )
        period = bel_config.control_period
        builder = DiagramBuilder()
        tsmc = builder.AddNamedSystem(
            "tsmc",
            TerminalSlidingModeController(
                M0, tsmc_gains, C0=C0, use_compensation_input=True
            ),
        )
        signals = builder.AddNamedSystem(
            "bel_signals",
            BelSignals(
                M0,
                bel_config.mu1,
                bel_config.mu2,
                period,
                force_delay=bel_config.ec_force_delay,
            ),
        )
        learner = builder.AddNamedSystem(
            "learner",
            BrainEmotionalLearner(
                2,
                2,
                gamma=bel_config.gamma,
                upsilon=bel_config.upsilon,
                period=period,
                normalized_step=bel_config.normalized_step,
                weight_bound=bel_config.weight_bound,
            ),
        )
        builder.Connect(tsmc.get_e_output_port(), signals.get_e_input_port())
        builder.Connect(tsmc.get_e_dot_output_port(), signals.get_e_dot_input_port())
        builder.Connect(
            tsmc.get_tau_bar_output_port(), signals.get_tau_bar_input_port()
        )
        builder.Connect(signals.get_si_output_port(), learner.get_si_input_port())
        builder.Connect(signals.get_ec_output_port(), learner.get_ec_input_port())
        builder.Connect(learner.get_mo_output_port(), tsmc.get_mo_input_port())

        builder.ExportInput(tsmc.get_V_d_input_port(), "V_d")
        builder.ExportInput(tsmc.get_V_d_dot_input_port(), "V_d_dot")
        V = builder.ExportInput(tsmc.get_V_input_port(), "V")
        builder.ConnectInput(V, signals.get_V_input_port())
        builder.ExportInput(tsmc.get_saturated_input_port(), "saturated")
        builder.ExportInput(signals.get_tau_applied_input_port(), "tau_applied")
        for port in ("tau_bar", "s", "e", "e_dot"):
            builder.ExportOutput(tsmc.GetOutputPort(port), port)
        builder.ExportOutput(learner.get_mo_output_port(), "mo")
        builder.ExportOutput(signals.get_ec_output_port(), "ec")
        builder.ExportOutput(signals.get_si_output_port(), "si")
        builder.ExportOutput(learner.get_G_A_output_port(), "G_A")
        builder.ExportOutput(learner.get_G_OC_output_port(), "G_OC")
        builder.BuildInto(self)

        self._tsmc = tsmc
        self._signals = signals
        self._learner = learner
        self._inputs = {
            name: self.GetInputPort(name)
            for name in ("V_d", "V_d_dot", "V", "saturated", "tau_applied")
        }
        self._outputs = {
            name: self.GetOutputPort(name)
            for name in ("tau_bar", "s", "e", "e_dot", "mo", "ec", "si", "G_A", "G_OC")
        }

    # -- parts ---------------------------------------------------------------

    def tsmc(self) -> TerminalSlidingModeController:
        """The TSMC law (named ``tsmc``)."""
        return self._tsmc

    def bel_signals(self) -> BelSignals:
        """The SI and EC system (named ``bel_signals``)."""
        return self._signals

    def learner(self) -> BrainEmotionalLearner:
        """The learner (named ``learner``); set its weights in its subcontext."""
        return self._learner

    # -- ports ---------------------------------------------------------------

    def get_V_d_input_port(self):
        return self._inputs["V_d"]

    def get_V_d_dot_input_port(self):
        return self._inputs["V_d_dot"]

    def get_V_input_port(self):
        return self._inputs["V"]

    def get_saturated_input_port(self):
        return self._inputs["saturated"]

    def get_tau_applied_input_port(self):
        return self._inputs["tau_applied"]

    def get_tau_bar_output_port(self):
        return self._outputs["tau_bar"]

    def get_s_output_port(self):
        return self._outputs["s"]

    def get_e_output_port(self):
        return self._outputs["e"]

    def get_e_dot_output_port(self):
        return self._outputs["e_dot"]

    def get_mo_output_port(self):
        return self._outputs["mo"]

    def get_ec_output_port(self):
        return self._outputs["ec"]

    def get_si_output_port(self):
        return self._outputs["si"]

    def get_G_A_output_port(self):
        return self._outputs["G_A"]

    def get_G_OC_output_port(self):
        return self._outputs["G_OC"]


# ----------------------------------------------------------------------------
# Scalar per-step paths (closures over floats: attribute access on a pydrake
# LeafSystem costs about 0.5 us per lookup). Tested to agree with the laws.
# ----------------------------------------------------------------------------


def _make_mo_2x2(si_port):
    """``mo`` of a 2 x 2 learner, eq. (1), (2), (4)."""
    eval_si = si_port.Eval

    def calc(context, output):
        s0, s1, s2, s3 = eval_si(context).tolist()
        a0, a1, a2, a3, o0, o1, o2, o3 = (
            context.get_discrete_state_vector().get_value().tolist()
        )
        value = output.get_mutable_value()
        value[0] = (a0 - o0) * s0 + (a1 - o1) * s1
        value[1] = (a2 - o2) * s2 + (a3 - o3) * s3

    return calc


def _make_update_2x2(si_port, ec_port, gamma, upsilon, normalized, bound):
    """The learning sample of a 2 x 2 learner, eq. (3), (5) (see :func:`bel_update`)."""
    eval_si = si_port.Eval
    eval_ec = ec_port.Eval

    def update(context, discrete_state):
        s0, s1, s2, s3 = eval_si(context).tolist()
        c0, c1 = eval_ec(context).tolist()
        # Drake hands the handler a copy of the current state: read and write it.
        weights = discrete_state.get_mutable_value()
        a0, a1, a2, a3, o0, o1, o2, o3 = weights.tolist()
        sum_a0 = a0 * s0 + a1 * s1
        sum_a1 = a2 * s2 + a3 * s3
        mo0 = sum_a0 - (o0 * s0 + o1 * s1)
        mo1 = sum_a1 - (o2 * s2 + o3 * s3)
        ka0 = c0 - sum_a0
        ka0 = gamma * ka0 if ka0 > 0.0 else 0.0
        ka1 = c1 - sum_a1
        ka1 = gamma * ka1 if ka1 > 0.0 else 0.0
        ko0 = upsilon * (mo0 - c0)
        ko1 = upsilon * (mo1 - c1)
        if normalized:
            n0 = 1.0 / (1.0 + s0 * s0 + s1 * s1)
            n1 = 1.0 / (1.0 + s2 * s2 + s3 * s3)
            ka0 *= n0
            ko0 *= n0
            ka1 *= n1
            ko1 *= n1
        new = [
            a0 + ka0 * s0,
            a1 + ka0 * s1,
            a2 + ka1 * s2,
            a3 + ka1 * s3,
            o0 + ko0 * s0,
            o1 + ko0 * s1,
            o2 + ko1 * s2,
            o3 + ko1 * s3,
        ]
        if bound is not None:
            new = [min(max(x, -bound), bound) for x in new]
        weights[:] = new

    return update


def _make_sensory_input(e_port, e_dot_port, mu1, mu2):
    """``si`` of :class:`BelSignals`, eq. (32), channel-major."""
    eval_e = e_port.Eval
    eval_e_dot = e_dot_port.Eval

    def calc(context, output):
        e_v, e_w = eval_e(context).tolist()
        d_v, d_w = eval_e_dot(context).tolist()
        value = output.get_mutable_value()
        value[0] = mu1 * e_v
        value[1] = mu2 * d_v
        value[2] = mu1 * e_w
        value[3] = mu2 * d_w

    return calc


def _make_applied_force(tau_applied_port, tau_bar_port):
    """``tau_applied`` if connected, else the controller's ``tau_bar``, as floats."""
    has_applied = tau_applied_port.HasValue
    eval_applied = tau_applied_port.Eval
    eval_tau_bar = tau_bar_port.Eval

    def applied_force(context):
        if has_applied(context):
            return eval_applied(context).tolist()
        return eval_tau_bar(context).tolist()

    return applied_force


def _make_emotional_cue(V_port, tau_applied_port, tau_bar_port, m, period, delay):
    """``ec`` of :class:`BelSignals`, eq. (33) with a backward-difference V_dot."""
    eval_V = V_port.Eval
    applied_force = _make_applied_force(tau_applied_port, tau_bar_port)
    m00, m01, m10, m11 = m

    def calc(context, output):
        v_prev, w_prev, force, moment, has_previous = (
            context.get_discrete_state_vector().get_value().tolist()
        )
        if delay == 0:
            force, moment = applied_force(context)
        if has_previous > 0.0:
            v, w = eval_V(context).tolist()
            v_dot = (v - v_prev) / period
            w_dot = (w - w_prev) / period
        else:
            v_dot = w_dot = 0.0
        value = output.get_mutable_value()
        value[0] = force - (m00 * v_dot + m01 * w_dot)
        value[1] = moment - (m10 * v_dot + m11 * w_dot)

    return calc


def _make_store_sample(V_port, tau_applied_port, tau_bar_port, delay):
    """The periodic update of :class:`BelSignals`: remember V (and the force)."""
    eval_V = V_port.Eval
    applied_force = _make_applied_force(tau_applied_port, tau_bar_port)

    def update(context, discrete_state):
        v, w = eval_V(context).tolist()
        previous = discrete_state.get_mutable_value()
        previous[0] = v
        previous[1] = w
        if delay == 1:
            previous[2], previous[3] = applied_force(context)
        previous[4] = 1.0

    return update
