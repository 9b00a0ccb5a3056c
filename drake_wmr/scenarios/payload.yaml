# A slow payload change: does BEL, which keeps what it learned, do better
# than an observer, which follows f as it changes, when the robot's mass
# grows slowly during the run? The `arms` scenario (ideal plant, every
# control arm) with:
#
# - plant: !IdealPlant with a payload: the mass seen by v grows by 50 % of
#   the true m-bar, linearly over 10 s from 6 s (PayloadChange), placed at
#   the axle, so the centre-of-mass terms and the yaw inertia stay. The
#   controllers keep their nominal model. The payload is a parameter of the
#   ideal plant only: the contact plant's chassis mass is fixed when its
#   MultibodyPlant is built, so this scenario does not run there with a
#   payload (with_plant contact drops it).
# - trajectory: figure_eight_arms' figure eight (2 m, 12 s a lap), whose speed varies
#   along it: a mass error matters through m-bar v_dot, which is zero on
#   the circle at constant speed, so on field's circle the payload would
#   change f only through the transient.
# - no disturbance: the payload is the one change (at 6 s, its change time:
#   the peak error and recovery time after it are metrics).
# - tracking.compare_from 6 s, as figure_eight_arms: after the initial
#   offset has died out.
# - duration 21 s: the ramp from 6 to 16 s and 5 s at the full payload.
name: payload
description: >-
  The control arms on the ideal plant along a figure eight while a payload
  half the robot's mass is loaded slowly: the lumped uncertainty drifts, and
  an estimate must follow it; no disturbance.
base: arms
plant: !IdealPlant
  payload: {mass_fraction: 0.5, start_time: 6.0, duration: 10.0}
trajectory: !FigureEightTrajectory
  size: 2.0
  period: 12.0
disturbance: !NoDisturbance {}
tracking: {compare_from: 6.0}
duration: 21.0
