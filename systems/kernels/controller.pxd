cdef class ControllerKernel:
    cdef public Py_ssize_t size
    cdef public double period
    cdef void sample(self, const double* x, const double* u, double* xn, double* y) except *

cdef class PythonKernel(ControllerKernel):
    cdef public object kernel
