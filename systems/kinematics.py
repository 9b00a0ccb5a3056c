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

from drake_wmr.systems.angles import wrap_angle
from drake_wmr.systems.validation import require_positive


@dataclasses.dataclass
class KinematicGains:
    """Gains of the kinematic law, eq. (16); the paper's section 5 values."""

    # Gain on the along-track error e1 in v_d, 1/s (> 0).
    k1: float = 8.0
    # Gain on the cross-track error e2 in w_d (times v_r), rad/m² (> 0).
    k2: float = 6.3
    # Gain on the heading error sin e3 in w_d (times v_r), rad/m (> 0).
    k3: float = 4.2

    def __post_init__(self):
        self.validate()

    def validate(self):
        require_positive("k1", self.k1)
        require_positive("k2", self.k2)
        require_positive("k3", self.k3)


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
        v_d, w_d = kinematic_law(e_q, eval_V_r(context).tolist(), gains)
        value = output.get_mutable_value()
        value[0] = v_d
        value[1] = w_d

    def calc_V_d_dot(context, output):
        e_q = pose_error(eval_q_r(context).tolist(), eval_q(context).tolist())
        v_d_dot, w_d_dot = kinematic_law_derivative(
            e_q,
            eval_V_r(context).tolist(),
            eval_V_r_dot(context).tolist(),
            eval_V(context).tolist(),
            gains,
        )
        value = output.get_mutable_value()
        value[0] = v_d_dot
        value[1] = w_d_dot

    return calc_V_d, calc_V_d_dot, calc_pose_error


def pose_error(q_r, q):
    """Tracking error in the robot frame, eq. (15) read as e_q = T(θ)(q_r − q).

    T(θ) = [[cos θ, sin θ, 0], [−sin θ, cos θ, 0], [0, 0, 1]] (erratum 1), so
    e1 is the error along the robot's heading, e2 across it (m), and
    e3 = θ_r − θ wrapped to (−π, π] (rad).

    Args:
        q_r: reference pose [x_r m, y_r m, θ_r rad], three floats.
        q: robot pose [x m, y m, θ rad], three floats.

    Returns:
        e_q = (e1, e2, e3), a tuple [m, m, rad].
    """
    x_r, y_r, theta_r = q_r
    x, y, theta = q
    c = math.cos(theta)
    s = math.sin(theta)
    dx = x_r - x
    dy = y_r - y
    return (c * dx + s * dy, c * dy - s * dx, wrap_angle(theta_r - theta))


def kinematic_law(e_q, V_r, gains: KinematicGains):
    """Velocity command V_d = [v_d, w_d] of eq. (16), with the erratum k3 v_r.

        v_d = k1 e1 + v_r cos e3
        w_d = w_r + k2 v_r e2 + k3 v_r sin e3

    Args:
        e_q: pose error [e1 m, e2 m, e3 rad], three floats.
        V_r: reference velocity [v_r m/s, w_r rad/s], two floats.
        gains: :class:`KinematicGains`.

    Returns:
        V_d = (v_d, w_d), a tuple [m/s, rad/s].
    """
    e1, e2, e3 = e_q
    v_r, w_r = V_r
    return (
        gains.k1 * e1 + v_r * math.cos(e3),
        w_r + v_r * (gains.k2 * e2 + gains.k3 * math.sin(e3)),
    )


def pose_error_rate(e_q, V_r, V):
    """Time derivative of e_q for a robot and a reference that roll without slip.

        ė1 = w e2 − v + v_r cos e3,  ė2 = −w e1 + v_r sin e3,  ė3 = w_r − w

    (NOTES.md item 3; derived in :func:`kinematic_law_derivative`).

    Args:
        e_q: pose error [e1 m, e2 m, e3 rad], three floats.
        V_r: reference velocity [v_r m/s, w_r rad/s], two floats.
        V: robot velocity [v m/s, w rad/s], two floats.

    Returns:
        ė_q, a tuple [m/s, m/s, rad/s].
    """
    e1, e2, e3 = e_q
    v_r, w_r = V_r
    v, w = V
    return (w * e2 - v + v_r * math.cos(e3), -w * e1 + v_r * math.sin(e3), w_r - w)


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

    Returns:
        V̇_d, a tuple [m/s², rad/s²].
    """
    _, e2, e3 = e_q
    v_r = V_r[0]
    v_r_dot, w_r_dot = V_r_dot
    e1_dot, e2_dot, e3_dot = pose_error_rate(e_q, V_r, V)
    c3 = math.cos(e3)
    s3 = math.sin(e3)
    return (
        gains.k1 * e1_dot + v_r_dot * c3 - v_r * s3 * e3_dot,
        w_r_dot
        + gains.k2 * (v_r_dot * e2 + v_r * e2_dot)
        + gains.k3 * (v_r_dot * s3 + v_r * c3 * e3_dot),
    )
