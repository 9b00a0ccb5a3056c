"""The paper's robot: the true robot, the plant that simulates it, the Robot interface.

Three things are kept apart, as they are on a real robot:

- the **true robot** (:class:`RobotModel`): the URDF and the model error
  applied to it (mass and inertia scale, centre-of-mass offset, viscous drag);
- the **plant** that simulates it: :class:`ContactPlant` (a MultibodyPlant with
  wheel-ground contact, Drake's own ``MultibodyPlantConfig`` for its settings;
  see :mod:`drake_wmr.wmr_plant`) or :class:`IdealPlant` (the paper's reduced
  model, eq. 8-9, with the same true parameters);
- the **nominal model** the controllers are told (:class:`NominalModel`,
  M̄0 and B̄ read off the unmodified URDF by :func:`read_nominal_model`).

:func:`add_robot` adds either plant to a user's ``DiagramBuilder`` and returns
a :class:`Robot`: the same ports (wheel torque in; q, V, wheel slip, chassis
height and tilt out) and the same nominal model, whichever plant it is.
"""

import dataclasses
import functools
from dataclasses import dataclass, field
from typing import ClassVar, NamedTuple

import numpy as np
from pydrake.geometry import SceneGraph
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import MatrixGain

from drake_wmr.systems.disturbances import (
    ChassisDisturbance,
    Disturbance,
    DisturbanceSource,
    NoDisturbance,
)
from drake_wmr.systems.ideal_plant import (
    IdealPlantParameters,
    IdealWmrPlant,
    ModelMismatch,
    PayloadChange,
)
from drake_wmr.systems.registry import Registry
from drake_wmr.systems.robot_state import RobotStateReader
from drake_wmr.systems.validation import (
    ConfigError,
    fail,
    require,
    require_choice,
)
from drake_wmr.wmr_plant import (
    BASE_LINK,
    DEFAULT_URDF,
    WHEEL_JOINTS,
    ContactPlant,
    WmrGeometry,
    WmrPlant,
    add_wmr_plant,
    apply_true_model,
    check_urdf,
    nominal_model,
    rest_height,
    robot_geometry,
    set_initial_state,
)


@dataclass
class RobotModel(ModelMismatch):
    """The true robot: its URDF and the model error applied to it (either plant).

    The model error (:class:`~drake_wmr.systems.ideal_plant.ModelMismatch`'s
    fields: ``mass_scale``, ``inertia_scale``, ``com_offset``,
    ``viscous_friction``, ``motor_gain``) is the same on both plants. On the
    contact plant the change of mass and inertia is carried by the chassis
    (a payload, as on a real robot), see :func:`apply_true_model`.
    """

    # URDF of the simulated robot: a package://drake_wmr/... URL or a file path.
    urdf: str = DEFAULT_URDF

    def validate(self):
        check_urdf("urdf", self.urdf)
        super().validate()
        for name, (low, high) in MODEL_ERROR_RANGES.items():
            value = getattr(self, name)
            values = value if isinstance(value, list) else [value]
            for index, item in enumerate(values):
                if not low <= item <= high:
                    fail(
                        name,
                        value,
                        f"lie in [{low:g}, {high:g}] ({MODEL_ERROR_WHY[name]})",
                        where=f"entry {index}" if isinstance(value, list) else "",
                    )


#: The model error a real robot of this class can have, [low, high] per field:
#: beyond it no state at t = 0 stays finite for long (a 1e-300 inertia turns a
#: torque into an infinite acceleration), and no real robot is there.
MODEL_ERROR_RANGES = {
    "mass_scale": (0.1, 10.0),
    "inertia_scale": (0.1, 10.0),
    "viscous_friction": (0.0, 1000.0),
    "motor_gain": (0.0, 10.0),
}
MODEL_ERROR_WHY = {
    "mass_scale": "a payload or a model error of a real robot: a tenth to ten "
    "times the nominal m̄",
    "inertia_scale": "a tenth to ten times the nominal Ī",
    "viscous_friction": "drag of a real robot, b_v in N s/m and b_w in N m s/rad",
    "motor_gain": "a motor or gearbox off its nominal value, at most ten times",
}


@dataclass
class NominalModelConfig:
    """What the controllers are told: the nominal model read off a URDF."""

    # URDF the nominal M̄0, B̄ are read from (default: the shipped robot, unmodified).
    urdf: str = DEFAULT_URDF

    def __post_init__(self):
        self.validate()

    def validate(self):
        check_urdf("urdf", self.urdf)


