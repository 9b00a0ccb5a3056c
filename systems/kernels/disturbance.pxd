cdef class DisturbanceKernel:
    cpdef (double, double) force(self, double t)

cdef class StepForce(DisturbanceKernel):
    cdef public double F, M, start_time
    cdef double gain(self, double t) noexcept

cdef class SinusoidForce(StepForce):
    cdef public double frequency, phase

cdef class PythonDisturbance(DisturbanceKernel):
    cdef public object disturbance
