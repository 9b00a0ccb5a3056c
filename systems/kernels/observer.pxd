from drake_wmr.systems.kernels.controller cimport ControllerKernel
from drake_wmr.systems.kernels.sliding_mode cimport TsmcKernel


cpdef (double, double) observer_update((double, double) f_hat, (double, double) ec, (double, double) bandwidth, double h) noexcept

cpdef (double, double) mean_update((double, double) f_hat, (double, double) ec, double n, double window) noexcept

cdef class DobTsmcKernel(ControllerKernel):
    cdef public TsmcKernel tsmc
    cdef public object config, M0
    cdef public double m00, m01, m10, m11, L0, L1
    cdef public int force_delay
    cdef public bint mean
    cdef public double window, skipped
    cdef void sample(self, const double* x, const double* u, double* xn, double* y) except *
