"""The kinematic tracking law (eq. 15-16, Kanayama's law) and its derivative.

The outer loop of all three controllers: from the reference (q_r, V_r, V̇_r)
and the robot's pose q and velocity V it computes the tracking error e_q in
the robot frame (eq. 15), the velocity command V_d (eq. 16) and its time
derivative V̇_d, which the sliding-mode controllers use as Z̈_d (NOTES.md,
item 3).

Readings of the paper (``paper/NOTES.md``):

- eq. (15) lost its right-hand vector: e_q = T(θ)(q_r − q), T the rotation
  shown, with e3 wrapped to (−π, π] (erratum 1);
- eq. (16) has ``k3 v3 sin e3``; read k3 v_r sin e3 (erratum 2):
  v_d = k1 e1 + v_r cos e3,  w_d = w_r + k2 v_r e2 + k3 v_r sin e3;
- V̇_d is computed analytically from the error dynamics (erratum 3), see
  :func:`kinematic_law_derivative`.

The pure functions work on plain floats (a pose is three floats, a velocity
two; they return tuples) with the math module, so that :class:`KinematicLaw`,
the LeafSystem, calls the same functions at every evaluation.
"""

import dataclasses
import math

from pydrake.systems.framework import LeafSystem

from drake_wmr.systems.kernels import kinematics as _kernel
from drake_wmr.systems.validation import require, require_positive


@dataclasses.dataclass
class KinematicGains:
    """Gains of the kinematic law, eq. (16); the paper's section 5 values."""

    # Gain on the along-track error e1 in v_d, 1/s (> 0).
    k1: float = 8.0
    # Gain on the cross-track error e2 in w_d (times v_r), rad/m² (> 0).
    k2: float = 6.3
    # Gain on the heading error sin e3 in w_d (times v_r), rad/m (> 0).
    k3: float = 4.2
    # The bounded law (:func:`kinematic_law`): True, False (the paper's law),
    # or None: on when the scenario limits the wheel torque (a motor limit or
    # a traction margin; a KinematicLaw built directly with None runs the
    # paper's law).
    bounded: bool | None = None
    # Error scale L of the bounded law [m]: the cross-track error enters as
    # e2 / sqrt(1 + |e|^2 / L^2), so its term stays below k2 |v_r| L (the
    # along-track term is shaped by max_acceleration, and clipped by
    # max_speed).
    length: float = 0.05
    # Speed limit of the bounded law, |v_d| <= max_speed [m/s].
    max_speed: float = 3.0
    # Turn-rate limit of the bounded law, |w_d| <= max_turn_rate [rad/s].
    max_turn_rate: float = 4.0
    # Acceleration the bounded law's e1 term may ask for [m/s²]; None: derived
    # by the scenario from the torque it has (Scenario.kinematic_gains), or
    # unshaped in a KinematicLaw built directly.
    max_acceleration: float | None = None
    # Angular acceleration its heading term may ask for [rad/s²]; None as above.
    max_angular_acceleration: float | None = None
    # Share of the wheels' torque the derived accelerations use (the rest is
    # left for the model error, the disturbance and the switching) [-].
    acceleration_share: float = 0.5

    def __post_init__(self):
        self.validate()

    def validate(self):
        require_positive("k1", self.k1)
        require_positive("k2", self.k2)
        require_positive("k3", self.k3)
        require(
            self.bounded in (None, True, False),
            "bounded",
            self.bounded,
            "be true, false or null (null: on with a motor limit)",
        )
        require_positive("length", self.length)
        require_positive("max_speed", self.max_speed)
        require_positive("max_turn_rate", self.max_turn_rate)
        for name in ("max_acceleration", "max_angular_acceleration"):
            if getattr(self, name) is not None:
                require_positive(name, getattr(self, name))
        require(
            0.0 < self.acceleration_share <= 1.0,
            "acceleration_share",
            self.acceleration_share,
            "be in (0, 1]",
        )

    def resolved(self, motor_limited: bool) -> "KinematicGains":
        """A copy with ``bounded`` decided: None becomes ``motor_limited``.

        Args:
            motor_limited: whether the scenario has a motor torque limit.
        """
        bounded = motor_limited if self.bounded is None else self.bounded
        return dataclasses.replace(self, bounded=bool(bounded))

    def with_accelerations(self, F_max, M_max, m, I) -> "KinematicGains":
        """A copy whose unset acceleration limits are derived from the torque.

        ``max_acceleration = share F_max / m``, ``max_angular_acceleration =
        share M_max / I`` (``share`` = :attr:`acceleration_share`).

        Args:
            F_max: the largest forward force the wheels give [N].
            M_max: the largest yaw torque they give [N m].
            m: the nominal m̄ [kg].
            I: the nominal Ī [kg m²].
        """
        share = self.acceleration_share
        a = self.max_acceleration
        alpha = self.max_angular_acceleration
        return dataclasses.replace(
            self,
            max_acceleration=share * F_max / m if a is None else a,
            max_angular_acceleration=share * M_max / I if alpha is None else alpha,
        )


