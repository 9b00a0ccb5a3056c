"""From the generalized force τ̄ = [F, M] to wheel torques τ = [τ_R, τ_L], with limits.

The input map of the reduced model (NOTES "Robot"): τ̄ = B̄ τ with

    B̄ = (1/r) [[1, 1], [R, −R]],   so   τ_R = (r/2)(F + M/R),  τ_L = (r/2)(F − M/R),

r the wheel radius [m], R half the wheel separation [m], right wheel first.

A per-wheel torque limit (a motor's, default none) is applied in one of two
ways:

* ``"clip"``: each wheel on its own, ``τ_i → clip(τ_i, −limit, limit)``. This
  is what a naive driver does; it changes the direction of τ̄ (clipping one
  wheel of a forward-and-turn command turns it into more of a spin).
* ``"scale"`` (default): both torques times one factor
  ``k = min(1, limit / max_i |τ_i|)``, which keeps the direction of τ (and so
  of τ̄ = B̄ τ) and only shortens it.
"""

import dataclasses

import numpy as np
from pydrake.systems.framework import LeafSystem

from drake_wmr.systems.kernels import actuation as _actuation
from drake_wmr.systems.validation import fail, require, require_choice, require_positive

SATURATION_MODES = ("clip", "scale")


@dataclasses.dataclass
class TorqueLimitConfig:
    """Per-wheel torque limit and how it is applied."""

    # Largest |wheel torque| per wheel, N·m; None = unlimited (the paper).
    limit: float | None = None
    # "clip" each wheel on its own, or "scale" both by one factor (keeps the
    # direction of τ̄).
    mode: str = "scale"
    # Traction-aware limit: with a margin c, each wheel's torque is also kept
    # under c μ m g r / 2 (the traction of a wheel carrying half the nominal
    # weight on a floor of friction μ); None: the motor limit alone.
    traction_margin: float | None = None
    # The floor's μ the controllers assume; None: the contact plant's μ (the
    # floor the robot was commissioned on), 1.0 on the ideal plant.
    friction: float | None = None
    # Chatter that fits the traction: the sliding-mode switching term alone
    # asks a wheel for at most this share of the applied limit (scaled by one
    # factor, drake_wmr.systems.sliding_mode.fit_switching); None: as tuned.
    switching_share: float | None = None

    def __post_init__(self):
        self.validate()

    def validate(self):
        if self.limit is not None:
            require_positive("limit", self.limit)
        require_choice("mode", self.mode, SATURATION_MODES)
        if self.traction_margin is not None:
            require(
                0.0 < self.traction_margin <= 1.0,
                "traction_margin",
                self.traction_margin,
                "be in (0, 1] (or null: no traction limit)",
            )
        if self.friction is not None:
            require_positive("friction", self.friction)
        if self.switching_share is not None:
            require(
                0.0 < self.switching_share <= 1.0,
                "switching_share",
                self.switching_share,
                "be in (0, 1] (a share of the torque limit; or null: as tuned)",
            )

    def wheel_limit(self, traction: float | None) -> float | None:
        """The per-wheel limit applied: the motor's, and ``traction_margin ×
        traction`` when that is set and lower.

        Args:
            traction: μ m g r / 2 of one wheel [N m] (None: unknown).
        """
        if self.traction_margin is None or traction is None:
            return self.limit
        cap = self.traction_margin * traction
        return cap if self.limit is None else min(self.limit, cap)


def input_matrix(r, R):
    """B̄ = (1/r) [[1, 1], [R, −R]] of τ̄ = B̄ τ, τ = [τ_R, τ_L] (NOTES "Robot").

    Args:
        r: wheel radius [m].
        R: half the wheel separation [m].
    """
    return np.array([[1.0, 1.0], [R, -R]]) / r


