# The paper's comparison made physically feasible on the 10 kg contact robot
# (rubber on concrete, mu = 1). Each change from the paper, and why:
#
# - Motor limit 2 N m per wheel, saturating by one common factor ("scale"):
#   traction is mu m g r / 2 = 2.45 N m per wheel for the 10 kg URDF robot
#   (2.71 N m with this scenario's +10 % mass), so a 2 N m motor cannot spin
#   the wheels on a level floor at rest; scaling keeps the direction of
#   tau_bar (clipping each wheel alone turns a forward command into a spin).
# - Traction-aware limit (traction_margin 0.7): each wheel is kept under
#   0.7 x the nominal robot's traction, 1.717 N m on mu = 1 (0.858 on
#   mu = 0.5): a wheel's load drops when the chassis rocks onto a caster and
#   under the lateral force of the turn (docs/systems.md, "Actuation").
# - The bounded kinematic law (kinematic.bounded: null turns it on with a
#   motor limit; docs/systems.md): commands no faster than 3 m/s and
#   4 rad/s, and no more acceleration than half of what 1.717 N m gives.
# - Switching gains / 10 (SMC K_r = 6, TSMC rho = 6, BEL-TSMC rho0 = 5):
#   rho = 60 alone asks (r/2)(rho + rho/R) = 7.5 N m per wheel, three times
#   the traction. The ratio rho0 / rho of the paper is kept.
# - Initial offset a quarter of the paper's: q(0) - q_r(0) = [0.25, 0.25,
#   -pi/48] instead of [1, 1, -pi/12], so the robot can catch up within the
#   traction it has.
# - Anti-windup (conditional integration of e while saturated) for all three
#   controllers: without it e winds up under the limit and nothing tracks.
# - The singular term (alpha/beta) l |e|^(alpha/beta - 1) e_dot capped at
#   10 m/s^2 (and rad/s^2) per channel: at e = 0 it asks for an acceleration
#   no 2 N m motor gives (F = 80 N at most, 7.6 m/s^2).
# - BEL's normalized step (divide by 1 + |SI|^2) and weights bounded to 50:
#   the paper's raw LMS step diverges once |SI| grows past sqrt(2 / Gamma).
# - EC uses the force held over the previous sample (ec_force_delay 1): the
#   discrete contact plant steps at the controller's instants.
#
# The model error and the disturbance are the paper scenario's, on either
# plant. The ablation runs on the contact plant.
name: field
description: >-
  The paper's comparison made feasible within the traction of a real robot's
  wheels (each change and why: see the file): a motor limit with
  direction-keeping saturation, kept under a share of the traction, the
  bounded kinematic law, switching gains a tenth of the paper's, a quarter
  of its initial offset, anti-windup, the singular term capped, BEL with a
  normalized, bounded step. The paper scenario's circle, model error,
  disturbance and run length.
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
