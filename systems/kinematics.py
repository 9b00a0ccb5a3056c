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

The pure functions are numpy-friendly: the last axis holds the components
(shape (3,) or (N, 3) for poses, (2,) or (N, 2) for velocities), so a batch of
samples is one call. :class:`KinematicLaw` is the LeafSystem; its per-step path
is the same algebra written on floats (tested to agree).
"""

import dataclasses
import math

import numpy as np
from pydrake.systems.framework import LeafSystem

from drake_wmr.systems.validation import require_positive

_TWO_PI = 2.0 * math.pi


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

    Parameters:
        gains: :class:`KinematicGains` (k1 1/s, k2 rad/m², k3 rad/m).
    """

    def __init__(self, gains: KinematicGains | None = None):
        super().__init__()
        gains = dataclasses.replace(gains) if gains is not None else KinematicGains()
        gains.validate()
        self._gains = gains
        self._k1, self._k2, self._k3 = float(gains.k1), float(gains.k2), float(gains.k3)
        self._q_r_port = self.DeclareVectorInputPort("q_r", 3)
        self._V_r_port = self.DeclareVectorInputPort("V_r", 2)
        self._V_r_dot_port = self.DeclareVectorInputPort("V_r_dot", 2)
        self._q_port = self.DeclareVectorInputPort("q", 3)
        self._V_port = self.DeclareVectorInputPort("V", 2)
        poses = {self._q_r_port.ticket(), self._q_port.ticket()}
        calc_V_d, calc_V_d_dot, calc_pose_error = _make_calcs(
            self._k1,
            self._k2,
            self._k3,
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


def _make_calcs(k1, k2, k3, q_r_port, V_r_port, V_r_dot_port, q_port, V_port):
    """(V_d, V_d_dot, pose_error) output callbacks of :class:`KinematicLaw`.

    The same algebra as :func:`pose_error`, :func:`kinematic_law` and
    :func:`kinematic_law_derivative`, on floats, as closures (no attribute
    lookups on the per-step path).
    """
    eval_q_r = q_r_port.Eval
    eval_V_r = V_r_port.Eval
    eval_V_r_dot = V_r_dot_port.Eval
    eval_q = q_port.Eval
    eval_V = V_port.Eval
    cos = math.cos
    sin = math.sin
    pi = math.pi

    def pose_error_floats(context):
        x_r, y_r, theta_r = eval_q_r(context).tolist()
        x, y, theta = eval_q(context).tolist()
        c = cos(theta)
        s = sin(theta)
        dx = x_r - x
        dy = y_r - y
        e3 = pi - (pi - (theta_r - theta)) % _TWO_PI
        return c * dx + s * dy, c * dy - s * dx, e3

    def calc_pose_error(context, output):
        e1, e2, e3 = pose_error_floats(context)
        value = output.get_mutable_value()
        value[0] = e1
        value[1] = e2
        value[2] = e3

    def calc_V_d(context, output):
        e1, e2, e3 = pose_error_floats(context)
        v_r, w_r = eval_V_r(context).tolist()
        value = output.get_mutable_value()
        value[0] = k1 * e1 + v_r * cos(e3)
        value[1] = w_r + v_r * (k2 * e2 + k3 * sin(e3))

    def calc_V_d_dot(context, output):
        e1, e2, e3 = pose_error_floats(context)
        v_r, w_r = eval_V_r(context).tolist()
        v_r_dot, w_r_dot = eval_V_r_dot(context).tolist()
        v, w = eval_V(context).tolist()
        c3 = cos(e3)
        s3 = sin(e3)
        e1_dot = w * e2 - v + v_r * c3
        e2_dot = -w * e1 + v_r * s3
        e3_dot = w_r - w
        value = output.get_mutable_value()
        value[0] = k1 * e1_dot + v_r_dot * c3 - v_r * s3 * e3_dot
        value[1] = (
            w_r_dot
            + k2 * (v_r_dot * e2 + v_r * e2_dot)
            + k3 * (v_r_dot * s3 + v_r * c3 * e3_dot)
        )

    return calc_V_d, calc_V_d_dot, calc_pose_error


def wrap_angle(angle):
    """Wrap an angle (rad; scalar or array) to (−π, π]: π stays π, −π maps to π."""
    return np.pi - np.mod(np.pi - np.asarray(angle, dtype=float), 2.0 * np.pi)


def pose_error(q_r, q):
    """Tracking error in the robot frame, eq. (15) read as e_q = T(θ)(q_r − q).

    T(θ) = [[cos θ, sin θ, 0], [−sin θ, cos θ, 0], [0, 0, 1]] (erratum 1), so
    e1 is the error along the robot's heading, e2 across it (m), and
    e3 = θ_r − θ wrapped to (−π, π] (rad).

    Args:
        q_r: reference pose [x_r, y_r, θ_r], shape (..., 3).
        q: robot pose [x, y, θ], shape (..., 3).

    Returns:
        e_q = [e1, e2, e3], shape (..., 3).
    """
    q_r = np.asarray(q_r, dtype=float)
    q = np.asarray(q, dtype=float)
    dx = q_r[..., 0] - q[..., 0]
    dy = q_r[..., 1] - q[..., 1]
    c = np.cos(q[..., 2])
    s = np.sin(q[..., 2])
    e3 = wrap_angle(q_r[..., 2] - q[..., 2])
    return np.stack([c * dx + s * dy, -s * dx + c * dy, e3], axis=-1)


def kinematic_law(e_q, V_r, gains: KinematicGains):
    """Velocity command V_d = [v_d, w_d] of eq. (16), with the erratum k3 v_r.

        v_d = k1 e1 + v_r cos e3
        w_d = w_r + k2 v_r e2 + k3 v_r sin e3

    Args:
        e_q: pose error [e1 m, e2 m, e3 rad], shape (..., 3).
        V_r: reference velocity [v_r m/s, w_r rad/s], shape (..., 2).
        gains: :class:`KinematicGains`.

    Returns:
        V_d [m/s, rad/s], shape (..., 2).
    """
    e_q = np.asarray(e_q, dtype=float)
    V_r = np.asarray(V_r, dtype=float)
    e1, e2, e3 = e_q[..., 0], e_q[..., 1], e_q[..., 2]
    v_r, w_r = V_r[..., 0], V_r[..., 1]
    v_d = gains.k1 * e1 + v_r * np.cos(e3)
    w_d = w_r + gains.k2 * v_r * e2 + gains.k3 * v_r * np.sin(e3)
    return np.stack([v_d, w_d], axis=-1)


def pose_error_rate(e_q, V_r, V):
    """Time derivative of e_q for a robot and a reference that roll without slip.

        ė1 = w e2 − v + v_r cos e3,  ė2 = −w e1 + v_r sin e3,  ė3 = w_r − w

    (NOTES.md item 3; derived in :func:`kinematic_law_derivative`).

    Args:
        e_q: pose error [e1, e2, e3], shape (..., 3).
        V_r: reference velocity [v_r, w_r], shape (..., 2).
        V: robot velocity [v, w], shape (..., 2).

    Returns:
        ė_q [m/s, m/s, rad/s], shape (..., 3).
    """
    e_q = np.asarray(e_q, dtype=float)
    V_r = np.asarray(V_r, dtype=float)
    V = np.asarray(V, dtype=float)
    e1, e2, e3 = e_q[..., 0], e_q[..., 1], e_q[..., 2]
    v_r, w_r = V_r[..., 0], V_r[..., 1]
    v, w = V[..., 0], V[..., 1]
    return np.stack(
        [w * e2 - v + v_r * np.cos(e3), -w * e1 + v_r * np.sin(e3), w_r - w], axis=-1
    )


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
        e_q: pose error [e1 m, e2 m, e3 rad], shape (..., 3).
        V_r: reference velocity [v_r m/s, w_r rad/s], shape (..., 2).
        V_r_dot: its derivative [v̇_r m/s², ẇ_r rad/s²], shape (..., 2).
        V: robot velocity [v m/s, w rad/s], shape (..., 2).
        gains: :class:`KinematicGains`.

    Returns:
        V̇_d [m/s², rad/s²], shape (..., 2).
    """
    e_q = np.asarray(e_q, dtype=float)
    V_r = np.asarray(V_r, dtype=float)
    V_r_dot = np.asarray(V_r_dot, dtype=float)
    e_dot = pose_error_rate(e_q, V_r, V)
    e2, e3 = e_q[..., 1], e_q[..., 2]
    e1_dot, e2_dot, e3_dot = e_dot[..., 0], e_dot[..., 1], e_dot[..., 2]
    v_r = V_r[..., 0]
    v_r_dot, w_r_dot = V_r_dot[..., 0], V_r_dot[..., 1]
    c3 = np.cos(e3)
    s3 = np.sin(e3)
    v_d_dot = gains.k1 * e1_dot + v_r_dot * c3 - v_r * s3 * e3_dot
    w_d_dot = (
        w_r_dot
        + gains.k2 * (v_r_dot * e2 + v_r * e2_dot)
        + gains.k3 * (v_r_dot * s3 + v_r * c3 * e3_dot)
    )
    return np.stack([v_d_dot, w_d_dot], axis=-1)
