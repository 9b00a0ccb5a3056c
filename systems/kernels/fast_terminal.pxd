from drake_wmr.systems.kernels.sliding_mode cimport SlidingModeKernel

cpdef (double, double) fast_terminal_surface((double, double) e, (double, double) e_dot, (double, double) k1, (double, double) k2, double gamma1,
                                 double gamma2)

cdef class FastTerminalKernel(SlidingModeKernel):
    cdef public double k1_0, k1_1, k2_0, k2_1, gamma1, gamma2, K_p0, K_p1, rho0, rho1
