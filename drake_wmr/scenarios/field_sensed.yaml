# The field scenario with the sensors a real robot of this size has. The
# controllers read q and V with noise and late; the plant and every metric
# keep the true state. The values, and why:
#
# - Pose q: 1 mm in x and y and 2 mrad in theta (about 0.1 deg), what wheel
#   odometry fused with an IMU heading holds over a few seconds.
# - Wheel encoders of 4096 counts per revolution (a 1024-line encoder
#   decoded x4), read at the 1 kHz control rate: one count per sample is
#   2 pi r / 4096 per ms = 0.077 m/s of rim speed, so differencing alone
#   gives a wheel speed quantised to 0.077 m/s (v within 0.016 m/s RMS, w
#   within 0.063 rad/s). The estimator (a Kalman filter per wheel, on by
#   default with encoders) turns the counts into the V the controllers read.
# - A MEMS yaw-rate gyro: 0.005 rad/s of noise per reading and an
#   uncalibrated bias of 0.01 rad/s (about 0.6 deg/s), fused into w by the
#   filter, which estimates the bias.
# - A delay of 2 samples (2 ms): reading and filtering the sensors.
#
# Everything else is field's.
name: field_sensed
description: >-
  field with what real sensors give the controllers: pose noise, quantised
  wheel encoders and a yaw-rate gyro with a bias, fused by the Kalman
  filter, and a measurement delay (the values and why: see the file).
sensor_noise:
  q: [0.001, 0.001, 0.002]
sensor_delay: 2
encoders:
  counts_per_revolution: 4096
gyro:
  enabled: true
  bias: 0.01
robot:
  mass_scale: 1.1
  inertia_scale: 1.1
  com_offset: 0.02
  viscous_friction: [0.5, 0.1]
plant: !ContactPlant {}
initial:
  q: [0.25, 0.25, 0.7199483164]
  V: [0.5, 0.5]
torque_limit:
  limit: 2.0
  mode: scale
  traction_margin: 0.7
controllers:
  SMC: !Smc
    K_r: [6.0, 6.0]
    anti_windup: true
  TSMC: !Tsmc
    rho: [6.0, 6.0]
    anti_windup: true
    singular_term_limit: 10.0
  BEL-TSMC: !BelTsmc
    rho: [5.0, 5.0]
    anti_windup: true
    singular_term_limit: 10.0
    bel:
      normalized_step: true
      weight_bound: 50.0
      ec_force_delay: 1
ablation:
  tsmc_smoothed: !Tsmc
    description: "TSMC with the smoothed switching (41) at its own rho: the effect of (41)"
    rho: [6.0, 6.0]
    anti_windup: true
    singular_term_limit: 10.0
    switching: smoothed
  bel_off: !Tsmc
    description: "BEL-TSMC with BEL switched off (rho0, eq. 41, no MO): the effect of BEL"
    rho: [5.0, 5.0]
    anti_windup: true
    singular_term_limit: 10.0
    switching: smoothed
  bel_tsmc_sign: !BelTsmc
    description: "BEL-TSMC with the sign switching (30) at rho0: BEL without (41)"
    rho: [5.0, 5.0]
    anti_windup: true
    singular_term_limit: 10.0
    switching: sign
    bel:
      normalized_step: true
      weight_bound: 50.0
      ec_force_delay: 1
disturbance: !SinusoidDisturbance
  magnitude: [2.0, 0.5]
  frequency: 0.5
duration: 10.0
