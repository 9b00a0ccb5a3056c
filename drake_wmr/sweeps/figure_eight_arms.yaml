# The figure eight at varying speed (the scenario `figure_eight_arms`: every
# control arm on the ideal plant, two laps of a lemniscate whose v_r and w_r
# vary along it, field's slow sinusoidal disturbance) over 20 seeds: each
# seed draws the initial offset per component around the arms' own and the
# disturbance's phase uniformly in [0, 2 pi). Paired by seed; the report
# compares each arm with BEL-TSMC-learns run by run.
#
# Declared before running: RMS position error from tracking.compare_from on
# (rms_error_compared_m) and over the steady part, torque total variation
# (each wheel), time at the torque limit, f_estimate_error where the arm has
# an estimate.
name: figure_eight_arms
description: >-
  Every control arm on the ideal plant along a figure eight at varying
  speed, twenty seeds of random initial offsets and disturbance phases: does
  BEL's fit of f in the reference's speed and yaw rate track better than an
  observer or a constant?
base: figure_eight_arms
controllers: [SMC, TSMC-rho2, TSMC-mean, DOB-TSMC, DOB-matched, BEL-TSMC-learns]
reference_controller: BEL-TSMC-learns
metrics:
  - rms_error_compared_m
  - rms_error_m
  - tv_rate_Nm_per_s_R
  - tv_rate_Nm_per_s_L
  - time_saturated_s
  - f_estimate_error
arrays: none
parts:
  seeds:
    monte_carlo:
      samples: 20
      parameters:
        initial.q: !UniformVector
          min: [0.15, 0.15, 0.65]
          max: [0.35, 0.35, 0.79]
        disturbance.phase: !Uniform {min: 0.0, max: 6.283185307}
