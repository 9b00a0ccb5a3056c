"""Brain emotional learning (BEL, eq. 1-5): the laws and a sampled learner.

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

The laws are written once, in :mod:`drake_wmr.systems.kernels.bel` (one
channel on flat doubles, compiled where built), for any size: called by
:class:`BrainEmotionalLearner` at every sample, by BEL-TSMC's kernel, and by
the pure functions here on plain floats (:func:`bel_output`,
:func:`bel_update`; a matrix is a sequence of ``n_channels`` rows of
``n_inputs`` floats).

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

BEL-TSMC, the controller that feeds this learner, is in
:mod:`drake_wmr.systems.bel_tsmc`.
"""

import math
from array import array

import numpy as np
from pydrake.systems.framework import BasicVector, Context, LeafSystem

from drake_wmr.systems.kernels import bel as _kernel
from drake_wmr.systems.validation import (
    fail,
    require,
    require_in_open_interval,
    require_nonnegative,
    require_positive,
)

__all__ = [
    "BrainEmotionalLearner",
    "bel_output",
    "bel_update",
]


# ----------------------------------------------------------------------------
# The laws (pure functions on floats): the kernel's, on rows of floats
# ----------------------------------------------------------------------------


def bel_output(si, G_A, G_OC) -> list[float]:
    """Model output MO of eq. (1), (2), (4), per channel.

    ``A_ij = G_A,ij SI_ij`` (2), ``OC_ij = G_OC,ij SI_ij`` (4) and
    ``MO_i = sum_j A_ij - sum_j OC_ij`` (1)
    (:func:`~drake_wmr.systems.kernels.bel.bel_outputs`, a channel at a time).

    Args:
        si: sensory input ``SI``, ``n_channels`` rows of ``n_inputs`` floats.
        G_A: amygdala weights, the shape of ``si``.
        G_OC: orbitofrontal weights, the shape of ``si``.

    Returns:
        ``MO``, a list of ``n_channels`` floats.
    """
    mo = array("d", [0.0])
    outputs = []
    for si_i, a_i, o_i in zip(si, G_A, G_OC, strict=True):
        n = _row_length(si_i, a_i, o_i)
        _kernel.bel_outputs(array("d", si_i), array("d", [*a_i, *o_i]), mo, n)
        outputs.append(mo[0])
    return outputs


def bel_update(
    si,
    ec,
    G_A,
    G_OC,
    gamma: float,
    upsilon: float,
    normalized: bool = False,
    weight_bound: float | None = None,
    dead_zone: float = 0.0,
    leakage: float = 0.0,
) -> tuple[list[list[float]], list[list[float]]]:
    """One learning sample of eq. (3) and (5); returns the new ``(G_A, G_OC)``.

    Per channel i and input j, with A and MO evaluated at the current weights:

        dG_A,ij  = Gamma   SI_ij max(0, EC_i - sum_j A_ij)     (3)
        dG_OC,ij = Upsilon SI_ij (MO_i - EC_i)                 (5)

    The increments are per sample (``gamma``, ``upsilon`` are per-sample
    rates). With ``normalized`` the increments of channel i are divided by
    ``1 + |SI_i|^2`` (normalized LMS, stable for any SI); with
    ``weight_bound`` the new weights are clipped to ``[-bound, bound]``
    (:func:`~drake_wmr.systems.kernels.bel.bel_learn`, a channel at a time).

    Args:
        si: ``SI``, ``n_channels`` rows of ``n_inputs`` floats.
        ec: emotional cue ``EC``, ``n_channels`` floats.
        G_A: current amygdala weights, the shape of ``si``.
        G_OC: current orbitofrontal weights, the shape of ``si``.
        gamma: amygdala learning rate Gamma (per sample).
        upsilon: orbitofrontal learning rate Upsilon (per sample).
        normalized: divide by ``1 + |SI_i|^2`` (not in the paper).
        weight_bound: clip bound on the weights, or None (not in the paper).
        dead_zone: a channel learns nothing while ``|MO_i - EC_i| <=
            dead_zone`` (not in the paper; 0: always).
        leakage: the σ-modification: every weight also loses ``leakage``
            times itself per sample (not in the paper; 0: none), so weights
            the inputs do not determine decay instead of drifting.

    Returns:
        ``(G_A, G_OC)`` after the sample, each a list of rows (lists of floats).
    """
    bound = math.inf if weight_bound is None else float(weight_bound)
    new_G_A = []
    new_G_OC = []
    for si_i, ec_i, a_i, o_i in zip(si, ec, G_A, G_OC, strict=True):
        n = _row_length(si_i, a_i, o_i)
        weights = array("d", [*a_i, *o_i])
        _kernel.bel_learn(
            array("d", si_i),
            array("d", [ec_i]),
            weights,
            weights,
            n,
            gamma,
            upsilon,
            normalized,
            bound,
            dead_zone,
            leakage,
        )
        new_G_A.append(weights[:n].tolist())
        new_G_OC.append(weights[n:].tolist())
    return new_G_A, new_G_OC


