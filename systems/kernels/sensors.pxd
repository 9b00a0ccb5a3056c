cpdef double encoder_count(double angle, double counts_per_revolution) noexcept

cdef class OdometryKernel:
    cdef public double counts, h, r, R
    cpdef (double, double) sample(self, const double[::1] held, Py_ssize_t at,
                                  bint integrate, double angle_R, double angle_L,
                                  double v, double w, double[::1] out,
                                  Py_ssize_t out_at)

cpdef (double, double, double, double, double) delayed(
    const double[::1] held, Py_ssize_t at, Py_ssize_t size, double q0, double q1,
    double q2, double v, double w, double[::1] out, Py_ssize_t out_at)