class KinematicLaw(LeafSystem):
    """The kinematic law (eq. 15-16) with V̇_d from the error dynamics.

    A static map, not sampled: outputs follow the inputs at every evaluation
    (direct feedthrough; the controllers downstream sample it).

    Input ports:

    - ``q_r`` (3): reference pose [x_r m, y_r m, θ_r rad].
    - ``V_r`` (2): reference velocity [v_r m/s, w_r rad/s].
    - ``V_r_dot`` (2): its derivative [v̇_r m/s², ẇ_r rad/s²].
    - ``q`` (3): robot pose [x m, y m, θ rad] (θ need not be wrapped).
    - ``V`` (2): robot velocity [v m/s, w rad/s].

    Output ports:

    - ``V_d`` (2): velocity command [v_d m/s, w_d rad/s], eq. (16); depends on
      ``q_r``, ``V_r``, ``q``.
    - ``V_d_dot`` (2): its time derivative [m/s², rad/s²],
      :func:`kinematic_law_derivative`; depends on all inputs.
    - ``pose_error`` (3): e_q = [e1 m, e2 m, e3 rad], eq. (15), e3 in (−π, π];
      depends on ``q_r``, ``q``.

    State: none.

    Args:
        gains: :class:`KinematicGains` (k1 1/s, k2 rad/m², k3 rad/m); default
            the paper's.
    """

    def __init__(self, gains: KinematicGains | None = None):
        super().__init__()
        gains = dataclasses.replace(gains) if gains is not None else KinematicGains()
        gains.validate()
        self._gains = gains
        self._q_r_port = self.DeclareVectorInputPort("q_r", 3)
        self._V_r_port = self.DeclareVectorInputPort("V_r", 2)
        self._V_r_dot_port = self.DeclareVectorInputPort("V_r_dot", 2)
        self._q_port = self.DeclareVectorInputPort("q", 3)
        self._V_port = self.DeclareVectorInputPort("V", 2)
        poses = {self._q_r_port.ticket(), self._q_port.ticket()}
        calc_V_d, calc_V_d_dot, calc_pose_error = _make_calcs(
            dataclasses.replace(gains),
            self._q_r_port,
            self._V_r_port,
            self._V_r_dot_port,
            self._q_port,
            self._V_port,
        )
        self._V_d_port = self.DeclareVectorOutputPort(
            "V_d",
            2,
            calc_V_d,
            prerequisites_of_calc=poses | {self._V_r_port.ticket()},
        )
        self._V_d_dot_port = self.DeclareVectorOutputPort(
            "V_d_dot",
            2,
            calc_V_d_dot,
            prerequisites_of_calc={self.all_input_ports_ticket()},
        )
        self._pose_error_port = self.DeclareVectorOutputPort(
            "pose_error", 3, calc_pose_error, prerequisites_of_calc=poses
        )

    @property
    def gains(self) -> KinematicGains:
        """A copy of the gains the system was built with."""
        return dataclasses.replace(self._gains)

    def get_q_r_input_port(self):
        return self._q_r_port

    def get_V_r_input_port(self):
        return self._V_r_port

    def get_V_r_dot_input_port(self):
        return self._V_r_dot_port

    def get_q_input_port(self):
        return self._q_port

    def get_V_input_port(self):
        return self._V_port

    def get_V_d_output_port(self):
        return self._V_d_port

    def get_V_d_dot_output_port(self):
        return self._V_d_dot_port

    def get_pose_error_output_port(self):
        return self._pose_error_port


