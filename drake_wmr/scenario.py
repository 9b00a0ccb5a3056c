"""Scenarios: one tree of typed dataclasses that says everything about a run.

A :class:`Scenario` holds the true robot and the plant that simulates it, the
nominal model the controllers are told, the reference trajectory, the initial
state, the one sample period of the digital controllers, the kinematic law,
the motor limit, the named controller entries to compare (and the ablation
variants), the disturbance, the run length, Drake's simulator settings, the
random seed and the limits that declare a run failed.

Parts are chosen by type with YAML tags, as Drake's ``hardware_sim`` does::

    plant: !IdealPlant {}
    trajectory: !FigureEightTrajectory {size: 3.0}
    disturbance: !SinusoidDisturbance {magnitude: [2.0, 0.5], frequency: 0.5}
    controllers:
      SMC: !Smc {K_r: [6.0, 6.0]}
      BEL-TSMC: !BelTsmc {rho: [5.0, 5.0]}

It loads with ``pydrake.common.yaml.yaml_load_typed`` (unknown keys and tags
are rejected) and is validated again after loading, field by field, with
errors that name the dotted path (``scenario.controllers.TSMC.alpha must be
...``). :func:`apply_overrides` sets dotted paths (``--set initial.q=[1,1,0]``),
:func:`dump_scenario` prints the fully resolved tree and
:func:`describe_scenario` says what a scenario runs, from its resolved values.

Two scenarios ship with the package (``drake_wmr/scenarios/*.yaml``):

``paper``
    Section 5 exactly, with the model error and disturbance the paper leaves
    open chosen here (see the file). Reproducible on the ideal plant; on the
    contact plant it asks for more torque than the wheels can transmit.
``field``
    The same comparison made physically feasible on the 10 kg contact robot.
"""

import copy
import dataclasses
import math
import os
import typing
from dataclasses import field

from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed
from pydrake.systems.analysis import GetIntegrationSchemes, SimulatorConfig

from drake_wmr import limits
from drake_wmr.catalog import BUILT_IN, PAPER_STUDY
from drake_wmr.controllers import ControllerEntry, controller_types
from drake_wmr.limits import (
    ASKED_LOG_COLUMNS,
    LOG_COLUMNS,
    auto_log_period,
    check_log_size,
    check_samples,
    read_input,
)
from drake_wmr.robot import (
    ContactPlant,
    NominalModelConfig,
    Plant,
    RobotModel,
    plant_from_name,
    read_nominal_model,
)
from drake_wmr.status import TrackingCriteria
from drake_wmr.systems.actuation import TorqueLimitConfig, inverse_input_matrix
from drake_wmr.systems.disturbances import Disturbance, NoDisturbance
from drake_wmr.systems.estimator import (
    EstimatorConfig,
    EstimatorDesign,
    GyroConfig,
    GyroTable,
    design_estimator,
)
from drake_wmr.systems.governor import GovernedTrajectory, TrajectoryGovernor
from drake_wmr.systems.kinematics import KinematicGains
from drake_wmr.systems.sensors import EncoderConfig, Odometry, SensorNoiseConfig
from drake_wmr.systems.speed_schedule import ScheduledTrajectory, SpeedSchedule
from drake_wmr.systems.traction import TractionControlConfig
from drake_wmr.systems.trajectories import CircleTrajectory, Trajectory
from drake_wmr.systems.validation import (
    ConfigError,
    fail,
    is_finite_number,
    require,
    require_choice,
    require_positive,
    require_vector,
    validate_tree,
)
from drake_wmr.wmr_plant import check_true_model, require_friction
from drake_wmr.yaml_strict import check_types, check_unique_keys, check_value_types

SCENARIO_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "scenarios")

#: Every controller entry type, chosen in YAML by its tag (``!Smc``, ``!Tsmc``, ...).
CONTROLLER_TYPES = controller_types()
Controller = typing.Union[CONTROLLER_TYPES]  # noqa: UP007 (pydrake's YAML reads Union)


def default_controllers() -> dict:
    """The paper's three controllers with the paper's gains (the entry types with a
    ``paper_role``): SMC, TSMC, BEL-TSMC."""
    return {cls.label: cls() for cls in CONTROLLER_TYPES if cls.paper_role}


@dataclasses.dataclass
class InitialState:
    """The robot's state at t = 0 (the paper's section 5 by default)."""

    # Pose q(0) = [x, y, θ] [m, m, rad].
    q: list[float] = field(default_factory=lambda: [1.0, 1.0, math.pi / 6])
    # Velocity V(0) = [v, w] [m/s, rad/s].
    V: list[float] = field(default_factory=lambda: [0.5, 0.5])

    def __post_init__(self):
        self.validate()

    def validate(self):
        require_vector("q", self.q, 3)
        require(
            abs(self.q[2]) <= MAX_HEADING,
            "q",
            self.q,
            f"have a heading |θ| <= {MAX_HEADING:g} rad (entry 2)",
        )
        require_vector("V", self.V, 2)


#: The largest heading θ(0) taken [rad]: a few hundred turns; beyond it
#: cos θ and sin θ lose their digits.
MAX_HEADING = 1000.0
#: The farthest the robot may start from the reference's start [m]: a robot
#: a kilometre from its path is not tracking it.
MAX_START_DISTANCE = 1000.0
#: The shortest control and logging period [s].
MIN_PERIOD = 1e-6
#: The longest sensor delay, in samples (1 s at 1 kHz): a sensor's latency,
#: not a recording; each sample of delay is state the loop shifts every step.
MAX_SENSOR_DELAY = 1000
#: The largest |F_d| [N] and |M_d| [N m] of a disturbance's magnitude: a hundred
#: times the 10 kg robot's weight, beyond any push it meets.
MAX_DISTURBANCE = 1.0e4
#: The longest name (scenario, controller entry), in characters: names become
#: file names, which the file system limits to 255 bytes.
MAX_NAME_LENGTH = 64


