"""The paper's reduced model, eq. (8)-(9), as a continuous LeafSystem.

Rolling without slip is enforced by construction (the state is [x, y, θ, v, w]
and eq. 9 is the kinematics), and any torque is available: this is the plant
the paper simulates. Its true parameters may differ from the nominal model the
controllers use, which makes it the paper's "uncertain" plant.
"""

from dataclasses import asdict, dataclass, field, fields

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_wmr.systems.kernels import plant as _plant
from drake_wmr.systems.validation import (
    require,
    require_finite,
    require_nonnegative,
    require_positive,
    require_vector,
)


@dataclass
class ModelMismatch:
    """How the true robot differs from the model the controllers are told.

    With m̄ = m + 2 I_w/r² and Ī = I + 2 I_w R²/r² the inertia of the rolling
    robot (eq. 8, I about the axle midpoint, wheels included), the true robot
    has ``mass_scale × m̄``, ``inertia_scale × Ī``, its centre of mass
    ``com_offset`` ahead of the axle, viscous drag b_v v, b_w w and wheels
    that give ``motor_gain`` times their commanded torque. Declared (and
    validated) once here: the scenario's ``robot`` (``RobotModel``) and the
    ideal plant's :class:`IdealPlantParameters` are this plus their own fields.
    """

    # Model error: true m̄ = mass_scale × nominal m̄ [-].
    mass_scale: float = 1.0
    # Model error: true Ī = inertia_scale × nominal Ī [-].
    inertia_scale: float = 1.0
    # Centre of mass ahead of the axle, d [m] (gives the C̄ terms).
    com_offset: float = 0.0
    # Viscous friction [b_v in N s/m, b_w in N m s/rad].
    viscous_friction: list[float] = field(default_factory=lambda: [0.0, 0.0])
    # Per-wheel motor gain [right, left]: each wheel gets gain × its commanded
    # torque (a motor constant or gearbox off its nominal value) [-].
    motor_gain: list[float] = field(default_factory=lambda: [1.0, 1.0])

    def __post_init__(self):
        self.validate()

    def validate(self):
        require_positive("mass_scale", self.mass_scale)
        require_positive("inertia_scale", self.inertia_scale)
        require_finite("com_offset", self.com_offset)
        require_vector("viscous_friction", self.viscous_friction, 2)
        for value in self.viscous_friction:
            require_nonnegative("viscous_friction", value)
        require_vector("motor_gain", self.motor_gain, 2)
        for value in self.motor_gain:
            require_positive("motor_gain", value)

    def mismatch(self) -> "ModelMismatch":
        """These fields alone, as a new :class:`ModelMismatch`."""
        values = asdict(self)  # copies of the lists
        return ModelMismatch(**{f.name: values[f.name] for f in fields(ModelMismatch)})

    def has_model_error(self) -> bool:
        """True unless the robot is exactly its nominal model (no scale, offset,
        drag or motor gain)."""
        return self.mismatch() != ModelMismatch()


@dataclass
class PayloadChange:
    """A payload loaded during the run, on the ideal plant only.

    The mass seen by v grows from the true m̄ by ``mass_fraction × m̄``,
    linearly over ``duration`` seconds from ``start_time`` (a step for a
    duration of 0), and stays:

        m̄(t) = m̄ (1 + mass_fraction · clamp((t − start_time) / duration, 0, 1)).

    The payload sits at the axle, so neither m d (the centre-of-mass terms)
    nor Ī changes; the controllers keep their nominal M̄0. The default (0) is
    no payload. ``start_time`` is the change time of the change metrics
    (:mod:`drake_wmr.change_metrics`).
    """

    # The mass added, a share of the true m̄ [-] (0.5: +50 %), in [0, 10].
    mass_fraction: float = 0.0
    # When the payload starts to be added [s].
    start_time: float = 0.0
    # Over how long it is added, linearly [s] (0: at once).
    duration: float = 0.0

    def __post_init__(self):
        self.validate()

    def validate(self):
        require_nonnegative("mass_fraction", self.mass_fraction)
        require(
            self.mass_fraction <= 10.0,
            "mass_fraction",
            self.mass_fraction,
            "be at most 10 (ten times the robot's mass)",
        )
        require_nonnegative("start_time", self.start_time)
        require_nonnegative("duration", self.duration)

    def change_times(self) -> list[float]:
        """When the payload starts to be added [s] (none without a payload)."""
        return [float(self.start_time)] if self.mass_fraction > 0.0 else []


