"""BEL-TSMC (eq. 28-33): the TSMC law plus a brain emotional learner's compensation.

:class:`BelTsmcController` is the terminal sliding mode law of
:mod:`drake_wmr.systems.sliding_mode` with the switching gain rho0, plus the
compensation ``tau_p = MO`` (31) of a 2 x 2 learner
(:class:`~drake_wmr.systems.bel.BrainEmotionalLearner`, eq. 1-5) fed with

    SI = [mu1 e, mu2 e_dot]          (32), per channel
    EC = tau_bar - M0 Zddot          (33)

where ``Zddot = V_dot`` is the backward difference of the measured V over one
sample and ``tau_bar`` is the generalized force applied over that sample
(:class:`BelSignals`; the event ordering is in :class:`BelTsmcController`).
:func:`sensory_input` and :func:`emotional_cue` are the laws (32) and (33),
pure functions on floats; they, :class:`BelSignals` (at every sample) and
:class:`BelTsmcKernel` call the kernel's (:mod:`drake_wmr.systems.kernels.bel`),
where each law is written once.

What the learner learns in closed loop (measured in ``tests/test_bel_tsmc.py``).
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
from pydrake.systems.framework import BasicVector, Diagram, DiagramBuilder, LeafSystem

from drake_wmr.systems.bel import BrainEmotionalLearner
from drake_wmr.systems.kernels import bel as _kernel
from drake_wmr.systems.sliding_mode import TerminalSlidingModeController, TsmcGains
from drake_wmr.systems.validation import (
    require,
    require_choice,
    require_in_open_interval,
    require_nonnegative,
    require_positive,
)

__all__ = [
    "BelConfig",
    "BelSignals",
    "BelTsmcController",
    "BelTsmcGains",
    "emotional_cue",
    "sensory_input",
]


# ----------------------------------------------------------------------------
# The laws (pure functions on floats): the kernel's
# (drake_wmr.systems.kernels.bel), on the values as the user holds them
# ----------------------------------------------------------------------------


def sensory_input(e, e_dot, mu1: float, mu2: float) -> list[list[float]]:
    """Sensory input of eq. (32), channel-major: ``[mu1 e_i, mu2 e_dot_i]`` per i.

    (:func:`~drake_wmr.systems.kernels.bel.sensory_pair` per channel.)

    Args:
        e: integrated velocity error, ``n_channels`` floats [m, rad].
        e_dot: its rate ``V_d - V``, ``n_channels`` floats [m/s, rad/s].
        mu1: weight of e in (32), in (0, 1).
        mu2: weight of e_dot in (32), in (0, 1).

    Returns:
        ``SI``, ``n_channels`` rows ``[mu1 e_i, mu2 e_dot_i]``; flattened
        (channel-major) it is the learner's ``si`` input.
    """
    return [
        list(_kernel.sensory_pair(x, x_dot, mu1, mu2))
        for x, x_dot in zip(e, e_dot, strict=True)
    ]


def emotional_cue(tau_bar, M0, V_dot) -> tuple[float, float]:
    """Emotional cue of eq. (33): ``EC = tau_bar - M0 Zddot`` with ``Zddot = V_dot``.

    With the model (26) ``M0 Zddot + f = tau_bar``, EC is the lumped
    uncertainty f seen through the measured acceleration
    (:func:`~drake_wmr.systems.kernels.bel.emotional_cue`).

    Args:
        tau_bar: applied generalized force ``[F, M]``, two floats [N, N m].
        M0: nominal inertia, 2 x 2 rows of floats [kg, kg m^2].
        V_dot: acceleration ``[v_dot, w_dot]``, two floats [m/s^2, rad/s^2].

    Returns:
        ``EC``, a pair [N, N m].
    """
    return _kernel.emotional_cue(tau_bar, _flat_inertia(M0), V_dot)


#: The learner's sensory inputs: eq. (32), or inputs that persist (BelConfig).
SENSORY_INPUTS = _kernel.SENSORY_INPUTS

#: Names of :func:`uncertainty_inputs`, in order.
UNCERTAINTY_INPUTS = _kernel.UNCERTAINTY_INPUTS


def uncertainty_inputs(V_d, V_d_dot) -> list[list[float]]:
    """Sensory inputs that persist at zero error and that f depends on.

    The lumped uncertainty of M0 V̇ + f = τ̄ on this robot is, per channel, a
    model-error part proportional to the acceleration (≈ V̇_d once tracking),
    viscous drag (∝ v, w), the centre-of-mass terms of eq. (8) (∝ w², v w) and
    a disturbance (slowly varying: the bias). Every channel senses
    ``[1, v_d, w_d, v_d w_d, w_d², v̇_d, ẇ_d]`` (:data:`UNCERTAINTY_INPUTS`,
    :func:`~drake_wmr.systems.kernels.bel.uncertainty_row`):
    the command V_d stands for the velocity (equal once tracking), because a
    measured V would carry the same sensor noise as EC's difference of V, and
    that correlation biases the learning (the weights drift to their bound;
    measured). For the same reason :class:`BelTsmcKernel` passes V̇_d of two
    samples before (V̇_d contains the measured V; EC_k the noise of samples k
    and k − 1). MO, a weighted sum of these, can represent f where the paper's
    SI (which vanishes with the error) cannot.

    Args:
        V_d: the kinematic law's command [v_d, w_d], pair [m/s, rad/s].
        V_d_dot: its derivative (two samples before, in the kernel), pair
            [m/s², rad/s²].

    Returns:
        Two rows (channels v, w) of seven inputs each.
    """
    row = list(_kernel.uncertainty_row(V_d, V_d_dot))
    return [row, list(row)]


def sensory_rows(config: "BelConfig", e, e_dot, V_d, V_d_dot) -> list[list[float]]:
    """SI of the learner for ``config.inputs``: eq. (32) or :func:`uncertainty_inputs`.

    Args:
        config: the :class:`BelConfig`.
        e: the integrated error held since the last sample, pair.
        e_dot: the ė held since the last sample, pair.
        V_d: the command, pair.
        V_d_dot: the command's derivative, pair.
    """
    if config.inputs == "paper":
        return sensory_input(e, e_dot, config.mu1, config.mu2)
    return uncertainty_inputs(V_d, V_d_dot)


def sampled_emotional_cue(previous, V, force_now, M0, period, delay):
    """EC (33) at a sample instant from the stored sample, as :class:`BelSignals`.

    ``V_dot`` is the backward difference ``(V - V_prev) / h`` (zero before
    the first stored sample) and the force is ``force_now`` (``delay = 0``)
    or the stored one (``delay = 1``); see :class:`BelSignals`, Timing
    (:func:`~drake_wmr.systems.kernels.bel.sampled_emotional_cue`).

    Args:
        previous: the stored ``[v_prev, w_prev, F_prev, M_prev, has_previous]``.
        V: measured velocity now, pair [m/s, rad/s].
        force_now: the applied generalized force read now, pair [N, N m]
            (None will do with ``delay = 1``).
        M0: nominal inertia, 2 x 2 rows of floats [kg, kg m^2].
        period: the sample period h [s].
        delay: 0 or 1 (``ec_force_delay``).

    Returns:
        ``EC``, a pair [N, N m].
    """
    return _kernel.sampled_emotional_cue(
        previous, V, _force(force_now), _flat_inertia(M0), period, delay
    )


def stored_sample(previous, V, force_now, delay) -> list[float]:
    """The sample :class:`BelSignals` stores at an instant (its discrete update).

    (:func:`~drake_wmr.systems.kernels.bel.stored_sample`.)

    Args:
        previous: the stored sample before this instant (five floats).
        V: measured velocity now, pair [m/s, rad/s].
        force_now: the applied generalized force read now, pair [N, N m]
            (None will do with ``delay = 0``).
        delay: 0 or 1; with 1 the force is stored for the next EC.

    Returns:
        ``[v, w, F, M, 1.0]``, the force entries kept from ``previous`` when
        ``delay`` is 0.
    """
    return list(_kernel.stored_sample(previous, V, _force(force_now), delay))


def _flat_inertia(M0):
    """A 2 x 2 ``M0`` as the kernel's ``(m00, m01, m10, m11)``."""
    (m00, m01), (m10, m11) = M0
    return (m00, m01, m10, m11)