@dataclasses.dataclass
class FailureLimits:
    """When a run counts as failed.

    Every ``check_period`` the samples logged since the last check are
    checked together (every logged sample, so a failure is dated to the
    sample where it happened); the wall time is checked at every step,
    however little simulated time a step advances; non-finite values in
    any logged signal always fail the run. A run stops at the first check
    after its failure (at most ``check_period`` later); its result ends at
    the failing sample.
    """

    # Position error beyond which the run has run away [m].
    max_position_error: float = 25.0
    # Speed beyond which the state has run away [m/s].
    max_speed: float = 30.0
    # Rim speed of a wheel beyond which it has run away [m/s] (30 m/s is
    # 600 rad/s at r = 5 cm, beyond any motor of this robot's class).
    max_wheel_speed: float = 30.0
    # Wall time allowed: wall_time_grace + this many wall seconds per
    # simulated second (a run that grinds, e.g. a stiff blow-up, stops).
    max_wall_time_rate: float = 20.0
    # Wall time any run may take before the rate applies [s].
    wall_time_grace: float = 60.0
    # Chassis tilt from vertical at which the robot has tipped over [rad].
    max_tilt: float = 0.35
    # Rise of the axle above its resting height: the robot left the floor [m].
    max_lift: float = 0.03
    # |e| beyond which the integrated error has wound up without bound [m, rad].
    max_integrated_error: float = 1.0e4
    # How often the limits are checked [s]: one vectorised check of the
    # samples since the last (a check costs about 110 us for 10 samples and
    # 135 us for 100 here, so 0.1 s costs about 1.4 us per 1 ms sample).
    check_period: float = 0.1

    def __post_init__(self):
        self.validate()

    def validate(self):
        for name in (
            "max_position_error",
            "max_speed",
            "max_wheel_speed",
            "max_wall_time_rate",
            "wall_time_grace",
            "max_tilt",
            "max_lift",
            "max_integrated_error",
            "check_period",
        ):
            require_positive(name, getattr(self, name))


@dataclasses.dataclass
class LogConfig:
    """Signals logged only when asked (each adds columns to every sample).

    In YAML ``log: {f_true: true}``; on the command line ``--set
    log.f_true=true``.
    """

    # Log the true lumped uncertainty f = B̄ τ − M̄0 V̇ of eq. (26) as the
    # signal f_true [N, N m] (and the f_estimate_error metrics against it):
    # on the ideal plant from its own eq. (8), on the contact plant from its
    # acceleration over each control period (docs/systems.md, "The true
    # lumped uncertainty f").
    f_true: bool = False

    def __post_init__(self):
        self.validate()

    def validate(self):
        require(
            isinstance(self.f_true, bool), "f_true", self.f_true, "be true or false"
        )


def default_simulator_config() -> SimulatorConfig:
    """Drake's simulator settings: RK3 with error control, steps of at most 1 ms.

    The contact plant is discrete (its own 1 ms step); the ideal plant is
    continuous and integrated by this integrator.
    """
    return SimulatorConfig(
        integration_scheme="runge_kutta3",
        max_step_size=1e-3,
        accuracy=1e-4,
        use_error_control=True,
    )


