"""The URDF robot in a MultibodyPlant: parse it, set up its contact, read it.

The robot is ``urdf/wmr.urdf`` (shipped as ``package://drake_wmr/wmr.urdf``: the
package ``drake_wmr`` of ``urdf/package.xml`` is the folder ``urdf/``): two
driven wheels, right then left, and two frictionless caster spheres that act
as tip stops 1 mm above the floor. :func:`add_wmr_plant` puts it, and a floor,
into a user's ``DiagramBuilder`` with the settings of a :class:`ContactPlant`
(Drake's own ``MultibodyPlantConfig`` inside); :func:`robot_geometry` and
:func:`nominal_model` read r, R, the inertia and the paper's M̄, B̄ (eq. 8-10)
off the plant; :func:`apply_true_model` gives the chassis a model error in a
context; :func:`set_initial_state` places the robot with its wheels rolling.

:mod:`drake_wmr.robot` builds the Robot interface on top of this.
"""

import copyreg
import functools
import math
import os
import xml.parsers.expat
from dataclasses import dataclass, field
from typing import ClassVar, NamedTuple

import numpy as np
from pydrake.common.yaml import yaml_dump_typed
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
from pydrake.multibody.tree import ModelInstanceIndex, RotationalInertia, SpatialInertia
from pydrake.systems.analysis import Simulator, SimulatorConfig
from pydrake.systems.framework import DiagramBuilder

from drake_wmr.systems.validation import (
    fail,
    require,
    require_choice,
    require_nonnegative,
    require_positive,
)

DEFAULT_URDF = "package://drake_wmr/wmr.urdf"

#: Names in the URDF that the library relies on.
BASE_LINK = "base_link"
WHEEL_JOINTS = ("wheel_right_joint", "wheel_left_joint")  # order of τ = [τ_R, τ_L]
WHEEL_LINKS = ("wheel_right", "wheel_left")

CONTACT_APPROXIMATIONS = ("lagged", "similar", "sap", "tamsi")
CONTACT_MODELS = ("point", "hydroelastic", "hydroelastic_with_fallback")

_PACKAGE_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "urdf")

#: The wheel-floor friction coefficients a floor can have: ice is about
#: 0.02-0.05, rubber on concrete about 1, sticky racing rubber about 2 [-].
FRICTION_RANGE = (0.01, 10.0)


def _config_from_fields(cls, fields: dict):
    return cls(**fields)


def _reduce_config(config):
    fields = {f.name: getattr(config, f.name) for f in type(config).__fields__}
    return _config_from_fields, (type(config), fields)


# Drake's config structs do not pickle (nor deepcopy) on their own; scenarios
# holding them go to worker processes, so teach pickle their fields.
for _cls in (MultibodyPlantConfig, SimulatorConfig):
    copyreg.pickle(_cls, _reduce_config)


def require_urdf(name: str, urdf) -> None:
    """Raise a ConfigError unless ``urdf`` names an existing file.

    Args:
        name: the field's name, for the message.
        urdf: a ``package://drake_wmr/...`` URL or a file path.
    """
    require(
        isinstance(urdf, str) and bool(urdf),
        name,
        urdf,
        "be a non-empty path or package:// URL",
    )
    path = resolve_model_path(urdf)
    require(
        os.path.isfile(path), name, urdf, f"name an existing file (resolved to {path})"
    )


def require_friction(name: str, value) -> None:
    """Raise a ConfigError unless ``value`` is a floor's friction coefficient,
    within :data:`FRICTION_RANGE`.

    Args:
        name: the field's name, for the message.
        value: the value checked.
    """
    require_positive(name, value)
    low, high = FRICTION_RANGE
    require(
        low <= value <= high,
        name,
        value,
        f"lie in [{low:g}, {high:g}], the friction of a real floor (ice is "
        "about 0.02, rubber on concrete 1)",
    )


