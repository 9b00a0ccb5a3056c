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
    ConstantDisturbance,
    DisturbanceSource,
    NoDisturbance,
    SinusoidDisturbance,
    StepDisturbance,
)
from drake_wmr.systems.governor import GovernedTrajectory, TrajectoryGovernor
from drake_wmr.systems.ideal_plant import (
    IdealPlantParameters,
    IdealWmrPlant,
    PayloadChange,
)
from drake_wmr.systems.kinematics import KinematicGains, KinematicLaw
from drake_wmr.systems.robot_state import RobotStateReader
from drake_wmr.systems.sliding_mode import (
    SlidingModeController,
    SmcGains,
    TerminalSlidingModeController,
    TsmcGains,
)
from drake_wmr.systems.speed_schedule import ScheduledTrajectory, SpeedSchedule
from drake_wmr.systems.spline import SplineCurve
from drake_wmr.systems.tracking import TrackingController
from drake_wmr.systems.traction import RimSpeed, TractionControl, TractionControlConfig
from drake_wmr.systems.trajectories import (
    CircleTrajectory,
    FigureEightTrajectory,
    LineTrajectory,
    ReferenceTrajectory,
    TrajectoryShape,
    WaypointTrajectory,
)
from drake_wmr.systems.uncertainty import IdealPlantUncertainty, SteppedUncertainty

__all__ = [
    "BelConfig",
    "BelSignals",
    "BelTsmcController",
    "BelTsmcGains",
    "BrainEmotionalLearner",
    "ChassisDisturbance",
    "CircleTrajectory",
    "ConstantDisturbance",
    "DisturbanceSource",
    "FigureEightTrajectory",
    "GovernedTrajectory",
    "IdealPlantParameters",
    "IdealPlantUncertainty",
    "IdealWmrPlant",
    "KinematicGains",
    "KinematicLaw",
    "LineTrajectory",
    "NoDisturbance",
    "PayloadChange",
    "ReferenceTrajectory",
    "RimSpeed",
    "RobotStateReader",
    "ScheduledTrajectory",
    "SinusoidDisturbance",
    "SlidingModeController",
    "SmcGains",
    "SpeedSchedule",
    "SplineCurve",
    "StepDisturbance",
    "SteppedUncertainty",
    "TerminalSlidingModeController",
    "TorqueLimitConfig",
    "TrackingController",
    "TrajectoryGovernor",
    "TractionControl",
    "TractionControlConfig",
    "TrajectoryShape",
    "TsmcGains",
    "WaypointTrajectory",
    "WheelTorqueMap",
]