@dataclasses.dataclass
class Scenario:
    """Everything one study run needs, as plain data (picklable)."""

    # Short name, used in file paths (letters, digits, '_' and '-').
    name: str = "custom"
    # What this scenario is for and why, in words; leave the numbers out: the
    # report heads it with describe_scenario, which adds them from the values.
    description: str = ""
    # Seed of everything random in a run (sensor noise, sampled parameters).
    random_seed: int = 0
    # The one sample period of the digital controllers (kinematic law, the
    # controller, BEL's per-sample learning) [s].
    control_period: float = 1e-3
    # The true robot: its URDF and model error (the same on either plant).
    robot: RobotModel = field(default_factory=RobotModel)
    # The plant that simulates it: !ContactPlant {...} or !IdealPlant {}.
    plant: Plant = field(default_factory=ContactPlant)
    # What the controllers are told: the nominal model's URDF.
    nominal: NominalModelConfig = field(default_factory=NominalModelConfig)
    # Reference trajectory (!CircleTrajectory, !FigureEightTrajectory, ...).
    trajectory: Trajectory = field(default_factory=CircleTrajectory)
    # Time scaling of the reference so that its nominal demand stays within
    # the torque limit and the friction circle (drake_wmr.systems.governor;
    # off by default).
    trajectory_governor: TrajectoryGovernor = field(default_factory=TrajectoryGovernor)
    # A speed schedule of the reference: the trajectory's path run at a rate
    # ṡ(t), piecewise linear through knots (drake_wmr.systems.speed_schedule;
    # no knots, the default: the trajectory's own speed).
    reference_speed: SpeedSchedule = field(default_factory=SpeedSchedule)
    # Robot state at t = 0.
    initial: InitialState = field(default_factory=InitialState)
    # Kinematic law, eq. (16) (every controller's): gains k1, k2, k3 and the
    # bounded law's limits (on by default when torque_limit has a limit).
    kinematic: KinematicGains = field(default_factory=KinematicGains)
    # Per-wheel motor limit and how it saturates (default: unlimited).
    torque_limit: TorqueLimitConfig = field(default_factory=TorqueLimitConfig)
    # The controllers a study compares, by name (the name labels them).
    controllers: dict[str, Controller] = field(default_factory=default_controllers)
    # Variants run beside them on the scenario's own plant, tabled apart.
    ablation: dict[str, Controller] = field(default_factory=dict)
    # External disturbance τ̄_d(t) on the chassis (!SinusoidDisturbance, ...).
    disturbance: Disturbance = field(default_factory=NoDisturbance)
    # Gaussian noise on the q and V the controllers read (seeded by
    # random_seed; default none).
    sensor_noise: SensorNoiseConfig = field(default_factory=SensorNoiseConfig)
    # The controllers read q and V this many samples late (0: no delay).
    sensor_delay: int = 0
    # Wheel encoders as the source of the V the controllers read (default
    # off: the true V); before the delay and the noise.
    encoders: EncoderConfig = field(default_factory=EncoderConfig)
    # The state estimator on the encoders (with encoders on): a Kalman
    # filter by default (filter: kalman), or the raw count differences
    # (filter: none). README "State estimation".
    estimator: EstimatorConfig = field(default_factory=EstimatorConfig)
    # A yaw-rate gyro fused by the estimator (default off: enabled false).
    gyro: GyroConfig = field(default_factory=GyroConfig)
    # Traction control: a slipping wheel's torque limit lowered while it
    # slips, restored after (default off; docs/systems.md, "Traction control").
    traction_control: TractionControlConfig = field(
        default_factory=TractionControlConfig
    )
    # Run length [s].
    duration: float = 10.0
    # Signals logged only when asked: log.f_true, the true lumped
    # uncertainty f (default off).
    log: LogConfig = field(default_factory=LogConfig)
    # Logging period [s]; None (the default): every control sample, or, for
    # a run whose log would pass drake_wmr.limits.LOG_BUDGET_BYTES, every
    # n-th with the smallest n that fits (logged_period says which).
    log_period: float | None = None
    # Drake's simulator settings (the integrator of the ideal plant).
    simulator: SimulatorConfig = field(default_factory=default_simulator_config)
    # When a run counts as failed.
    failure: FailureLimits = field(default_factory=FailureLimits)
    # When a run that finished counts as tracking (ok) or not (not_converged).
    tracking: TrackingCriteria = field(default_factory=TrackingCriteria)

    def __post_init__(self):
        self.validate()

    def validate(self):
        require_word("name", self.name)
        require(
            isinstance(self.random_seed, int)
            and not isinstance(self.random_seed, bool)
            and 0 <= self.random_seed < 2**32,
            "random_seed",
            self.random_seed,
            "be an integer in [0, 2**32)",
        )
        require_positive("control_period", self.control_period)
        require(
            isinstance(self.controllers, dict) and len(self.controllers) > 0,
            "controllers",
            self.controllers,
            "name at least one controller",
        )
        for group in ("controllers", "ablation"):
            entries = getattr(self, group)
            for name, entry in entries.items():
                require(
                    isinstance(name, str)
                    and bool(name)
                    and len(name) <= MAX_NAME_LENGTH
                    and all(c.isalnum() or c in "_-+" for c in name),
                    group,
                    name,
                    f"have names of letters, digits, '_', '-' or '+', at most "
                    f"{MAX_NAME_LENGTH} characters",
                )
                require(
                    isinstance(entry, ControllerEntry),
                    f"{group}.{name}",
                    entry,
                    "be a controller entry (!Smc, !Tsmc, !BelTsmc, ...)",
                )
        both = set(self.controllers) & set(self.ablation)
        require(not both, "ablation", sorted(both), "not repeat a controllers name")
        require_positive("duration", self.duration)
        if self.log_period is not None:
            require_positive("log_period", self.log_period)
        require(
            isinstance(self.sensor_delay, int)
            and not isinstance(self.sensor_delay, bool)
            and self.sensor_delay >= 0,
            "sensor_delay",
            self.sensor_delay,
            "be a whole number of samples, 0 or more",
        )
        require(
            self.sensor_delay <= MAX_SENSOR_DELAY,
            "sensor_delay",
            self.sensor_delay,
            f"be at most {MAX_SENSOR_DELAY} samples (a sensor's latency)",
        )
        for period in ("control_period", "log_period"):
            if getattr(self, period) is None:
                continue
            require(
                getattr(self, period) >= MIN_PERIOD,
                period,
                getattr(self, period),
                f"be at least {MIN_PERIOD:g} s (1 MHz, beyond any digital "
                "controller or logger of this robot)",
            )
        check_run_length("duration", self.duration, self)
        require(
            self.sensor_delay * self.control_period < self.duration,
            "sensor_delay",
            self.sensor_delay,
            f"be shorter than the run ({self.duration:g} s; it is "
            f"{self.sensor_delay * self.control_period:g} s)",
        )
        require(
            self.failure.check_period >= self.control_period,
            "failure.check_period",
            self.failure.check_period,
            f"be at least the control_period ({self.control_period:g} s)",
        )
        if self.torque_limit.friction is not None:
            require_friction("torque_limit.friction", self.torque_limit.friction)
        if self.torque_limit.switching_share is not None:
            require(
                self.wheel_torque_limit() is not None,
                "torque_limit.switching_share",
                self.torque_limit.switching_share,
                "have a torque limit to be a share of",
            )
        if self.traction_control.enabled:
            require(
                self.torque_limit.limit is not None
                or self.torque_limit.traction_margin is not None,
                "traction_control.enabled",
                self.traction_control.enabled,
                "have a torque limit to lower (torque_limit.limit or "
                "torque_limit.traction_margin)",
            )
        magnitude = getattr(self.disturbance, "magnitude", None)
        if isinstance(magnitude, (list, tuple)):
            for index, value in enumerate(magnitude):
                if is_finite_number(value) and abs(value) > MAX_DISTURBANCE:
                    fail(
                        "disturbance.magnitude",
                        magnitude,
                        f"stay within ±{MAX_DISTURBANCE:g} N and N m (a hundred "
                        "times the robot's weight)",
                        where=f"entry {index}",
                    )
        check_simulator_config("simulator", self.simulator)
        if self.gyro.enabled:
            require(
                self.encoders.active() and self.estimator.active(),
                "gyro.enabled",
                self.gyro.enabled,
                "need encoders (encoders.counts_per_revolution > 0) and "
                "estimator.filter: kalman, which fuses the gyro",
            )

    @property
    def logged_period(self) -> float:
        """The period the run logs at [s]: ``log_period``, or when that is
        None every control sample, or every n-th with the smallest n whose
        log fits :data:`~drake_wmr.limits.LOG_BUDGET_BYTES`
        (:func:`~drake_wmr.limits.auto_log_period`)."""
        if self.log_period is not None:
            return self.log_period
        return auto_log_period(self.duration, self.control_period, self.log_columns)

    @property
    def log_columns(self) -> int:
        """The columns of this run's log: the time, every signal, and the
        signals ``log`` asks for."""
        asked = sum(
            width
            for name, width in ASKED_LOG_COLUMNS.items()
            if getattr(self.log, name)
        )
        return LOG_COLUMNS + asked

    def logging(self) -> str:
        """How the run logs, in words (``describe_scenario``, the metadata)."""
        period = self.logged_period
        if self.log_period is not None:
            return f"logged every {period * 1e3:g} ms (log_period)"
        n = round(period / self.control_period)
        if n == 1:
            return "every control sample logged"
        return (
            f"every {_ordinal(n)} control sample logged ({period * 1e3:g} ms), to keep "
            f"the log within {limits.LOG_BUDGET_BYTES / 2**20:.3g} MiB"
        )

    @property
    def plant_name(self) -> str:
        """ "contact" or "ideal"."""
        return self.plant.name

    def with_plant(self, plant: str) -> "Scenario":
        """This scenario on another plant ("contact" or "ideal").

        The true robot, its model error and everything else are kept; the
        plant's own settings are the new plant's defaults unless the plant
        is the scenario's own.

        Args:
            plant: "contact" or "ideal".
        """
        if plant == self.plant.name:
            return self
        return validated(dataclasses.replace(self, plant=plant_from_name(plant)))

    def odometry(self) -> Odometry | None:
        """The encoders' parameters (counts, h, and the nominal r and R the
        odometry computes V with), or None when ``encoders`` is off."""
        if not self.encoders.active():
            return None
        geometry = read_nominal_model(self.nominal.urdf).geometry
        return Odometry(
            self.encoders.counts_per_revolution,
            self.control_period,
            geometry.wheel_radius,
            geometry.half_axle,
        )

    def raw_odometry(self) -> Odometry | None:
        """The encoders' parameters when the controllers read their raw count
        differences (``estimator.filter: none``), else None."""
        return None if self.estimator.active() else self.odometry()

    def estimator_design(self) -> EstimatorDesign | None:
        """The state estimator's gains (encoders on, ``estimator.filter:
        kalman``), or None; the position fix's σ is ``sensor_noise.q``."""
        odometry = self.odometry()
        if odometry is None or not self.estimator.active():
            return None
        return design_estimator(
            self.estimator,
            odometry,
            self.gyro,
            self.sensor_noise.q,
            self.sensor_delay,
        )

    def gyro_table(self) -> GyroTable | None:
        """The gyro's seeded errors (gyro enabled), or None."""
        if not self.gyro.enabled:
            return None
        return GyroTable(self.gyro, self.random_seed, self.control_period)

    def assumed_friction(self) -> float:
        """μ̂, the floor's friction the controllers assume: ``torque_limit.friction``
        (None: the contact plant's μ, 1.0 on the ideal plant) [-]."""
        mu = self.torque_limit.friction
        if mu is None:
            mu = getattr(self.plant, "friction", 1.0)
        return mu

    def assumed_traction(self) -> float:
        """μ̂ m̂ g r / 2: the traction of one wheel as the controllers estimate
        it, from the nominal model (half its weight on each wheel, g = 9.81
        m/s²) and :meth:`assumed_friction` [N m]."""
        geometry = read_nominal_model(self.nominal.urdf).geometry
        return (
            self.assumed_friction() * geometry.mass * 9.81 / 2.0 * geometry.wheel_radius
        )

    def true_mass(self) -> float:
        """The true robot's mass: its URDF's, plus (mass_scale − 1) m̄, the
        payload that carries the model error (:class:`RobotModel`) [kg]."""
        true = read_nominal_model(self.robot.urdf)
        extra = (self.robot.mass_scale - 1.0) * float(true.M0[0, 0])
        return true.geometry.mass + extra

    def true_traction(self) -> float | None:
        """μ m g r / 2: the traction of one wheel of the true robot on the
        contact plant's floor, half its weight on each wheel, g = 9.81 m/s²
        (what ``ContactRobot.traction_limit`` measures on the built plant);
        None on a plant without contact [N m]."""
        mu = getattr(self.plant, "friction", None)
        if mu is None:
            return None
        r = read_nominal_model(self.robot.urdf).geometry.wheel_radius
        return mu * self.true_mass() * 9.81 / 2.0 * r

    def wheel_torque_limit(self) -> float | None:
        """The per-wheel torque limit the controllers apply [N m]: the motor's,
        lowered to ``traction_margin`` × :meth:`assumed_traction` when that is
        set (None: unlimited)."""
        limit = self.torque_limit
        if limit.traction_margin is None:
            return limit.limit
        return limit.wheel_limit(self.assumed_traction())

    def nominal_demand(self) -> tuple:
        """The arguments of the reference's :class:`~drake_wmr.systems.kernels.
        governor.NominalDemand`: M̄0 and B̄⁻¹ (row-major), the nominal r and
        mass, g = 9.81 m/s², :meth:`assumed_friction` and
        :meth:`wheel_torque_limit` (0: none)."""
        nominal = read_nominal_model(self.nominal.urdf)
        limit = self.wheel_torque_limit()
        return (
            tuple(float(x) for x in nominal.M0.ravel()),
            inverse_input_matrix(nominal.B),
            nominal.geometry.wheel_radius,
            nominal.geometry.mass,
            9.81,
            self.assumed_friction(),
            0.0 if limit is None else limit,
        )

    def reference(self):
        """The reference the loops run: ``trajectory``, through the governor
        (a :class:`~drake_wmr.systems.governor.GovernedTrajectory`) when
        ``trajectory_governor.enabled``, on the ``reference_speed`` schedule
        (a :class:`~drake_wmr.systems.speed_schedule.ScheduledTrajectory`)
        when it has knots."""
        shape = self.trajectory
        if self.reference_speed.enabled:
            shape = ScheduledTrajectory(shape, self.reference_speed)
        if not self.trajectory_governor.enabled:
            return shape
        return GovernedTrajectory(
            shape,
            self.trajectory_governor,
            self.nominal_demand(),
            self.control_period,
        )

    def change_times(self) -> list[float]:
        """The times the scenario changes something the controllers must
        follow [s], sorted: each ramp of ``reference_speed``, a step of the
        disturbance and the ideal plant's payload (their ``change_times()``)
        within the run. The peak error and recovery time after each are metrics
        (:mod:`drake_wmr.change_metrics`)."""
        times = list(self.reference_speed.change_times())
        times += getattr(self.disturbance, "change_times", list)()
        times += getattr(self.plant, "change_times", list)()
        return sorted({t for t in times if 0.0 < t < self.duration})

    def switching_limit(self) -> float | None:
        """The wheel torque the switching term may ask for:
        ``torque_limit.switching_share`` × :meth:`wheel_torque_limit` [N m],
        or None (no share, or no limit)."""
        share = self.torque_limit.switching_share
        limit = self.wheel_torque_limit()
        if share is None or limit is None:
            return None
        return share * limit

    def traction_kernel(self):
        """Traction control's kernel (:mod:`drake_wmr.systems.traction`) with
        the nominal half axle and :meth:`assumed_friction`, or None when
        ``traction_control`` is off."""
        if not self.traction_control.enabled:
            return None
        geometry = read_nominal_model(self.nominal.urdf).geometry
        return self.traction_control.kernel(
            self.control_period,
            geometry.half_axle,
            self.assumed_friction(),
            geometry.mass * 9.81 / 2.0 * geometry.wheel_radius,
        )

    def kinematic_gains(self) -> KinematicGains:
        """The kinematic law this scenario runs: ``kinematic`` with ``bounded``
        decided (None: the bounded law when the motors are limited) and the
        bounded law's unset accelerations derived from the wheel torque limit
        and the nominal model (F = 2 τ/r, M = 2 R τ/r, a = share F/m̄,
        α = share M/Ī)."""
        limit = self.wheel_torque_limit()
        gains = self.kinematic.resolved(limit is not None)
        if not gains.bounded or limit is None:
            return gains
        nominal = read_nominal_model(self.nominal.urdf)
        r = nominal.geometry.wheel_radius
        R = nominal.geometry.half_axle
        (m, _), (_, inertia) = nominal.M0.tolist()
        return gains.with_accelerations(2 * limit / r, 2 * R * limit / r, m, inertia)

    def all_controllers(self) -> dict:
        """``controllers`` then ``ablation``, by name."""
        return {**self.controllers, **self.ablation}


