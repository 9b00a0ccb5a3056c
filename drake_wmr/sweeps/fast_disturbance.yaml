# A disturbance faster than the estimators follow (the scenario
# `fast_disturbance`: every control arm on the ideal plant, 2 N and 0.5 N m at
# 10 Hz) over 20 seeds: each seed draws the initial offset per component
# around the arms' own and the disturbance's phase uniformly in [0, 2 pi).
# Paired by seed; the report compares each arm with BEL-TSMC-learns run by
# run.
#
# Declared before running: RMS position error from tracking.compare_from on
# (rms_error_compared_m) and over the steady part, torque total variation
# (each wheel), time at the torque limit, f_estimate_error where the arm has
# an estimate (no change times: the disturbance is stationary).
name: fast_disturbance
description: >-
  Every control arm on the ideal plant under a sinusoidal disturbance above
  the estimators' bandwidths, twenty seeds of random initial offsets and
  disturbance phases: does an estimate of f that cannot follow f help, or
  hurt?
base: fast_disturbance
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