#: The force the EC laws do not read (``force_now`` given as None).
_NO_FORCE = (0.0, 0.0)


def _force(force_now):
    """``force_now``, or a placeholder where it is None (and not read)."""
    return _NO_FORCE if force_now is None else force_now


#: BEL-TSMC's sample (TSMC + SI/EC + learner) as one kernel: state
#: ``[τ̄, e, ė, s, G_A, G_OC, stored, ...]``
#: (:class:`drake_wmr.systems.kernels.bel.BelTsmcKernel`).
BelTsmcKernel = _kernel.BelTsmcKernel


# ----------------------------------------------------------------------------
# Configuration
# ----------------------------------------------------------------------------


@dataclasses.dataclass
class BelConfig:
    """The BEL part of BEL-TSMC (eq. 1-5, 31-33); defaults are the paper's section 5.

    The learning rates are per-sample (``paper/NOTES.md`` item 6): Gamma and
    Upsilon go with the controller's ``control_period`` (an argument of
    :class:`BelTsmcController`, ``ControllerConfig.control_period`` in a
    TrackingController). Changing the period without retuning the rates
    changes the learning speed per second.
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
    # Samples between the held force and the velocity change it causes, for EC
    # (33): 0 for a continuous plant (the ideal model), 1 for a discrete plant
    # stepping at the controller's instants (see BelSignals).
    ec_force_delay: int = 0
    # What the learner senses: "paper" (eq. 32, SI = [mu1 e, mu2 e_dot] per
    # channel) or "uncertainty" (inputs that persist at zero error and that
    # f depends on, :func:`uncertainty_inputs`; not in the paper).
    inputs: str = "paper"
    # Skip a channel's learning sample while |MO - EC| <= dead_zone [N, N m]
    # (the dead zone of robust adaptive laws; 0: always learn).
    dead_zone: float = 0.0
    # The σ-modification: each weight loses this share of itself per sample
    # (0: none), so weights the inputs do not determine decay instead of
    # drifting; in [0, 1).
    leakage: float = 0.0
    # Time constant of a first-order low-pass of EC before learning [s]
    # (0: none). EC differences the measured V over one sample, so velocity
    # noise reaches it amplified by M0 / h: a noisy V wants a filter.
    ec_filter: float = 0.0

    def __post_init__(self):
        self.validate()

    def validate(self):
        require_choice("inputs", self.inputs, SENSORY_INPUTS)
        require_nonnegative("dead_zone", self.dead_zone)
        require_nonnegative("leakage", self.leakage)
        require(self.leakage < 1.0, "leakage", self.leakage, "be below 1")
        require_nonnegative("ec_filter", self.ec_filter)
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
        require(
            self.ec_force_delay in (0, 1) and not isinstance(self.ec_force_delay, bool),
            "ec_force_delay",
            self.ec_force_delay,
            "be 0 or 1",
        )


# ----------------------------------------------------------------------------
# SI and EC of BEL-TSMC
# ----------------------------------------------------------------------------


class BelSignals(LeafSystem):
    """Sensory input and emotional cue (33) of BEL-TSMC, two channels [v, w].

    Input ports:
        e (2): integrated velocity error ``[e_v, e_w]`` [m, rad] (TSMC output).
        e_dot (2): velocity error ``V_d - V`` [m/s, rad/s] (TSMC output).
        V (2): measured velocity ``[v, w]`` [m/s, rad/s].
        tau_applied (2, optional to connect): the generalized force ``[F, M]``
            [N, N m] the robot receives, e.g. ``WheelTorqueMap``'s
            ``applied_tau_bar`` (which accounts for saturation). When it is
            not connected, ``tau_bar`` is used.
        tau_bar (2): the controller's own held command [N, N m], the fallback.
        V_d, V_d_dot (2 each, only with ``inputs = "uncertainty"``): the
            command and its derivative, what those inputs are made of.

    Output ports:
        si (2 n): with ``inputs = "paper"`` (n = 2) ``SI = [mu1 e_v, mu2
            e_dot_v, mu1 e_w, mu2 e_dot_w]`` (32), channel-major, from ``e``
            and ``e_dot`` only; with ``"uncertainty"`` (n = 7) the row
            :func:`uncertainty_inputs` of V_d and of V̇_d two samples before,
            for each channel.
        ec (2): ``EC = tau - M0 V_dot`` (33) [N, N m], with V_dot the backward
            difference ``(V_k - V_{k-1}) / h`` of the sampled velocity and tau
            the force that produced that change (see Timing); with
            ``ec_filter`` > 0 the first-order low-pass of it (time constant
            ``ec_filter``, one Euler step per sample, gain min(1, h /
            ec_filter); held at its last value before the first sample).

    State:
        One discrete group ``[v_prev, w_prev, F_prev, M_prev, has_previous]``:
        V and the applied force sampled at the last sample instant, and 1 once
        there is one; with ``"uncertainty"`` four more, V̇_d of the last two
        samples (k − 1, then k − 2); with ``ec_filter`` two more, the filtered
        EC. A periodic update at ``period`` (first at t = 0) stores them.
        Before the first sample V_dot is taken as zero.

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

    Args:
        M0: nominal inertia M0, 2 x 2 [kg, kg m^2].
        mu1: SI weight of e in (32), in (0, 1).
        mu2: SI weight of e_dot in (32), in (0, 1).
        period: sample period h [s].
        force_delay: 0 or 1, see Timing.
        inputs: ``"paper"`` (32) or ``"uncertainty"`` (``BelConfig.inputs``).
        ec_filter: time constant of EC's low-pass [s] (0: none).
    """

    def __init__(
        self, M0, mu1: float, mu2: float, period: float, force_delay=0, *,
        inputs: str = "paper", ec_filter: float = 0.0,
    ):  # fmt: skip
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
        require_choice("inputs", inputs, SENSORY_INPUTS)
        require_nonnegative("ec_filter", ec_filter)
        self._M0 = tuple(tuple(float(x) for x in row) for row in M0)
        self._mu1 = float(mu1)
        self._mu2 = float(mu2)
        self._period = float(period)
        self._force_delay = int(force_delay)
        self._paper = inputs == "paper"
        self.n_inputs = 2 if self._paper else len(UNCERTAINTY_INPUTS)
        # Where the lagged V̇_d and the filtered EC are in the state (or None).
        self._lagged = None if self._paper else 5
        self._filtered = None if ec_filter == 0.0 else (5 if self._paper else 9)
        self._ec_gain = min(1.0, self._period / ec_filter) if ec_filter else 1.0
        size = 5 + (0 if self._paper else 4) + (0 if ec_filter == 0.0 else 2)

        self._e = self.DeclareVectorInputPort(name="e", size=2)
        self._e_dot = self.DeclareVectorInputPort(name="e_dot", size=2)
        self._V = self.DeclareVectorInputPort(name="V", size=2)
        self._tau_applied = self.DeclareVectorInputPort(name="tau_applied", size=2)
        self._tau_bar = self.DeclareVectorInputPort(name="tau_bar", size=2)
        self._V_d = self._V_d_dot = None
        if not self._paper:
            self._V_d = self.DeclareVectorInputPort(name="V_d", size=2)
            self._V_d_dot = self.DeclareVectorInputPort(name="V_d_dot", size=2)
        self._previous = self.DeclareDiscreteState(BasicVector(np.zeros(size)))
        state = self.discrete_state_ticket(self._previous)
        if self._paper:
            si_sources = {self._e, self._e_dot}
        else:
            si_sources = {self._V_d}
        self._si = self.DeclareVectorOutputPort(
            name="si",
            size=2 * self.n_inputs,
            calc=_make_sensory_input(self),
            prerequisites_of_calc={
                state,
                *(self.input_port_ticket(p.get_index()) for p in si_sources),
            },
        )
        ec_prerequisites = {self.input_port_ticket(self._V.get_index()), state}
        if self._force_delay == 0:
            ec_prerequisites |= {
                self.input_port_ticket(self._tau_applied.get_index()),
                self.input_port_ticket(self._tau_bar.get_index()),
            }
        cue = _make_emotional_cue(self)
        self._ec = self.DeclareVectorOutputPort(
            name="ec",
            size=2,
            calc=lambda context, output: output.SetFromVector(
                cue(context, context.get_discrete_state_vector().get_value())
            ),
            prerequisites_of_calc=ec_prerequisites,
        )
        self.DeclarePeriodicDiscreteUpdateEvent(
            period_sec=self._period,
            offset_sec=0.0,
            update=_make_store_sample(self, cue),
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

    def get_V_d_input_port(self):
        """The ``V_d`` input (``inputs = "uncertainty"`` only, else None)."""
        return self._V_d

    def get_V_d_dot_input_port(self):
        """The ``V_d_dot`` input (``inputs = "uncertainty"`` only, else None)."""
        return self._V_d_dot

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

    Args:
        M0: nominal inertia M0, 2 x 2 symmetric positive definite [kg, kg m^2].
        tsmc_gains: :class:`BelTsmcGains` (or ``TsmcGains``); default
            ``BelTsmcGains()``.
        bel_config: :class:`BelConfig`; default ``BelConfig()``.
        control_period: the one sample period h of the TSMC, the SI/EC
            signals and the learner [s]; BEL's per-sample rates go with it.
        C0: optional nominal 2 x 2 C0 (eq. 29 of the paper has none).
    """

    def __init__(
        self,
        M0,
        tsmc_gains: TsmcGains | None = None,
        bel_config: BelConfig | None = None,
        *,
        control_period: float = 1e-3,
        C0=None,
    ):
        super().__init__()
        tsmc_gains = BelTsmcGains() if tsmc_gains is None else tsmc_gains
        bel_config = BelConfig() if bel_config is None else bel_config
        tsmc_gains.validate()
        bel_config.validate()
        require_positive("control_period", control_period)
        period = float(control_period)
        builder = DiagramBuilder()
        tsmc = builder.AddNamedSystem(
            "tsmc",
            TerminalSlidingModeController(
                M0,
                tsmc_gains,
                control_period=period,
                C0=C0,
                use_compensation_input=True,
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
                inputs=bel_config.inputs,
                ec_filter=bel_config.ec_filter,
            ),
        )
        learner = builder.AddNamedSystem(
            "learner",
            BrainEmotionalLearner(
                2,
                signals.n_inputs,
                gamma=bel_config.gamma,
                upsilon=bel_config.upsilon,
                period=period,
                normalized_step=bel_config.normalized_step,
                weight_bound=bel_config.weight_bound,
                dead_zone=bel_config.dead_zone,
                leakage=bel_config.leakage,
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

        V_d = builder.ExportInput(tsmc.get_V_d_input_port(), "V_d")
        V_d_dot = builder.ExportInput(tsmc.get_V_d_dot_input_port(), "V_d_dot")
        if bel_config.inputs != "paper":
            builder.ConnectInput(V_d, signals.get_V_d_input_port())
            builder.ConnectInput(V_d_dot, signals.get_V_d_dot_input_port())
        V = builder.ExportInput(tsmc.get_V_input_port(), "V")
        builder.ConnectInput(V, signals.get_V_input_port())
        builder.ExportInput(tsmc.get_saturated_input_port(), "saturated")
        builder.ExportInput(signals.get_tau_applied_input_port(), "tau_applied")
        for port in ("tau_bar", "s", "e", "e_dot"):
            builder.ExportOutput(tsmc.GetOutputPort(port), port)
        builder.ExportOutput(learner.get_mo_output_port(), "mo")
        builder.ExportOutput(signals.get_ec_output_port(), "ec")
        builder.ExportOutput(signals.get_si_output_port(), "si")
        weights = ("G_A", "G_OC") if signals.n_inputs == 2 else ()
        if weights:  # the 2 x 7 weights of "uncertainty" stay the learner's
            builder.ExportOutput(learner.get_G_A_output_port(), "G_A")
            builder.ExportOutput(learner.get_G_OC_output_port(), "G_OC")
        builder.BuildInto(self)

        self._tsmc = tsmc
        self._signals = signals
        self._learner = learner
        self._bel_config = dataclasses.replace(bel_config)
        self._M0 = np.array(M0, dtype=float)
        self._inputs = {
            name: self.GetInputPort(name)
            for name in ("V_d", "V_d_dot", "V", "saturated", "tau_applied")
        }
        self._outputs = {
            name: self.GetOutputPort(name)
            for name in ("tau_bar", "s", "e", "e_dot", "mo", "ec", "si", *weights)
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

    def kernel(self) -> BelTsmcKernel:
        """This controller's sample as one :class:`BelTsmcKernel` (same parts)."""
        return BelTsmcKernel(
            self._tsmc.kernel(),
            self._bel_config,
            self._M0,
            self._learner.initial_weights(),
        )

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


def _make_sensory_input(system: BelSignals):
    """``si`` of :class:`BelSignals`: the kernel's SI, flattened channel-major."""
    if system._paper:
        eval_e = system._e.Eval
        eval_e_dot = system._e_dot.Eval
        mu1, mu2 = system._mu1, system._mu2
        sensory_pair = _kernel.sensory_pair

        def calc(context, output):
            e = eval_e(context)
            e_dot = eval_e_dot(context)
            value = output.get_mutable_value()
            value[0], value[1] = sensory_pair(e[0], e_dot[0], mu1, mu2)
            value[2], value[3] = sensory_pair(e[1], e_dot[1], mu1, mu2)

        return calc

    eval_V_d = system._V_d.Eval
    row = _kernel.uncertainty_row
    k2 = system._lagged + 2  # V̇_d of two samples before

    def calc_uncertainty(context, output):
        x = context.get_discrete_state_vector().get_value()
        value = row(tuple(eval_V_d(context).tolist()), (x[k2], x[k2 + 1]))
        output.get_mutable_value()[:] = (*value, *value)

    return calc_uncertainty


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


def _make_emotional_cue(system: BelSignals):
    """EC of :class:`BelSignals` on a state ``x``: the kernel's EC (33) of a
    differenced V, low-passed with ``ec_filter``."""
    eval_V = system._V.Eval
    applied_force = _make_applied_force(system._tau_applied, system._tau_bar)
    cue = _kernel.sampled_emotional_cue
    inertia = _flat_inertia(system._M0)
    period, delay = system._period, system._force_delay
    q, gain = system._filtered, system._ec_gain

    def ec(context, x):
        force_now = applied_force(context) if delay == 0 else _NO_FORCE
        previous = tuple(x[:5].tolist())
        raw = cue(previous, eval_V(context), force_now, inertia, period, delay)
        if q is None:
            return raw
        if previous[4] > 0.0:  # as the kernel: filtered from the first sample
            return (
                x[q] + gain * (raw[0] - x[q]),
                x[q + 1] + gain * (raw[1] - x[q + 1]),
            )
        return (x[q], x[q + 1])

    return ec


def _make_store_sample(system: BelSignals, ec):
    """The periodic update of :class:`BelSignals`: remember V (and the force),
    V̇_d of the last two samples and the filtered EC."""
    eval_V = system._V.Eval
    applied_force = _make_applied_force(system._tau_applied, system._tau_bar)
    store = _kernel.stored_sample
    delay = system._force_delay
    lagged, q = system._lagged, system._filtered
    eval_V_d_dot = None if lagged is None else system._V_d_dot.Eval

    def update(context, discrete_state):
        x = discrete_state.get_mutable_value()
        if q is not None:
            x[q : q + 2] = ec(context, x)
        if lagged is not None:
            x[lagged + 2 : lagged + 4] = x[lagged : lagged + 2]
            x[lagged : lagged + 2] = eval_V_d_dot(context)
        force_now = applied_force(context) if delay == 1 else _NO_FORCE
        x[:5] = store(tuple(x[:5].tolist()), eval_V(context), force_now, delay)

    return update
