# The paper's section 5, exactly (paper/NOTES.md lists the values).
# Everything not written here keeps the library's defaults, which ARE the
# paper's values: kinematic gains k1 = 8, k2 = 6.3, k3 = 4.2; l = 5 I for all
# three controllers; SMC K_r = 60 I; TSMC rho = 60, K_p = 4 I, alpha = 3,
# beta = 5; BEL-TSMC mu1 = 0.3, mu2 = 0.4, Gamma = 0.15, Upsilon = 0.03 per
# 1 ms sample, rho0 = 50, eta = 0.01 with the smoothed switching (41); no
# torque limit; circle V_r = [2, 1] from q_r(0) = [0, 0, pi/4]; the robot
# starts at q(0) = [1, 1, pi/6] with V(0) = [0.5, 0.5]; one 1 ms sample
# period for every controller. The nominal model the controllers use is read
# off the shipped URDF: M0 = diag(10.5, 5.03125) (wheel spin inertia
# included; the paper's diag(10, 5) leaves it out).
#
# The paper leaves the model error, the disturbance and the run length open.
# Chosen here (and nowhere else):
#   - run length 10 s (the paper's figures span about 10 s);
#   - the true robot, on either plant, is 10 % heavier and 10 % more inert
#     than the nominal model, its centre of mass 2 cm ahead of the axle (C
#     terms the controllers do not know), with viscous drag 0.5 N s/m and
#     0.1 N m s/rad; on the contact plant wheel-ground contact, the casters
#     and slip add to it;
#   - a sinusoidal disturbance of 2 N and 0.5 N m at 0.5 Hz, well inside the
#     switching gains (rho = 60 > D_kappa), so the paper's Assumption 2.1
#     holds.
#
# The ablation separates BEL from the smoothed switching (41) and from the
# smaller gain rho0; it runs on the scenario's own plant.
name: paper
description: >-
  The paper's section 5 exactly: its circle, initial state and gains, no
  torque limit; the model error, disturbance and run length it leaves open
  are chosen here (see the file).
robot:
  mass_scale: 1.1
  inertia_scale: 1.1
  com_offset: 0.02
  viscous_friction: [0.5, 0.1]
plant: !IdealPlant {}
controllers:
  SMC: !Smc {}
  TSMC: !Tsmc {}
  BEL-TSMC: !BelTsmc {}
ablation:
  tsmc_smoothed: !Tsmc
    description: "TSMC with the smoothed switching (41) at its own rho: the effect of (41)"
    switching: smoothed
  bel_off: !Tsmc
    description: "BEL-TSMC with BEL switched off (rho0, eq. 41, no MO): the effect of BEL"
    rho: [50.0, 50.0]
    switching: smoothed
  bel_tsmc_sign: !BelTsmc
    description: "BEL-TSMC with the sign switching (30) at rho0: BEL without (41)"
    switching: sign
disturbance: !SinusoidDisturbance
  magnitude: [2.0, 0.5]
  frequency: 0.5
duration: 10.0