@dataclass
class IdealPlant:
    """The paper's reduced model, eq. (8)-(9): rolling enforced, any torque available.

    Its parameters are the true robot's (:class:`RobotModel`), read off the
    same URDF; its one setting of its own is a payload loaded during the run
    (:class:`~drake_wmr.systems.ideal_plant.PayloadChange`, default none),
    which the contact plant does not have (its chassis' mass is fixed when
    the plant is built).
    """

    name: ClassVar[str] = "ideal"
    # A payload loaded during the run: m̄ grows by mass_fraction x m̄ over
    # duration seconds from start_time (default: none).
    payload: PayloadChange = field(default_factory=PayloadChange)

    def validate(self):
        self.payload.validate()

    def change_times(self) -> list[float]:
        """When the payload starts to be added [s] (none without one)."""
        return self.payload.change_times()


#: The plants a scenario may choose (YAML tags ``!ContactPlant``, ``!IdealPlant``;
#: the contact plant is the default), and those of modules ``drake_wmr.plant_*``.
PLANTS = Registry("plant", "drake_wmr", prefix="plant_")
PLANTS.register(ContactPlant)
PLANTS.register(IdealPlant)
PLANT_TYPES = PLANTS.types()
Plant = PLANTS.union()
#: Plant names, as used in file paths and on the command line.
PLANT_NAMES = tuple(cls.name for cls in PLANT_TYPES)


def plant_from_name(name: str) -> Plant:
    """The plant type called ``name`` ("contact" or "ideal") with its defaults.

    Args:
        name: a plant name of :data:`PLANT_NAMES`.
    """
    require_choice("plant", name, PLANT_NAMES)
    return {cls.name: cls for cls in PLANT_TYPES}[name]()


# ---------------------------------------------------------------------------
# The nominal model and the true model
# ---------------------------------------------------------------------------


class NominalModel(NamedTuple):
    """What the controllers know of the robot (eq. 8-10).

    ``M0`` nominal inertia M̄0 (2x2) [kg, kg m²], ``B`` the input matrix B̄
    (2x2, τ̄ = B̄ τ), ``geometry`` the :class:`WmrGeometry` it was read from.
    """

    M0: np.ndarray
    B: np.ndarray
    geometry: WmrGeometry


def read_nominal_model(urdf: str = DEFAULT_URDF) -> NominalModel:
    """M̄0, B̄ and the geometry of the robot in ``urdf``, read off a plant of it.

    The URDF is parsed into a plant of its own (nothing is simulated), so the
    model is the robot as described, whatever a scenario does to the robot
    it simulates. Parsed once per URDF; each call returns fresh arrays.

    Args:
        urdf: a ``package://drake_wmr/...`` URL or a file path.
    """
    check_urdf("urdf", urdf)
    try:
        M0, B, geometry = _read_nominal(urdf)
    except ConfigError:
        raise
    except (RuntimeError, ValueError) as error:
        # Drake's own words, on one line: a joint or geometry the robot needs.
        detail = " ".join(str(error).split())
        fail("urdf", urdf, f"describe the two-wheeled robot ({detail})")
    return NominalModel(np.array(M0), np.array(B), geometry)


@functools.lru_cache(maxsize=8)
def _read_nominal(urdf: str):
    wmr = add_wmr_plant(DiagramBuilder(), urdf=urdf)
    M0, B = nominal_model(wmr)
    return tuple(map(tuple, M0)), tuple(map(tuple, B)), robot_geometry(wmr)


# ---------------------------------------------------------------------------
# The Robot interface
# ---------------------------------------------------------------------------


