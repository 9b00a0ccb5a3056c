"""Read the paper's robot state q = [x, y, θ], V = [v, w] off the contact plant.

This is the one place that turns a MultibodyPlant state into the controller's
signals.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_wmr.systems.kernels import plant as _plant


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
        chassis_height (1): height of the base frame origin (the axle
            midpoint) above z = 0 [m]; the wheel radius while resting.
        chassis_tilt (1): angle between the chassis z axis and vertical [rad].

    State:
        one discrete variable, the continuous heading of the last sample, used
        to unwrap θ; updated every ``period`` seconds (the plant's time step),
        so θ stays continuous as long as the yaw turns less than π per period.

    The floating base's quaternion drifts off unit length in a long discrete
    simulation (about 1.4e-4 per second); it is normalized before the yaw is
    read.
    """

    def __init__(
        self,
        plant,
        base_body,
        wheel_joints,
        wheel_radius: float,
        half_axle: float,
        period: float = 1e-3,
    ):
        """
        Args:
            plant: the finalized MultibodyPlant holding the robot.
            base_body: the chassis (a floating RigidBody of ``plant``).
            wheel_joints: the (right, left) wheel joints of ``plant``.
            wheel_radius: r [m], for the slip.
            half_axle: R, half the wheel separation [m], for the slip.
            period: how often the heading branch is updated [s].
        """
        super().__init__()
        if not period > 0:
            raise ValueError(f"period must be positive, got period={period!r}")
        self._quaternion, self._velocity, self._wheel_rates = state_indices(
            plant, base_body, wheel_joints
        )
        self._r = float(wheel_radius)
        self._R = float(half_axle)

        self.plant_state_input = self.DeclareVectorInputPort(
            "plant_state", plant.num_multibody_states()
        )
        self._heading = self.DeclareDiscreteState(1)
        calc_q, calc_V, calc_slip, calc_height, calc_tilt, update_heading = (
            _make_callbacks(
                self.plant_state_input,
                self._heading,
                self._quaternion,
                self._velocity,
                self._wheel_rates,
                self._r,
                self._R,
            )
        )
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, update_heading)
        # q depends on the plant state and the heading branch only (not on
        # time), so a time change alone does not recompute it. V and the slip
        # do not depend on the heading branch: declaring that keeps the
        # heading update from invalidating (and recomputing) them.
        state_only = {self.input_port_ticket(self.plant_state_input.get_index())}
        self.q_output = self.DeclareVectorOutputPort(
            "q",
            3,
            calc_q,
            prerequisites_of_calc=state_only
            | {self.discrete_state_ticket(self._heading)},
        )
        self.V_output = self.DeclareVectorOutputPort(
            "V", 2, calc_V, prerequisites_of_calc=state_only
        )
        self.wheel_slip_output = self.DeclareVectorOutputPort(
            "wheel_slip", 2, calc_slip, prerequisites_of_calc=state_only
        )
        self.chassis_height_output = self.DeclareVectorOutputPort(
            "chassis_height", 1, calc_height, prerequisites_of_calc=state_only
        )
        self.chassis_tilt_output = self.DeclareVectorOutputPort(
            "chassis_tilt", 1, calc_tilt, prerequisites_of_calc=state_only
        )

    def get_plant_state_input_port(self):
        return self.plant_state_input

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

    def set_heading(self, context, theta: float) -> None:
        """Choose the branch of θ: the next output is the yaw nearest ``theta``.

        Args:
            context: this system's context (e.g. from
                ``GetMyMutableContextFromRoot``), whose heading state is set.
            theta: the heading to unwrap around [rad], e.g. the initial θ
                of the scenario; any real value (not wrapped).
        """
        context.get_mutable_discrete_state(self._heading).SetAtIndex(0, float(theta))


def state_indices(plant, base_body, wheel_joints) -> tuple[int, int, tuple[int, int]]:
    """Where :func:`planar_state` finds the robot in the plant's state vector.

    Args:
        plant: the finalized MultibodyPlant.
        base_body: the chassis (a floating body of ``plant``).
        wheel_joints: the (right, left) wheel joints.

    Returns:
        ``(quaternion, velocity, (right rate, left rate))`` indices into
        ``[q_plant; v_plant]``.
    """
    nq = plant.num_positions()
    return (
        base_body.floating_positions_start(),
        nq + base_body.floating_velocities_start_in_v(),
        tuple(nq + joint.velocity_start() for joint in wheel_joints),
    )


def wheel_angle_indices(wheel_joints) -> tuple[int, int]:
    """Where the (right, left) wheel angles are in ``[q_plant; v_plant]`` (for
    the wheel encoders, :func:`~drake_wmr.systems.sensors.odometry`).

    Args:
        wheel_joints: the (right, left) revolute wheel joints.
    """
    right, left = (int(joint.position_start()) for joint in wheel_joints)
    return right, left


def planar_state(x, previous_heading, quaternion, velocity, wheel_rates, r, R):
    """The robot's signals from a plant state list, as :class:`RobotStateReader`.

    The plant kernel's readout (:func:`drake_wmr.systems.kernels.plant.planar_state`),
    which the reader's output ports and the fused loop call.

    Args:
        x: the plant's state ``[q_plant; v_plant]`` (an array or a list).
        previous_heading: the heading branch held since the last sample [rad].
        quaternion: index of the base's quaternion [w, x, y, z] in ``x``
            (followed by its position).
        velocity: index of the base's angular velocity in ``x`` (followed by
            its translational velocity).
        wheel_rates: indices of the (right, left) wheel rates in ``x``.
        r: wheel radius [m].
        R: half the wheel separation [m].

    Returns:
        ``(px, py, θ, v, w, slip_R, slip_L, height, tilt)``: θ on the branch
        nearest ``previous_heading``; v along the heading, w the yaw rate.
    """
    return _plant.planar_state(
        np.ascontiguousarray(x, dtype=float), previous_heading, quaternion,
        velocity, wheel_rates[0], wheel_rates[1], r, R,
    )  # fmt: skip


def _make_callbacks(port, heading, quaternion, velocity, wheel_rates, r, R):
    """(calc_q, calc_V, calc_slip, calc_height, calc_tilt, update_heading).

    Closures over plain ints and floats that read the plant state once per
    callback as a list and take their entries of :func:`planar_state`.
    """
    eval_state = port.Eval
    readout = _plant.planar_state
    right, left = wheel_rates

    def read(context, previous=0.0):
        return readout(
            eval_state(context), previous, quaternion, velocity, right, left, r, R
        )

    def update_heading(context, discrete_state):
        # Drake hands the handler a copy of the current discrete state: read
        # the previous heading from it and overwrite it.
        value = discrete_state.get_mutable_value(heading)
        value[0] = read(context, value[0])[2]

    def calc_q(context, output: BasicVector):
        previous = context.get_discrete_state(heading).GetAtIndex(0)
        px, py, theta = read(context, previous)[:3]
        value = output.get_mutable_value()
        value[0] = px
        value[1] = py
        value[2] = theta

    def calc_V(context, output: BasicVector):
        v, w = read(context)[3:5]
        value = output.get_mutable_value()
        value[0] = v
        value[1] = w

    def calc_slip(context, output: BasicVector):
        slip_R, slip_L = read(context)[5:7]
        value = output.get_mutable_value()
        value[0] = slip_R
        value[1] = slip_L

    def calc_height(context, output: BasicVector):
        output.get_mutable_value()[0] = read(context)[7]

    def calc_tilt(context, output: BasicVector):
        output.get_mutable_value()[0] = read(context)[8]

    return calc_q, calc_V, calc_slip, calc_height, calc_tilt, update_heading
