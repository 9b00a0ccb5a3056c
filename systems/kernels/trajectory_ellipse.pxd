from drake_wmr.systems.kernels.reference cimport ReferenceKernel

cdef class EllipseReference(ReferenceKernel):
    cdef public double a, b, rate, psi, cos_psi, sin_psi, x0, y0