class Robot:
    """A robot added to a builder by :func:`add_robot`: the same ports on either plant.

    A handle on the robot's ports in the user's builder (as Drake's
    ``AddMultibodyPlant`` returns the plant and scene graph it adds), not a
    sub-diagram: the contact robot's MultibodyPlant and SceneGraph stay at the
    top of the diagram, where several robots can share them and visualizers
    attach. The same attributes on both plants and in both loops: the fused
    loop's robot (``add_fused_loop(...).robot``) has as ``q``, ``V``, ... the
    fused loop's signal ports. :meth:`eval` reads one in a root context.

    Attributes:
        name: the robot's name (its systems are named after it).
        plant_name: "contact" or "ideal".
        wheel_torque: input port, [τ_R, τ_L] [N m] (None for the ideal robot
            of a fused loop, which steps the plant inside its callback).
        q, V, wheel_slip: output ports ([x, y, θ]; [v, w]; slip per wheel).
        chassis_height, chassis_tilt: output ports (axle height [m], tilt
            from vertical [rad]).
        nominal: the :class:`NominalModel` the controllers use (M0, B).
        geometry: the true robot's :class:`WmrGeometry` (r, R, mass, inertia).
        model: the true robot (:class:`RobotModel`).
    """

    plant_name: ClassVar[str] = ""
    #: Whether the plant can slip (the ideal plant's rolling is enforced).
    measures_slip: ClassVar[bool] = False

    def __init__(self, name, ports, nominal: NominalModel, geometry, model):
        """Made by :func:`add_robot`, which adds the systems and wires the ports.

        Args:
            name: the robot's name (its systems are named after it).
            ports: the six ports (wheel_torque, q, V, wheel_slip,
                chassis_height, chassis_tilt), in that order, as described
                in the class docstring.
            nominal: the :class:`NominalModel` the controllers are told.
            geometry: the robot's :class:`WmrGeometry`, read off its URDF
                (before the model error of ``model``).
            model: the true robot (:class:`RobotModel`).
        """
        self.name = name
        (
            self.wheel_torque,
            self.q,
            self.V,
            self.wheel_slip,
            self.chassis_height,
            self.chassis_tilt,
        ) = ports
        self.nominal = nominal
        self.geometry = geometry
        self.model = model

    @property
    def M0(self) -> np.ndarray:
        """Nominal inertia M̄0 (2x2) the controllers use."""
        return self.nominal.M0

    @property
    def B(self) -> np.ndarray:
        """Nominal input matrix B̄ (2x2), τ̄ = B̄ τ."""
        return self.nominal.B

    def output_ports(self) -> dict:
        """The robot's output ports by signal name."""
        return {
            "q": self.q,
            "V": self.V,
            "wheel_slip": self.wheel_slip,
            "chassis_height": self.chassis_height,
            "chassis_tilt": self.chassis_tilt,
        }

    def set_initial_state(self, root_context, q0, V0) -> None:
        """Start the robot at ``q0`` = [x, y, θ] with ``V0`` = [v, w].

        Args:
            root_context: the context of the diagram that holds the robot.
            q0: pose [x, y, θ] [m, m, rad].
            V0: velocity [v, w] [m/s, rad/s].
        """
        raise NotImplementedError

    def eval(self, signal: str, root_context) -> np.ndarray:
        """The value of one of the robot's outputs in a context of the whole
        diagram, the same call on either plant and in either loop.

        Args:
            signal: ``"q"``, ``"V"``, ``"wheel_slip"``, ``"chassis_height"``
                or ``"chassis_tilt"``.
            root_context: the context of the diagram that holds the robot.
        """
        ports = self.output_ports()
        if signal not in ports:
            fail("signal", signal, f"be one of {', '.join(ports)}")
        port = ports[signal]
        if port is None:
            fail("signal", signal, "be an output this robot has (added without)")
        return port.Eval(port.get_system().GetMyContextFromRoot(root_context))

    def traction_limit(self) -> float | None:
        """Wheel-floor traction per wheel, μ m g r / 2 [N m]; None without contact."""
        return None

    def torque_clip(self) -> float | None:
        """The motors' hardware clip per wheel [N m], or None (no clip)."""
        return None


