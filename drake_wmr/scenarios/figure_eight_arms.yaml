# The figure eight at varying speed: f changes along the path with v_r and
# w_r (and their rates), which run through a wide range on the lemniscate:
# v_r between 0.66 and 1.41 times its mean, w_r changing sign at every
# crossing. An estimate that is a function of the reference (BEL's fit) can
# follow that where a constant cannot, and lead where an observer lags. The
# `arms` scenario (ideal plant, every control arm) with:
#
# - trajectory: a figure eight 2 m across each lobe (size 2) in 12 s a lap,
#   crossing its centre at t = 0 heading pi/4 as the circle does, so the
#   arms' initial offset is the same; its nominal demand stays under the
#   1.72 N m limit (drake-wmr show figure_eight_arms --plant ideal).
# - disturbance: field's sinusoid (2 N and 0.5 N m at 0.5 Hz, slow enough to
#   be followed), its phase drawn per seed by the sweep `figure_eight_arms`.
# - duration 24 s: two laps.
# - tracking.compare_from 6 s: on the figure eight the initial offset takes
#   longer to die out (from the largest offsets the sweep draws the error is
#   still 0.4 mm at 4 s and below 0.1 mm from 5 s).
name: figure_eight_arms
description: >-
  The control arms on the ideal plant along a figure eight, whose speed and
  yaw rate vary along the path, under a slow sinusoidal disturbance, with the
  model error of the learning scenario.
base: arms
trajectory: !FigureEightTrajectory
  size: 2.0
  period: 12.0
disturbance: !SinusoidDisturbance
  magnitude: [2.0, 0.5]
  frequency: 0.5
tracking: {compare_from: 6.0}
duration: 24.0