def check_urdf(name: str, urdf: str) -> None:
    """Raise a ConfigError unless ``urdf`` describes a physical robot Drake reads
    as written, with its meshes inside its own package.

    Drake replaces a link's mass that is not positive, or an inertia that
    cannot be physical, by 1 kg and a WARNING, and simulates that other
    robot; and it reads a mesh from any path. So the file is read here first:

    - a ``.urdf`` file that is XML;
    - every ``<inertial>`` has a finite mass > 0 and a rotational inertia
      that passes Drake's ``RotationalInertia.CouldBePhysicallyValid`` (real
      moments that satisfy the triangle inequality); ``base_link`` and the
      wheels have one;
    - every ``<mesh filename>`` lies inside the URDF's package: the
      directory of ``package://drake_wmr/`` for such URLs, else the nearest
      directory above the URDF holding a ``package.xml`` (or the URDF's own
      directory), after following ``..`` and symbolic links.

    Checked once per file version (path, size, modification time).

    Args:
        name: the field's name, for the message (``urdf``).
        urdf: a ``package://drake_wmr/...`` URL or a file path.
    """
    require_urdf(name, urdf)
    path = resolve_model_path(urdf)
    status = os.stat(path)
    problem = _urdf_problem(path, status.st_size, status.st_mtime_ns)
    if problem is not None:
        rule, where = problem
        fail(name, urdf, rule, where=where)


@functools.lru_cache(maxsize=32)
def _urdf_problem(path: str, size: int, mtime_ns: int):
    """(rule, where) of the first problem of the URDF at ``path``, or None."""
    if not path.endswith(".urdf"):
        return "be a URDF Drake can parse (a file ending in .urdf)", ""
    inertials, meshes, problem = _read_urdf(path)
    if problem is not None:
        return f"be a URDF Drake can parse (not XML: {problem})", ""
    for link in (BASE_LINK, *WHEEL_LINKS):
        if link in inertials.get("#links", ()) and link not in inertials:
            return f"give link {link!r} an <inertial> with a positive mass", ""
    for link, (line, mass, moments) in inertials.items():
        if link == "#links":
            continue
        where = f"link {link!r}, line {line}"
        if mass is None or not (math.isfinite(mass) and mass > 0):
            return "give every <inertial> a finite mass > 0 [kg]", where
        moments = (0.0,) * 6 if moments is None else moments
        if not all(math.isfinite(m) for m in moments):
            return "give every <inertial> an <inertia> of finite numbers", where
        if not RotationalInertia(*moments).CouldBePhysicallyValid():
            return (
                "give every <inertial> a physically valid rotational inertia "
                "(moments >= 0, each at most the sum of the other two)",
                f"{where}: ixx, iyy, izz, ixy, ixz, iyz = "
                + ", ".join(f"{m:g}" for m in moments),
            )
    own = _package_root(path)
    for line, filename in meshes:
        where = f"mesh {filename!r}, line {line}"
        if filename.startswith("package://drake_wmr/"):
            root, target = _PACKAGE_DIR, resolve_model_path(filename)
        elif filename.startswith("package://"):
            rule = "name meshes by package://drake_wmr/ or by a path in its package"
            return rule, where
        else:
            root = own
            target = filename.removeprefix("file://")
            target = os.path.join(os.path.dirname(path), target)
        root, target = os.path.realpath(root), os.path.realpath(target)
        if os.path.commonpath([root, target]) != root:
            return f"keep its meshes inside its package directory {root}", where
    return None


def _read_urdf(path: str):
    """({link: (line, mass, moments)} plus "#links": every link name,
    [(line, mesh filename)], an XML problem or None) of the URDF at ``path``.

    Read with expat without namespace processing, as Drake reads it (a
    ``drake:`` prefix needs no declaration).
    """
    inertials: dict = {"#links": set()}
    meshes: list = []
    stack: list[str] = []
    link = [None]

    def number(attributes, key, default="nan"):
        try:
            return float(attributes.get(key, default))
        except ValueError:
            return math.nan

    def start(tag, attributes):
        stack.append(tag)
        line = parser.CurrentLineNumber
        if tag == "link" and len(stack) == 2:
            link[0] = attributes.get("name", "?")
            inertials["#links"].add(link[0])
        elif tag == "inertial" and stack[-2:] == ["link", "inertial"]:
            inertials[link[0]] = (line, None, None)
        elif tag == "mass" and stack[-3:] == ["link", "inertial", "mass"]:
            line0, _, moments = inertials[link[0]]
            inertials[link[0]] = (line0, number(attributes, "value"), moments)
        elif tag == "inertia" and stack[-3:] == ["link", "inertial", "inertia"]:
            line0, mass, _ = inertials[link[0]]
            keys = ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
            moments = tuple(number(attributes, k, "0") for k in keys)
            inertials[link[0]] = (line0, mass, moments)
        elif tag == "mesh":
            meshes.append((line, attributes.get("filename", "")))

    parser = xml.parsers.expat.ParserCreate()
    parser.StartElementHandler = start
    parser.EndElementHandler = lambda tag: stack.pop()
    try:
        with open(path, "rb") as handle:
            parser.ParseFile(handle)
    except xml.parsers.expat.ExpatError as error:
        return inertials, meshes, str(error)
    except OSError as error:
        return inertials, meshes, error.strerror or type(error).__name__
    return inertials, meshes, None


