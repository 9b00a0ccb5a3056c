"""The true lumped uncertainty f of eq. (26), as a signal of the modular diagram.

The controllers' nominal model is ``M̄0 V̇ + f = τ̄`` (eq. 26): f is what it
leaves out (model error, drag, the centre-of-mass offset, disturbances, on
the contact plant also the contact). Given the torque τ a plant really
applies, f is what the plant does minus what the nominal model predicts,

    f = B̄ τ − M̄0 V̇,

with V̇ the plant's true acceleration. The two systems here compute it with
:class:`~drake_wmr.systems.kernels.plant.UncertaintyKernel`, the same kernel
the fused loop calls, so both loops log the same f:

- :class:`IdealPlantUncertainty`: on the ideal plant, V̇ from eq. (8) at
  the instant (the plant's own derivative), with the torque the plant holds.
- :class:`SteppedUncertainty`: on the contact plant, V̇ over the last
  control period, ``(V_k − V_{k−1}) / h``, with the torque held over it.

On the contact plant, ``B̄ τ`` and ``M̄0`` are the projections onto the
rolling velocities V = [v, w] of the plant's own actuation and mass matrices
(:func:`drake_wmr.wmr_plant.nominal_model`: M̄0 = Sᵀ M S, B̄ = Sᵀ B_u with S
the generalized velocity of a rolling V); V is the plant state's readout
(:func:`~drake_wmr.systems.kernels.plant.planar_state`). Drake's inverse
dynamics ``ID(u̇) = M u̇ + C u − τ_g`` of the step's generalized
acceleration u̇ would split f into parts (``Sᵀ ID(u̇) − M̄0 V̇``, the
inertia and Coriolis terms the nominal model lacks, and ``B̄ τ − Sᵀ ID(u̇)``,
the contact and external forces); their sum is f, which needs only V̇, so
no inverse-dynamics call is made per sample.
"""

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_wmr.systems.kernels.plant import UNCERTAINTY_MEMORY, UncertaintyKernel
from drake_wmr.systems.validation import require_positive


class IdealPlantUncertainty(LeafSystem):
    """f on the ideal plant at each instant, from eq. (8) itself.

    ``f = B̄ τ − M̄0 V̇(x, τ, τ̄_d)``: V̇ is the plant's derivative
    (:meth:`~drake_wmr.systems.kernels.plant.IdealDynamicsKernel.derivatives`,
    the true mass, inertia, drag, centre-of-mass offset and motor gains) at
    its state, with the torque it holds and the disturbance it feels.

    Input ports:
        q (3): the plant's pose [x, y, θ] [m, m, rad].
        V (2): its velocity [v, w] [m/s, rad/s].
        wheel_torque (2): the wheel torques the plant holds [τ_R, τ_L] [N m].
        disturbance (2): τ̄_d = [F_d, M_d] [N, N m]; optional, zero when
            not connected.

    Output ports:
        f_true (2): [f_v, f_w] [N, N m].

    Args:
        dynamics: the plant's :class:`~drake_wmr.systems.ideal_plant.IdealDynamics`.
        M0: the controllers' nominal inertia M̄0 (2x2).
        B: their nominal input matrix B̄ (2x2).
    """

    def __init__(self, dynamics, M0, B):
        super().__init__()
        self.kernel = UncertaintyKernel(np.ravel(M0), np.ravel(B), 1.0)
        self.dynamics = dynamics
        self.q_input = self.DeclareVectorInputPort("q", 3)
        self.V_input = self.DeclareVectorInputPort("V", 2)
        self.wheel_torque_input = self.DeclareVectorInputPort("wheel_torque", 2)
        self.disturbance_input = self.DeclareVectorInputPort("disturbance", 2)
        self.f_true_output = self.DeclareVectorOutputPort(
            "f_true", 2, self._calc_f_true
        )

    def get_f_true_output_port(self):
        return self.f_true_output

    def _calc_f_true(self, context, output: BasicVector):
        theta = float(self.q_input.Eval(context)[2])
        v, w = self.V_input.Eval(context).tolist()
        tau_R, tau_L = self.wheel_torque_input.Eval(context).tolist()
        F_d = M_d = 0.0
        if self.disturbance_input.HasValue(context):
            F_d, M_d = self.disturbance_input.Eval(context).tolist()
        output.SetFromVector(
            self.kernel.instant(
                self.dynamics, context.get_time(), theta, v, w, tau_R, tau_L, F_d, M_d
            )
        )


class SteppedUncertainty(LeafSystem):
    """f on a discrete plant over each control period, from its V.

    ``f = B̄ τ_{k−1} − M̄0 (V_k − V_{k−1}) / h``: at each sample the
    velocity V and the applied force ``B̄ τ`` (of the torque the plant holds
    over the next period) are stored; the output at t_k is f over the
    period that ends there. Zero before the first period.

    Input ports:
        V (2): the plant's velocity [v, w] [m/s, rad/s].
        wheel_torque (2): the wheel torques the plant holds [τ_R, τ_L] [N m].

    Output ports:
        f_true (2): [f_v, f_w] [N, N m].

    Discrete state: ``[v, w, F, M, has_previous]`` of the last sample
    (:data:`~drake_wmr.systems.kernels.plant.UNCERTAINTY_MEMORY`).

    Args:
        M0: the controllers' nominal inertia M̄0 (2x2).
        B: their nominal input matrix B̄ (2x2).
        period: the control period h [s] (> 0).
    """

    def __init__(self, M0, B, period: float):
        super().__init__()
        require_positive("period", period)
        self.kernel = UncertaintyKernel(np.ravel(M0), np.ravel(B), period)
        self.V_input = self.DeclareVectorInputPort("V", 2)
        self.wheel_torque_input = self.DeclareVectorInputPort("wheel_torque", 2)
        self.DeclareDiscreteState(UNCERTAINTY_MEMORY)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._remember)
        self.f_true_output = self.DeclareVectorOutputPort(
            "f_true",
            2,
            self._calc_f_true,
            prerequisites_of_calc={
                self.xd_ticket(),
                self.V_input.ticket(),
            },
        )

    def get_f_true_output_port(self):
        return self.f_true_output

    def _remember(self, context, discrete_state):
        v, w = self.V_input.Eval(context).tolist()
        tau_R, tau_L = self.wheel_torque_input.Eval(context).tolist()
        memory = np.zeros(UNCERTAINTY_MEMORY)
        self.kernel.remember(memory, 0, v, w, tau_R, tau_L)
        discrete_state.get_mutable_vector().SetFromVector(memory)

    def _calc_f_true(self, context, output: BasicVector):
        memory = np.array(context.get_discrete_state_vector().CopyToVector())
        v, w = self.V_input.Eval(context).tolist()
        output.SetFromVector(self.kernel.stepped(memory, 0, v, w))


__all__ = ["IdealPlantUncertainty", "SteppedUncertainty"]