class ContactRobot(Robot):
    """The URDF robot on a contact MultibodyPlant (see :class:`Robot`).

    More attributes: ``plant``, ``scene_graph``, ``model_instance``,
    ``reader`` (its :class:`RobotStateReader`) and ``base_body``.
    """

    plant_name = "contact"
    measures_slip = True

    def __init__(
        self, name, ports, nominal, geometry, model, wmr, reader, friction, config
    ):
        """Made by :func:`add_robot`, which adds the systems and wires the ports.

        Args:
            name: the robot's name (its systems are named after it).
            ports: the six ports (wheel_torque, q, V, wheel_slip,
                chassis_height, chassis_tilt), in that order, as described
                in the class docstring.
            nominal: the :class:`NominalModel` the controllers are told.
            geometry: the robot's :class:`WmrGeometry`, read off its URDF
                (before the model error of ``model``).
            model: the true robot (:class:`RobotModel`).
            wmr: the :class:`WmrPlant` (plant, scene graph, model instance)
                holding the robot; the plant finalized.
            reader: the robot's :class:`RobotStateReader` (the output ports
                are its ports; :meth:`set_initial_state` sets its heading),
                or None when the plant was added without its readout.
            friction: the wheel-floor Coulomb friction coefficient μ [-],
                for :meth:`traction_limit`.
            config: the :class:`ContactPlant` settings the robot was added
                with (for its rest height, :func:`rest_height`).
        """
        super().__init__(name, ports, nominal, geometry, model)
        self.config = config
        self.plant, self.scene_graph, self.model_instance = wmr
        self.reader = reader
        self.base_body = self.plant.GetBodyByName(BASE_LINK, self.model_instance)
        self.friction = friction
        self.effort_limit = min(
            self.plant.get_joint_actuator(i).effort_limit()
            for i in self.plant.GetJointActuatorIndices(self.model_instance)
        )

    def set_initial_state(self, root_context, q0, V0) -> None:
        """Apply the true model, place the robot at its rest height
        (:func:`~drake_wmr.wmr_plant.rest_height`), pick the heading branch.

        Args:
            root_context: the context of the diagram that holds the robot.
            q0: pose [x, y, θ] [m, m, rad].
            V0: velocity [v, w] [m/s, rad/s].
        """
        plant_context = self.plant.GetMyMutableContextFromRoot(root_context)
        wmr = WmrPlant(self.plant, self.scene_graph, self.model_instance)
        apply_true_model(wmr, plant_context, self.model, self.geometry)
        height = rest_height(self.config, self.model.urdf, self.model)
        set_initial_state(wmr, plant_context, q0, V0, self.geometry, height)
        if self.reader is not None:
            reader_context = self.reader.GetMyMutableContextFromRoot(root_context)
            self.reader.set_heading(reader_context, float(q0[2]))

    def torque_clip(self) -> float | None:
        """The plant's actuator effort limit per wheel [N m] (Drake clips there)."""
        return self.effort_limit

    def traction_limit(self) -> float | None:
        """μ m g r / 2 per wheel with the weight on the two wheels, the plant's g."""
        g = -float(self.plant.gravity_field().gravity_vector()[2])
        mass = self.geometry.mass + (self.model.mass_scale - 1.0) * float(
            self.nominal.M0[0, 0]
        )
        return self.friction * mass * g / 2.0 * self.geometry.wheel_radius


class IdealRobot(Robot):
    """The paper's reduced model (see :class:`Robot`); ``ideal_plant`` is the system."""

    plant_name = "ideal"

    def __init__(
        self, name, ports, nominal, geometry, model, ideal_plant, disturbance=None
    ):
        """Made by :func:`add_robot`, which adds the systems and wires the ports.

        Args:
            name: the robot's name (its systems are named after it).
            ports: the six ports (wheel_torque, q, V, wheel_slip,
                chassis_height, chassis_tilt), in that order, as described
                in the class docstring.
            nominal: the :class:`NominalModel` the controllers are told.
            geometry: the robot's :class:`WmrGeometry`, read off its URDF
                (before the model error of ``model``).
            model: the true robot (:class:`RobotModel`).
            ideal_plant: the robot's :class:`IdealWmrPlant` in the builder.
            disturbance: the ``tau_d`` output port of its disturbance
                source, or None (no disturbance).
        """
        super().__init__(name, ports, nominal, geometry, model)
        self.ideal_plant = ideal_plant
        #: The disturbance τ̄_d's output port (None without a disturbance).
        self.disturbance = disturbance

    def set_initial_state(self, root_context, q0, V0) -> None:
        """Set the plant's continuous state [q0, V0].

        Args:
            root_context: the context of the diagram that holds the robot.
            q0: pose [x, y, θ] [m, m, rad].
            V0: velocity [v, w] [m/s, rad/s].
        """
        context = self.ideal_plant.GetMyMutableContextFromRoot(root_context)
        self.ideal_plant.set_initial_state(context, q0, V0)


