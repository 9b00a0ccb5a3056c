"""The paper's robot on a contact MultibodyPlant.

The robot is ``urdf/wmr.urdf`` (shipped as ``package://drake_wmr/wmr.urdf``: the
package ``drake_wmr`` of ``urdf/package.xml`` is the folder ``urdf/``):
two driven wheels, right then left, and two frictionless caster spheres that
act as tip stops 1 mm above the floor. :func:`add_wmr_plant` puts it, and a
floor, into a user's ``DiagramBuilder``; :func:`nominal_model` reads the
paper's nominal model M̄0, B̄ (eq. 8-10) off the plant, so controllers always
use the robot that is simulated; :func:`set_initial_state` places the robot at
q(0) = [x, y, θ] with V(0) = [v, w], its wheels spinning at the rolling rates.

Every setting comes from one :class:`PlantConfig`.
"""

import math
import os
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
from pydrake.geometry import (
    Box,
    ProximityProperties,
    RoleAssign,
    SceneGraph,
    Sphere,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.math import SpatialVelocity
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    CoulombFriction,
    MultibodyPlant,
    MultibodyPlantConfig,
)
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import DiagramBuilder

from drake_wmr.systems.ideal_plant import IdealPlantParameters
from drake_wmr.systems.validation import (
    fail,
    require,
    require_choice,
    require_nonnegative,
    require_positive,
)

#: The robot's URDF, as a ``package://`` URL (resolved by :func:`configure_parser`).
DEFAULT_URDF = "package://drake_wmr/wmr.urdf"

#: Names in the URDF that the library relies on.
BASE_LINK = "base_link"
WHEEL_JOINTS = ("wheel_right_joint", "wheel_left_joint")  # order of τ = [τ_R, τ_L]
WHEEL_LINKS = ("wheel_right", "wheel_left")

CONTACT_APPROXIMATIONS = ("lagged", "similar", "sap", "tamsi")

_PACKAGE_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "urdf")


@dataclass
class PlantConfig:
    """Robot model and contact-plant settings (one place for all of them).

    Rubber on concrete is μ ≈ 1 (dry). The ``lagged`` discrete contact
    approximation at 1 ms slides correctly under wheel slip; SAP makes a
    spinning wheel hop (measured, see DESIGN.md).
    """

    # URDF of the robot: a package://drake_wmr/... URL or a file path.
    urdf: str = DEFAULT_URDF
    # Plant time step [s]; 0 gives a continuous plant (about 100x slower).
    time_step: float = 1e-3
    # Discrete contact approximation: lagged, similar, sap or tamsi.
    contact_approximation: str = "lagged"
    # Wheel-floor Coulomb friction coefficient μ (static = dynamic) [-].
    friction: float = 1.0
    # Point-contact penetration allowance [m] (sets contact stiffness).
    penetration_allowance: float = 1e-3
    # Stiction tolerance of the regularised friction [m/s].
    stiction_tolerance: float = 1e-4
    # Hardware clip of each wheel motor [N m]; Drake clips here silently, so it
    # stays above any limit a scenario applies visibly in WheelTorqueMap.
    actuator_effort_limit: float = 1000.0

    def __post_init__(self):
        self.validate()

    def validate(self):
        require(
            isinstance(self.urdf, str) and bool(self.urdf),
            "urdf",
            self.urdf,
            "be a non-empty path or package:// URL",
        )
        path = resolve_model_path(self.urdf)
        require(
            os.path.isfile(path),
            "urdf",
            self.urdf,
            f"name an existing file (resolved to {path})",
        )
        require_nonnegative("time_step", self.time_step)
        require_choice(
            "contact_approximation", self.contact_approximation, CONTACT_APPROXIMATIONS
        )
        require_positive("friction", self.friction)
        require_positive("penetration_allowance", self.penetration_allowance)
        require_positive("stiction_tolerance", self.stiction_tolerance)
        require_positive("actuator_effort_limit", self.actuator_effort_limit)


class WmrPlant(NamedTuple):
    """What :func:`add_wmr_plant` returns."""

    plant: MultibodyPlant
    scene_graph: SceneGraph
    model_instance: ModelInstanceIndex