def require_word(name: str, value, extra: str = "_-") -> None:
    """Raise a ConfigError unless ``value`` is a non-empty word (a name in paths)
    of at most :data:`MAX_NAME_LENGTH` characters.

    Args:
        name: the field's name, for the message.
        value: the value checked.
        extra: the characters allowed besides letters and digits.
    """
    allowed = ", ".join(["letters", "digits", *(f"'{c}'" for c in extra[:-1])])
    allowed += f" or '{extra[-1]}'"
    require(
        isinstance(value, str)
        and bool(value)
        and all(c.isalnum() or c in extra for c in value),
        name,
        value,
        f"be a non-empty word of {allowed}",
    )
    require(
        len(value) <= MAX_NAME_LENGTH,
        name,
        value,
        f"be at most {MAX_NAME_LENGTH} characters long (it names files)",
    )


def check_simulator_config(name: str, config) -> None:
    """Raise a ConfigError unless ``config`` is a SimulatorConfig a run can use.

    Drake aborts the process on a start time it cannot reach and raises
    mid-run on an unknown integrator, so both are checked here: the run
    starts at t = 0 (the reference, the disturbances and the logs are
    functions of t from 0), the integration scheme is one of Drake's own
    (``GetIntegrationSchemes()``), the step and accuracy are positive, and
    ``target_realtime_rate`` is 0: a study runs as fast as it can (pace a
    run to real time with ``drake-wmr run --meshcat --realtime``).

    Args:
        name: the field's name, for the message (``simulator``).
        config: the value checked.
    """
    require(isinstance(config, SimulatorConfig), name, config, "be a SimulatorConfig")
    schemes = tuple(GetIntegrationSchemes())
    require_choice(f"{name}.integration_scheme", config.integration_scheme, schemes)
    require_positive(f"{name}.max_step_size", config.max_step_size)
    require_positive(f"{name}.accuracy", config.accuracy)
    require(
        config.start_time == 0,
        f"{name}.start_time",
        config.start_time,
        "be 0 (a run starts at t = 0: its reference and disturbance are "
        "functions of t from 0)",
    )
    require(
        config.target_realtime_rate == 0,
        f"{name}.target_realtime_rate",
        config.target_realtime_rate,
        "be 0 (runs go as fast as they can; drake-wmr run --meshcat --realtime "
        "paces one to real time)",
    )


