cpdef (double, double, double, double) velocity_along_curve(
    double dx, double dy, double ddx, double ddy, double dddx, double dddy)

cdef inline void write_sample(double* out, double x, double y, double theta, double v,
                              double w, double v_dot, double w_dot) noexcept

cdef class ReferenceKernel:
    cdef void sample(self, double t, double* out) except *

cdef class CircleReference(ReferenceKernel):
    cdef public double v, w, x0, y0, theta0, rho, sin0, cos0

cdef class FigureEightReference(ReferenceKernel):
    cdef public double a, rate, a1, a2, a3, psi, cos_psi, sin_psi, cx, cy

cdef class LineReference(ReferenceKernel):
    cdef public double x0, y0, theta0, cos0, sin0, speed, acceleration

cdef class SplineReference(ReferenceKernel):
    cdef double[::1] knots, quintics, coefficients, widths, headings
    cdef public Py_ssize_t pieces, samples
    cdef public bint closed
    cdef public double length, turn_per_lap, speed
    cdef public double start_x, start_y, start_dx, start_dy
    cdef public double end_x, end_y, end_dx, end_dy
    cdef Py_ssize_t piece(self, double s) except? -1
    cdef void straight(self, double x, double y, double dx, double dy, double theta,
                       double distance, double* out) except *

cdef class ScheduledReference(ReferenceKernel):
    cdef public ReferenceKernel base
    cdef double[::1] times, rates, taus
    cdef public Py_ssize_t knots
    cpdef (double, double, double) timing(self, double t)

cdef class PythonReference(ReferenceKernel):
    cdef public object shape