@dataclass(frozen=True)
class WmrGeometry:
    """Geometry read from a plant (never from constants).

    ``wheel_radius`` r [m], ``half_axle`` R [m] (half the wheel separation),
    ``mass`` total mass of the model instance [kg], ``yaw_inertia`` about the
    vertical axis through the axle midpoint, wheels included [kg m²],
    ``wheel_spin_inertia`` of one wheel about its axle [kg m²].
    """

    wheel_radius: float
    half_axle: float
    mass: float
    yaw_inertia: float
    wheel_spin_inertia: float


def configure_parser(parser: Parser) -> Parser:
    """Register the ``drake_wmr`` package so ``package://drake_wmr/...`` resolves."""
    package_map = parser.package_map()
    if not package_map.Contains("drake_wmr"):
        package_map.AddPackageXml(os.path.join(_PACKAGE_DIR, "package.xml"))
    return parser


def resolve_model_path(url: str) -> str:
    """File path of a ``package://drake_wmr/...`` URL, or ``url`` itself."""
    prefix = "package://drake_wmr/"
    if url.startswith(prefix):
        return os.path.join(_PACKAGE_DIR, url[len(prefix) :])
    return url


def add_wmr_plant(
    builder: DiagramBuilder,
    config: PlantConfig | None = None,
    *,
    plant: MultibodyPlant | None = None,
    scene_graph: SceneGraph | None = None,
    model_name: str = "wmr",
    add_floor: bool = True,
    finalize: bool = True,
) -> WmrPlant:
    """Add the robot (and a floor) to ``builder``; return plant, scene graph, model.

    Args:
        builder: the user's builder.
        config: plant settings; defaults to :class:`PlantConfig`.
        plant, scene_graph: an existing plant (not finalized) to add the robot
            to, composing it with other models; both or neither. When given,
            the plant's own time step and contact settings are kept.
        model_name: model instance name, distinct for several robots.
        add_floor: register the floor (a box whose top face is z = 0, with
            the config's μ); pass False for a second robot in one plant.
        finalize: finalize the plant; pass False to add more models first.
    """
    config = config or PlantConfig()
    config.validate()
    if (plant is None) != (scene_graph is None):
        fail("plant", plant, "be given together with scene_graph")
    if plant is None:
        plant, scene_graph = AddMultibodyPlant(
            MultibodyPlantConfig(
                time_step=config.time_step,
                contact_model="point",
                discrete_contact_approximation=config.contact_approximation,
                penetration_allowance=config.penetration_allowance,
                stiction_tolerance=config.stiction_tolerance,
                # Sampled output ports report the state of the previous step:
                # a controller sampling at the plant's instants would then see
                # the pose one step late (measured: a steady along-track lag
                # of v_r h, 2 mm at 2 m/s and 1 ms). Unsampled ports give it
                # the state at the sample instant.
                use_sampled_output_ports=False,
            ),
            builder,
        )
    parser = configure_parser(Parser(plant))
    parser.SetAutoRenaming(True)
    path = resolve_model_path(config.urdf)
    (model_instance,) = parser.AddModels(path)
    if model_name != plant.GetModelInstanceName(model_instance):
        plant.RenameModelInstance(model_instance, model_name)
    _set_wheel_friction(plant, scene_graph, model_instance, config.friction)
    for actuator_index in _wheel_actuator_indices(plant, model_instance):
        plant.get_joint_actuator(actuator_index).set_effort_limit(
            config.actuator_effort_limit
        )
    if add_floor:
        _add_floor(plant, config.friction)
    if finalize:
        plant.Finalize()
    return WmrPlant(plant, scene_graph, model_instance)


