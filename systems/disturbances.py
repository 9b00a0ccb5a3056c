"""External disturbances τ̄_d(t) in the (v, w) coordinates of eq. (8).

The paper names a disturbance τ̄_d = [F_d, M_d] but never gives it; a scenario
picks one of these profiles. Each is a typed configuration dataclass
(validated, loadable from YAML) with a pure ``force(t)``, so the same profile
can act on the ideal plant (added to eq. 8) or be logged as the "true" f of
eq. (26):

- :class:`NoDisturbance`: τ̄_d = 0 (the default).
- :class:`ConstantDisturbance`: τ̄_d = magnitude.
- :class:`StepDisturbance`: τ̄_d = magnitude from ``start_time`` on.
- :class:`SinusoidDisturbance`: τ̄_d = magnitude · sin(2π frequency t +
  phase) from ``start_time`` on.

Each profile's law is a kernel
(:mod:`drake_wmr.systems.kernels.disturbance`, compiled where built), which
the profile builds once and delegates ``force`` to; the systems below and the
fused loop call the kernel (:func:`disturbance_kernel`), a profile of your
own through a Python wrapper.

A scenario field ``disturbance: Disturbance`` (the union of
:data:`DISTURBANCE_TYPES`) picks one in YAML by its tag,
``disturbance: !StepDisturbance {magnitude: [2, 0], start_time: 1}``;
untagged, it is a :class:`NoDisturbance`.

Two systems apply a profile: :class:`DisturbanceSource` outputs τ̄_d as a
signal (for the ideal plant's ``disturbance`` input), and
:class:`ChassisDisturbance` turns it, with viscous drag, into generalized
forces on the contact plant's chassis.
"""

import copy
import dataclasses
from dataclasses import field

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_wmr.systems.kernels import KernelConfig, kernel_of
from drake_wmr.systems.kernels import plant as _plant
from drake_wmr.systems.kernels.disturbance import (
    DisturbanceKernel,
    PythonDisturbance,
    SinusoidForce,
    StepForce,
)
from drake_wmr.systems.registry import Registry
from drake_wmr.systems.validation import (
    fail,
    require_finite,
    require_nonnegative,
    require_vector,
    validate_tree,
)

#: The disturbance profiles: the built-in ones below, then those of any module
#: ``drake_wmr.systems.disturbance_<name>``.
DISTURBANCES = Registry("disturbance", "drake_wmr.systems", prefix="disturbance_")


class _Profile(KernelConfig):
    """What the profiles share: a kernel (``build_kernel()``) that gives ``force``.

    A profile's law is its
    :class:`~drake_wmr.systems.kernels.disturbance.DisturbanceKernel`, built
    once from its fields (:class:`~drake_wmr.systems.kernels.KernelConfig`);
    ``force`` is the kernel's, and so is what the systems below and the fused
    loop evaluate.
    """

    def force(self, t: float) -> tuple[float, float]:
        """τ̄_d(t) = [F_d, M_d] [N, N m].

        Args:
            t: time [s].
        """
        return self.kernel().force(t)


@DISTURBANCES.register
@dataclasses.dataclass
class NoDisturbance(_Profile):
    """No disturbance: τ̄_d = 0."""

    def validate(self) -> None:
        """Nothing to check (no fields)."""

    def build_kernel(self) -> DisturbanceKernel:
        """The kernel of τ̄_d = 0."""
        return DisturbanceKernel()


@DISTURBANCES.register
@dataclasses.dataclass
class ConstantDisturbance(_Profile):
    """A constant disturbance: τ̄_d = magnitude at all times.

    Args:
        magnitude: [F_d in N, M_d in N m].
    """

    magnitude: list[float] = field(default_factory=lambda: [0.0, 0.0])

    def __post_init__(self):
        self.validate()

    def validate(self) -> None:
        """Raise ConfigError naming the field, value and rule of a bad field."""
        require_vector("magnitude", self.magnitude, 2)

    def build_kernel(self) -> StepForce:
        """A step at −∞: always on."""
        return StepForce(self.magnitude, -float("inf"))


