from drake_wmr.systems.kernels.sliding_mode cimport SlidingModeKernel

cdef class ComputedTorqueKernel(SlidingModeKernel):
    cdef public double K_d0, K_d1
