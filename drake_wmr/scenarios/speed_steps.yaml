# Speed steps of the reference: does an estimate that extrapolates (BEL's fit
# of f in its inputs v_d, w_d, v_d w_d, w_d^2, the accelerations) beat one
# that only follows f (a disturbance observer lags it by 1/L = 50 ms at its
# default bandwidth) right after each change? The `arms` scenario (ideal
# plant, every control arm) with:
#
# - reference_speed: field's circle run at the rate 1 -> 1.1 at 5 s,
#   1.1 -> 1 at 8 s, 1 -> 0.9 at 11 s and 0.9 -> 1 at 14 s, each step a 20 ms
#   ramp (faster than the observer's 50 ms lag): v_r steps by 0.2 m/s and w_r
#   by 0.1 rad/s, the path stays the circle. Each ramp's start is a change
#   time: the peak error and the recovery time into 20 um (arms.yaml) after
#   each are metrics (drake_wmr.change_metrics).
# - no disturbance: what changes f at a step is the model error (20 % more
#   mass and inertia than the controllers are told, times the step's
#   acceleration), the drag (0.5 N s/m times v) and the centre-of-mass
#   offset's m d w^2 and m d v w: each a function of V and V_dot, which BEL's
#   inputs span.
# - torque_limit 8 N m per wheel, no traction margin: a step of 0.1 in the
#   rate within 20 ms asks about 6 N m per wheel of the nominal robot, more
#   than the 1.72 N m that `learning` allows; under that limit every arm
#   would only saturate at each step and the steps would test saturation,
#   not estimation. The ideal plant has no traction limit (rolling is
#   enforced), so the higher motor limit is the only change of the robot.
# - duration 17 s: 5 s of settling before the first step (from the largest
#   offsets the sweep draws the error is below 5 um only after 4 s), 3 s
#   between steps, 3 s after the last.
name: speed_steps
description: >-
  The control arms on the ideal plant with the reference's speed stepped up
  and down within milliseconds, faster than the disturbance observer
  follows, with no disturbance: the lumped uncertainty changes with the
  speed and its rate, which BEL's inputs span; motors strong enough for the
  steps.
base: arms
reference_speed:
  times: [5.0, 5.02, 8.0, 8.02, 11.0, 11.02, 14.0, 14.02]
  rates: [1.0, 1.1, 1.1, 1.0, 1.0, 0.9, 0.9, 1.0]
torque_limit:
  limit: 8.0
  traction_margin: null
disturbance: !NoDisturbance {}
duration: 17.0