@DISTURBANCES.register
@dataclasses.dataclass
class StepDisturbance(_Profile):
    """A step: τ̄_d = magnitude for t ≥ start_time, 0 before.

    Args:
        magnitude: [F_d in N, M_d in N m] after the step.
        start_time: time of the step [s] (>= 0).
    """

    magnitude: list[float] = field(default_factory=lambda: [0.0, 0.0])
    start_time: float = 0.0

    def __post_init__(self):
        self.validate()

    def validate(self) -> None:
        """Raise ConfigError naming the field, value and rule of a bad field."""
        require_vector("magnitude", self.magnitude, 2)
        require_nonnegative("start_time", self.start_time)

    def build_kernel(self) -> StepForce:
        """The step's kernel."""
        return StepForce(self.magnitude, self.start_time)

    def change_times(self) -> list[float]:
        """When τ̄_d changes [s]: the step (none for a step at t = 0)."""
        return [float(self.start_time)] if self.start_time > 0.0 else []


@DISTURBANCES.register
@dataclasses.dataclass
class SinusoidDisturbance(_Profile):
    """A sinusoid: τ̄_d = magnitude · sin(2π frequency t + phase) for t ≥ start_time.

    The phase is that of t, not of t − start_time: the sinusoid is switched on
    at ``start_time``, not restarted there. Zero before ``start_time``.

    Args:
        magnitude: amplitude [F_d in N, M_d in N m].
        frequency: frequency [Hz] (>= 0).
        start_time: onset [s] (>= 0).
        phase: phase at t = 0 [rad] (finite; a sweep draws it per seed).
    """

    magnitude: list[float] = field(default_factory=lambda: [0.0, 0.0])
    frequency: float = 0.5
    start_time: float = 0.0
    phase: float = 0.0

    def __post_init__(self):
        self.validate()

    def validate(self) -> None:
        """Raise ConfigError naming the field, value and rule of a bad field."""
        require_vector("magnitude", self.magnitude, 2)
        require_nonnegative("frequency", self.frequency)
        require_nonnegative("start_time", self.start_time)
        require_finite("phase", self.phase)

    def build_kernel(self) -> SinusoidForce:
        """The sinusoid's kernel."""
        return SinusoidForce(
            self.magnitude, self.frequency, self.start_time, self.phase
        )


#: The disturbance profiles, in the order of :data:`Disturbance`.
DISTURBANCE_TYPES = DISTURBANCES.types()

#: A disturbance as configuration: a scenario field ``disturbance:
#: Disturbance`` loads one with a YAML tag (``!ConstantDisturbance
#: {magnitude: [1, 0]}``); untagged it is a NoDisturbance, the first (default)
#: type.
Disturbance = DISTURBANCES.union()


class DisturbanceSource(LeafSystem):
    """τ̄_d(t) of a disturbance profile as a signal.

    Input ports: none.

    Output ports:
        tau_d (2): [F_d, M_d] [N, N m], a function of the context time only.

    State: none.

    Args:
        disturbance: one of :data:`DISTURBANCE_TYPES` (or any object with a
            ``force(t)`` returning two floats). The system keeps a validated
            deep copy.
    """

    def __init__(self, disturbance: Disturbance):
        super().__init__()
        self._disturbance = _validated_copy(disturbance)
        force = disturbance_kernel(self._disturbance).force

        def calc(context, output):
            F_d, M_d = force(context.get_time())
            value = output.get_mutable_value()
            value[0] = F_d
            value[1] = M_d

        self.tau_d_output = self.DeclareVectorOutputPort(
            "tau_d", 2, calc, prerequisites_of_calc={self.time_ticket()}
        )

    @property
    def disturbance(self) -> Disturbance:
        """The system's own copy of the profile (do not modify it)."""
        return self._disturbance

    def get_tau_d_output_port(self):
        return self.tau_d_output