def _package_root(path: str) -> str:
    """The nearest directory above ``path`` holding a package.xml, or its own."""
    here = os.path.dirname(os.path.realpath(path))
    directory = here
    while True:
        if os.path.isfile(os.path.join(directory, "package.xml")):
            return directory
        parent = os.path.dirname(directory)
        if parent == directory:
            return here
        directory = parent


def default_multibody_config() -> MultibodyPlantConfig:
    """The contact plant's Drake settings, each measured here (DESIGN.md).

    A discrete plant at 1 ms with point contact and the ``lagged`` discrete
    approximation (slides correctly under wheel slip; SAP makes a spinning
    wheel hop), and unsampled output ports: sampled ports report the state of
    the previous step, so a controller sampling at the plant's instants would
    see the pose one step late (measured: a steady along-track lag of v_r h,
    2 mm at 2 m/s and 1 ms).
    """
    return MultibodyPlantConfig(
        time_step=1e-3,
        contact_model="point",
        discrete_contact_approximation="lagged",
        penetration_allowance=1e-3,
        stiction_tolerance=1e-4,
        use_sampled_output_ports=False,
    )


@dataclass
class ContactPlant:
    """The URDF robot on a MultibodyPlant with wheel-ground contact (the real thing).

    Rubber on concrete is μ ≈ 1 (dry). ``multibody`` is Drake's own
    ``MultibodyPlantConfig`` (time step, contact model and approximation,
    penetration allowance, stiction tolerance), with the defaults of
    :func:`default_multibody_config`.
    """

    # Wheel-floor Coulomb friction coefficient μ (static = dynamic) [-].
    friction: float = 1.0
    # Drake's plant settings (time_step 0 gives a continuous plant, ~100x slower).
    multibody: MultibodyPlantConfig = field(default_factory=default_multibody_config)
    # Hardware clip of each wheel motor [N m]; Drake clips here silently, so it
    # stays above any limit a scenario applies visibly in WheelTorqueMap.
    actuator_effort_limit: float = 1000.0

    name: ClassVar[str] = "contact"

    def __post_init__(self):
        self.validate()

    def validate(self):
        require_friction("friction", self.friction)
        m = self.multibody
        require(
            isinstance(m, MultibodyPlantConfig),
            "multibody",
            m,
            "be a MultibodyPlantConfig",
        )
        require_nonnegative("multibody.time_step", m.time_step)
        require_choice("multibody.contact_model", m.contact_model, CONTACT_MODELS)
        require_choice(
            "multibody.discrete_contact_approximation",
            m.discrete_contact_approximation,
            CONTACT_APPROXIMATIONS,
        )
        require_positive("multibody.penetration_allowance", m.penetration_allowance)
        require_positive("multibody.stiction_tolerance", m.stiction_tolerance)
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
    """Register the ``drake_wmr`` package so ``package://drake_wmr/...`` resolves.

    Args:
        parser: a Drake ``Parser``; its package map gains ``drake_wmr``
            unless it already has it. Returned, for chaining.
    """
    package_map = parser.package_map()
    if not package_map.Contains("drake_wmr"):
        package_map.AddPackageXml(os.path.join(_PACKAGE_DIR, "package.xml"))
    return parser


def resolve_model_path(url: str) -> str:
    """File path of a ``package://drake_wmr/...`` URL, or ``url`` itself.

    Args:
        url: a ``package://drake_wmr/...`` URL (resolved inside the
            installed package) or anything else (returned unchanged, e.g.
            a file path).
    """
    prefix = "package://drake_wmr/"
    if url.startswith(prefix):
        return os.path.join(_PACKAGE_DIR, url[len(prefix) :])
    return url


