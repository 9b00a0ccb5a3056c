from drake_wmr.systems.kernels.actuation cimport TorqueMapKernel
from drake_wmr.systems.kernels.controller cimport ControllerKernel
from drake_wmr.systems.kernels.disturbance cimport DisturbanceKernel
from drake_wmr.systems.kernels.estimator cimport EstimatorKernel
from drake_wmr.systems.kernels.kinematics cimport KinematicLawKernel
from drake_wmr.systems.kernels.plant cimport IdealDynamicsKernel, UncertaintyKernel
from drake_wmr.systems.kernels.reference cimport ReferenceKernel
from drake_wmr.systems.kernels.sensors cimport OdometryKernel
from drake_wmr.systems.kernels.traction cimport TractionControlKernel

cdef class FusedStep:
    cdef public ControllerKernel controller
    cdef public ReferenceKernel reference
    cdef public DisturbanceKernel disturbance
    cdef public KinematicLawKernel law
    cdef public TorqueMapKernel torques
    cdef public IdealDynamicsKernel ideal
    cdef public OdometryKernel odometry
    cdef public EstimatorKernel estimator
    cdef public TractionControlKernel traction
    cdef public UncertaintyKernel uncertainty
    cdef public bint contact, has_encoder, has_estimator, noisy, has_traction
    cdef public bint has_uncertainty
    cdef public Py_ssize_t quaternion, velocity, right, left, angle_R, angle_L
    cdef public Py_ssize_t plant_at, buffer_at, buffer_size, encoder_at, estimator_at
    cdef public Py_ssize_t c0, c1, log_at, traction_at, f_at, f_memory_at
    cdef public double wheel_r, half_axle, drag_v, drag_w, h
    cpdef void step(self, double t, const double[::1] held, const double[::1] plant,
                    double[::1] out, double n0, double n1, double n2, double n3, double n4,
                    double g)
    cdef void sample_controller(self, const double[::1] held, double[::1] out,
                                double v_d, double w_d, double v_d_dot, double w_d_dot,
                                double v_c, double w_c, double saturated, double f_a,
                                double m_a) except *

cdef void write_log(double[::1] out, Py_ssize_t at, double px, double py, double theta,
                    double x_r, double y_r, double theta_r, double v, double w,
                    double v_d, double w_d, double e1, double e2, double e3)