def add_robot(
    builder: DiagramBuilder,
    plant: Plant | None = None,
    model: RobotModel | None = None,
    *,
    name: str = "wmr",
    nominal: NominalModel | None = None,
    disturbance: Disturbance | None = None,
    multibody_plant: MultibodyPlant | None = None,
    scene_graph: SceneGraph | None = None,
    readout: bool = True,
) -> Robot:
    """Add the true robot on the chosen plant to ``builder``; return its :class:`Robot`.

    Systems are named after ``name``: on the contact plant ``<name>_plant``,
    ``<name>_scene_graph``, ``<name>_state`` (the state reader) and
    ``<name>_disturbance``; the ideal plant is ``<name>`` (with
    ``<name>_disturbance``). So several robots, of either plant, coexist.

    Args:
        builder: the user's builder.
        plant: :class:`ContactPlant` (default) or :class:`IdealPlant`.
        model: the true robot (default: the shipped URDF, no model error).
        name: the robot's name.
        nominal: the model the controllers are told (default: read off the
            shipped, unmodified URDF).
        disturbance: an external τ̄_d(t) acting on the chassis (default none).
        multibody_plant: with a contact plant, an existing MultibodyPlant.
            Not finalized: the robot (and a floor) is added to it and it is
            finalized here. Finalized: the robot is its model instance named
            ``name``, already added by :func:`add_wmr_plant` (with
            ``finalize=False``, and ``add_floor=False`` after the first), which
            is how several robots share one plant; give the same ``plant``
            config to both calls.
        scene_graph: the scene graph of ``multibody_plant``.
        readout: False to add only the contact plant, without the state
            reader and the disturbance (the fused loop of
            :mod:`drake_wmr.fast_loop` reads the state and applies the
            disturbance itself): the robot's q, V, ... ports are then None.
            The ideal plant always has its readout.
    """
    plant = ContactPlant() if plant is None else plant
    model = RobotModel() if model is None else model
    disturbance = NoDisturbance() if disturbance is None else disturbance
    nominal = read_nominal_model() if nominal is None else nominal
    plant.validate()
    model.validate()
    if isinstance(plant, IdealPlant):
        if multibody_plant is not None:
            fail("multibody_plant", multibody_plant, "be None for the ideal plant")
        return _add_ideal_robot(builder, model, name, nominal, disturbance, plant)
    return _add_contact_robot(
        builder,
        plant,
        model,
        name,
        nominal,
        disturbance,
        multibody_plant,
        scene_graph,
        readout,
    )


def _add_contact_robot(
    builder,
    plant,
    model,
    name,
    nominal,
    disturbance,
    multibody_plant,
    scene_graph,
    readout=True,
):
    shared = multibody_plant is not None
    if shared and multibody_plant.is_finalized():
        # A finalized plant takes no more models, and the state reader needs
        # a finalized plant: robots sharing a plant are added before this.
        require(
            multibody_plant.HasModelInstanceNamed(name),
            "name",
            name,
            "name a robot already in the finalized multibody_plant (add each "
            "with add_wmr_plant(..., finalize=False), then finalize)",
        )
        if scene_graph is None:
            fail("scene_graph", scene_graph, "be given with multibody_plant")
        wmr = WmrPlant(
            multibody_plant, scene_graph, multibody_plant.GetModelInstanceByName(name)
        )
    else:
        wmr = add_wmr_plant(
            builder,
            plant,
            urdf=model.urdf,
            plant=multibody_plant,
            scene_graph=scene_graph,
            model_name=name,
        )
    geometry = robot_geometry(wmr)
    mb = wmr.plant
    actuation = _motor_gain(
        builder, name, model, mb.get_actuation_input_port(wmr.model_instance)
    )
    if not readout:
        ports = (actuation, *(None,) * 5)
        return ContactRobot(
            name, ports, nominal, geometry, model, wmr, None, plant.friction, plant
        )
    reader = builder.AddNamedSystem(
        f"{name}_state",
        RobotStateReader(
            mb,
            mb.GetBodyByName(BASE_LINK, wmr.model_instance),
            [mb.GetJointByName(j, wmr.model_instance) for j in WHEEL_JOINTS],
            geometry.wheel_radius,
            geometry.half_axle,
            mb.time_step() or 1e-3,
        ),
    )
    builder.Connect(mb.get_state_output_port(), reader.get_plant_state_input_port())
    ports = (
        actuation,
        reader.get_q_output_port(),
        reader.get_V_output_port(),
        reader.get_wheel_slip_output_port(),
        reader.get_chassis_height_output_port(),
        reader.get_chassis_tilt_output_port(),
    )
    robot = ContactRobot(
        name, ports, nominal, geometry, model, wmr, reader, plant.friction, plant
    )
    drag = [float(b) for b in model.viscous_friction]
    if not isinstance(disturbance, NoDisturbance) or any(drag):
        if shared:
            fail(
                "disturbance",
                disturbance,
                "be NoDisturbance, with no viscous drag, for a robot added to "
                "a shared plant (its generalized-force input is the plant's)",
            )
        applier = builder.AddNamedSystem(
            f"{name}_disturbance",
            ChassisDisturbance(mb, robot.base_body, disturbance, drag),
        )
        builder.Connect(robot.q, applier.get_q_input_port())
        builder.Connect(robot.V, applier.get_V_input_port())
        builder.Connect(
            applier.get_generalized_force_output_port(),
            mb.get_applied_generalized_force_input_port(),
        )
    return robot