def check_run_length(name: str, duration, scenario: "Scenario") -> None:
    """Raise a ConfigError unless ``duration`` is a run length ``scenario`` can have.

    Finite and positive, at least one control period and one logging
    period long (a shorter run is a single sample, not a run), and within
    the ceilings of :mod:`drake_wmr.limits`: at most
    :data:`~drake_wmr.limits.MAX_RUN_SAMPLES` control samples and contact
    plant steps, a log within :data:`~drake_wmr.limits.LOG_BUDGET_BYTES`.

    Args:
        name: the field's name for the message (``duration``, ``--duration``).
        duration: the run length [s].
        scenario: the scenario whose periods it must hold.
    """
    require_positive(name, duration)
    for period in ("control_period", "log_period"):
        value = getattr(scenario, period)
        if value is None:
            continue
        require(
            duration >= value,
            name,
            duration,
            f"be at least the {period} ({value:g} s)",
        )
    if scenario.log_period is not None:
        check_log_size(
            duration,
            scenario.log_period,
            scenario.control_period,
            scenario.log_columns,
        )
    check_samples("control_period", scenario.control_period, duration, "samples")
    time_step = getattr(getattr(scenario.plant, "multibody", None), "time_step", 0)
    if time_step:  # a discrete contact plant
        check_samples("plant.multibody.time_step", time_step, duration, "steps")


def validated(scenario: Scenario) -> Scenario:
    """Validate every field of ``scenario`` (errors name the dotted path).

    Args:
        scenario: the scenario.
    """
    if not isinstance(scenario, Scenario):
        fail("scenario", scenario, "be a Scenario")
    validate_tree(scenario, "scenario")
    for group in ("controllers", "ablation"):
        for name, entry in getattr(scenario, group).items():
            validate_tree(entry, f"scenario.{group}.{name}")
    # The URDFs parse and describe the robot (parsed once per file).
    for part in ("robot", "nominal"):
        try:
            read_nominal_model(getattr(scenario, part).urdf)
        except ConfigError as error:
            raise ConfigError(f"scenario.{part}.{error}") from None
    try:
        check_true_model(scenario.robot)
        _check_first_state(scenario)
    except ConfigError as error:
        raise ConfigError(f"scenario.{error}") from None
    return scenario


def _check_first_state(scenario: Scenario) -> None:
    """Raise a ConfigError if the state at t = 0 cannot start a run: a pose
    more than :data:`MAX_START_DISTANCE` from the reference's start, or a
    speed or wheel rim speed |v ± R w| beyond the failure limits (the run
    would fail at its first sample)."""
    limits, initial = scenario.failure, scenario.initial
    (x_r, y_r, _), _, _ = scenario.trajectory.evaluate(0.0)
    x, y, _ = initial.q
    error = math.hypot(x - x_r, y - y_r)
    require(
        error <= MAX_START_DISTANCE,
        "initial.q",
        initial.q,
        f"lie within {MAX_START_DISTANCE:g} m of the reference's start "
        f"({x_r:.3g}, {y_r:.3g}); it is {error:.3g} m away",
    )
    v, w = initial.V
    require(
        abs(v) <= limits.max_speed,
        "initial.V",
        initial.V,
        f"have |v| within failure.max_speed ({limits.max_speed:g} m/s)",
    )
    R = read_nominal_model(scenario.robot.urdf).geometry.half_axle
    rim = max(abs(v + R * w), abs(v - R * w))
    require(
        rim <= limits.max_wheel_speed,
        "initial.V",
        initial.V,
        f"give wheel rim speeds |v ± R w| within failure.max_wheel_speed "
        f"({limits.max_wheel_speed:g} m/s, R = {R:g} m); they reach {rim:.3g} m/s",
    )


def scenario_path(source: str) -> str:
    """The YAML file of a built-in scenario name, or ``source`` if it is a file.

    Args:
        source: a built-in name (``paper``, ``field``) or a YAML file path.
    """
    path = (
        os.path.join(SCENARIO_DIR, f"{source}.yaml") if source in BUILT_IN else source
    )
    if not os.path.isfile(path):
        fail(
            "scenario",
            source,
            f"be one of {', '.join(BUILT_IN)} or an existing YAML file",
        )
    return path