def robot_geometry(wmr: WmrPlant) -> WmrGeometry:
    """Read r, R, total mass, yaw inertia and wheel spin inertia off the model.

    r is the radius of the wheel's sphere collision geometry (from the scene
    graph), R half the distance between the wheel joints; mass and inertia
    are summed over the model instance's bodies.
    """
    plant, model_instance = wmr.plant, wmr.model_instance
    context = plant.CreateDefaultContext()
    right = plant.GetJointByName(WHEEL_JOINTS[0], model_instance)
    left = plant.GetJointByName(WHEEL_JOINTS[1], model_instance)
    p_right = right.frame_on_parent().GetFixedPoseInBodyFrame().translation()
    p_left = left.frame_on_parent().GetFixedPoseInBodyFrame().translation()
    half_axle = 0.5 * float(np.linalg.norm(p_left - p_right))
    wheel_radius = _wheel_collision_radius(wmr)
    bodies = plant.GetBodyIndices(model_instance)
    base = plant.GetBodyByName(BASE_LINK, model_instance)
    mass = sum(plant.get_body(b).default_mass() for b in bodies)
    # Yaw inertia of every body about the base frame's z axis (axle midpoint).
    yaw_inertia = 0.0
    for body_index in bodies:
        body = plant.get_body(body_index)
        X_BA = plant.CalcRelativeTransform(
            context, base.body_frame(), body.body_frame()
        )
        M_AAo_A = body.default_spatial_inertia()
        M_ABo_B = M_AAo_A.ReExpress(X_BA.rotation()).Shift(-X_BA.translation())
        yaw_inertia += M_ABo_B.CalcRotationalInertia().get_moments()[2]
    wheel = plant.GetBodyByName(WHEEL_LINKS[0], model_instance)
    spin_axis = np.asarray(right.revolute_axis())
    inertia = wheel.default_rotational_inertia().CopyToFullMatrix3()
    wheel_spin_inertia = float(spin_axis @ inertia @ spin_axis)
    return WmrGeometry(
        wheel_radius=wheel_radius,
        half_axle=half_axle,
        mass=float(mass),
        yaw_inertia=float(yaw_inertia),
        wheel_spin_inertia=wheel_spin_inertia,
    )


def nominal_model(wmr: WmrPlant) -> tuple[np.ndarray, np.ndarray]:
    """Nominal M̄0 and B̄ (eq. 8-10) of the robot, computed from the plant.

    The plant's mass matrix M (nv × nv) and actuation matrix B_u (nv × 2) are
    projected on the rolling velocities: with S (nv × 2) the generalized
    velocity produced by V = [v, w] while rolling without slip (wheel rates
    (v ± R w)/r), M̄0 = Sᵀ M S and B̄ = Sᵀ B_u, so τ̄ = [F, M] = B̄ τ. For the
    paper's robot this is M̄0 = diag(m + 2 I_w/r², I + 2 I_w R²/r²) and
    B̄ = (1/r) [[1, 1], [R, −R]] (wheel spin inertia I_w included).

    Returns:
        (M0, B): two 2×2 arrays.
    """
    plant, model_instance = wmr.plant, wmr.model_instance
    context = plant.CreateDefaultContext()
    geometry = robot_geometry(wmr)
    columns = []
    for V in ([1.0, 0.0], [0.0, 1.0]):
        set_initial_state(wmr, context, [0, 0, 0], V, geometry)
        columns.append(plant.GetVelocities(context))
    S = np.array(columns).T
    set_initial_state(wmr, context, [0, 0, 0], [0, 0], geometry)
    mass_matrix = plant.CalcMassMatrix(context)
    actuation = plant.MakeActuationMatrix()
    actuated = [
        plant.get_joint_actuator(i).input_start()
        for i in _wheel_actuator_indices(plant, model_instance)
    ]
    M0 = S.T @ mass_matrix @ S
    B = S.T @ actuation[:, actuated]
    return 0.5 * (M0 + M0.T), B


def set_initial_state(
    wmr: WmrPlant,
    plant_context,
    q0,
    V0,
    geometry: WmrGeometry | None = None,
) -> None:
    """Place the robot at ``q0`` = [x, y, θ] moving with ``V0`` = [v, w].

    The chassis is level with its wheels touching the floor (axle at height r,
    zero penetration; the point contact then settles by about 0.1 mm within
    10 ms), and the wheels spin at the rolling rates ω_R = (v + R w)/r,
    ω_L = (v − R w)/r, so nothing drops or slips at t = 0.
    """
    plant, model_instance = wmr.plant, wmr.model_instance
    geometry = geometry or robot_geometry(wmr)
    x, y, theta = (float(value) for value in q0)
    v, w = (float(value) for value in V0)
    r, R = geometry.wheel_radius, geometry.half_axle
    base = plant.GetBodyByName(BASE_LINK, model_instance)
    z = r
    X_WB = RigidTransform(RotationMatrix.MakeZRotation(theta), [x, y, z])
    plant.SetFreeBodyPose(plant_context, base, X_WB)
    plant.SetFreeBodySpatialVelocity(
        plant_context,
        base,
        SpatialVelocity(
            w=[0.0, 0.0, w], v=[v * math.cos(theta), v * math.sin(theta), 0.0]
        ),
    )
    for joint_name, rate in zip(
        WHEEL_JOINTS, ((v + R * w) / r, (v - R * w) / r), strict=True
    ):
        joint = plant.GetJointByName(joint_name, model_instance)
        joint.set_angle(plant_context, 0.0)
        joint.set_angular_rate(plant_context, rate)


