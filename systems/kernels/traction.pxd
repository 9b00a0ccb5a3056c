cpdef (double, double) rim_speeds(double v, double w, double slip_R, double slip_L,
                                  double R)

cdef class TractionControlKernel:
    cdef public double h, half_axle, slip_speed, max_acceleration, drop, floor, hold
    cdef public double recovery, friction, traction_per_friction
    cdef public Py_ssize_t window, size
    cpdef (double, double, double, double) sample(
        self, const double[::1] held, Py_ssize_t at, double rim_R, double rim_L,
        double v, double w, double tau_R, double tau_L, double[::1] out,
        Py_ssize_t out_at)
    cpdef double onset_friction(self, double mu, double tau)
    cpdef (double, double, double) wheel(self, double k, double hold, double rim,
                                         double ground, double oldest)
