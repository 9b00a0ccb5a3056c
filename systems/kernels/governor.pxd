from drake_wmr.systems.kernels.reference cimport ReferenceKernel

cdef class NominalDemand:
    cdef public double m00, m01, m10, m11, i00, i01, i10, i11, r, mass, g, mu, limit
    cdef public double load
    cpdef (double, double) wheel_torques(self, double v_dot, double w_dot)
    cpdef double friction_use(self, double tau, double v, double w)
    cpdef double ratio(self, double v, double w, double v_dot, double w_dot, double accel)

cdef class GovernedReference(ReferenceKernel):
    cdef public ReferenceKernel inner
    cdef public NominalDemand demand
    cdef public double h, margin, recovery, lag, rate, last_rate, min_rate
    cdef public Py_ssize_t k
    cdef double target(self, double tau) except? -1.0
    cdef double ahead(self, double tau) except? -1.0
    cpdef void advance(self, Py_ssize_t k) except *
    cpdef tuple state(self, double t)
    cdef double time_at(self, double t, Py_ssize_t k) noexcept

cpdef (double, double, double, double) demand_peaks(ReferenceKernel reference,
                                                    NominalDemand demand, double h,
                                                    Py_ssize_t samples)