def _wheel_actuator_indices(plant: MultibodyPlant, model_instance) -> list:
    indices = []
    for joint_name in WHEEL_JOINTS:
        joint = plant.GetJointByName(joint_name, model_instance)
        for actuator_index in plant.GetJointActuatorIndices(model_instance):
            if plant.get_joint_actuator(actuator_index).joint().index() == (
                joint.index()
            ):
                indices.append(actuator_index)
    return indices


def _wheel_collision_radius(wmr: WmrPlant) -> float:
    inspector = wmr.scene_graph.model_inspector()
    wheel = wmr.plant.GetBodyByName(WHEEL_LINKS[0], wmr.model_instance)
    radii = []
    for geometry_id in wmr.plant.GetCollisionGeometriesForBody(wheel):
        shape = inspector.GetShape(geometry_id)
        if isinstance(shape, Sphere):
            radii.append(shape.radius())
    if not radii:
        fail("urdf", WHEEL_LINKS[0], "give the wheel a sphere collision geometry")
    return float(radii[0])


def _set_wheel_friction(plant, scene_graph, model_instance, friction: float) -> None:
    """Give the wheels' collision geometry Coulomb μ = ``friction``.

    The floor gets the same μ; Drake combines two coefficients as
    2 μ1 μ2 / (μ1 + μ2), which is μ again.
    """
    inspector = scene_graph.model_inspector()
    for link in WHEEL_LINKS:
        body = plant.GetBodyByName(link, model_instance)
        for geometry_id in plant.GetCollisionGeometriesForBody(body):
            props = ProximityProperties(inspector.GetProximityProperties(geometry_id))
            props.UpdateProperty(
                "material", "coulomb_friction", CoulombFriction(friction, friction)
            )
            scene_graph.AssignRole(
                plant.get_source_id(), geometry_id, props, RoleAssign.kReplace
            )


def _add_floor(plant: MultibodyPlant, friction: float) -> None:
    # A thick box rather than a HalfSpace: Drake warns that half spaces do not
    # support deformable contact. Its top face is z = 0.
    world = plant.world_body()
    X_WF = RigidTransform([0.0, 0.0, -0.5])
    plant.RegisterCollisionGeometry(
        world, X_WF, Box(40.0, 40.0, 1.0), "floor", CoulombFriction(friction, friction)
    )
    plant.RegisterVisualGeometry(
        world,
        RigidTransform([0.0, 0.0, -0.005]),
        Box(12.0, 12.0, 0.01),
        "floor_visual",
        np.array([0.85, 0.85, 0.80, 1.0]),
    )


PLANT_KINDS = ("contact", "ideal")


@dataclass
class RobotConfig:
    """Which robot to simulate and its settings.

    ``contact`` is the URDF robot on a MultibodyPlant with wheel-ground
    contact (the real thing); ``ideal`` the paper's eq. (8)-(9) with rolling
    enforced (:class:`drake_wmr.systems.ideal_plant.IdealWmrPlant`).
    """

    # Plant kind: contact or ideal.
    plant: str = "contact"
    # Settings of the contact plant.
    contact: PlantConfig = field(default_factory=PlantConfig)
    # True parameters of the ideal plant (its model error).
    ideal: IdealPlantParameters = field(default_factory=IdealPlantParameters)

    def __post_init__(self):
        self.validate()

    def validate(self):
        require_choice("plant", self.plant, PLANT_KINDS)