def _row_length(si_i, a_i, o_i):
    """The inputs of one channel (its SI and weights must have as many)."""
    if not len(si_i) == len(a_i) == len(o_i):
        raise ValueError(
            f"a channel's SI and weights differ in length: SI {len(si_i)}, "
            f"G_A {len(a_i)}, G_OC {len(o_i)}"
        )
    return len(si_i)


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
        update at ``period`` (first at t = 0) applies eq. (3) and (5)
        (:func:`bel_update`) to the values of ``si`` and ``ec`` read at the
        sample instant; ``mo`` is :func:`bel_output`.

    Args:
        n_channels: number of channels (a positive integer).
        n_inputs: number of sensory inputs per channel (a positive integer).
        gamma: amygdala learning rate Gamma, per sample, in (0, 1).
        upsilon: orbitofrontal learning rate Upsilon, per sample, in (0, 1).
        period: sample period [s].
        initial_G_A: initial amygdala weights, shape
            ``(n_channels, n_inputs)`` or flat channel-major; default zero.
        initial_G_OC: initial orbitofrontal weights, likewise.
        normalized_step: divide the increments by ``1 + |SI_i|^2``.
        weight_bound: clip the weights to ``[-weight_bound, weight_bound]``,
            or None.
        dead_zone: a channel learns nothing while ``|MO_i - EC_i| <=
            dead_zone`` (0: always learns; not in the paper).
        leakage: each weight also loses this share of itself per sample
            (σ-modification, in [0, 1); 0: none; not in the paper).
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
        dead_zone: float = 0.0,
        leakage: float = 0.0,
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
        require_nonnegative("dead_zone", dead_zone)
        require_nonnegative("leakage", leakage)
        require(leakage < 1.0, "leakage", leakage, "be below 1")
        self._n_channels = int(n_channels)
        self._n_inputs = int(n_inputs)
        self._size = self._n_channels * self._n_inputs
        self._period = float(period)

        initial = np.concatenate(
            (
                self._initial_weights("initial_G_A", initial_G_A),
                self._initial_weights("initial_G_OC", initial_G_OC),
            )
        )
        self._si = self.DeclareVectorInputPort(name="si", size=self._size)
        self._ec = self.DeclareVectorInputPort(name="ec", size=self._n_channels)
        self._weights = self.DeclareDiscreteState(BasicVector(initial))
        self._initial = initial.copy()
        self._mo = self.DeclareVectorOutputPort(
            name="mo",
            size=self._n_channels,
            calc=_make_calc_mo(self._si, self._n_inputs, self._n_channels),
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
            update=_make_update(
                self._si,
                self._ec,
                self._n_inputs,
                self._n_channels,
                float(gamma),
                float(upsilon),
                bool(normalized_step),
                None if weight_bound is None else float(weight_bound),
                float(dead_zone),
                float(leakage),
            ),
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

    def initial_weights(self) -> tuple[np.ndarray, np.ndarray]:
        """Copies of the initial ``(G_A, G_OC)``, flat channel-major."""
        return self._initial[: self._size].copy(), self._initial[self._size :].copy()

    def amygdala_weights(self, context: Context) -> np.ndarray:
        """G_A in ``context``, shape ``(n_channels, n_inputs)`` (a copy).

        Args:
            context: this system's context.
        """
        value = context.get_discrete_state(self._weights).get_value()
        return value[: self._size].reshape(self._n_channels, self._n_inputs).copy()

    def orbitofrontal_weights(self, context: Context) -> np.ndarray:
        """G_OC in ``context``, shape ``(n_channels, n_inputs)`` (a copy).

        Args:
            context: this system's context.
        """
        value = context.get_discrete_state(self._weights).get_value()
        return value[self._size :].reshape(self._n_channels, self._n_inputs).copy()

    def set_weights(self, context: Context, G_A, G_OC) -> None:
        """Set G_A and G_OC in ``context``.

        Args:
            context: this system's context.
            G_A: amygdala weights, shape ``(n_channels, n_inputs)`` or flat.
            G_OC: orbitofrontal weights, likewise.
        """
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


# ----------------------------------------------------------------------------
# Per-sample callbacks: closures over the ports' bound methods (attribute
# access on a pydrake LeafSystem costs about 0.5 us per lookup) that call the
# kernel's laws on the flat, channel-major values.
# ----------------------------------------------------------------------------


def _make_calc_mo(si_port, n_inputs, n_channels):
    """``mo`` of the learner: the kernel's MO of the sampled SI and weights."""
    eval_si = si_port.Eval
    outputs = _kernel.bel_outputs

    def calc(context, output):
        outputs(
            eval_si(context),
            context.get_discrete_state_vector().get_value(),
            output.get_mutable_value(),
            n_inputs,
        )

    return calc


def _make_update(
    si_port, ec_port, n_inputs, n_channels, gamma, upsilon, normalized, bound,
    dead_zone, leakage,
):  # fmt: skip
    """The learning sample: the kernel's step on the sampled SI, EC, weights."""
    eval_si = si_port.Eval
    eval_ec = ec_port.Eval
    learn = _kernel.bel_learn
    bound = math.inf if bound is None else bound

    def update(context, discrete_state):
        # Drake hands the handler a copy of the current state: read and write
        # it (each weight is read before it is written).
        value = discrete_state.get_mutable_value()
        learn(
            eval_si(context),
            eval_ec(context),
            value,
            value,
            n_inputs,
            gamma,
            upsilon,
            normalized,
            bound,
            dead_zone,
            leakage,
        )

    return update