def _make_calcs(gains, q_r_port, V_r_port, V_r_dot_port, q_port, V_port):
    """(V_d, V_d_dot, pose_error) output callbacks of :class:`KinematicLaw`.

    Closures over the ports' bound methods (attribute access on a pydrake
    LeafSystem costs about 0.5 µs per lookup) that call the pure functions.
    """
    law = _kernel.KinematicLawKernel(gains)
    command = law.command
    command_rate = law.command_rate
    eval_q_r = q_r_port.Eval
    eval_V_r = V_r_port.Eval
    eval_V_r_dot = V_r_dot_port.Eval
    eval_q = q_port.Eval
    eval_V = V_port.Eval

    def calc_pose_error(context, output):
        e1, e2, e3 = pose_error(eval_q_r(context).tolist(), eval_q(context).tolist())
        value = output.get_mutable_value()
        value[0] = e1
        value[1] = e2
        value[2] = e3

    def calc_V_d(context, output):
        e_q = pose_error(eval_q_r(context).tolist(), eval_q(context).tolist())
        v_d, w_d = command(e_q, eval_V_r(context).tolist())
        value = output.get_mutable_value()
        value[0] = v_d
        value[1] = w_d

    def calc_V_d_dot(context, output):
        e_q = pose_error(eval_q_r(context).tolist(), eval_q(context).tolist())
        v_d_dot, w_d_dot = command_rate(
            e_q,
            eval_V_r(context).tolist(),
            eval_V_r_dot(context).tolist(),
            eval_V(context).tolist(),
        )
        value = output.get_mutable_value()
        value[0] = v_d_dot
        value[1] = w_d_dot

    return calc_V_d, calc_V_d_dot, calc_pose_error


#: The wrap of e3 to (−π, π] (the kernel's).
wrap_angle = _kernel.wrap_angle
#: Eq. (15) (the kernel's, compiled from the same source where built).
pose_error = _kernel.pose_error
#: ė_q (the kernel's).
pose_error_rate = _kernel.pose_error_rate


def kinematic_law(e_q, V_r, gains: KinematicGains):
    """Velocity command V_d = [v_d, w_d] of eq. (16), with the erratum k3 v_r.

    The paper's law (``gains.bounded`` false or None)::

        v_d = k1 e1 + v_r cos e3
        w_d = w_r + k2 v_r e2 + k3 v_r sin e3

    The bounded law (``gains.bounded`` true; docs/systems.md): the cross-track
    error enters normalised, ρ = sqrt(1 + (e1² + e2²)/L²), the along-track
    and heading terms are shaped by :func:`shaped` so that following them
    asks for at most the accelerations a_v, a_w, and the command is clipped
    to the robot's speed and turn-rate limits::

        v_d = clip(v_r cos e3 + φ(e1; k1, a_v), ±max_speed)
        w_d = clip(w_r + k2 v_r e2/ρ + φ(sin e3; k3 v_r, a_w), ±max_turn_rate)

    Near the reference the two laws agree (φ(x; k, a) = k x for
    |x| <= a/k², and ρ → 1).

    Args:
        e_q: pose error [e1 m, e2 m, e3 rad], three floats.
        V_r: reference velocity [v_r m/s, w_r rad/s], two floats.
        gains: :class:`KinematicGains`.

    Returns:
        V_d = (v_d, w_d), a tuple [m/s, rad/s].
    """
    return _kernel.KinematicLawKernel(gains).command(e_q, V_r)