def load_scenario(source: str, overrides=()) -> Scenario:
    """A built-in scenario by name (``paper``, ``field``) or a YAML file path.

    Keys missing from the file keep their defaults (the paper's values), or
    the values of the scenario its first key ``base:`` names (a built-in
    name, or a file path relative to this file): ``base: field`` then the
    fields to change. Over a base, a nested part is merged field by field
    (``robot: {com_offset: 0.0}`` keeps the base's ``mass_scale``; a tagged
    part of the base's own type too, ``plant: !ContactPlant {friction:
    0.3}`` keeps its ``multibody``), a tagged part of another type replaces
    it (that type's defaults and the given fields), lists and scalars are
    replaced. Unknown keys and tags are an error, and so is an unknown base
    or a chain of bases that comes back to a file. A ``controllers`` or
    ``ablation`` map in the file replaces the default (or base's) one (it is
    not merged).

    Args:
        source: a built-in name or a YAML file path.
        overrides: ``"dotted.path=value"`` strings applied after loading
            (see :func:`apply_overrides`); those other than ``description``
            are added to the description ("Set on top of field.yaml:
            plant.friction=0.5."), since its words may assume the file's
            values.
    """
    overrides = list(overrides)
    path = scenario_path(source)
    scenario = apply_overrides(validated(_load_file(path, source, ())), overrides)
    changed = [
        str(o).strip()
        for o in overrides
        if str(o).partition("=")[0].strip() != "description"
    ]
    if changed:
        words = scenario.description.strip()
        note = f"Set on top of {os.path.basename(path)}: {'; '.join(changed)}."
        scenario.description = f"{words} {note}" if words else note
    return scenario


#: How many ``base:`` files may chain (a file on a file on ... a built-in).
MAX_BASE_DEPTH = 8


#: Scenario files parsed in this process: (real path, chain) -> (the
#: ((real path, text), ...) of the file and each base below it, the parsed
#: scenario). Parsing and the strict checks cost tens of milliseconds per
#: file in pure-Python YAML, and a sweep or a tuning loads its base once per
#: batch of runs; a hit is returned only while every file of its chain still
#: holds the same text (each is read again and compared), as a deep copy.
_PARSED: dict = {}
#: Files kept in :data:`_PARSED` (the oldest is dropped past it; 0: no cache).
_PARSED_LIMIT = 32


def _load_file(path: str, source: str, chain: tuple) -> Scenario:
    """The scenario of the YAML file ``path`` over its ``base:`` (or the defaults).

    Args:
        path: the file.
        source: how the user named it (for messages).
        chain: the files already being loaded below this one (their bases).
    """
    return _load_file_and_texts(path, source, chain)[0]


def _load_file_and_texts(path: str, source: str, chain: tuple) -> tuple:
    """(:func:`_load_file`'s scenario, the (real path, text) of each file read)."""
    text = read_input(path, "scenario", source)
    key = (os.path.realpath(path), chain)
    hit = _PARSED.get(key)
    if hit is not None and hit[0][0][1] == text:
        files, parsed = hit
        if all(read_input(p, "scenario", p) == t for p, t in files[1:]):
            return copy.deepcopy(parsed), files
    scenario, files = _parse_file(path, source, chain, text)
    if _PARSED_LIMIT <= 0:
        return scenario, files
    while len(_PARSED) >= _PARSED_LIMIT:
        _PARSED.pop(next(iter(_PARSED)))
    _PARSED[key] = (files, copy.deepcopy(scenario))
    return scenario, files


def _parse_file(path: str, source: str, chain: tuple, text: str) -> tuple:
    """(the scenario of ``text``, the file ``path``, over its base; the files
    read): :func:`_load_file` without the cache."""
    files = ((os.path.realpath(path), text),)
    # pydrake's loader keeps the last of duplicate keys without a word.
    check_unique_keys(text, path)
    text, base = _split_base(text, path)
    # A file of only ``base:`` is its base.
    empty = base is not None and all(
        not line.strip() or line.lstrip().startswith("#") for line in text.splitlines()
    )
    if not empty:
        check_types(text, path, Scenario)
    defaults = Scenario()
    if base is not None:
        real = os.path.realpath(path)
        if real in chain:
            _bad_base(path, base, "not come back to a file of its own chain of bases")
        if len(chain) >= MAX_BASE_DEPTH:
            _bad_base(path, base, f"chain at most {MAX_BASE_DEPTH} files")
        written = base
        if base not in BUILT_IN and not os.path.isabs(base):
            base = os.path.join(os.path.dirname(path), base)
        if base not in BUILT_IN and not os.path.isfile(base):
            _bad_base(
                path,
                written,
                f"be one of {', '.join(BUILT_IN)} or an existing YAML file",
            )
        defaults, below = _load_file_and_texts(
            scenario_path(base), base, (*chain, real)
        )
        files += below
    if empty:
        return defaults, files
    try:
        loaded = yaml_load_typed(
            schema=Scenario,
            data=text,
            defaults=defaults,
            retain_map_defaults=False,
        )
        return loaded, files
    except ConfigError:
        raise
    except (RuntimeError, KeyError, TypeError, ValueError, AssertionError) as error:
        raise ConfigError(f"scenario file {path}: {error}") from None


def _split_base(text: str, path: str) -> tuple[str, str | None]:
    """(``text`` without its top-level ``base:`` line, the base's name or None).

    The line is blanked, not removed, so the loader's line numbers stay the
    file's. ``base`` must be a plain string on one line.
    """
    lines = text.splitlines(keepends=True)
    for index, line in enumerate(lines):
        key, colon, rest = line.partition(":")
        if key != "base" or not colon:
            continue
        value = rest.split(" #", 1)[0].strip().strip("'\"")
        if not value or value.startswith(("[", "{", "!", "&", "*", "|", ">")):
            _bad_base(
                f"{path} line {index + 1}",
                rest.strip(),
                "name a built-in scenario or a YAML file, on its line",
            )
        lines[index] = "\n" if line.endswith("\n") else ""
        return "".join(lines), value
    return text, None


def _bad_base(path: str, base: str, rule: str) -> None:
    """Raise the one-line error of a bad ``base:`` in the scenario file ``path``."""
    raise ConfigError(f"scenario file {path}: base must {rule}, got base={base!r}")


def _ordinal(n: int) -> str:
    """2nd, 3rd, 9th, 11th, 21st."""
    suffix = {1: "st", 2: "nd", 3: "rd"}.get(n % 10, "th")
    return f"{n}{'th' if 10 <= n % 100 <= 20 else suffix}"


