"""Any controller kernel as a LeafSystem with the sliding-mode controllers' ports.

A kernel (``size``, ``initial_state()``, ``step(x, V_d, V_d_dot, V,
saturated, tau_applied) -> (new state, logged)``, the form the fused loop runs,
:mod:`drake_wmr.systems.fused_loop`) is the whole sample of a controller. A
:class:`KernelController` runs that same ``step`` as its periodic discrete
update, so a controller written once as a kernel is also a system for the
modular diagram and for diagrams of your own: one implementation, both paths.
"""

from pydrake.systems.framework import BasicVector, LeafSystem

from drake_wmr.systems.validation import require_positive


class KernelController(LeafSystem):
    """A digital controller whose sample is ``kernel.step``.

    Input ports:
        V_d (2), V_d_dot (2), V (2): as the sliding-mode controllers'.
        saturated (1, optional to connect): > 0.5 when the held torque was
            limited; 0 when unconnected.
        tau_applied (2, optional to connect): the applied generalized force
            [N, N m]; the held τ̄ when unconnected.
        mo (2, only for a kernel with ``compensated`` true): a compensation
            its sample adds to τ̄ (BEL's MO in BEL-TSMC's diagram) [N, N m].

    Output ports:
        tau_bar (2), e (2), e_dot (2), s (2): the first eight state entries
        ``[τ̄, e, ė, s]`` every kernel starts with (held between samples).
        logged (18): the kernel's logged values of the instant
            (``step(...)[1]``, what the fused loop logs), and from it
            mo (2), ec (2), G_A (4), G_OC (4): an estimate of f and what it
            estimates, a learner's weights (zero for a kernel without them).

    State: one discrete group, the kernel's state, updated every
    ``control_period`` from t = 0.

    Args:
        kernel: the controller's kernel (kept; its ``initial_state()`` is the
            default state).
        control_period: the sample period h [s].
    """

    def __init__(self, kernel, control_period: float):
        super().__init__()
        require_positive("control_period", control_period)
        self._kernel = kernel
        self._period = float(control_period)
        self._V_d = self.DeclareVectorInputPort("V_d", 2)
        self._V_d_dot = self.DeclareVectorInputPort("V_d_dot", 2)
        self._V = self.DeclareVectorInputPort("V", 2)
        self._saturated = self.DeclareVectorInputPort("saturated", 1)
        self._tau_applied = self.DeclareVectorInputPort("tau_applied", 2)
        self._mo = None
        if getattr(kernel, "compensated", False):
            self._mo = self.DeclareVectorInputPort("mo", 2)
        state = self.DeclareDiscreteState(BasicVector(kernel.initial_state()))
        self.DeclarePeriodicDiscreteUpdateEvent(
            self._period, 0.0, _make_update(self, kernel.step)
        )
        for name, start in (("tau_bar", 0), ("e", 2), ("e_dot", 4), ("s", 6)):
            self.DeclareVectorOutputPort(
                name,
                2,
                _make_slice(start),
                prerequisites_of_calc={self.discrete_state_ticket(state)},
            )
        # The kernel's logged values, computed once per instant (Drake caches
        # the port) and sliced by the four named outputs.
        logged = self.DeclareVectorOutputPort(
            "logged", 18, _make_logged(_make_sample(self, kernel.step))
        )
        for name, start, size in (
            ("mo", 6, 2),
            ("ec", 8, 2),
            ("G_A", 10, 4),
            ("G_OC", 14, 4),
        ):
            self.DeclareVectorOutputPort(
                name, size, _make_port_slice(logged, start, size)
            )

    def kernel(self):
        """The kernel this system runs (the fused loop runs it too)."""
        return self._kernel

    def get_V_d_input_port(self):
        return self.get_input_port(0)

    def get_V_d_dot_input_port(self):
        return self.get_input_port(1)

    def get_V_input_port(self):
        return self.get_input_port(2)

    def get_saturated_input_port(self):
        return self.get_input_port(3)

    def get_tau_applied_input_port(self):
        return self.get_input_port(4)

    def get_mo_input_port(self):
        """The ``mo`` input; only for a kernel whose ``compensated`` is true."""
        if self._mo is None:
            raise RuntimeError(
                f"{type(self).__name__} has no mo input; construct it with "
                "use_compensation_input=True (a kernel with compensated = True)"
            )
        return self._mo

    def get_tau_bar_output_port(self):
        return self.GetOutputPort("tau_bar")

    def get_e_output_port(self):
        return self.GetOutputPort("e")

    def get_e_dot_output_port(self):
        return self.GetOutputPort("e_dot")

    def get_s_output_port(self):
        return self.GetOutputPort("s")

    def get_logged_output_port(self):
        return self.GetOutputPort("logged")

    def get_mo_output_port(self):
        return self.GetOutputPort("mo")

    def control_period(self) -> float:
        """The sample period h [s]."""
        return self._period


def _make_sample(system, step):
    """``step`` on the sampled inputs and the state: ``(new state, logged)``."""
    eval_V_d = system._V_d.Eval
    eval_V_d_dot = system._V_d_dot.Eval
    eval_V = system._V.Eval
    saturated_port = system._saturated
    applied_port = system._tau_applied
    eval_mo = None if system._mo is None else system._mo.Eval

    def sample(context, x):
        saturated = (
            saturated_port.HasValue(context) and saturated_port.Eval(context)[0] > 0.5
        )
        if applied_port.HasValue(context):
            applied = applied_port.Eval(context).tolist()
        else:
            applied = [x[0], x[1]]
        inputs = (
            eval_V_d(context).tolist(),
            eval_V_d_dot(context).tolist(),
            eval_V(context).tolist(),
            saturated,
            applied,
        )
        if eval_mo is None:
            return step(x, *inputs)
        return step(x, *inputs, eval_mo(context).tolist())

    return sample


def _make_update(system, step):
    """The periodic update: the kernel's new state."""
    sample = _make_sample(system, step)

    def update(context, discrete_state):
        value = discrete_state.get_mutable_value()
        value[:] = sample(context, value.tolist())[0]

    return update


def _make_logged(sample):
    """The ``logged`` output: the kernel's logged values of the instant."""

    def calc(context, output):
        x = context.get_discrete_state_vector().get_value().tolist()
        output.get_mutable_value()[:] = sample(context, x)[1]

    return calc


def _make_port_slice(port, start, size):
    """An output of entries ``[start, start + size)`` of another output port."""
    evaluate = port.Eval

    def calc(context, output):
        output.get_mutable_value()[:] = evaluate(context)[start : start + size]

    return calc


def _make_slice(start):
    def calc(context, output):
        x = context.get_discrete_state_vector().get_value()
        output.get_mutable_value()[:] = x[start : start + 2]

    return calc


__all__ = ["KernelController"]
