
cpdef double wrap_angle(double angle)
cpdef (double, double, double) pose_error((double, double, double) q_r, (double, double, double) q)
cpdef (double, double, double) pose_error_rate((double, double, double) e_q, (double, double) V_r, (double, double) V)
cpdef (double, double, double) shaped(double x, double k, double a)
cpdef double clip(double x, double limit) noexcept

cdef class KinematicLawKernel:
    cdef public object gains
    cdef public double k1, k2, k3, length, max_speed, max_turn_rate
    cdef public double max_acceleration, max_angular_acceleration
    cdef public bint bounded
    cpdef (double, double) command(self, (double, double, double) e_q, (double, double) V_r)
    cpdef (double, double, double, double, double, double, double, double) bounded_terms(
        self, (double, double, double) e_q, (double, double) V_r)
    cpdef (double, double) command_rate(self, (double, double, double) e_q, (double, double) V_r, (double, double) V_r_dot, (double, double) V)
    cpdef (double, double) bounded_command_rate(self, (double, double, double) e_q, (double, double) V_r, (double, double) V_r_dot, (double, double) V)