def _motor_gain(builder, name, model: RobotModel, actuation):
    """The input the wheel torque commands go to: the plant's actuation, or a
    ``<name>_motor_gain`` (diag(motor_gain)) in front of it when not 1."""
    gains = [float(g) for g in model.motor_gain]
    if gains == [1.0, 1.0]:
        return actuation
    gain = builder.AddNamedSystem(f"{name}_motor_gain", MatrixGain(np.diag(gains)))
    builder.Connect(gain.get_output_port(), actuation)
    return gain.get_input_port()


def ideal_plant_parameters(
    model: RobotModel, plant: IdealPlant | None = None
) -> IdealPlantParameters:
    """The ideal plant's true parameters: ``model``'s URDF robot with its error.

    Args:
        model: the true robot.
        plant: the ideal plant's settings (its payload); None: no payload.
    """
    geometry = _read_nominal(model.urdf)[2]
    return IdealPlantParameters(
        mass=geometry.mass,
        yaw_inertia=geometry.yaw_inertia,
        half_axle=geometry.half_axle,
        wheel_radius=geometry.wheel_radius,
        wheel_spin_inertia=geometry.wheel_spin_inertia,
        payload=dataclasses.replace(plant.payload) if plant else PayloadChange(),
        **dataclasses.asdict(model.mismatch()),
    )


def ideal_robot_description(
    model: RobotModel, nominal: NominalModel, name: str = "wmr"
) -> "IdealRobot":
    """An :class:`IdealRobot` with no system (its ports None until the fused
    loop sets its outputs to its signals): the ideal robot the fused loop
    steps inside its own callback.

    Args:
        model: the true robot.
        nominal: the model the controllers are told.
        name: the robot's name.
    """
    geometry = _read_nominal(model.urdf)[2]
    return IdealRobot(name, (None,) * 6, nominal, geometry, model, None)


def _add_ideal_robot(builder, model, name, nominal, disturbance, plant_config):
    geometry = _read_nominal(model.urdf)[2]
    parameters = ideal_plant_parameters(model, plant_config)
    plant = builder.AddNamedSystem(name, IdealWmrPlant(parameters))
    ports = (
        plant.get_wheel_torque_input_port(),
        plant.get_q_output_port(),
        plant.get_V_output_port(),
        plant.get_wheel_slip_output_port(),
        plant.get_chassis_height_output_port(),
        plant.get_chassis_tilt_output_port(),
    )
    tau_d = None
    if not isinstance(disturbance, NoDisturbance):
        source = builder.AddNamedSystem(
            f"{name}_disturbance", DisturbanceSource(disturbance)
        )
        tau_d = source.get_tau_d_output_port()
        builder.Connect(tau_d, plant.get_disturbance_input_port())
    return IdealRobot(name, ports, nominal, geometry, model, plant, tau_d)


__all__ = [
    "ContactPlant",
    "ContactRobot",
    "IdealPlant",
    "IdealRobot",
    "NominalModel",
    "NominalModelConfig",
    "PLANT_NAMES",
    "PLANT_TYPES",
    "Plant",
    "Robot",
    "RobotModel",
    "MODEL_ERROR_RANGES",
    "add_robot",
    "ideal_plant_parameters",
    "ideal_robot_description",
    "plant_from_name",
    "read_nominal_model",
]
