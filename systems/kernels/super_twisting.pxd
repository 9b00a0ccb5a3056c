from drake_wmr.systems.kernels.controller cimport ControllerKernel
from drake_wmr.systems.kernels.sliding_mode cimport NominalModel

cpdef double sign(double x) noexcept

cdef class SuperTwistingKernel(ControllerKernel):
    cdef public NominalModel nominal
    cdef public object model, gains
    cdef public double l0, l1, k1_0, k1_1, k2_0, k2_1, initial_e0, initial_e1
    cdef public bint anti_windup
    cdef void sample(self, const double* x, const double* u, double* xn, double* y) except *