def shaped(x, k, a):
    """φ(x; k, a) and its slopes: k x near 0, the square-root law beyond.

        φ = k x                                 for |x| <= a/k²,
        φ = sign(k x) sqrt(2 a |x| − a²/k²)     beyond (C¹ at the knee),

    so that a first-order loop ẋ = −φ(x) asks for φ̇ = −φ'(x) φ(x), of size
    k² |x| <= a inside and exactly a beyond: the command never changes
    faster than the acceleration a. With ``a`` None (or k = 0), φ = k x.

    Args:
        x: the error.
        k: the gain at 0.
        a: the largest rate of φ along ẋ = −φ(x) (> 0), or None.

    Returns:
        (φ, ∂φ/∂x, ∂φ/∂k).
    """
    return _kernel.shaped(x, k, math.inf if a is None else a)


def kinematic_law_derivative(e_q, V_r, V_r_dot, V, gains: KinematicGains):
    """Time derivative V̇_d of the command of eq. (16), analytic (NOTES.md item 3).

    Derivation. The robot and the reference are unicycles:
    ẋ = v cos θ, ẏ = v sin θ, θ̇ = w, and likewise ẋ_r = v_r cos θ_r,
    ẏ_r = v_r sin θ_r, θ̇_r = w_r. With Δx = x_r − x, Δy = y_r − y, eq. (15)
    reads e1 = cos θ Δx + sin θ Δy, e2 = −sin θ Δx + cos θ Δy, e3 = θ_r − θ
    (the wrapping adds a constant multiple of 2π, whose derivative is zero).
    Differentiating:

        ė1 = w (−sin θ Δx + cos θ Δy) + cos θ (ẋ_r − ẋ) + sin θ (ẏ_r − ẏ)
           = w e2 + v_r (cos θ cos θ_r + sin θ sin θ_r) − v (cos²θ + sin²θ)
           = w e2 − v + v_r cos e3,
        ė2 = −w (cos θ Δx + sin θ Δy) − sin θ (ẋ_r − ẋ) + cos θ (ẏ_r − ẏ)
           = −w e1 + v_r (sin θ_r cos θ − cos θ_r sin θ) − v (0)
           = −w e1 + v_r sin e3,
        ė3 = w_r − w.

    Differentiating eq. (16) (v_d = k1 e1 + v_r cos e3,
    w_d = w_r + k2 v_r e2 + k3 v_r sin e3) by the product and chain rules:

        v̇_d = k1 ė1 + v̇_r cos e3 − v_r sin e3 ė3,
        ẇ_d = ẇ_r + k2 (v̇_r e2 + v_r ė2) + k3 (v̇_r sin e3 + v_r cos e3 ė3).

    V̇_d depends on the robot's velocity V (through ė_q) but not on its
    acceleration. It is exact while the robot rolls without slip; when the
    wheels slip, the robot's true pose rate differs from [v cos θ, v sin θ, w]
    and this is V̇_d along the no-slip model.

    Args:
        e_q: pose error [e1 m, e2 m, e3 rad], three floats.
        V_r: reference velocity [v_r m/s, w_r rad/s], two floats.
        V_r_dot: its derivative [v̇_r m/s², ẇ_r rad/s²], two floats.
        V: robot velocity [v m/s, w rad/s], two floats.
        gains: :class:`KinematicGains`.

    The bounded law's V̇_d is the chain rule through ρ, zero where clipped.
    With n2 = e2/ρ, ρ̇ = (e1 ė1 + e2 ė2)/(L² ρ), ṅ2 = (ė2 − n2 ρ̇)/ρ and φ, φ'
    of :func:`shaped` (k = k1 on e1; k = k3 v_r on sin e3, a gain that moves
    with v_r):

        v̇_d = ∂φ/∂x(e1) ė1 + v̇_r cos e3 − v_r sin e3 ė3,
        ẇ_d = ẇ_r + k2 (v̇_r n2 + v_r ṅ2) + ∂φ/∂x(sin e3) cos e3 ė3
              + ∂φ/∂k k3 v̇_r,

    and 0 in a channel whose command is at its limit (the derivative of the
    clipped value; exact except at the instant it reaches the limit).

    Returns:
        V̇_d, a tuple [m/s², rad/s²].
    """
    return _kernel.KinematicLawKernel(gains).command_rate(e_q, V_r, V_r_dot, V)