class ChassisDisturbance(LeafSystem):
    """Apply τ̄_d and viscous drag to the contact robot's chassis, as eq. (8) does.

    Eq. (8) subtracts τ̄_d and the drag [b_v v, b_w w] from the drive force and
    moment (the ideal plant, ``IdealWmrPlant``, applies exactly these), so the
    chassis receives the force −(F_d + b_v v) along its heading and the yaw
    moment −(M_d + b_w w), at the base frame's origin (the axle midpoint). They
    enter the plant as generalized forces on the floating base (whose
    generalized forces are the torque and the force at the body origin,
    expressed in world), a plain vector: much cheaper per step than a list of
    spatial forces. One callback per step, in place, on plain floats.

    Input ports:
        q (3): the robot pose [x m, y m, θ rad] (θ for the heading).
        V (2): the robot velocity [v m/s, w rad/s] (for the drag).

    Output ports:
        generalized_force (nv): for the plant's ``applied_generalized_force``
            input; zero but for the base body's yaw torque and planar force.

    State: none.

    Args:
        plant: the finalized MultibodyPlant holding the robot.
        base_body: the chassis, a floating-base RigidBody of ``plant`` (e.g.
            ``plant.GetBodyByName("base_link", model_instance)``).
        disturbance: one of :data:`DISTURBANCE_TYPES` (or any object with a
            ``force(t)`` returning two floats); the system keeps a validated
            deep copy.
        viscous_friction: [b_v in N s/m, b_w in N m s/rad] (each >= 0).
    """

    def __init__(
        self,
        plant,
        base_body,
        disturbance: Disturbance,
        viscous_friction=(0.0, 0.0),
    ):
        super().__init__()
        if not (plant.is_finalized() and base_body.is_floating_base_body()):
            fail(
                "base_body",
                base_body.name(),
                "be the floating base body of a finalized plant",
            )
        require_vector("viscous_friction", viscous_friction, 2)
        for value in viscous_friction:
            require_nonnegative("viscous_friction", value)
        self._disturbance = _validated_copy(disturbance)
        self._viscous_friction = tuple(float(b) for b in viscous_friction)
        nv = plant.num_velocities()
        self.q_input = self.DeclareVectorInputPort("q", 3)
        self.V_input = self.DeclareVectorInputPort("V", 2)
        # The output starts as zeros and the callback writes only the base
        # body's three planar entries in place, so the rest stays zero.
        self.generalized_force_output = self.DeclareVectorOutputPort(
            "generalized_force",
            BasicVector(np.zeros(nv)),
            _make_chassis_calc(
                self, base_body.floating_velocities_start_in_v(), self._disturbance
            ),
            prerequisites_of_calc={
                self.time_ticket(),
                self.q_input.ticket(),
                self.V_input.ticket(),
            },
        )

    @property
    def disturbance(self) -> Disturbance:
        """The system's own copy of the profile (do not modify it)."""
        return self._disturbance

    @property
    def viscous_friction(self) -> tuple[float, float]:
        """[b_v N s/m, b_w N m s/rad]."""
        return self._viscous_friction

    def get_q_input_port(self):
        return self.q_input

    def get_V_input_port(self):
        return self.V_input

    def get_generalized_force_output_port(self):
        return self.generalized_force_output


def _make_chassis_calc(system: ChassisDisturbance, start: int, disturbance):
    """The output callback of :class:`ChassisDisturbance`, on plain floats.

    A floating base's generalized velocities start with the angular velocity
    of the body in world, then its translational velocity, so its yaw torque
    sits at ``start + 2`` and the planar force at ``start + 3``, ``start + 4``.
    """
    force = disturbance_kernel(disturbance).force
    eval_q = system.q_input.Eval
    eval_V = system.V_input.Eval
    b_v, b_w = system.viscous_friction
    yaw, fx, fy = start + 2, start + 3, start + 4

    def calc(context, output):
        F_d, M_d = force(context.get_time())
        yaw_torque, f_x, f_y = chassis_wrench(
            F_d, M_d, eval_q(context)[2], *eval_V(context).tolist(), b_v, b_w
        )
        value = output.get_mutable_value()
        value[yaw] = yaw_torque
        value[fx] = f_x
        value[fy] = f_y

    return calc


#: The planar wrench on the chassis, ``−(τ̄_d + b V)`` along the heading:
#: ``chassis_wrench(F_d, M_d, θ, v, w, b_v, b_w) -> (yaw torque, f_x, f_y)``
#: in world. The plant kernel's, which :class:`ChassisDisturbance` and the
#: fused loop call.
chassis_wrench = _plant.chassis_wrench


def disturbance_kernel(disturbance) -> DisturbanceKernel:
    """The kernel of a profile: its own, or a profile of yours through
    :class:`~drake_wmr.systems.kernels.disturbance.PythonDisturbance`.

    Args:
        disturbance: one of :data:`DISTURBANCE_TYPES`, a kernel, or any
            object with a ``force(t)`` returning two floats.
    """
    return kernel_of(disturbance, DisturbanceKernel, PythonDisturbance)


def _validated_copy(disturbance):
    """A deep copy of ``disturbance``, validated if it is a dataclass."""
    if not callable(getattr(disturbance, "force", None)):
        raise TypeError(
            f"a disturbance needs a force(t) method, got {type(disturbance).__name__}"
        )
    disturbance = copy.deepcopy(disturbance)
    if dataclasses.is_dataclass(disturbance):
        validate_tree(disturbance, type(disturbance).__name__)
    return disturbance
