from drake_wmr.systems.kernels.controller cimport ControllerKernel
from drake_wmr.systems.kernels.sliding_mode cimport TsmcKernel


cdef (double, double) channel_outputs(const double* si, Py_ssize_t s, const double* w,
                          Py_ssize_t a, Py_ssize_t o, Py_ssize_t n) noexcept
cdef void channel_update(const double* si, Py_ssize_t s, double ec, double amygdala,
                         double mo, const double* w, double* wn, Py_ssize_t a,
                         Py_ssize_t o, Py_ssize_t n, double gamma, double upsilon,
                         bint normalized, double bound, double dead_zone,
                         double leakage) noexcept
cpdef void bel_outputs(const double[::1] si, const double[::1] weights, double[::1] mo,
                       Py_ssize_t n_inputs) except *
cpdef void bel_learn(const double[::1] si, const double[::1] ec,
                     const double[::1] weights, double[::1] new, Py_ssize_t n_inputs,
                     double gamma, double upsilon, bint normalized, double bound,
                     double dead_zone, double leakage) except *
cpdef (double, double) sensory_pair(double e, double e_dot, double mu1, double mu2) noexcept
cpdef (double, double, double, double, double, double, double) uncertainty_row((double, double) V_d, (double, double) V_d_dot) noexcept
cpdef (double, double) emotional_cue((double, double) tau_bar, (double, double, double, double) M0, (double, double) V_dot) noexcept
cpdef (double, double) sampled_emotional_cue((double, double, double, double, double) previous, (double, double) V, (double, double) force_now, (double, double, double, double) M0,
                                 double period, int delay) except *
cpdef (double, double, double, double, double) stored_sample((double, double, double, double, double) previous, (double, double) V, (double, double) force_now, int delay) noexcept

cdef class BelTsmcKernel(ControllerKernel):
    cdef public TsmcKernel tsmc
    cdef public object config, M0, initial_weights
    cdef public Py_ssize_t n_inputs, lagged, filtered, stored
    cdef public double m00, m01, m10, m11, mu1, mu2, gamma, upsilon, bound
    cdef public double dead_zone, leakage, ec_gain
    cdef public bint paper, normalized
    cdef public int force_delay
    cdef void sample(self, const double* x, const double* u, double* xn, double* y) except *
