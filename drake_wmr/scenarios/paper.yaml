# The paper's section 5, exactly (paper/NOTES.md lists the values).
# Everything not written here keeps the library's defaults, which ARE the
# paper's values: kinematic gains k1 = 8, k2 = 6.3, k3 = 4.2; l = 5 I for all
# three controllers; SMC K_r = 60 I; TSMC rho = 60, K_p = 4 I, alpha = 3,
# beta = 5; BEL-TSMC mu1 = 0.3, mu2 = 0.4, Gamma = 0.15, Upsilon = 0.03 per
# 1 ms sample, rho0 = 50, eta = 0.01 with the smoothed switching (41); no
# torque limit; circle V_r = [2, 1] from q_r(0) = [0, 0, pi/4]; the robot
# starts at q(0) = [1, 1, pi/6] with V(0) = [0.5, 0.5].
#
# The paper leaves the model error, the disturbance and the run length open.
# Chosen here (and nowhere else):
#   - run length 10 s (the paper's figures span about 10 s);
#   - ideal plant: the true robot is 10 % heavier and 10 % more inert than the
#     nominal model, its centre of mass 2 cm ahead of the axle (C terms the
#     controllers do not know), viscous drag 0.5 N s/m and 0.1 N m s/rad;
#   - contact plant: the URDF robot itself (wheel inertia, casters, contact
#     compliance and slip are its model error);
#   - on both: a sinusoidal disturbance of 2 N and 0.5 N m at 0.5 Hz, well
#     inside the switching gains (rho = 60 > D_kappa), so the paper's
#     Assumption 2.1 holds.
name: paper
description: >-
  The paper's section 5 exactly: circle V_r = [2, 1], start q(0) = [1, 1, pi/6],
  V(0) = [0.5, 0.5], the paper's gains, no torque limit, 10 s. Model error on
  the ideal plant: +10 % mass and inertia, centre of mass 2 cm ahead of the
  axle, viscous drag; disturbance 2 N / 0.5 N m at 0.5 Hz on both plants.
robot:
  plant: ideal
  ideal:
    mass_scale: 1.1
    inertia_scale: 1.1
    com_offset: 0.02
    viscous_friction: [0.5, 0.1]
disturbance: !SinusoidDisturbance
  magnitude: [2.0, 0.5]
  frequency: 0.5
duration: 10.0