def inverse_input_matrix(B) -> tuple[float, float, float, float]:
    """The entries (i00, i01, i10, i11) of B̄⁻¹, row-major, as floats.

    For the paper's B̄ this is τ_R = (r/2)(F + M/R), τ_L = (r/2)(F − M/R).

    Args:
        B: the 2x2 input matrix B̄ (invertible).
    """
    try:
        B = np.array(B, dtype=float)
    except (TypeError, ValueError):
        fail("B", B, "be an invertible 2x2 matrix")
    require(
        B.shape == (2, 2) and bool(np.all(np.isfinite(B))),
        "B",
        B.tolist() if B.ndim else B,
        "be an invertible 2x2 matrix",
    )
    b00, b01, b10, b11 = (float(x) for x in B.ravel())
    det = b00 * b11 - b01 * b10
    require(
        abs(det) > 1e-12 * max(1.0, float(np.max(np.abs(B)))) ** 2,
        "B",
        B.tolist(),
        "be an invertible 2x2 matrix",
    )
    return b11 / det, -b01 / det, -b10 / det, b00 / det


def wheel_torques(tau_bar, B_inverse) -> tuple[float, float]:
    """τ = B̄⁻¹ τ̄ = [τ_R, τ_L] for one τ̄ = [F, M] (before any limit).

    Args:
        tau_bar: [F, M] [N, N·m], a pair of floats.
        B_inverse: the entries of B̄⁻¹ from :func:`inverse_input_matrix`.
    """
    return _actuation.TorqueMapKernel(
        (1.0, 0.0, 0.0, 1.0), B_inverse, None, "scale"
    ).map(*tau_bar)[:2]


def saturate(tau, limit, mode="scale") -> tuple[float, float, bool]:
    """Limit wheel torques ``tau`` = [τ_R, τ_L] to ``|τ_i| <= limit``.

    ``mode="clip"`` clips each wheel on its own; ``mode="scale"`` multiplies
    both by ``min(1, limit / max_i |τ_i|)`` (keeps τ_R/τ_L).

    Args:
        tau: [τ_R, τ_L] [N·m], a pair of floats.
        limit: per-wheel limit [N·m], or None (unlimited).
        mode: "scale" or "clip".

    Returns:
        (τ_R, τ_L, saturated): the applied torques and whether the limit
        changed them.
    """
    require_choice("mode", mode, SATURATION_MODES)
    t0, t1, saturated = _actuation.saturate(
        tau[0],
        tau[1],
        limit is not None,
        0.0 if limit is None else limit,
        mode == "clip",
    )
    return t0, t1, saturated > 0.5


def torque_map(tau_bar, B, B_inverse, limit, mode="scale"):
    """What :class:`WheelTorqueMap` outputs for ``tau_bar``, on floats.

    Args:
        tau_bar: [F, M] [N, N·m].
        B: B̄ as four floats, row-major (``b00, b01, b10, b11``).
        B_inverse: B̄⁻¹ as returned by :func:`inverse_input_matrix`.
        limit: per-wheel limit [N·m] or None.
        mode: "scale" or "clip" (see :func:`saturate`).

    Returns:
        ``(demand, applied, saturated, applied_tau_bar)``: B̄⁻¹ τ̄ before the
        limit, the wheel torques after it (pairs [N·m]), whether the limit
        acted, and B̄ times the applied torques (pair [N, N·m]).
    """
    require_choice("mode", mode, SATURATION_MODES)
    d0, d1, t0, t1, saturated, f, m = _actuation.TorqueMapKernel(
        B, B_inverse, limit, mode
    ).map(*tau_bar)
    return (d0, d1), (t0, t1), saturated > 0.5, (f, m)