def add_wmr_plant(
    builder: DiagramBuilder,
    config: ContactPlant | None = None,
    *,
    urdf: str = DEFAULT_URDF,
    plant: MultibodyPlant | None = None,
    scene_graph: SceneGraph | None = None,
    model_name: str = "wmr",
    add_floor: bool = True,
    finalize: bool = True,
) -> "WmrPlant":
    """Add the robot (and a floor) to ``builder``; return plant, scene graph, model.

    Args:
        builder: the user's builder.
        config: contact plant settings; defaults to :class:`ContactPlant`.
        urdf: the robot's URDF (package:// URL or path).
        plant: an existing plant (not finalized) to add the robot to,
            composing it with other models; give ``scene_graph`` with it.
            Its own time step and contact settings are kept.
        scene_graph: the scene graph of ``plant``.
        model_name: model instance name, distinct for several robots; a plant
            made here is named ``<model_name>_plant`` and its scene graph
            ``<model_name>_scene_graph``, so several coexist in one diagram.
        add_floor: register the floor (a box whose top face is z = 0, with
            the config's μ); pass False for a second robot in one plant.
        finalize: finalize the plant; pass False to add more models first.
    """
    config = config or ContactPlant()
    config.validate()
    check_urdf("urdf", urdf)
    if (plant is None) != (scene_graph is None):
        fail("plant", plant, "be given together with scene_graph")
    if plant is None:
        plant, scene_graph = AddMultibodyPlant(config.multibody, builder)
        plant.set_name(f"{model_name}_plant")
        scene_graph.set_name(f"{model_name}_scene_graph")
    parser = configure_parser(Parser(plant))
    parser.SetAutoRenaming(True)
    try:
        (model_instance,) = parser.AddModels(resolve_model_path(urdf))
    except (RuntimeError, ValueError) as error:
        fail("urdf", urdf, f"be a URDF Drake can parse ({error})")
    if model_name != plant.GetModelInstanceName(model_instance):
        plant.RenameModelInstance(model_instance, model_name)
    for name in (BASE_LINK, *WHEEL_LINKS):
        require(
            plant.HasBodyNamed(name, model_instance),
            "urdf",
            urdf,
            f"have a link named {name!r}",
        )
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

    Args:
        wmr: the robot's plant, scene graph and model instance (as
            :func:`add_wmr_plant` returns them); the plant finalized. The
            default parameters are read, so a model error applied in a
            context (:func:`apply_true_model`) is not seen.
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


