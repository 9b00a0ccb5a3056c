cpdef (double, double, double) saturate(double t0, double t1, bint has_limit, double limit,
                                        bint clip)

cpdef (double, double, double) saturate_each(double t0, double t1, double limit_R,
                                             double limit_L, bint clip)

cdef class TorqueMapKernel:
    cdef public double b00, b01, b10, b11, i00, i01, i10, i11, limit
    cdef public bint has_limit, clip
    cpdef (double, double, double, double, double, double, double) map(self, double f, double m)
    cpdef (double, double, double, double, double, double, double) map_limited(
        self, double f, double m, double factor_R, double factor_L)
