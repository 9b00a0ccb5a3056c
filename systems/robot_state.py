"""Read the paper's robot state q = [x, y, θ], V = [v, w] off the contact plant.

This is the one place that turns a MultibodyPlant state into the controller's
signals.
"""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem


class RobotStateReader(LeafSystem):
    """q, V and wheel slip of a two-wheeled robot from the plant's state vector.

    Input ports:
        plant_state: the plant's full state [q_plant; v_plant]
            (``plant.get_state_output_port()``).

    Output ports:
        q (3): [x, y, θ] of the base frame (axle midpoint) in world [m, m, rad].
            θ is the yaw, continuous (not wrapped): a circle turns past π.
        V (2): [v, w], forward speed along the heading [m/s] and yaw rate
            [rad/s].
        wheel_slip (2): per wheel [right, left], rim speed minus ground speed
            at the contact point, ω_i r − (v ± R w) [m/s]; zero while rolling.

    State:
        one discrete variable, the continuous heading of the last sample, used
        to unwrap θ; updated every ``period`` seconds (the plant's time step),
        so θ stays continuous as long as the yaw turns less than π per period.

    The floating base's quaternion drifts off unit length in a long discrete
    simulation (about 1.4e-4 per second); it is normalized before the yaw is
    read.
    """

    def __init__(self, plant, model_instance, geometry, period: float = 1e-3):
        """
        Args:
            plant: the finalized MultibodyPlant holding the robot.
            model_instance: the robot's model instance.
            geometry: the robot's :class:`drake_wmr.robot.WmrGeometry`
                (r and R for the slip).
            period: how often the heading branch is updated [s].
        """
        super().__init__()
        from drake_wmr.robot import BASE_LINK, WHEEL_JOINTS

        if not period > 0:
            raise ValueError(f"period must be positive, got period={period!r}")
        base = plant.GetBodyByName(BASE_LINK, model_instance)
        nq = plant.num_positions()
        self._quaternion = base.floating_positions_start()
        self._velocity = nq + base.floating_velocities_start_in_v()
        self._wheel_rates = tuple(
            nq + plant.GetJointByName(name, model_instance).velocity_start()
            for name in WHEEL_JOINTS
        )
        self._r = float(geometry.wheel_radius)
        self._R = float(geometry.half_axle)

        self.plant_state_input = self.DeclareVectorInputPort(
            "plant_state", plant.num_multibody_states()
        )
        self._heading = self.DeclareDiscreteState(1)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update_heading)
        # V and the slip do not depend on the heading branch: declaring that
        # keeps the heading update from invalidating (and recomputing) them.
        state_only = {self.input_port_ticket(self.plant_state_input.get_index())}
        self.q_output = self.DeclareVectorOutputPort(
            "q", 3, self._calc_q, prerequisites_of_calc={self.all_sources_ticket()}
        )
        self.V_output = self.DeclareVectorOutputPort(
            "V", 2, self._calc_V, prerequisites_of_calc=state_only
        )
        self.wheel_slip_output = self.DeclareVectorOutputPort(
            "wheel_slip", 2, self._calc_slip, prerequisites_of_calc=state_only
        )

    def get_plant_state_input_port(self):
        return self.plant_state_input

    def get_q_output_port(self):
        return self.q_output

    def get_V_output_port(self):
        return self.V_output

    def get_wheel_slip_output_port(self):
        return self.wheel_slip_output

    def set_heading(self, context, theta: float) -> None:
        """Choose the branch of θ: the next output is the yaw nearest ``theta``."""
        context.get_mutable_discrete_state(self._heading).SetAtIndex(0, float(theta))

    def _yaw(self, x) -> float:
        i = self._quaternion
        qw, qx, qy, qz = x[i], x[i + 1], x[i + 2], x[i + 3]
        norm2 = qw * qw + qx * qx + qy * qy + qz * qz
        # atan2 is invariant to a common scale of its arguments except through
        # the "1" below, so normalize explicitly.
        return math.atan2(
            2.0 * (qw * qz + qx * qy) / norm2, 1.0 - 2.0 * (qy * qy + qz * qz) / norm2
        )

    def _continuous_heading(self, context, x) -> float:
        previous = context.get_discrete_state(self._heading).GetAtIndex(0)
        delta = self._yaw(x) - previous
        return previous + math.remainder(delta, 2.0 * math.pi)

    def _update_heading(self, context, discrete_state):
        x = self.plant_state_input.Eval(context)
        discrete_state.get_mutable_vector(self._heading).SetAtIndex(
            0, self._continuous_heading(context, x)
        )

    def _calc_q(self, context, output: BasicVector):
        x = self.plant_state_input.Eval(context)
        i = self._quaternion + 4
        output.SetFromVector(
            np.array([x[i], x[i + 1], self._continuous_heading(context, x)])
        )

    def _forward_and_yaw_rate(self, x) -> tuple[float, float]:
        theta = self._yaw(x)
        j = self._velocity
        w = x[j + 2]
        v = math.cos(theta) * x[j + 3] + math.sin(theta) * x[j + 4]
        return v, w

    def _calc_V(self, context, output: BasicVector):
        x = self.plant_state_input.Eval(context)
        v, w = self._forward_and_yaw_rate(x)
        output.SetFromVector(np.array([v, w]))

    def _calc_slip(self, context, output: BasicVector):
        x = self.plant_state_input.Eval(context)
        v, w = self._forward_and_yaw_rate(x)
        right, left = self._wheel_rates
        Rw = self._R * w
        output.SetFromVector(
            np.array([x[right] * self._r - (v + Rw), x[left] * self._r - (v - Rw)])
        )