def nominal_model(
    wmr: WmrPlant, context=None, geometry: WmrGeometry | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """M̄ and B̄ (eq. 8-10) of the robot, computed from the plant.

    The plant's mass matrix M (nv × nv) and actuation matrix B_u (nv × 2) are
    projected on the rolling velocities: with S (nv × 2) the generalized
    velocity produced by V = [v, w] while rolling without slip (wheel rates
    (v ± R w)/r), M̄0 = Sᵀ M S and B̄ = Sᵀ B_u, so τ̄ = [F, M] = B̄ τ. For the
    paper's robot this is M̄0 = diag(m + 2 I_w/r², I + 2 I_w R²/r²) and
    B̄ = (1/r) [[1, 1], [R, −R]] (wheel spin inertia I_w included).

    Args:
        wmr: the robot's plant (finalized).
        context: a plant context whose parameters to use (its state is
            overwritten); default: a new default context (the URDF as is).
        geometry: the robot's geometry, if already read.

    Returns:
        (M0, B): two 2×2 arrays.
    """
    plant, model_instance = wmr.plant, wmr.model_instance
    context = plant.CreateDefaultContext() if context is None else context
    geometry = robot_geometry(wmr) if geometry is None else geometry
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


#: How long :func:`rest_height` lets the robot settle [s] (the wheels' point
#: contact settles within about 10 ms).
SETTLE_TIME = 0.05
_REST_HEIGHTS: dict = {}


def rest_height(config: "ContactPlant", urdf: str, model=None) -> float:
    """The axle height at which the robot stands on the floor at rest [m].

    The robot (with the true model ``model`` applied) is put down level with
    its wheels just touching the floor (axle at r), left alone with no wheel
    torque for :data:`SETTLE_TIME` on a plant of its own with ``config``'s
    settings, and its axle height read: r minus the wheels' static sinkage
    into the compliant point contact (0.108 mm for the field robot, which is
    its weight per wheel over Drake's contact stiffness for these settings).
    Starting a run there, the wheels carry their load from t = 0 instead of
    sinking in while the controllers already push (which slipped the wheels
    by up to 0.17 m/s in the first 5 ms). Memoised per (config, URDF, model).

    Args:
        config: the contact plant's settings.
        urdf: the robot's URDF (package:// URL or path).
        model: the true robot (a :class:`drake_wmr.robot.RobotModel`) or None.
    """
    key = (yaml_dump_typed(config), urdf, repr(model))
    if key not in _REST_HEIGHTS:
        builder = DiagramBuilder()
        wmr = add_wmr_plant(builder, config, urdf=urdf)
        diagram = builder.Build()
        simulator = Simulator(diagram)
        context = wmr.plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
        geometry = robot_geometry(wmr)
        if model is not None:
            apply_true_model(wmr, context, model, geometry)
        set_initial_state(wmr, context, [0.0, 0.0, 0.0], [0.0, 0.0], geometry)
        wmr.plant.get_actuation_input_port(wmr.model_instance).FixValue(
            context, np.zeros(2)
        )
        simulator.AdvanceTo(SETTLE_TIME)
        base = wmr.plant.GetBodyByName(BASE_LINK, wmr.model_instance)
        _REST_HEIGHTS[key] = float(
            wmr.plant.GetFreeBodyPose(context, base).translation()[2]
        )
    return _REST_HEIGHTS[key]


def set_initial_state(
    wmr: WmrPlant,
    plant_context,
    q0,
    V0,
    geometry: WmrGeometry | None = None,
    height: float | None = None,
) -> None:
    """Place the robot at ``q0`` = [x, y, θ] moving with ``V0`` = [v, w].

    The chassis is level with its axle at ``height`` (None: at r, the wheels
    touching the floor with zero penetration; the point contact then settles
    by about 0.1 mm within 10 ms; :func:`rest_height` gives the settled
    height), and the wheels spin at the rolling rates ω_R = (v + R w)/r,
    ω_L = (v − R w)/r, so nothing drops or slips at t = 0.

    Args:
        wmr: the robot's plant, scene graph and model instance (finalized).
        plant_context: the plant's own context (not the diagram's), whose
            state is set.
        q0: pose [x, y, θ] [m, m, rad].
        V0: velocity [v, w] [m/s, rad/s].
        geometry: the robot's :class:`WmrGeometry` (r and R are used); None
            reads it with :func:`robot_geometry`.
        height: the axle height [m]; None: the wheel radius r.
    """
    plant, model_instance = wmr.plant, wmr.model_instance
    geometry = geometry or robot_geometry(wmr)
    x, y, theta = (float(value) for value in q0)
    v, w = (float(value) for value in V0)
    r, R = geometry.wheel_radius, geometry.half_axle
    base = plant.GetBodyByName(BASE_LINK, model_instance)
    z = r if height is None else float(height)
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


def apply_true_model(wmr: WmrPlant, plant_context, model, geometry) -> None:
    """Give the chassis of the robot in ``plant_context`` the model error of ``model``.

    The chassis (``base_link``) carries the change, as a payload would: its
    mass grows by (mass_scale − 1) m̄, its centre of mass moves so that the
    robot's lies ``com_offset`` ahead of the axle, and its inertia about its
    centre of mass grows by the (ΔI/2, ΔI/2, ΔI) that brings the rolling yaw
    inertia to inertia_scale × Ī (the principal moments stay a valid
    inertia). Then M̄ of the plant, projected as in :func:`nominal_model`, is
    diag(mass_scale m̄, inertia_scale Ī). Viscous drag is applied by
    :class:`~drake_wmr.systems.disturbances.ChassisDisturbance`.

    Args:
        wmr: the robot's plant (finalized).
        plant_context: its context (the parameters are set there).
        model: the true robot (a :class:`drake_wmr.robot.RobotModel`).
        geometry: the robot's :class:`WmrGeometry`.
    """
    if (model.mass_scale, model.inertia_scale, model.com_offset) == (1.0, 1.0, 0.0):
        return
    plant, model_instance = wmr.plant, wmr.model_instance
    base = plant.GetBodyByName(BASE_LINK, model_instance)
    M_new = true_chassis_inertia(_chassis_facts(wmr, geometry), model)
    base.SetSpatialInertiaInBodyFrame(plant_context, M_new)


class ChassisFacts(NamedTuple):
    """What :func:`true_chassis_inertia` needs of the robot as described.

    ``inertia`` the chassis' spatial inertia about its body origin, ``total``
    the robot's mass [kg], ``m_bar`` and ``I_bar`` its nominal M̄0 diagonal
    [kg, kg m²].
    """

    inertia: SpatialInertia
    total: float
    m_bar: float
    I_bar: float


def _chassis_facts(wmr: WmrPlant, geometry) -> ChassisFacts:
    plant, model_instance = wmr.plant, wmr.model_instance
    base = plant.GetBodyByName(BASE_LINK, model_instance)
    M0, _ = nominal_model(wmr, plant.CreateDefaultContext(), geometry)
    total = sum(
        plant.get_body(b).default_mass() for b in plant.GetBodyIndices(model_instance)
    )
    return ChassisFacts(
        base.default_spatial_inertia(), float(total), float(M0[0, 0]), float(M0[1, 1])
    )


@functools.lru_cache(maxsize=8)
def _urdf_chassis_facts(urdf: str) -> ChassisFacts:
    wmr = add_wmr_plant(DiagramBuilder(), urdf=urdf)
    return _chassis_facts(wmr, robot_geometry(wmr))


def check_true_model(model) -> None:
    """Raise a ConfigError unless ``model``'s model error leaves its URDF's
    chassis a positive mass and a physically valid inertia (what
    :func:`apply_true_model` will give it), so a scenario is refused when it
    is loaded rather than failing in its first run; on either plant, which
    simulate the same true robot.

    Args:
        model: the true robot (a :class:`drake_wmr.robot.RobotModel`).
    """
    if (model.mass_scale, model.inertia_scale, model.com_offset) == (1.0, 1.0, 0.0):
        return
    true_chassis_inertia(_urdf_chassis_facts(model.urdf), model)


def true_chassis_inertia(facts: ChassisFacts, model) -> SpatialInertia:
    """The chassis' spatial inertia that carries ``model``'s model error.

    Its mass grows by (mass_scale − 1) m̄, its centre of mass moves so that
    the robot's lies ``com_offset`` ahead of the axle, and its inertia about
    its centre of mass grows by the (ΔI/2, ΔI/2, ΔI) that brings the rolling
    yaw inertia to inertia_scale × Ī.

    Args:
        facts: the robot as described (:class:`ChassisFacts`).
        model: the true robot (a :class:`drake_wmr.robot.RobotModel`).

    Raises:
        ConfigError: naming mass_scale when the chassis' mass would not be
            positive, and inertia_scale with com_offset when its inertia
            would not be physically valid.
    """
    M_BBo_B = facts.inertia
    m_base = M_BBo_B.get_mass()
    p_BoBcm = np.array(M_BBo_B.get_com())
    G_cm = M_BBo_B.Shift(p_BoBcm).CalcRotationalInertia().CopyToFullMatrix3()
    new_mass = m_base + (model.mass_scale - 1.0) * facts.m_bar
    require(
        new_mass > 0.0,
        "robot.mass_scale",
        model.mass_scale,
        f"leave the chassis a positive mass (it has {m_base:g} kg)",
    )
    new_total = facts.total + (new_mass - m_base)
    # The robot's centre of mass (the wheels sit on the axle) at com_offset ahead.
    new_com = p_BoBcm.copy()
    new_com[0] = model.com_offset * new_total / new_mass
    shift = new_mass * (new_com[0] ** 2 + new_com[1] ** 2) - m_base * (
        p_BoBcm[0] ** 2 + p_BoBcm[1] ** 2
    )
    delta = (model.inertia_scale - 1.0) * facts.I_bar - shift
    moments = np.diag(G_cm) + np.array([0.5 * delta, 0.5 * delta, delta])
    inertia = RotationalInertia(*moments, *G_cm[[0, 0, 1], [1, 2, 2]])
    if not (np.all(np.isfinite(moments)) and inertia.CouldBePhysicallyValid()):
        fail(
            "robot.inertia_scale",
            model.inertia_scale,
            "leave the chassis a physically valid inertia, with com_offset="
            f"{model.com_offset:g} m (its principal moments about its centre "
            "of mass would be "
            + ", ".join(f"{m:.3g}" for m in moments)
            + " kg m²; each must be >= 0)",
        )
    return SpatialInertia.MakeFromCentralInertia(new_mass, new_com, inertia)


__all__ = [
    "BASE_LINK",
    "ChassisFacts",
    "FRICTION_RANGE",
    "check_true_model",
    "check_urdf",
    "require_friction",
    "true_chassis_inertia",
    "CONTACT_APPROXIMATIONS",
    "CONTACT_MODELS",
    "ContactPlant",
    "DEFAULT_URDF",
    "WHEEL_JOINTS",
    "WHEEL_LINKS",
    "WmrGeometry",
    "WmrPlant",
    "add_wmr_plant",
    "apply_true_model",
    "configure_parser",
    "default_multibody_config",
    "nominal_model",
    "require_urdf",
    "resolve_model_path",
    "rest_height",
    "robot_geometry",
    "set_initial_state",
]
