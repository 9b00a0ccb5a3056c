# Gains for the field scenario that hold over the robustness sweep's ranges
# (drake_wmr/sweeps/robustness.yaml): the initial offset 0.25x to 2x the
# paper's (per component), floor friction 0.3 to 1.0, true mass 0.8x to 1.4x
# the URDF's and motor limit 1.5 to 3 N m, drawn uniformly.
#
# Training: 16 Monte Carlo samples of those ranges (seed 1), 4 s runs on the
# contact robot, as in the robustness sweep: the objective of a candidate is
# the mean cost of its 16 runs (docs/tuning.md). Validation: 32 other
# samples of the same ranges (seed 2), never seen by the search.
#
# Every controller entry of `field` and `learning` can be tuned
# (--controller NAME; `learning`'s entries are tuned on field's conditions).
# Gains are searched in their logarithm within bounds that hold each hand
# value: the switching gains per channel [v, w], the surface and reaching
# gains one value for both channels (fewer dimensions for a budget of 48).
name: field_robust
description: >-
  The field scenario's controllers tuned over the robustness sweep's ranges
  of initial offset, friction, mass and motor limit: 16 training samples per
  candidate (seed 1), 32 validation samples (seed 2), 4 s contact runs.
base: field
set:
  - duration=4.0
entries: learning
controller: TSMC
budget: 48
seed: 1
parameters:
  SMC:
    - {path: K_r, min: 1.0, max: 30.0, scale: log}
    - {path: l, min: 1.0, max: 20.0, scale: log, per_channel: false}
  TSMC:
    - {path: rho, min: 1.0, max: 30.0, scale: log}
    - {path: l, min: 1.0, max: 20.0, scale: log, per_channel: false}
    - {path: K_p, min: 0.5, max: 20.0, scale: log, per_channel: false}
  BEL-TSMC:
    - {path: rho, min: 1.0, max: 30.0, scale: log}
    - {path: l, min: 1.0, max: 20.0, scale: log, per_channel: false}
    - {path: K_p, min: 0.5, max: 20.0, scale: log, per_channel: false}
  BEL-TSMC-learns:
    - {path: rho, min: 0.5, max: 30.0, scale: log}
    - {path: l, min: 1.0, max: 20.0, scale: log, per_channel: false}
    - {path: K_p, min: 0.5, max: 20.0, scale: log, per_channel: false}
  DOB-TSMC:
    - {path: rho, min: 0.5, max: 30.0, scale: log}
    - {path: K_p, min: 0.5, max: 20.0, scale: log, per_channel: false}
    - {path: observer.bandwidth, min: 2.0, max: 100.0, scale: log, per_channel: false}
  STA:
    - {path: k1, min: 2.0, max: 60.0, scale: log}
    - {path: k2, min: 2.0, max: 60.0, scale: log}
    - {path: l, min: 1.0, max: 20.0, scale: log, per_channel: false}
  NFTSM:
    - {path: rho, min: 1.0, max: 30.0, scale: log}
    - {path: K_p, min: 0.5, max: 20.0, scale: log, per_channel: false}
    - {path: k1, min: 0.1, max: 10.0, scale: log, per_channel: false}
training:
  seed: 1
  parts:
    monte_carlo:
      monte_carlo:
        samples: 16
        parameters:
          initial.q: !UniformVector
            min: [0.25, 0.25, 0.2617993878]
            max: [2.0, 2.0, 0.7199483164]
          plant.friction: !Uniform {min: 0.3, max: 1.0}
          robot.mass_scale: !Uniform {min: 0.8, max: 1.4}
          torque_limit.limit: !Uniform {min: 1.5, max: 3.0}
validation:
  seed: 2
  parts:
    monte_carlo:
      monte_carlo:
        samples: 32
        parameters:
          initial.q: !UniformVector
            min: [0.25, 0.25, 0.2617993878]
            max: [2.0, 2.0, 0.7199483164]
          plant.friction: !Uniform {min: 0.3, max: 1.0}
          robot.mass_scale: !Uniform {min: 0.8, max: 1.4}
          torque_limit.limit: !Uniform {min: 1.5, max: 3.0}
