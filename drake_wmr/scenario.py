"""Scenarios: one tree of dataclasses that says everything about a study run.

A :class:`Scenario` holds the robot (which plant, its settings and true
parameters), the reference trajectory, the initial state, the controllers
and their gains (with the motor limit), the disturbance, the run length and
the limits that declare a run failed. It loads from YAML with
``pydrake.common.yaml.yaml_load_typed`` (unknown keys are rejected) and is
validated again after loading, field by field, with errors that name the
dotted path (``scenario.controllers.tsmc.alpha must be ...``).

Two scenarios ship with the package (``drake_wmr/scenarios/*.yaml``):

``paper``
    Section 5 exactly, with the model error and disturbance the paper leaves
    open chosen here (see the file). Reproducible on the ideal plant; on the
    contact plant it asks for more torque than the wheels can transmit.
``field``
    The same comparison made physically feasible on the 10 kg contact robot.
"""

import dataclasses
import math
import os
from dataclasses import field

from pydrake.common.yaml import yaml_load_typed

from drake_wmr.robot import RobotConfig
from drake_wmr.systems.disturbances import Disturbance, NoDisturbance
from drake_wmr.systems.tracking import CONTROLLER_KINDS, ControllerConfig
from drake_wmr.systems.trajectories import CircleTrajectory, Trajectory
from drake_wmr.systems.validation import (
    ConfigError,
    fail,
    require,
    require_positive,
    require_vector,
    validate_tree,
)

SCENARIO_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "scenarios")
BUILT_IN = ("paper", "field")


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
        require_vector("V", self.V, 2)


@dataclasses.dataclass
class FailureLimits:
    """When a run counts as failed (checked every ``check_period``).

    Non-finite values in any logged signal always fail the run.
    """

    # Position error beyond which the run has run away [m].
    max_position_error: float = 25.0
    # Speed beyond which the state has run away [m/s].
    max_speed: float = 30.0
    # Chassis tilt from vertical at which the robot has tipped over [rad].
    max_tilt: float = 0.35
    # Rise of the axle above its resting height: the robot left the floor [m].
    max_lift: float = 0.03
    # |e| beyond which the integrated error has wound up without bound [m, rad].
    max_integrated_error: float = 1.0e4
    # How often the limits are checked [s].
    check_period: float = 0.01

    def __post_init__(self):
        self.validate()

    def validate(self):
        for name in (
            "max_position_error",
            "max_speed",
            "max_tilt",
            "max_lift",
            "max_integrated_error",
            "check_period",
        ):
            require_positive(name, getattr(self, name))


@dataclasses.dataclass
class Scenario:
    """Everything one study run needs, as plain data (picklable)."""

    # Short name, used in file paths (letters, digits, '_' and '-').
    name: str = "custom"
    # One paragraph: what this scenario is and how it differs from the paper.
    description: str = ""
    # Robot: which plant (contact or ideal), its settings and true parameters.
    robot: RobotConfig = field(default_factory=RobotConfig)
    # Reference trajectory.
    trajectory: Trajectory = field(default_factory=CircleTrajectory)
    # Robot state at t = 0.
    initial: InitialState = field(default_factory=InitialState)
    # Controllers, their gains and the motor limit; `kind` is overridden per run.
    controllers: ControllerConfig = field(default_factory=ControllerConfig)
    # Which controllers a study compares.
    compare: list[str] = field(default_factory=lambda: list(CONTROLLER_KINDS))
    # External disturbance τ̄_d(t) acting on the robot (either plant).
    disturbance: Disturbance = field(default_factory=NoDisturbance)
    # Run length [s].
    duration: float = 10.0
    # Logging period [s]; the controllers' period gives every sample.
    log_period: float = 1e-3
    # When a run counts as failed.
    failure: FailureLimits = field(default_factory=FailureLimits)

    def __post_init__(self):
        self.validate()

    def validate(self):
        require(
            isinstance(self.name, str)
            and bool(self.name)
            and all(c.isalnum() or c in "_-" for c in self.name),
            "name",
            self.name,
            "be a non-empty word of letters, digits, '_' or '-'",
        )
        require(
            isinstance(self.compare, list) and len(self.compare) > 0,
            "compare",
            self.compare,
            "list at least one controller",
        )
        for kind in self.compare:
            require(
                kind in CONTROLLER_KINDS,
                "compare",
                self.compare,
                f"contain only {', '.join(CONTROLLER_KINDS)}",
            )
        require_positive("duration", self.duration)
        require_positive("log_period", self.log_period)

    def with_plant(self, plant: str) -> "Scenario":
        """A copy of this scenario on another plant ("contact" or "ideal")."""
        robot = dataclasses.replace(self.robot, plant=plant)
        return validated(dataclasses.replace(self, robot=robot))


def validated(scenario: Scenario) -> Scenario:
    """Validate every field of ``scenario`` (errors name the dotted path)."""
    return validate_tree(scenario, "scenario")


def load_scenario(source: str) -> Scenario:
    """A built-in scenario by name (``paper``, ``field``) or a YAML file path.

    Keys missing from the file keep their defaults (the paper's values);
    unknown keys are an error.
    """
    if source in BUILT_IN:
        path = os.path.join(SCENARIO_DIR, f"{source}.yaml")
    else:
        path = source
    if not os.path.isfile(path):
        fail(
            "scenario",
            source,
            f"be one of {', '.join(BUILT_IN)} or an existing YAML file",
        )
    try:
        scenario = yaml_load_typed(schema=Scenario, filename=path, defaults=Scenario())
    except ConfigError:
        raise
    except (RuntimeError, KeyError, TypeError, ValueError, AssertionError) as error:
        raise ConfigError(f"scenario file {path}: {error}") from None
    return validated(scenario)


__all__ = [
    "BUILT_IN",
    "FailureLimits",
    "InitialState",
    "Scenario",
    "load_scenario",
    "validated",
]
