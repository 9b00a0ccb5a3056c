# cython: infer_types=True
"""The controller kernel: the interface every controller's sample implements.

A controller kernel is the whole sample of a digital controller on flat
doubles. Its state (``size`` doubles) always starts with the held τ̄ (2),
e (2), ė (2) and s (2); its sample reads the inputs

    u = [V_d (2), V_d_dot (2), V (2), saturated (1), tau_applied (2), mo (2)]

(:data:`INPUTS`) and writes the state after the sample and what a logger
sees at the instant, before the update (:data:`LOGGED`, 18 doubles):

    y = [e (2), s (2), τ̄ (2), mo (2), ec (2), G_A (4), G_OC (4)]

``mo`` and ``ec`` are an estimate of the lumped uncertainty f and what it
estimates, ``G_A`` and ``G_OC`` a learner's weights (zero where a controller
has none). The fused loop calls :meth:`ControllerKernel.sample` on pointers
into its buffers; :meth:`ControllerKernel.step` is the same sample on Python
sequences, for :class:`~drake_wmr.systems.kernel_controller.KernelController`
and for tests.
"""

import array

import cython

COMPILED = cython.compiled

#: The sample's inputs, in order, with their widths.
INPUTS = (
    ("V_d", 2),
    ("V_d_dot", 2),
    ("V", 2),
    ("saturated", 1),
    ("tau_applied", 2),
    ("mo", 2),
)

#: Length of the inputs.
INPUTS_SIZE = 11

#: What the sample logs, in order, with their widths.
LOGGED = (
    ("e", 2),
    ("s", 2),
    ("tau_bar", 2),
    ("mo", 2),
    ("ec", 2),
    ("G_A", 4),
    ("G_OC", 4),
)

#: Length of the logged values.
LOGGED_SIZE = 18


class ControllerKernel:
    """Base of every controller kernel (a subclass sets ``size`` and ``period``).

    Args:
        size: the length of the state (kept as ``size``).
        period: the sample period h [s] (kept as ``period``).
    """

    def __init__(self, size, period):
        self.size = size
        self.period = period

    def initial_state(self) -> list[float]:
        """The state before the first sample (a subclass gives it)."""
        raise NotImplementedError

    def sample(self, x, u, xn, y):
        """One sample: the new state into ``xn``, the logged values into ``y``.

        Args:
            x: the state before the sample (``size`` doubles).
            u: the inputs (:data:`INPUTS`).
            xn: where the state after the sample goes (``size`` doubles).
            y: where the logged values go (:data:`LOGGED`).
        """
        raise NotImplementedError

    def step(self, x, V_d, V_d_dot, V, saturated, tau_applied, mo=(0.0, 0.0)):
        """:meth:`sample` on Python values: ``(new state, logged)`` as lists.

        Args:
            x: the state before the sample.
            V_d: desired velocity, pair [m/s, rad/s].
            V_d_dot: its derivative, pair [m/s², rad/s²].
            V: measured velocity, pair [m/s, rad/s].
            saturated: whether the torque held over the last period was limited.
            tau_applied: the applied generalized force, pair [N, N m].
            mo: a compensation added to τ̄ by a kernel that reads it (a
                learner's MO), pair [N, N m]; others ignore it.
        """
        n = self.size
        if len(x) != n:
            raise ValueError(
                f"a state of {type(self).__name__} has {n} entries, got {len(x)}"
            )
        u = [V_d[0], V_d[1], V_d_dot[0], V_d_dot[1], V[0], V[1],
             1.0 if saturated else 0.0, tau_applied[0], tau_applied[1], mo[0],
             mo[1]]  # fmt: skip
        if cython.compiled:
            xa: cython.double[::1] = array.array("d", x)
            ua: cython.double[::1] = array.array("d", u)
            xna: cython.double[::1] = array.array("d", bytes(8 * n))
            ya: cython.double[::1] = array.array("d", bytes(8 * LOGGED_SIZE))
            self.sample(
                cython.address(xa[0]),
                cython.address(ua[0]),
                cython.address(xna[0]),
                cython.address(ya[0]),
            )
            return list(xna), list(ya)
        x = [float(v) for v in x]
        xn = [0.0] * n
        y = [0.0] * LOGGED_SIZE
        self.sample(x, u, xn, y)
        return xn, y


class PythonKernel(ControllerKernel):
    """A controller kernel written in Python, run through the kernel interface.

    ``kernel`` has ``size``, ``initial_state()`` and ``step(x, V_d, V_d_dot,
    V, saturated, tau_applied) -> (new state, logged)`` (the form of
    :meth:`ControllerKernel.step`); each sample converts to and from Python
    lists, so it runs at Python speed whatever form the other kernels have.

    Args:
        kernel: the Python kernel (kept as ``kernel``).
        control_period: the sample period h [s].
    """

    def __init__(self, kernel, control_period):
        super().__init__(int(kernel.size), float(control_period))
        self.kernel = kernel

    def initial_state(self) -> list[float]:
        """The wrapped kernel's initial state."""
        return [float(v) for v in self.kernel.initial_state()]

    def sample(self, x, u, xn, y):
        """One sample through the wrapped kernel's ``step``, on Python lists.

        Args:
            x: the state before the sample (``size`` doubles).
            u: the inputs (:data:`INPUTS`).
            xn: where the state after the sample goes (``size`` doubles).
            y: where the logged values go (:data:`LOGGED`).
        """
        new, logged = self.kernel.step(
            [x[i] for i in range(self.size)],
            (u[0], u[1]), (u[2], u[3]), (u[4], u[5]), u[6] > 0.5, (u[7], u[8]),
        )  # fmt: skip
        for i in range(self.size):
            xn[i] = new[i]
        for i in range(LOGGED_SIZE):
            y[i] = logged[i]


__all__ = [
    "INPUTS",
    "INPUTS_SIZE",
    "LOGGED",
    "LOGGED_SIZE",
    "ControllerKernel",
    "PythonKernel",
]
