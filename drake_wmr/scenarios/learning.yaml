# Does BEL earn its place? The `field` comparison with an uncertainty that
# persists: 20 % more mass and inertia than the controllers are told, and a
# step disturbance of 2 N and 0.5 N m at 5 s (instead of field's sinusoid),
# over 15 s on the contact robot. Each change from `field`, and why:
#
# - robot.mass_scale / inertia_scale 1.2 (field: 1.1): a model error the
#   paper's BEL is meant to learn; the centre-of-mass offset and the drag are
#   field's.
# - A step disturbance at 5 s: a lumped uncertainty f that is constant in the
#   steady part, so "MO approximates f" has one clear answer.
# - duration 15 s: 10 s of steady part after the step.
#
# The entries, all with field's motor limit, anti-windup and singular-term cap:
#
# - SMC, TSMC (rho = 6, sign switching (30)) and BEL-TSMC (the paper's BEL,
#   field's settings) as in field: the reference at full switching gain.
# - BEL-TSMC-learns: BEL with sensory inputs that persist at zero error
#   (bel.inputs: uncertainty), its MO added to tau_bar (eq. 31), and rho0
#   reduced 3x (6 -> 2) with the sign switching (30): BEL's own contribution,
#   without (41). A leakage (sigma-modification) of 1e-4 per sample keeps the
#   weights the inputs do not determine from drifting under sensor noise.
# - DOB-TSMC: the same TSMC and rho = 2 with a disturbance observer's f_hat
#   added instead: "observing" against "learning".
# - STA (super-twisting) and NFTSM (nonsingular fast terminal): the
#   baselines a researcher would pick instead.
name: learning
description: >-
  field with an uncertainty that persists, for BEL to learn: a larger mass
  and inertia error and a step disturbance instead of the sinusoid, over a
  longer run; the paper's BEL, a BEL whose inputs persist (a third of rho0,
  sign switching), a disturbance observer and two other sliding-mode
  baselines.
robot:
  mass_scale: 1.2
  inertia_scale: 1.2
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
  BEL-TSMC-learns: !BelTsmc
    rho: [2.0, 2.0]
    switching: sign
    anti_windup: true
    singular_term_limit: 10.0
    bel:
      inputs: uncertainty
      gamma: 0.05
      upsilon: 0.05
      normalized_step: true
      weight_bound: 50.0
      leakage: 1.0e-4
      ec_force_delay: 1
  DOB-TSMC: !DobTsmc
    rho: [2.0, 2.0]
    anti_windup: true
    singular_term_limit: 10.0
  STA: !SuperTwisting
    anti_windup: true
  NFTSM: !FastTerminal
    rho: [6.0, 6.0]
    anti_windup: true
disturbance: !StepDisturbance
  magnitude: [2.0, 0.5]
  start_time: 5.0
duration: 15.0
