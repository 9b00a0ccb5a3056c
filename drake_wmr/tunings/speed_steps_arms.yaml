# The control arms of the speed-steps experiment (docs/study.md, "Control
# arms") with tuned gains, so that "BEL beats the observer after speed steps"
# is not a matter of hand-chosen gains: BEL-TSMC-learns, the disturbance
# observer (DOB-matched, its bandwidth tuned) and TSMC without an estimate
# (TSMC-rho2), each searched with the same budget over the same 8 training
# seeds of the experiment's random initial offsets (seed 1), compared on 20
# other seeds (seed 2). 17 s runs on the ideal plant, four speed steps.
#
# The objective's RMS error is the experiment's declared one, from 4 s
# (tracking.compare_from: the speed steps, without the approach from the
# initial offset, whose 0.7 mm would swamp them), weighed 10^5 per metre
# (the errors here are 10-60 µm, so 1-6 units, comparable with the settling
# time's 0.9 s) instead of the default 10, with which it would weigh nothing.
# The switching gain, the reaching gain K_p and each arm's estimator
# parameters are tuned (BEL's learning rates gamma and upsilon, the
# observer's bandwidth), in their logarithm within bounds that hold each
# hand value.
name: speed_steps_arms
description: >-
  The speed-steps experiment's control arms (BEL-TSMC-learns, DOB-matched,
  TSMC-rho2) tuned with the same budget on 8 training seeds of its random
  initial offsets (seed 1), compared on 20 validation seeds (seed 2); the
  RMS error from 4 s (the steps) weighted 1e5 per metre; 17 s ideal-plant
  runs.
base: speed_steps
controller: BEL-TSMC-learns
budget: 24
seed: 1
objective:
  rms_metric: rms_error_compared_m
  rms_error: 100000.0
parameters:
  BEL-TSMC-learns:
    - {path: rho, min: 0.5, max: 10.0, scale: log, per_channel: false}
    - {path: K_p, min: 0.5, max: 20.0, scale: log, per_channel: false}
    - {path: bel.gamma, min: 0.005, max: 0.5, scale: log}
    - {path: bel.upsilon, min: 0.005, max: 0.5, scale: log}
  DOB-matched:
    - {path: rho, min: 0.5, max: 10.0, scale: log, per_channel: false}
    - {path: K_p, min: 0.5, max: 20.0, scale: log, per_channel: false}
    - {path: observer.bandwidth, min: 5.0, max: 200.0, scale: log, per_channel: false}
  TSMC-rho2:
    - {path: rho, min: 0.5, max: 10.0, scale: log, per_channel: false}
    - {path: K_p, min: 0.5, max: 20.0, scale: log, per_channel: false}
    - {path: l, min: 1.0, max: 20.0, scale: log, per_channel: false}
training:
  seed: 1
  parts:
    seeds:
      monte_carlo:
        samples: 8
        parameters:
          initial.q: !UniformVector
            min: [0.15, 0.15, 0.65]
            max: [0.35, 0.35, 0.79]
validation:
  seed: 2
  parts:
    seeds:
      monte_carlo:
        samples: 20
        parameters:
          initial.q: !UniformVector
            min: [0.15, 0.15, 0.65]
            max: [0.35, 0.35, 0.79]
