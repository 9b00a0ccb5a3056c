from drake_wmr.systems.kernels.controller cimport ControllerKernel


cpdef double odd_power(double x, double alpha, double beta)
cpdef (double, double) linear_surface((double, double) e, (double, double) e_dot, (double, double) l)
cpdef (double, double) terminal_surface((double, double) e, (double, double) e_dot, (double, double) l, double alpha, double beta)
cpdef (double, double) nonsingular_surface((double, double) e, (double, double) e_dot, (double, double) l, double alpha, double beta)
cpdef (double, double) terminal_singular_term((double, double) e, (double, double) e_dot, (double, double) l, double alpha,
                                  double beta, double epsilon, double limit)
cpdef (double, double) nonsingular_term((double, double) e_dot, (double, double) l, double alpha, double beta)
cpdef (double, double) sign_switching((double, double) s, (double, double) rho)
cdef void write_state(double* xn, double f, double m, double e0, double e1,
                      double d0, double d1, double s0, double s1) noexcept
cdef void write_logged(double* y, const double* x, double mo0, double mo1,
                       double ec0, double ec1) noexcept

cdef class NominalModel:
    cdef public double m00, m01, m10, m11, i00, i01, i10, i11, inverse_norm
    cdef public double c00, c01, c10, c11
    cdef public bint has_C0
    cpdef (double, double) force(self, (double, double) acceleration, (double, double) V)
    cpdef (double, double) smoothed_switching(self, (double, double) s, (double, double) rho0, double eta)

cdef class SlidingModeKernel(ControllerKernel):
    cdef public NominalModel nominal
    cdef public object model, gains
    cdef public double initial_e0, initial_e1
    cdef public bint anti_windup, compensated, fitted
    cdef public double j00, j01, j10, j11, switching_limit, mo0, mo1
    cpdef (double, double) fitted_switching(self, double f_s, double m_s)
    cpdef (double, double, double, double) control(self, (double, double) e, (double, double) e_dot,
                                                   (double, double) V_d_dot, (double, double) V)
    cpdef (double, double, double, double, double, double, double, double) update(
        self, (double, double) e, (double, double) e_dot, (double, double) V_d, (double, double) V_d_dot, (double, double) V, bint saturated,
        bint has_mo, (double, double) mo)
    cdef void sample(self, const double* x, const double* u, double* xn, double* y) except *

cdef class SmcKernel(SlidingModeKernel):
    cdef public double l0, l1, K_r0, K_r1

cdef class TsmcKernel(SlidingModeKernel):
    cdef public double l0, l1, K_p0, K_p1, rho0, rho1, alpha, beta, eta, epsilon, term_limit
    cdef public bint terminal, sign
    cpdef (double, double) singular_term(self, (double, double) e, (double, double) e_dot)
    cpdef (double, double) equivalent_control(self, (double, double) s, (double, double) e, (double, double) e_dot, (double, double) V_d_dot, (double, double) V)
