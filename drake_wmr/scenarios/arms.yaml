# The control arms of issue 23, on the ideal plant: can BEL's learning do
# anything that plain TSMC, a constant estimate of f, or a disturbance
# observer (at its default bandwidth and at BEL's own) cannot? This file is
# the `learning` scenario on the ideal plant with every arm, and the base of
# the experiment scenarios (speed_steps, fast_disturbance, figure_eight_arms),
# which change only what they test. Each change from `learning`, and why:
#
# - plant: !IdealPlant {}: the true lumped uncertainty f is exact there (the
#   paper's eq. 8-9 with the model error and the disturbance), rolling is
#   enforced (no slip to confound tracking), and a 15 s run takes about a
#   fifth of a second, so twenty seeds per arm cost seconds.
# - force_delay / ec_force_delay 0 for every estimator: the ideal plant is
#   continuous, so the force applied over the last period is the one held
#   since the sample before (the contact plant's discrete step is 1).
# - duration 15 s, the step disturbance at 5 s as in `learning`: one change
#   (its time is the change time of the peak-error and recovery metrics).
# - tracking.compare_from 4 s: every arm is within 1 cm by 2.6 s (SMC) or
#   1.6 s (the others), but from the largest offsets the sweeps draw the
#   error is still up to 0.1 mm at 3 s; rms_error_m, from each run's own
#   settling time, is mostly that settling tail (0.83 mm for every TSMC arm
#   where the error after 5 s is 2 to 50 um); rms_error_compared_m is the
#   RMS from 4 s on, one window for all.
# - log: {f_true: true}: the true f is logged, so f_estimate_error is the
#   estimate's error against f itself (from the plant's eq. 8 at each
#   sample, the payload's mass included), not against EC.
# - tracking.recovery_band 20 um: after a change the ideal plant's errors are
#   tens of micrometres, all inside the default 1 mm band, so a recovery time
#   into 1 mm would be 0 for every arm.
#
# The arms, all with rho = 2 per channel (a third of field's TSMC), the sign
# switching (30), anti-windup and the capped singular term, so they differ
# only in the estimate of f added to tau_bar:
#
# - TSMC-rho2: no estimate at all (the surface's integral term is the only
#   thing absorbing the constant part of f).
# - TSMC-mean: the running mean of EC (ObserverConfig estimate: mean) from
#   t = 1 s, over a 5 s window: a constant (slowly forgetting) estimate.
# - DOB-TSMC: the disturbance observer at its default bandwidth L = 20 1/s
#   (a 50 ms lag).
# - DOB-matched: the observer at BEL-TSMC-learns' effective bandwidth,
#   47 1/s: BEL's orbitofrontal update, linearised, is the same low-pass of
#   EC with the per-sample gain Upsilon |SI|^2 / (1 + |SI|^2) = 0.0458 on
#   field's circle (|SI|^2 = 11), so L = -ln(1 - 0.0458) / 1 ms = 46.9 1/s;
#   a fit of the low-pass to BEL's own MO against its EC in this scenario
#   gives the same within 10 % (docs/study.md, "Control arms").
# - BEL-TSMC-learns: learning's BEL with inputs that persist.
# - SMC: field's, at its own gain K_r = 6 (a reference, not a same-rho arm).
name: arms
description: >-
  The learning scenario on the ideal plant with the control arms: TSMC at
  the same switching gain without an estimate, with a constant estimate
  (the running mean of the emotional cue), with a disturbance observer at
  its default bandwidth and at BEL's measured one, and BEL-TSMC whose inputs
  persist; SMC beside them.
base: learning
plant: !IdealPlant {}
controllers:
  SMC: !Smc
    K_r: [6.0, 6.0]
    anti_windup: true
  TSMC-rho2: !Tsmc
    rho: [2.0, 2.0]
    switching: sign
    anti_windup: true
    singular_term_limit: 10.0
  TSMC-mean: !DobTsmc
    rho: [2.0, 2.0]
    switching: sign
    anti_windup: true
    singular_term_limit: 10.0
    observer: {estimate: mean, window: 5.0, start_time: 1.0, force_delay: 0}
  DOB-TSMC: !DobTsmc
    rho: [2.0, 2.0]
    switching: sign
    anti_windup: true
    singular_term_limit: 10.0
    observer: {force_delay: 0}
  DOB-matched: !DobTsmc
    rho: [2.0, 2.0]
    switching: sign
    anti_windup: true
    singular_term_limit: 10.0
    observer: {bandwidth: [47.0, 47.0], force_delay: 0}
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
      ec_force_delay: 0
ablation: {}
log: {f_true: true}
tracking:
  compare_from: 4.0
  recovery_band: 2.0e-5
duration: 15.0
