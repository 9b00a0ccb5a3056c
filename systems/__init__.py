"""LeafSystems and Diagrams of drake-wmr (imported as ``drake_wmr.systems``).

One module per family; the public names are re-exported here. Ports, state,
equations and readings of the paper: ``docs/systems.md``.
"""

from drake_wmr.systems.actuation import TorqueLimitConfig, WheelTorqueMap
from drake_wmr.systems.bel import BrainEmotionalLearner
from drake_wmr.systems.bel_tsmc import (
    BelConfig,
    BelSignals,
    BelTsmcController,
    BelTsmcGains,
)
from drake_wmr.systems.disturbances import (
    ChassisDisturbance,
    DisturbanceConfig,
    DisturbanceSource,
)
from drake_wmr.systems.ideal_plant import IdealPlantParameters, IdealWmrPlant
from drake_wmr.systems.kinematics import KinematicGains, KinematicLaw
from drake_wmr.systems.robot_state import RobotStateReader
from drake_wmr.systems.sliding_mode import (
    SlidingModeController,
    SmcGains,
    TerminalSlidingModeController,
    TsmcGains,
)
from drake_wmr.systems.tracking import ControllerConfig, TrackingController
from drake_wmr.systems.trajectories import (
    CircleTrajectory,
    FigureEightTrajectory,
    LineTrajectory,
    ReferenceTrajectory,
    TrajectoryConfig,
    TrajectoryShape,
    WaypointTrajectory,
)

__all__ = [
    "BelConfig",
    "BelSignals",
    "BelTsmcController",
    "BelTsmcGains",
    "BrainEmotionalLearner",
    "ChassisDisturbance",
    "CircleTrajectory",
    "ControllerConfig",
    "DisturbanceConfig",
    "DisturbanceSource",
    "FigureEightTrajectory",
    "IdealPlantParameters",
    "IdealWmrPlant",
    "KinematicGains",
    "KinematicLaw",
    "LineTrajectory",
    "ReferenceTrajectory",
    "RobotStateReader",
    "SlidingModeController",
    "SmcGains",
    "TerminalSlidingModeController",
    "TorqueLimitConfig",
    "TrackingController",
    "TrajectoryConfig",
    "TrajectoryShape",
    "TsmcGains",
    "WaypointTrajectory",
    "WheelTorqueMap",
]
