# The robustness sweep with the sensors of a real robot: the field_sensed
# scenario (pose noise of 1 mm / 2 mrad, 4096-count wheel encoders read
# through the Kalman filter, a yaw-rate gyro with a 0.01 rad/s bias, a 2 ms
# delay) over the robustness spec's grid and Monte Carlo ranges of initial
# offset, floor friction, true mass and motor limit, in 10 s runs (long
# enough for the twice-offset starts to settle). Compare with the same grid
# without sensors (docs/study.md, "Robustness sweep, before and after").
name: robustness_sensed
description: >-
  The robustness sweep on field_sensed (pose noise, 4096-count encoders
  through the Kalman filter, a biased gyro, 2 ms delay): offset 0.25x to 2x
  the paper's, friction 0.3 to 1.0, true mass 0.8x to 1.4x, motor limit 1.5
  to 3 N m, SMC, TSMC and BEL-TSMC, 10 s runs: a full grid and a 200-sample
  Monte Carlo of the same ranges.
base: field_sensed
set:
  - duration=10.0
controllers: [SMC, TSMC, BEL-TSMC]
arrays: failed
parts:
  grid:
    grid:
      - name: offset
        path: initial.q
        values:
          - [0.25, 0.25, 0.7199483164]
          - [0.5, 0.5, 0.6544984695]
          - [1.0, 1.0, 0.5235987756]
          - [2.0, 2.0, 0.2617993878]
        coordinates: [0.25, 0.5, 1.0, 2.0]
        harder: larger
      - name: friction
        path: plant.friction
        values: [1.0, 0.6, 0.3]
        harder: smaller
      - name: mass_scale
        path: robot.mass_scale
        values: [1.1, 0.8, 1.4]
        harder: larger
      - name: torque_limit
        path: torque_limit.limit
        values: [2.0, 1.5, 3.0]
        harder: smaller
  monte_carlo:
    monte_carlo:
      samples: 200
      parameters:
        initial.q: !UniformVector
          min: [0.25, 0.25, 0.2617993878]
          max: [2.0, 2.0, 0.7199483164]
        plant.friction: !Uniform {min: 0.3, max: 1.0}
        robot.mass_scale: !Uniform {min: 0.8, max: 1.4}
        torque_limit.limit: !Uniform {min: 1.5, max: 3.0}
