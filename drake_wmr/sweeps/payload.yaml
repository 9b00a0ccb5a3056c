# A slow payload change (the scenario `payload`: every control arm on the
# ideal plant along a figure eight while m-bar grows by 50 % over 10 s from
# 6 s) over 20 seeds: each seed draws the initial offset per component around
# the arms' own. Paired by seed; the report compares each arm with
# BEL-TSMC-learns run by run.
#
# Declared before running: RMS position error from tracking.compare_from on
# (rms_error_compared_m) and over the steady part, torque total variation
# (each wheel), time at the torque limit, the peak position error after the
# payload starts and the time to recover into 20 um, f_estimate_error where
# the arm has an estimate.
name: payload
description: >-
  Every control arm on the ideal plant along a figure eight while a payload
  half the robot's mass is loaded slowly, twenty seeds of random initial
  offsets: does an estimate that keeps what it learned, or one that follows
  f, track a drifting uncertainty better?
base: payload
controllers: [SMC, TSMC-rho2, TSMC-mean, DOB-TSMC, DOB-matched, BEL-TSMC-learns]
reference_controller: BEL-TSMC-learns
metrics:
  - rms_error_compared_m
  - rms_error_m
  - tv_rate_Nm_per_s_R
  - tv_rate_Nm_per_s_L
  - time_saturated_s
  - change_peak_error_m
  - change_recovery_s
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