class Robot:
    """A robot added to a builder by :func:`add_robot`: the same ports either way.

    Attributes:
        wheel_torque: input port, [τ_R, τ_L] [N m].
        q, V, wheel_slip: output ports ([x, y, θ]; [v, w]; slip per wheel).
        M0, B: the nominal model of eq. (8)-(10) (2×2 arrays), τ̄ = B τ.
        geometry: :class:`WmrGeometry` (r, R, mass, inertia).
        kind: "contact" or "ideal".
        plant, scene_graph, model_instance, reader: the contact plant's parts
            (None for the ideal plant); ideal_plant: the IdealWmrPlant (or None).
    """

    def __init__(self, kind, wheel_torque, q, V, wheel_slip, M0, B, geometry):
        self.kind = kind
        self.wheel_torque = wheel_torque
        self.q = q
        self.V = V
        self.wheel_slip = wheel_slip
        self.M0 = M0
        self.B = B
        self.geometry = geometry
        self.plant = None
        self.scene_graph = None
        self.model_instance = None
        self.reader = None
        self.ideal_plant = None

    def set_initial_state(self, root_context, q0, V0) -> None:
        """Start the robot at ``q0`` = [x, y, θ] with ``V0`` = [v, w].

        ``root_context`` is the context of the diagram that holds the robot.
        """
        if self.kind == "ideal":
            context = self.ideal_plant.GetMyMutableContextFromRoot(root_context)
            self.ideal_plant.set_initial_state(context, q0, V0)
            return
        plant_context = self.plant.GetMyMutableContextFromRoot(root_context)
        wmr = WmrPlant(self.plant, self.scene_graph, self.model_instance)
        set_initial_state(wmr, plant_context, q0, V0, self.geometry)
        reader_context = self.reader.GetMyMutableContextFromRoot(root_context)
        self.reader.set_heading(reader_context, float(q0[2]))


def add_robot(
    builder: DiagramBuilder, config: RobotConfig | None = None, name: str = "wmr"
) -> Robot:
    """Add the chosen robot to ``builder``; its systems are named after ``name``.

    The contact plant comes with its :class:`RobotStateReader`
    (``<name>_state``); the ideal plant is one system (``<name>``). Either way
    the returned :class:`Robot` exposes the ports ``wheel_torque``, ``q``,
    ``V``, ``wheel_slip`` and the nominal model M0, B that controllers use.
    """
    from drake_wmr.systems.ideal_plant import IdealWmrPlant
    from drake_wmr.systems.robot_state import RobotStateReader

    config = config or RobotConfig()
    config.validate()
    if config.plant == "ideal":
        p = config.ideal
        plant = builder.AddNamedSystem(name, IdealWmrPlant(p))
        nominal = IdealPlantParameters(
            mass=p.mass,
            yaw_inertia=p.yaw_inertia,
            half_axle=p.half_axle,
            wheel_radius=p.wheel_radius,
            wheel_spin_inertia=p.wheel_spin_inertia,
        )
        m_bar, I_bar = nominal.inertia()
        r, R = p.wheel_radius, p.half_axle
        geometry = WmrGeometry(r, R, p.mass, p.yaw_inertia, p.wheel_spin_inertia)
        robot = Robot(
            "ideal",
            plant.get_wheel_torque_input_port(),
            plant.get_q_output_port(),
            plant.get_V_output_port(),
            plant.get_wheel_slip_output_port(),
            np.diag([m_bar, I_bar]),
            np.array([[1.0, 1.0], [R, -R]]) / r,
            geometry,
        )
        robot.ideal_plant = plant
        return robot
    wmr = add_wmr_plant(builder, config.contact, model_name=name)
    geometry = robot_geometry(wmr)
    M0, B = nominal_model(wmr)
    period = config.contact.time_step or 1e-3
    reader = builder.AddNamedSystem(
        f"{name}_state",
        RobotStateReader(wmr.plant, wmr.model_instance, geometry, period),
    )
    builder.Connect(
        wmr.plant.get_state_output_port(), reader.get_plant_state_input_port()
    )
    robot = Robot(
        "contact",
        wmr.plant.get_actuation_input_port(wmr.model_instance),
        reader.get_q_output_port(),
        reader.get_V_output_port(),
        reader.get_wheel_slip_output_port(),
        M0,
        B,
        geometry,
    )
    robot.plant, robot.scene_graph = wmr.plant, wmr.scene_graph
    robot.model_instance, robot.reader = wmr.model_instance, reader
    return robot


__all__ = [
    "PLANT_KINDS",
    "Robot",
    "RobotConfig",
    "add_robot",
    "DEFAULT_URDF",
    "PlantConfig",
    "WmrGeometry",
    "WmrPlant",
    "add_wmr_plant",
    "configure_parser",
    "nominal_model",
    "resolve_model_path",
    "robot_geometry",
    "set_initial_state",
]