@dataclass
class IdealPlantParameters(ModelMismatch):
    """True parameters of the reduced model (defaults: the URDF robot).

    With the centre of mass a distance d ahead of the axle (Fierro & Lewis),
    eq. (8) reads

        m̄ v̇ − m d w² + b_v v + F_d = F
        Ī ẇ + m d v w + b_w w + M_d = M

    (τ̄_d = [F_d, M_d] arrives on the plant's ``disturbance`` input port.)

    with m̄ = s_m (m + 2 I_w/r²), Ī = s_I (I + 2 I_w R²/r²) (I about the axle
    midpoint, wheels included), F = (g_R τ_R + g_L τ_L)/r,
    M = R (g_R τ_R − g_L τ_L)/r with the motor gains g (1 by default). The
    fields: the robot's geometry below, the :class:`ModelMismatch` ones and a
    ``payload`` (:class:`PayloadChange`: m̄ grows during the run). The
    defaults equal the URDF robot's nominal model, so with no scaling,
    offset, friction or disturbance the plant is exactly the nominal model.
    """

    # Total mass m [kg].
    mass: float = 10.0
    # Yaw inertia about the axle midpoint, wheels included, I [kg m²].
    yaw_inertia: float = 5.0
    # Half the wheel separation R [m].
    half_axle: float = 0.25
    # Wheel radius r [m].
    wheel_radius: float = 0.05
    # Spin inertia of one wheel about its axle I_w [kg m²].
    wheel_spin_inertia: float = 6.25e-4
    # A payload loaded during the run (default none).
    payload: PayloadChange = field(default_factory=PayloadChange)

    def validate(self):
        self.payload.validate()
        require_positive("mass", self.mass)
        require_positive("yaw_inertia", self.yaw_inertia)
        require_positive("half_axle", self.half_axle)
        require_positive("wheel_radius", self.wheel_radius)
        require_nonnegative("wheel_spin_inertia", self.wheel_spin_inertia)
        super().validate()

    def inertia(self) -> tuple[float, float]:
        """True (m̄, Ī) of eq. (8) [kg, kg m²]."""
        r2 = self.wheel_radius**2
        m_bar = self.mass + 2.0 * self.wheel_spin_inertia / r2
        I_bar = (
            self.yaw_inertia + 2.0 * self.wheel_spin_inertia * self.half_axle**2 / r2
        )
        return self.mass_scale * m_bar, self.inertia_scale * I_bar


class IdealWmrPlant(LeafSystem):
    """Eq. (8)-(9) with rolling enforced: the paper's simulation model.

    Input ports:
        wheel_torque (2): [τ_R, τ_L] [N m].
        disturbance (2): τ̄_d = [F_d, M_d] of eq. (8) [N, N m]; optional,
            zero when not connected.

    Output ports:
        q (3): [x, y, θ] [m, m, rad], θ continuous.
        V (2): [v, w] [m/s, rad/s].
        wheel_slip (2): always zero (rolling is enforced); present so that
            both robots expose the same ports.
        chassis_height (1): always the wheel radius r [m] (flat floor).
        chassis_tilt (1): always zero [rad] (the model is planar).

    Continuous state: [x, y, θ, v, w].
    """

    def __init__(self, parameters: IdealPlantParameters | None = None):
        """
        Args:
            parameters: the true parameters of eq. (8) (validated again
                here); None for the defaults, which equal the URDF robot's
                nominal model.
        """
        super().__init__()
        self.parameters = parameters or IdealPlantParameters()
        self.parameters.validate()
        p = self.parameters
        self.dynamics = ideal_dynamics(p)
        self._r = p.wheel_radius

        self.wheel_torque_input = self.DeclareVectorInputPort("wheel_torque", 2)
        self.disturbance_input = self.DeclareVectorInputPort("disturbance", 2)
        self.DeclareContinuousState(5)
        self.q_output = self.DeclareVectorOutputPort(
            "q", 3, self._calc_q, prerequisites_of_calc={self.xc_ticket()}
        )
        self.V_output = self.DeclareVectorOutputPort(
            "V", 2, self._calc_V, prerequisites_of_calc={self.xc_ticket()}
        )
        self.wheel_slip_output = self.DeclareVectorOutputPort(
            "wheel_slip",
            2,
            lambda context, output: output.SetZero(),
            prerequisites_of_calc={self.nothing_ticket()},
        )
        radius = self._r
        self.chassis_height_output = self.DeclareVectorOutputPort(
            "chassis_height",
            1,
            lambda context, output: output.SetAtIndex(0, radius),
            prerequisites_of_calc={self.nothing_ticket()},
        )
        self.chassis_tilt_output = self.DeclareVectorOutputPort(
            "chassis_tilt",
            1,
            lambda context, output: output.SetZero(),
            prerequisites_of_calc={self.nothing_ticket()},
        )
        self._derivatives = _make_derivatives(self)

    def get_wheel_torque_input_port(self):
        return self.wheel_torque_input

    def get_q_output_port(self):
        return self.q_output

    def get_V_output_port(self):
        return self.V_output

    def get_wheel_slip_output_port(self):
        return self.wheel_slip_output

    def get_chassis_height_output_port(self):
        return self.chassis_height_output

    def get_chassis_tilt_output_port(self):
        return self.chassis_tilt_output

    def get_disturbance_input_port(self):
        return self.disturbance_input

    def set_initial_state(self, context, q0, V0) -> None:
        """Start at pose ``q0`` = [x, y, θ] with velocity ``V0`` = [v, w].

        Args:
            context: this system's context, whose continuous state is set.
            q0: initial pose [x, y, θ] [m, m, rad], three numbers.
            V0: initial velocity [v, w] [m/s, rad/s], two numbers.
        """
        state = np.concatenate([np.asarray(q0, float), np.asarray(V0, float)])
        context.SetContinuousState(state)

    def DoCalcTimeDerivatives(self, context, derivatives):
        """Eq. (8)-(9): d/dt [x, y, θ, v, w] (the LeafSystem override).

        Args:
            context: this system's context (state and input ports).
            derivatives: the ContinuousState to fill with
                [ẋ, ẏ, θ̇, v̇, ẇ] [m/s, m/s, rad/s, m/s², rad/s²].
        """
        self._derivatives(context, derivatives)

    def _calc_q(self, context, output: BasicVector):
        output.SetFromVector(context.get_continuous_state_vector().CopyToVector()[:3])

    def _calc_V(self, context, output: BasicVector):
        output.SetFromVector(context.get_continuous_state_vector().CopyToVector()[3:])


