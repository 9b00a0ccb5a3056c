from drake_wmr.systems.kernels.sensors cimport OdometryKernel

cdef double PI
cdef Py_ssize_t ODOMETRY, TRAVEL, YAW, POSE, PHASE, GYRO, RIM, SUMS, SIZE

cdef class EstimatorKernel:
    cdef public OdometryKernel odometry
    cdef public double h, r, R, count, k_s, k_v, k_a, fix_gain, heading_gain, lead
    cdef public double[::1] yaw_gains
    cdef public Py_ssize_t phases
    cdef public bint gyro
    cpdef (double, double, double) ahead(self, double x, double y, double theta,
                                         double v, double w)
    cpdef (double, double, double, double, double) sample(
        self, const double[::1] held, Py_ssize_t at, bint integrate, double angle_R,
        double angle_L, double v, double w, double gyro, double fix_x, double fix_y,
        double fix_theta, double[::1] out, Py_ssize_t out_at)
