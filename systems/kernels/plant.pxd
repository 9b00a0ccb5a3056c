
cpdef double yaw(double qw, double qx, double qy, double qz)
cpdef (double, double, double, double, double, double, double, double, double) planar_state(
    const double[::1] x, double previous_heading, Py_ssize_t quaternion,
    Py_ssize_t velocity, Py_ssize_t right, Py_ssize_t left, double r, double R)
cpdef (double, double, double) chassis_wrench(double F_d, double M_d, double theta,
                                              double v, double w, double b_v, double b_w)

cdef class IdealDynamicsKernel:
    cdef public double m, I, md, bv, bw, r, R, g_R, g_L
    cdef public double payload, payload_start, payload_duration
    cpdef double mass_at(self, double t) noexcept
    cpdef (double, double, double, double, double) derivatives_at(self, double t, double theta, double v, double w,
                                double tau_R, double tau_L, double F_d, double M_d)
    cpdef (double, double, double, double, double) derivatives(self, double theta, double v, double w, double tau_R,
                                double tau_L, double F_d, double M_d)
    cpdef (double, double, double, double, double) dynamics(self, double m, double theta, double v, double w,
                                double tau_R, double tau_L, double F_d, double M_d)
    cpdef void rk3_step(self, const double[::1] state, Py_ssize_t at, double t,
                        double h, double tau_R, double tau_L, (double, double, double, double, double, double) forces,
                        double[::1] out, Py_ssize_t out_at)

cdef class UncertaintyKernel:
    cdef public double m00, m01, m10, m11, b00, b01, b10, b11, period
    cpdef (double, double) applied(self, double tau_R, double tau_L) noexcept
    cpdef (double, double) instant(self, IdealDynamicsKernel model, double t, double theta, double v,
                                   double w, double tau_R, double tau_L, double F_d,
                                   double M_d)
    cpdef (double, double) stepped(self, const double[::1] memory, Py_ssize_t at,
                                   double v, double w)
    cpdef void remember(self, double[::1] out, Py_ssize_t at, double v, double w,
                        double tau_R, double tau_L)
