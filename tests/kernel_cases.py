"""Random inputs over every branch of every kernel, and what each kernel gives.

:func:`evaluate` runs each kernel law on seeded random inputs (with the
configurations and magnitudes that reach each branch) and returns the outputs
as float arrays. ``tests/test_kernels.py`` calls it in-process (the compiled
kernels, where built) and in a subprocess with ``DRAKE_WMR_FUSED_STEP=python``
(the interpreted ``.py`` sources), and compares the doubles bit for bit.
Imported from the tests directory only (not part of the package).
"""

import math
import sys

import numpy as np

N = 400  # random samples per configuration


def evaluate(seed: int = 7) -> dict[str, np.ndarray]:
    """``{case: outputs}`` of every kernel on seeded inputs (see module docstring)."""
    from drake_wmr.systems.bel_tsmc import BelConfig
    from drake_wmr.systems.disturbances import (
        ConstantDisturbance,
        NoDisturbance,
        SinusoidDisturbance,
        StepDisturbance,
    )
    from drake_wmr.systems.fast_terminal import FastTerminalGains
    from drake_wmr.systems.ideal_plant import IdealDynamics
    from drake_wmr.systems.kernels import (
        actuation,
        disturbance,
        fast_terminal,
        governor,
        kinematics,
        observer,
        plant,
        reference,
        sensors,
        sliding_mode,
        super_twisting,
        traction,
    )
    from drake_wmr.systems.kernels import bel as bel_kernel
    from drake_wmr.systems.kinematics import KinematicGains
    from drake_wmr.systems.observer import ObserverConfig
    from drake_wmr.systems.sensors import Odometry
    from drake_wmr.systems.sliding_mode import SmcGains, TsmcGains, nominal_dynamics
    from drake_wmr.systems.super_twisting import SuperTwistingGains
    from drake_wmr.systems.trajectories import (
        CircleTrajectory,
        FigureEightTrajectory,
        LineTrajectory,
        WaypointTrajectory,
    )
    from drake_wmr.systems.trajectory_ellipse import EllipseTrajectory

    rng = np.random.default_rng(seed)
    out: dict[str, list] = {}

    def scaled(n):
        """Floats over many magnitudes, signs and exact zeros."""
        x = rng.uniform(-1, 1, n) * 10.0 ** rng.uniform(-6, 1, n)
        x[rng.random(n) < 0.05] = 0.0
        return x.tolist()

    def record(case, values):
        out.setdefault(case, []).append([float(v) for v in values])

    models = {
        "diag": nominal_dynamics([[10.5, 0.0], [0.0, 5.03]]),
        "coupled_C0": nominal_dynamics(
            [[10.0, 0.3], [0.3, 0.5]], [[0.2, 0.0], [0.1, 0.4]]
        ),
    }
    period = 1e-3

    # Controllers: every configuration of each law, saturated or not.
    controllers = []
    for name, model in models.items():
        for surface in ("terminal", "nonsingular"):
            for switching in ("sign", "smoothed"):
                for limit in (None, 2.0):
                    for anti_windup in (False, True):
                        gains = TsmcGains(
                            surface=surface,
                            switching=switching,
                            singular_term_limit=limit,
                            anti_windup=anti_windup,
                        )
                        tsmc = sliding_mode.TsmcKernel(model, gains, period)
                        key = f"tsmc/{name}/{surface}/{switching}/{limit}/{anti_windup}"
                        controllers.append((key, tsmc))
        compensated = sliding_mode.TsmcKernel(model, TsmcGains(), period)
        compensated.compensated = True  # adds the input mo (BEL-TSMC's diagram)
        controllers.append((f"tsmc/{name}/compensated", compensated))
        smc = sliding_mode.SmcKernel(model, SmcGains(anti_windup=True), period)
        controllers.append((f"smc/{name}", smc))
        # The feedback fitted to a wheel torque (inside and beyond it).
        fit = (0.025, 0.1, 0.025, -0.1)
        for limit in (0.3, 50.0):
            smc = sliding_mode.SmcKernel(model, SmcGains(), period)
            smc.fit_switching(fit, limit)
            controllers.append((f"smc/{name}/fitted/{limit}", smc))
            for switching in ("sign", "smoothed"):
                tsmc = sliding_mode.TsmcKernel(
                    model, TsmcGains(switching=switching), period
                )
                tsmc.fit_switching(fit, limit)
                controllers.append((f"fitted_tsmc/{name}/{switching}/{limit}", tsmc))
            fitted = sliding_mode.TsmcKernel(model, TsmcGains(), period)
            fitted.fit_switching(fit, limit)
            bel = bel_kernel.BelTsmcKernel(
                fitted, BelConfig(), model.M0, (np.ones(4) * 0.3, np.ones(4) * 0.2)
            )
            controllers.append((f"fitted_bel/{name}/{limit}", bel))
        nftsm = fast_terminal.FastTerminalKernel(
            model, FastTerminalGains(anti_windup=True), period
        )
        controllers.append((f"nftsm/{name}", nftsm))
        sta = super_twisting.SuperTwistingKernel(
            model, SuperTwistingGains(anti_windup=True), period
        )
        controllers.append((f"sta/{name}", sta))
        base = sliding_mode.TsmcKernel(model, TsmcGains(anti_windup=True), period)
        for delay in (0, 1):
            config = ObserverConfig(force_delay=delay)
            dob = observer.DobTsmcKernel(base, config, model.M0)
            controllers.append((f"dob/{name}/{delay}", dob))
        for inputs in ("paper", "uncertainty"):
            for normalized in (False, True):
                for bound in (None, 0.5):
                    for extras in ((0.0, 0.0, 0.0), (0.05, 1e-3, 0.02)):
                        for delay in (0, 1):
                            dead_zone, leakage, ec_filter = extras
                            config = BelConfig(
                                inputs=inputs,
                                normalized_step=normalized,
                                weight_bound=bound,
                                dead_zone=dead_zone,
                                leakage=leakage,
                                ec_filter=ec_filter,
                                ec_force_delay=delay,
                            )
                            n = 2 if inputs == "paper" else 7
                            weights = (
                                rng.uniform(-0.5, 0.5, 2 * n),
                                rng.uniform(-0.5, 0.5, 2 * n),
                            )
                            kernel = bel_kernel.BelTsmcKernel(
                                base, config, model.M0, weights
                            )
                            key = f"bel/{name}/{inputs}/{normalized}/{bound}/"
                            key += f"{extras}/{delay}"
                            controllers.append((key, kernel))
    for case, kernel in controllers:
        for _ in range(N // 8):
            x = scaled(kernel.size)
            if case.startswith(("bel", "dob", "fitted_bel")):  # a stored sample?
                stored = 10 if case.startswith("dob") else kernel.stored
                x[stored + 4] = float(rng.random() < 0.8)
            u = scaled(11)
            new, logged = kernel.step(
                x, u[0:2], u[2:4], u[4:6], bool(rng.random() < 0.3), u[7:9], u[9:11]
            )
            record(case, [*new, *logged])

    # The laws on pairs.
    for _ in range(N):
        e, e_dot, l = scaled(2), scaled(2), np.abs(scaled(2)) + 0.1  # noqa: E741
        rho = np.abs(scaled(2)).tolist()
        record("odd_power", [sliding_mode.odd_power(v, 3.0, 5.0) for v in e])
        record("sign_switching", sliding_mode.sign_switching(e, rho))
        record(
            "terminal_term",
            sliding_mode.terminal_singular_term(
                e, e_dot, l, 3.0, 5.0, 1e-3, math.inf if rng.random() < 0.5 else 1.0
            ),
        )
        record("nonsingular_term", sliding_mode.nonsingular_term(e_dot, l, 3.0, 5.0))

    # The kinematic law: paper and bounded, shaped or not, clipped or not.
    for bounded in (False, True):
        for shaped in (False, True):
            gains = KinematicGains(
                bounded=bounded,
                max_acceleration=1.0 if shaped else None,
                max_angular_acceleration=3.0 if shaped else None,
            )
            law = kinematics.KinematicLawKernel(gains)
            for _ in range(N):
                size = 10.0 ** rng.uniform(-4, 1)
                q_r = [*rng.uniform(-size, size, 2), rng.uniform(-7, 7)]
                q = [*rng.uniform(-size, size, 2), rng.uniform(-7, 7)]
                V_r, V_r_dot, V = (rng.uniform(-3, 3, 2).tolist() for _ in range(3))
                e_q = kinematics.pose_error(q_r, q)
                record(
                    f"kinematic/{bounded}/{shaped}",
                    [
                        *e_q,
                        *law.command(e_q, V_r),
                        *law.command_rate(e_q, V_r, V_r_dot, V),
                        *kinematics.pose_error_rate(e_q, V_r, V),
                        kinematics.wrap_angle(q[2]),
                    ],
                )

    # The torque map: unlimited, scale, clip; inside and beyond the limit.
    B = (40.0, 40.0, 10.0, -10.0)
    B_inverse = (0.0125, 0.05, 0.0125, -0.05)
    for limit, mode in ((None, "scale"), (1.5, "scale"), (1.5, "clip")):
        torques = actuation.TorqueMapKernel(B, B_inverse, limit, mode)
        for _ in range(N):
            f, m = rng.uniform(-200, 200, 2)
            record(f"torque_map/{limit}/{mode}", torques.map(f, m))
        if limit is not None:  # per-wheel limits: one, both or no wheel cut
            for _ in range(N):
                f, m = rng.uniform(-200, 200, 2)
                k = rng.choice([0.3, 0.77, 1.0], 2)
                record(f"torque_map_limited/{mode}", torques.map_limited(f, m, *k))
                a, b, l0, l1 = rng.uniform(-3, 3, 4)
                clip = mode == "clip"
                record(
                    f"saturate_each/{mode}",
                    actuation.saturate_each(a, b, abs(l0), abs(l1), clip),
                )

    # Traction control: slipping by speed, by acceleration, holding,
    # recovering, at the floor and at 1; the rim speeds.
    control = traction.TractionControlKernel(
        1e-3, 0.25, 0.1, 9.81, 4, 0.8, 0.3, 3.0, 0.002, 1.0, 2.4525
    )
    for _ in range(N):
        held = np.ascontiguousarray(
            [
                *rng.choice([0.3, 0.31, 0.999, 1.0, 0.6], 2),
                *rng.choice([0.0, 1.0, 3.0], 2),
                rng.choice([1.0, 0.6]),
                *rng.normal(size=8) * 0.02,
            ]
        )
        new = np.zeros(control.size)
        rim = held[8], held[12]  # the newest, then nudged
        rim_R = rim[0] + rng.choice([0.0, 0.05, 0.3, -0.2]) * rng.random()
        rim_L = rim[1] + rng.choice([0.0, 0.05, 0.3, -0.2]) * rng.random()
        v, w = rng.normal(size=2) * 0.05
        tau = rng.uniform(-3, 3, 2)
        result = control.sample(held, 0, rim_R, rim_L, v, w, *tau, new, 0)
        record(
            "traction",
            [*result, *new, *traction.rim_speeds(*rng.normal(size=5))],
        )

    # The plant side: readout, wrench, ideal dynamics and RK3.
    ideal = IdealDynamics(11.0, 5.5, 0.2, 0.5, 0.1, 0.08, 0.2, 1.1, 0.9)
    for _ in range(N):
        x = rng.normal(size=14)
        x[0:4] /= np.linalg.norm(x[0:4]) * rng.uniform(0.99, 1.01)
        record(
            "planar_state",
            plant.planar_state(
                np.ascontiguousarray(x), rng.uniform(-10, 10), 0, 7, 12, 13, 0.08, 0.2
            ),
        )
        record("chassis_wrench", plant.chassis_wrench(*rng.normal(size=7)))
        state = rng.normal(size=5)
        forces = tuple(rng.normal(size=6).tolist())
        result = np.zeros(5)
        ideal.rk3_step(state, 0, 0.0, 1e-3, *rng.normal(size=2), forces, result, 0)
        record("rk3", [*ideal.derivatives(*rng.normal(size=7)), *result])

    # The true f: at an instant (ideal), over a period (contact), before and
    # after the first sample's memory.
    uncertainty = plant.UncertaintyKernel((10.5, 0.1, 0.2, 5.03), (20, 20, 5, -5), 1e-3)
    for _ in range(N):
        memory = np.ascontiguousarray(rng.normal(size=5))
        memory[4] = float(rng.uniform() < 0.8)
        remembered = np.zeros(5)
        uncertainty.remember(remembered, 0, *rng.normal(size=4))
        record(
            "uncertainty",
            [
                *uncertainty.instant(ideal, *rng.normal(size=8)),
                *uncertainty.stepped(memory, 0, *rng.normal(size=2)),
                *remembered,
            ],
        )

    # The sensors: encoders (given or integrated angles) and the delay line.
    odometry = sensors.OdometryKernel(Odometry(4096, 1e-3, 0.08, 0.2))
    for _ in range(N):
        held = np.ascontiguousarray(rng.normal(size=6) * [100, 100, 5, 5, 1, 1])
        held[0:2] = np.floor(held[0:2])
        new = np.zeros(6)
        integrate = bool(rng.random() < 0.5)
        angles = rng.normal(size=2)
        if rng.random() < 0.3:  # the wheels have not moved a count
            integrate = False
            angles = (held[0:2] + 0.5) * 2.0 * math.pi / 4096
        V = odometry.sample(held, 0, integrate, *angles, *rng.normal(size=2), new, 0)
        buffer = rng.normal(size=15)
        shifted = np.zeros(15)
        oldest = sensors.delayed(buffer, 0, 15, *rng.normal(size=5), shifted, 0)
        record(
            "sensors",
            [
                *V,
                *new,
                *oldest,
                *shifted,
                sensors.encoder_count(rng.normal() * 10, 4096),
            ],
        )

    # The estimator: without and with a gyro (every phase of a 3-sample
    # period), an exact, a partial and no position fix, given or integrated
    # angles.
    from drake_wmr.systems.estimator import (
        SIZE,
        EstimatorConfig,
        GyroConfig,
        design_estimator,
        estimator_kernel,
    )

    wheels = Odometry(4096, 1e-3, 0.05, 0.25)
    designs = [
        design_estimator(EstimatorConfig(), wheels, GyroConfig(), [0.0, 0.0, 0.0]),
        design_estimator(
            EstimatorConfig(jerk_density=50.0),
            wheels,
            GyroConfig(enabled=True),
            [0.001, 0.001, 0.002],
        ),
        design_estimator(
            EstimatorConfig(position_fix=False),
            wheels,
            GyroConfig(enabled=True, period=3),
            [0.001, 0.0, 0.0],
            delay=2,
        ),
    ]
    for design in designs:
        kernel = estimator_kernel(design)
        for _ in range(N // 2):
            held = np.ascontiguousarray(rng.normal(size=SIZE) * 10.0)
            held[0:2] = np.floor(held[0:2] * 100)
            held[16] = float(rng.integers(0, design.phases))
            new = np.zeros(SIZE)
            integrate = bool(rng.random() < 0.5)
            estimate = kernel.sample(
                held, 0, integrate, *rng.normal(size=2) * 5, *rng.normal(size=2),
                *rng.normal(size=4), new, 0,
            )  # fmt: skip
            ahead = kernel.ahead(*rng.normal(size=5))
            record("estimator", [*estimate, *new, *ahead])

    # The references: every shape; the spline open (before its start, along
    # it, after its end) and closed (laps either way); a Python shape.
    shapes = {
        "circle": CircleTrajectory(v=1.3, w=-0.7, start=[1.0, -2.0, 3.0]),
        "figure_eight": FigureEightTrajectory([1.0, 2.0], 3.0, 7.0, 0.4),
        "line": LineTrajectory([1.0, 2.0, 0.3], speed=2.0),
        "line_ramp": LineTrajectory([1.0, 2.0, 0.3], speed=2.0, acceleration=0.7),
        "spline_open": WaypointTrajectory([[0, 0], [2, 1], [4, 0], [6, 1.5]], 1.3),
        "spline_closed": WaypointTrajectory(
            [[0, 0], [2, 0], [2.5, 2], [0, 2]], 1.7, closed=True
        ),
        "spline_clockwise": WaypointTrajectory(
            [[0, 0], [0, 2], [2.5, 2], [2, 0]], 0.9, closed=True
        ),
        "ellipse": EllipseTrajectory([1.0, 1.0], [1.0, 3.0], 5.0, -1.0),
    }
    for name, shape in shapes.items():
        kernel = shape.kernel()
        span = shape.duration if name.startswith("spline") else 10.0
        for t in [0.0, span, *rng.uniform(-1.5 * span, 2.5 * span, N).tolist()]:
            (x, y, theta), (v, w), (v_dot, w_dot) = kernel.evaluate(t)
            record(f"reference/{name}", [t, x, y, theta, v, w, v_dot, w_dot])
    python_shape = reference.PythonReference(shapes["circle"])
    for t in rng.uniform(-10, 10, 20).tolist():
        record("reference/python", [t, *sum(python_shape.evaluate(t), ())])

    # The nominal demand (with and without a torque limit, with and without
    # the s̈ reserve) and the governed reference: a figure eight it slows,
    # recovers and slows again (the memo stepped forward, and restarted by an
    # earlier time), and a circle it never slows (the reference unchanged).
    for limit in (0.0, 1.7):
        demand = governor.NominalDemand(
            (10.5, 0.1, 0.1, 5.03), (0.025, 0.1, 0.025, -0.1), 0.05, 10.0, 9.81,
            0.6, limit,
        )  # fmt: skip
        for v, w, v_dot, w_dot, accel in zip(
            scaled(N // 4), scaled(N // 4), scaled(N // 4), scaled(N // 4),
            [0.0, 0.5] * (N // 8), strict=True,
        ):  # fmt: skip
            torques = demand.wheel_torques(v_dot, w_dot)
            use = demand.friction_use(torques[0], v, w)
            ratio = demand.ratio(v, w, v_dot, w_dot, accel)
            record(
                f"governor/demand/{limit}",
                [v, w, v_dot, w_dot, accel, *torques, use, ratio],
            )
    demand = governor.NominalDemand(
        (10.5, 0.0, 0.0, 5.03), (0.025, 0.1, 0.025, -0.1), 0.05, 10.0, 9.81, 1.0, 1.7
    )
    governed = {
        "figure_eight": FigureEightTrajectory([0.0, 0.0], 2.5, 9.0, 0.0),
        "circle": CircleTrajectory(v=1.0, w=0.5),
    }
    for name, shape in governed.items():
        kernel = governor.GovernedReference(shape.kernel(), demand, 1e-3, 0.8, 0.5)
        times = [k * 1e-3 for k in range(0, 12000, 7)] + [-0.5, 3.0005, 0.25]
        for t in times:
            (x, y, theta), (v, w), (v_dot, w_dot) = kernel.evaluate(t)
            tau, rate, lowest = kernel.state(t) if t >= 0.0 else (t, 1.0, 1.0)
            record(
                f"governor/{name}",
                [t, x, y, theta, v, w, v_dot, w_dot, tau, rate, lowest],
            )

        record(
            f"governor/peaks/{name}", governor.demand_peaks(kernel, demand, 1e-3, 9000)
        )
        record(
            f"governor/peaks/{name}/own",
            governor.demand_peaks(shape.kernel(), demand, 1e-3, 9000),
        )

    # The disturbances: every profile, before and after its start.
    profiles = {
        "none": NoDisturbance(),
        "constant": ConstantDisturbance([1.5, -2.0]),
        "step": StepDisturbance([1.5, -2.0], 1.0),
        "sinusoid": SinusoidDisturbance([1.5, -2.0], 0.7, 1.0),
    }
    for name, profile in profiles.items():
        kernel = profile.kernel()
        for t in [1.0, *rng.uniform(-1.0, 3.0, N // 4).tolist()]:
            record(f"disturbance/{name}", [t, *kernel.force(t)])
    python_profile = disturbance.PythonDisturbance(profiles["sinusoid"])
    for t in rng.uniform(-1.0, 3.0, 20).tolist():
        record("disturbance/python", [t, *python_profile.force(t)])

    return {case: np.array(values, dtype=float) for case, values in out.items()}


if __name__ == "__main__":
    np.savez(sys.argv[1], **evaluate())
