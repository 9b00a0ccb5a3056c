"""``!ComputedTorque``: computed-torque PD on the velocity error (not in the paper)."""

from dataclasses import dataclass, field

from drake_wmr.controllers import ControllerEntry, register
from drake_wmr.systems.kernel_controller import KernelController
from drake_wmr.systems.kernels.computed_torque import ComputedTorqueKernel
from drake_wmr.systems.sliding_mode import nominal_dynamics
from drake_wmr.systems.validation import require, require_vector


@register
@dataclass
class ComputedTorque(ControllerEntry):
    """PD: ``τ̄ = M̄0 (V̇_d + K_d (V_d − V))``, the nominal model inverted, no switching.

    The baseline a control engineer tries first: it tracks the kinematic
    command exactly on the nominal model and has nothing against the model
    error and the disturbance but its gain K_d. Its kernel
    (:class:`~drake_wmr.systems.kernels.computed_torque.ComputedTorqueKernel`)
    runs compiled in the fused loop like the built-in controllers.
    """

    # Gain on the velocity error ė = V_d − V, per channel [1/s] (> 0).
    K_d: list[float] = field(default_factory=lambda: [20.0, 20.0])
    # Skip the integration of e while the torque is saturated (e is logged
    # only: it does not enter this law).
    anti_windup: bool = False
    # Integrated error at t = 0, per channel [m, rad].
    initial_e: list[float] = field(default_factory=lambda: [0.0, 0.0])

    label = "PD"
    color = "#7F7F7F"
    order = 60

    def __post_init__(self):
        self.validate()

    def validate(self):
        """Check the gains (a positive K_d per channel)."""
        require_vector("K_d", self.K_d, 2)
        require(all(k > 0 for k in self.K_d), "K_d", self.K_d, "be positive")
        require(isinstance(self.anti_windup, bool), "anti_windup", self.anti_windup,
                "be true or false")  # fmt: skip
        require_vector("initial_e", self.initial_e, 2)

    def build(self, M0, *, control_period: float):
        """A :class:`KernelController` running the computed-torque kernel.

        Args:
            M0: nominal inertia M̄0, 2x2 [kg, kg m²].
            control_period: sample period [s].
        """
        kernel = ComputedTorqueKernel(nominal_dynamics(M0), self, control_period)
        return KernelController(kernel, control_period)