def describe_scenario(scenario: Scenario) -> str:
    """What ``scenario`` runs, in one paragraph made from its resolved values.

    Its ``description`` (the author's words: what the scenario is for, and
    what ``--set`` changed) comes first; then the plant and the traction of
    its floor, the model error, the torque limit, the kinematic law, the
    reference and the initial state, the disturbance, what the controllers
    read, the compared controllers (not the ablation, which runs on the
    scenario's own plant only) and the run length, each read off
    ``scenario``: on either plant and after any ``--set`` every number is the
    one that runs. So a description says why and leaves the numbers to this
    text.

    Args:
        scenario: the scenario, on the plant it runs on
            (:meth:`Scenario.with_plant`).
    """
    sentences = [scenario.description.strip()] if scenario.description.strip() else []
    sentences += [
        _plant_text(scenario),
        _robot_text(scenario.robot, scenario.nominal),
        _limit_text(scenario),
        _kinematic_text(scenario.kinematic_gains()),
        f"Reference {_part(scenario.trajectory)} from q(0) = "
        f"{_value(scenario.initial.q)}, V(0) = {_value(scenario.initial.V)}"
        + _schedule_text(scenario.reference_speed)
        + _governor_text(scenario.trajectory_governor)
        + ".",
        "No disturbance."
        if isinstance(scenario.disturbance, NoDisturbance)
        else f"Disturbance {_part(scenario.disturbance)}.",
        _sensor_text(scenario),
        f"Controllers {', '.join(scenario.controllers)}, sampled every "
        f"{scenario.control_period * 1e3:g} ms.",
        f"{scenario.duration:g} s per run, {scenario.logging()}.",
    ]
    return " ".join(sentences)


def _schedule_text(schedule: SpeedSchedule) -> str:
    if not schedule.enabled:
        return ""
    knots = ", ".join(
        f"{r:g} at {t:g} s" for t, r in zip(schedule.times, schedule.rates, strict=True)
    )
    return f", run at a scheduled speed (rate ṡ through {knots})"


def _governor_text(governor: TrajectoryGovernor) -> str:
    if not governor.enabled:
        return ""
    return (
        f", run by the reference governor (ṡ kept so that the nominal demand "
        f"stays within {governor.margin:g} of the limits, recovering at most at "
        f"{governor.recovery:g} ṡ² per second)"
    )


def _plant_text(scenario: Scenario) -> str:
    traction = scenario.true_traction()
    if traction is None:
        payload = getattr(scenario.plant, "payload", None)
        loaded = ""
        if payload is not None and payload.mass_fraction > 0.0:
            loaded = (
                f" A payload of {payload.mass_fraction * 100:g} % of the mass is "
                f"loaded from {payload.start_time:g} s over {payload.duration:g} s."
            )
        return (
            f"On the {scenario.plant_name} plant (the paper's eq. 8-9): rolling "
            "without slip is enforced, so every torque reaches the floor (no "
            "traction limit)." + loaded
        )
    return (
        f"On the {scenario.plant_name} plant, wheel-floor μ = "
        f"{scenario.plant.friction:g}: traction {traction:.3g} N m per wheel for "
        f"the {scenario.true_mass():.4g} kg robot."
    )


def _robot_text(robot: RobotModel, nominal: NominalModelConfig) -> str:
    errors = []
    if robot.urdf != nominal.urdf:
        errors.append(f"the robot of {robot.urdf}")
    if robot.mass_scale != 1.0:
        errors.append(f"mass × {robot.mass_scale:g}")
    if robot.inertia_scale != 1.0:
        errors.append(f"inertia × {robot.inertia_scale:g}")
    if robot.com_offset != 0.0:
        errors.append(f"centre of mass {robot.com_offset:g} m ahead of the axle")
    b_v, b_w = robot.viscous_friction
    if b_v or b_w:
        errors.append(f"viscous drag {b_v:g} N s/m and {b_w:g} N m s/rad")
    if any(g != 1.0 for g in robot.motor_gain):
        errors.append(f"motor gains {_value(robot.motor_gain)}")
    if not errors:
        return "The true robot is the controllers' nominal model (no model error)."
    return (
        "The true robot against the controllers' nominal model: "
        + ", ".join(errors)
        + "."
    )


def _limit_text(scenario: Scenario) -> str:
    limit = scenario.torque_limit
    if limit.limit is None and limit.traction_margin is None:
        return "No torque limit."
    how = (
        "scaled by one factor, keeping the direction of τ̄"
        if limit.mode == "scale"
        else "each wheel clipped on its own"
    )
    text = (
        f"Motor limit {limit.limit:g} N m per wheel"
        if limit.limit is not None
        else "No motor limit"
    )
    text += f" ({how})"
    if limit.traction_margin is not None:
        text += (
            f", each wheel kept under {limit.traction_margin:g} of the traction "
            f"the controllers assume (μ̂ = {scenario.assumed_friction():g}: "
            f"{scenario.assumed_traction():.3g} N m): at most "
            f"{scenario.wheel_torque_limit():.3g} N m"
        )
    text += "."
    if scenario.switching_limit() is not None:
        text += (
            f" The sliding-mode feedback fitted to {limit.switching_share:g} of "
            f"the limit ({scenario.switching_limit():.3g} N m per wheel)."
        )
    control = scenario.traction_control
    if control.enabled:
        text += (
            f" Traction control: a wheel slipping by more than "
            f"{control.slip_speed:g} m/s or accelerating faster than "
            f"{control.acceleration_margin:g} μ̂ g has its limit multiplied by "
            f"{control.drop:g} at each slipping sample, down to {control.floor:g} of "
            f"it, held "
            f"{control.hold_time:g} s, restored at {control.recovery_rate:g} /s."
        )
    return text


def _kinematic_text(gains: KinematicGains) -> str:
    text = (
        f"Kinematic law (16): k1 = {gains.k1:g}, k2 = {gains.k2:g}, k3 = {gains.k3:g}"
    )
    if gains.bounded:
        text += (
            f", bounded to |v_d| ≤ {gains.max_speed:g} m/s and |w_d| ≤ "
            f"{gains.max_turn_rate:g} rad/s"
        )
        a, alpha = gains.max_acceleration, gains.max_angular_acceleration
        if a is not None and alpha is not None:
            text += f", accelerations ≤ {a:.3g} m/s² and {alpha:.3g} rad/s²"
    return text + "."


