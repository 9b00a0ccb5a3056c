"""The paper's robot by hand, for the robot tests (section 5 and the URDF).

m = 10 kg, I = 5 kg m² about the axle midpoint, R = 0.25 m, r = 0.05 m; the
wheels are 0.5 kg solid cylinders of radius r: the closed form the plant
must reproduce.
"""

M, I, R, r = 10.0, 5.0, 0.25, 0.05
I_WHEEL = 0.5 * 0.5 * r**2
M_BAR = M + 2 * I_WHEEL / r**2  # 10.5 kg
I_BAR = I + 2 * I_WHEEL * R**2 / r**2  # 5.03125 kg m²
G = 9.81  # Drake's default gravity [m/s²]