#: The constants of eq. (8)-(9) as doubles: ``m``, ``I`` (the true mass and
#: yaw inertia seen by v and w, :meth:`IdealPlantParameters.inertia`), ``md``
#: (mass times the centre-of-mass offset), ``bv``, ``bw`` (viscous drag), ``r``,
#: ``R`` (wheel radius, half axle), ``g_R``, ``g_L`` (motor gains), and the
#: payload's mass, start and duration (``mass_at(t)``). It is the
#: plant kernel itself (its ``derivatives_at`` and ``rk3_step``), the one object
#: the IdealWmrPlant and the fused loop step.
IdealDynamics = _plant.IdealDynamicsKernel


def ideal_dynamics(parameters: IdealPlantParameters) -> IdealDynamics:
    """The :class:`IdealDynamics` of validated ``parameters``.

    Args:
        parameters: the plant's :class:`IdealPlantParameters`.
    """
    parameters.validate()
    m, I = parameters.inertia()  # noqa: E741
    bv, bw = (float(b) for b in parameters.viscous_friction)
    g_R, g_L = (float(g) for g in parameters.motor_gain)
    return IdealDynamics(
        float(m),
        float(I),
        float(parameters.mass * parameters.com_offset),
        bv,
        bw,
        float(parameters.wheel_radius),
        float(parameters.half_axle),
        g_R,
        g_L,
        float(parameters.payload.mass_fraction * m),
        float(parameters.payload.start_time),
        float(parameters.payload.duration),
    )


def rk3_step(x, t, h, tau, force, model: IdealDynamics) -> list[float]:
    """One step of Drake's third-order Runge-Kutta (Kutta's) rule on eq. (8)-(9).

    The tableau of ``RungeKutta3Integrator``: stages at t, t + h/2, t + h,
    ``k2`` at ``x + h/2 k1``, ``k3`` at ``x + h (−k1 + 2 k2)``, and
    ``x + h (k1 + 4 k2 + k3) / 6``; the wheel torque is held over the step and
    the disturbance is evaluated at each stage's time.

    Args:
        x: ``[x, y, θ, v, w]`` at ``t``.
        t: the step's start [s].
        h: the step [s].
        tau: the held wheel torques ``(τ_R, τ_L)`` [N m].
        force: ``t -> (F_d, M_d)``, the disturbance (e.g. a disturbance's
            ``force`` method).
        model: the :class:`IdealDynamics`.

    Returns:
        The state at ``t + h``.
    """
    half = 0.5 * h
    forces = (*force(t), *force(t + half), *force(t + h))
    state = np.array(x, dtype=float)
    model.rk3_step(state, 0, t, h, *tau, forces, state, 0)
    return state.tolist()


def _make_derivatives(plant: IdealWmrPlant):
    """Eq. (8)-(9) on floats, a closure over the plant's constants and ports."""
    dynamics = plant.dynamics.derivatives_at
    eval_tau = plant.wheel_torque_input.Eval
    has_disturbance = plant.disturbance_input.HasValue
    eval_disturbance = plant.disturbance_input.Eval
    array = np.array

    def derivatives(context, output):
        _, _, theta, v, w = (
            context.get_continuous_state_vector().CopyToVector().tolist()
        )
        tau_R, tau_L = eval_tau(context).tolist()
        if has_disturbance(context):
            F_d, M_d = eval_disturbance(context).tolist()
        else:
            F_d = M_d = 0.0
        output.get_mutable_vector().SetFromVector(
            array(dynamics(context.get_time(), theta, v, w, tau_R, tau_L, F_d, M_d))
        )

    return derivatives