def _sensor_text(scenario: Scenario) -> str:
    reads = []
    noise = scenario.sensor_noise
    if noise.active():
        reads.append(
            f"Gaussian noise of σ = {_value(noise.q)} on q and {_value(noise.V)} on V"
        )
    if scenario.encoders.active():
        counts = scenario.encoders.counts_per_revolution
        if scenario.estimator.active():
            gyro = " and a gyro" if scenario.gyro.enabled else ""
            reads.append(
                f"V from {counts}-count wheel encoders{gyro} through a Kalman "
                f"filter (jerk density {scenario.estimator.jerk_density:g} m²/s⁵), "
                "the pose dead-reckoned and corrected by the position fix"
            )
        else:
            reads.append(f"V from {counts}-count wheel encoders (raw differences)")
    if scenario.sensor_delay:
        delay = scenario.sensor_delay * scenario.control_period * 1e3
        reads.append(f"a {scenario.sensor_delay}-sample ({delay:g} ms) delay")
    if not reads:
        return "The controllers read the true q and V."
    return "The controllers read q and V with " + ", ".join(reads) + "."


def _part(part) -> str:
    """A tagged part as YAML writes it: ``!CircleTrajectory {v: 2, w: 1, ...}``."""
    fields = ", ".join(
        f"{f.name}: {_value(getattr(part, f.name))}" for f in dataclasses.fields(part)
    )
    return f"!{type(part).__name__} {{{fields}}}"


def _value(value) -> str:
    """A number (3 significant digits) or a list of them, as in YAML."""
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    if isinstance(value, float):
        return f"{value:.3g}"
    return str(value)


def dump_scenario(scenario: Scenario) -> str:
    """The fully resolved ``scenario`` as YAML that :func:`load_scenario` reads back.

    Args:
        scenario: the scenario.
    """
    return yaml_dump_typed(scenario)


def apply_overrides(scenario: Scenario, overrides) -> Scenario:
    """A copy of ``scenario`` with each ``"dotted.path=value"`` of ``overrides`` set.

    The path walks fields and map keys (``initial.q``,
    ``controllers.TSMC.rho``, ``plant.multibody.time_step``); the value is
    YAML (``[1, 1, 0.5236]``, ``0.5``, ``!IdealPlant {}``) and is read with
    the type of the field it sets, so the result is validated like a file.
    Unknown paths are errors that name the path.

    Args:
        scenario: the scenario to start from (not modified).
        overrides: an iterable of ``"path=value"`` strings.
    """
    overrides = list(overrides)
    if not overrides:
        return scenario
    scenario = copy.deepcopy(scenario)
    for override in overrides:
        path, sep, text = str(override).partition("=")
        path = path.strip()
        if not sep or not path:
            fail("--set", override, "have the form dotted.path=value")
        parent, key, schema = _walk(scenario, path)
        document = f"value: {text}\n" if text.strip() else "value: null\n"
        if isinstance(parent, dict):
            current = parent.get(key)
        else:
            current = getattr(parent, key)
        check_value_types(text if text.strip() else "null", "--set", schema, path)
        holder = dataclasses.make_dataclass(
            "Override", [("value", schema, field(default=None))]
        )
        try:
            value = yaml_load_typed(
                schema=holder,
                data=document,
                defaults=holder(copy.deepcopy(current)),
                retain_map_defaults=False,
            ).value
        except (RuntimeError, KeyError, TypeError, ValueError) as error:
            raise ConfigError(f"--set {path}: {error}") from None
        if isinstance(parent, dict):
            parent[key] = value
        else:
            setattr(parent, key, value)
    return validated(scenario)


def _walk(scenario, path: str):
    """(parent object, key, the key's type) for a dotted ``path`` into ``scenario``."""
    node, schema = scenario, Scenario
    parts = path.split(".")
    for depth, part in enumerate(parts):
        here = ".".join(parts[: depth + 1])
        if isinstance(node, dict):
            value_type = typing.get_args(schema)[1] if typing.get_args(schema) else None
            if part not in node and depth < len(parts) - 1:
                fail("--set", path, f"name an existing key ({here!r} is not one)")
            parent, key, field_type = node, part, value_type
        else:
            hints = _field_types(type(node))
            if part not in hints:
                fail(
                    "--set",
                    path,
                    f"name a field ({here!r} is not one; "
                    f"fields here: {', '.join(sorted(hints))})",
                )
            parent, key, field_type = node, part, hints[part]
        if depth == len(parts) - 1:
            return parent, key, field_type
        node = node[part] if isinstance(node, dict) else getattr(node, part)
        schema = field_type
        if not (isinstance(node, dict) or _field_types(type(node))):
            kind = type(node).__name__
            fail(
                "--set",
                path,
                f"stop at a value ({here!r} is a {kind}, which has no fields)",
            )
    raise AssertionError("unreachable")


def _field_types(cls) -> dict:
    """Field name -> type of a dataclass or a pydrake config class ({} otherwise)."""
    if dataclasses.is_dataclass(cls):
        hints = typing.get_type_hints(cls)
        return {f.name: hints[f.name] for f in dataclasses.fields(cls)}
    fields = getattr(cls, "__fields__", None)
    if fields:
        return {f.name: f.type for f in fields}
    return {}


def controller_entry(
    scenario: Scenario, controller: str
) -> tuple[str, ControllerEntry]:
    """(name, entry) of the scenario's controller (or ablation) entry ``controller``.

    Names match ignoring case and the difference of '-' and '_'
    (``bel_tsmc`` is ``BEL-TSMC``); an unknown name is an error listing the
    scenario's names.

    Args:
        scenario: the scenario.
        controller: an entry name (``"TSMC"``, ``"bel-tsmc"``, ...).
    """
    entries = scenario.all_controllers()
    if controller in entries:
        return controller, entries[controller]
    wanted = str(controller).lower().replace("-", "_")
    matches = [n for n in entries if n.lower().replace("-", "_") == wanted]
    if len(matches) != 1:
        fail("controller", controller, f"be one of {', '.join(entries)}")
    return matches[0], entries[matches[0]]


__all__ = [
    "controller_entry",
    "BUILT_IN",
    "PAPER_STUDY",
    "check_run_length",
    "check_simulator_config",
    "MAX_DISTURBANCE",
    "MAX_HEADING",
    "MAX_NAME_LENGTH",
    "MAX_SENSOR_DELAY",
    "MAX_START_DISTANCE",
    "MIN_PERIOD",
    "require_word",
    "TrackingCriteria",
    "CONTROLLER_TYPES",
    "Controller",
    "FailureLimits",
    "InitialState",
    "LogConfig",
    "Scenario",
    "apply_overrides",
    "default_controllers",
    "default_simulator_config",
    "describe_scenario",
    "dump_scenario",
    "load_scenario",
    "scenario_path",
    "validated",
]
