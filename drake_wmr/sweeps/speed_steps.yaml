# Speed steps of the reference (the scenario `speed_steps`: every control
# arm on the ideal plant, field's circle with the rate stepped by 0.1 within
# 20 ms at 5, 8, 11 and 14 s) over 20 seeds: each seed draws the initial
# offset per component around the arms' own (x and y offsets 0.15 to
# 0.35 m, the heading 0.65 to 0.79 rad against the reference's pi/4), so a
# difference between arms is not one start's. The controllers of one seed
# see the same draw (paired), and the report compares each arm with
# BEL-TSMC-learns run by run.
#
# Declared before running: RMS position error from tracking.compare_from on
# (rms_error_compared_m) and over the steady part, torque total variation
# (each wheel), time at the torque limit, and after each speed step the peak
# position error and the time to recover into 20 um (the worst of the four
# steps, and the mean peak); f_estimate_error where the arm has an estimate.
name: speed_steps
description: >-
  Every control arm on the ideal plant through four fast speed steps of the
  reference, twenty seeds of random initial offsets: which estimate of f
  keeps the error smallest right after a change, and recovers first?
base: speed_steps
controllers: [SMC, TSMC-rho2, TSMC-mean, DOB-TSMC, DOB-matched, BEL-TSMC-learns]
reference_controller: BEL-TSMC-learns
metrics:
  - rms_error_compared_m
  - rms_error_m
  - tv_rate_Nm_per_s_R
  - tv_rate_Nm_per_s_L
  - time_saturated_s
  - change_peak_error_m
  - change_mean_peak_error_m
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