class WheelTorqueMap(LeafSystem):
    """Maps τ̄ = [F, M] to wheel torques τ = B̄⁻¹ τ̄ and applies a torque limit.

    Stateless, direct feedthrough (scalar closed-form 2x2 algebra).

    Input ports:
        tau_bar (2): generalized force [F, M], [N, N·m].
    Output ports:
        wheel_torque (2): applied wheel torques [τ_R, τ_L], N·m (limited).
        saturated (1): 1.0 when the limit changed the torques (some
            |B̄⁻¹ τ̄|_i > limit), else 0.0. Feed it to the controllers'
            ``saturated`` input for anti-windup.
        applied_tau_bar (2): B̄ τ_applied, the generalized force the robot
            actually gets, [N, N·m] (for anti-windup and BEL's EC, eq. 33).
        wheel_torque_demand (2): B̄⁻¹ τ̄ before the limit [τ_R, τ_L], N·m.
    Input port with ``per_wheel``:
        wheel_limit_factor (2): [k_R, k_L], each wheel's share of ``limit``
            (traction control, :mod:`drake_wmr.systems.traction`): the right
            wheel limited to k_R limit, the left to k_L limit.
    Parameters:
        B: the 2x2 input matrix B̄ (from the plant's nominal model, e.g.
            :func:`input_matrix`), invertible.
        limit: per-wheel torque limit [N·m], None = unlimited.
        mode: "scale" (default, keeps the direction of τ̄) or "clip".
        per_wheel: whether the ``wheel_limit_factor`` input exists (needs a
            limit).
    """

    def __init__(
        self,
        B,
        limit: float | None = None,
        mode: str = "scale",
        per_wheel: bool = False,
    ):
        super().__init__()
        config = TorqueLimitConfig(limit=limit, mode=mode)
        inverse = inverse_input_matrix(B)
        B = np.array(B, dtype=float)
        self._B = B.copy()
        self._limit = config.limit
        self._mode = config.mode
        self._tau_bar = self.DeclareVectorInputPort(name="tau_bar", size=2)
        self._factor = None
        if per_wheel:
            require(
                config.limit is not None,
                "limit",
                config.limit,
                "be set for per-wheel limits (traction control lowers it)",
            )
            self._factor = self.DeclareVectorInputPort("wheel_limit_factor", 2)
        wheel_torque, saturated, applied_tau_bar, demand = _make_calcs(
            B,
            inverse,
            config.limit,
            config.mode,
            self._tau_bar.Eval,
            None if self._factor is None else self._factor.Eval,
        )
        # The outputs are functions of tau_bar (and the limit factors) alone:
        # declaring just that keeps a change of time or of another system's
        # state from recomputing them.
        tau_bar_only = {self._tau_bar.ticket()}
        if self._factor is not None:
            tau_bar_only.add(self._factor.ticket())
        self._wheel_torque_out = self.DeclareVectorOutputPort(
            "wheel_torque", 2, wheel_torque, prerequisites_of_calc=tau_bar_only
        )
        self._saturated_out = self.DeclareVectorOutputPort(
            "saturated", 1, saturated, prerequisites_of_calc=tau_bar_only
        )
        self._applied_tau_bar_out = self.DeclareVectorOutputPort(
            "applied_tau_bar", 2, applied_tau_bar, prerequisites_of_calc=tau_bar_only
        )
        self._demand_out = self.DeclareVectorOutputPort(
            "wheel_torque_demand", 2, demand, prerequisites_of_calc=tau_bar_only
        )

    def get_tau_bar_input_port(self):
        return self._tau_bar

    def get_wheel_torque_output_port(self):
        return self._wheel_torque_out

    def get_wheel_limit_factor_input_port(self):
        """The per-wheel limit factors (None unless built with ``per_wheel``)."""
        return self._factor

    def get_saturated_output_port(self):
        return self._saturated_out

    def get_applied_tau_bar_output_port(self):
        return self._applied_tau_bar_out

    def get_wheel_torque_demand_output_port(self):
        return self._demand_out

    def input_matrix(self):
        """A copy of B̄."""
        return self._B.copy()

    def torque_limit(self):
        """The limit configuration, a :class:`TorqueLimitConfig`."""
        return TorqueLimitConfig(limit=self._limit, mode=self._mode)


def _make_calcs(B, inverse, limit, mode, eval_tau_bar, eval_factor=None):
    """Output callbacks on floats (closures: no LeafSystem attribute lookups)."""
    kernel = _actuation.TorqueMapKernel(tuple(B.ravel()), inverse, limit, mode)

    if eval_factor is None:

        def mapped(context):
            return kernel.map(*eval_tau_bar(context).tolist())

    else:

        def mapped(context):
            return kernel.map_limited(
                *eval_tau_bar(context).tolist(), *eval_factor(context).tolist()
            )

    def wheel_torque(context, output):
        x = output.get_mutable_value()
        _, _, x[0], x[1], _, _, _ = mapped(context)

    def saturated(context, output):
        output.get_mutable_value()[0] = mapped(context)[4]

    def applied_tau_bar(context, output):
        x = output.get_mutable_value()
        _, _, _, _, _, x[0], x[1] = mapped(context)

    def demand(context, output):
        x = output.get_mutable_value()
        x[0], x[1], _, _, _, _, _ = mapped(context)

    return wheel_torque, saturated, applied_tau_bar, demand
