"""The sim_driver's parameters: one table (PARAMETERS) with each description, unit and range."""
from dataclasses import dataclass

import numpy as np
from rclpy.parameter import Parameter as RosParameter

from arm_control.contact import ForceSensor, planes_from_parameters
from arm_control.held_joints import HeldJoints
from arm_control.simulation import COMMAND_INTERFACES, check_positions
from arm_kinematics.robot_tree import tree_from_urdf
from arm_ros.common import ROBOT_PARAMETERS, Parameter, declare_parameters, declare_robot

ParameterType = RosParameter.Type


START_MARGIN = 0.1      # of a joint's range: the default start pose keeps this far from a limit


def default_initial_positions(model):
    """Zero where zero is inside the limits with a margin (START_MARGIN of the range), else the
    middle of the range (a Panda's joint 6 at zero would sit 0.0175 rad from its lower limit)."""
    mid = 0.5 * (model.lower + model.upper)
    margin = START_MARGIN * (model.upper - model.lower)
    return np.where((model.lower + margin <= 0.0) & (model.upper - margin >= 0.0), 0.0, mid)


@dataclass
class DriverParameters:
    model: object
    publish_rate: float
    physics_rate: float
    command_interface: str
    time_mode: str
    lockstep_period: float
    command_timeout: float
    initial_positions: np.ndarray
    planes: tuple
    sensor: ForceSensor
    disturbance_torque: np.ndarray | None
    disturbance_wrench_B: np.ndarray | None
    held: HeldJoints | None         # the joints off the chain it publishes, None = none


def _array(name, description, read_only=True):
    """An optional double array (unset = empty), its range given in the description."""
    return Parameter(name, ParameterType.DOUBLE_ARRAY, description, read_only=read_only)


PARAMETERS = ROBOT_PARAMETERS + (
    Parameter("publish_rate", 100.0, "Rate of /joint_states (realtime mode); the physics steps due "
              "run in one batch per period", "Hz", 1.0, 2000.0, read_only=True),
    Parameter("physics_rate", 1000.0, "Rate of the fixed simulation step", "Hz", 1.0, 20000.0,
              read_only=True),
    Parameter("command_interface", "position", "Field of /joint_commands that drives the joints",
              choices=COMMAND_INTERFACES, read_only=True),
    Parameter("time_mode", "realtime", "realtime: steps follow the wall clock; lockstep: one "
              "lockstep_period per /joint_commands message, /clock published",
              choices=("realtime", "lockstep"), read_only=True),
    Parameter("lockstep_period", 0.0, "Simulated time per command in lockstep; 0 = 1/publish_rate",
              "s", 0.0, 10.0, read_only=True),
    Parameter("command_timeout", 0.0, "Hold (position/velocity) or brake (effort) when no command "
              "arrives for this long (wall clock); 0 = never; may change at run time", "s", 0.0, 3600.0),
    Parameter("initial_positions", [float("nan")], "Initial joint positions in the model's joint "
              "order; [nan] = zero where it is 10 % of the range inside the limits, else mid-range",
              "rad | m", read_only=True),
    _array("contact_plane_points", "Contact planes: a point on each surface in {B}, x y z per plane "
           "[m] (finite)"),
    _array("contact_plane_normals", "Contact planes: unit normal of each surface in {B}, pointing out "
           "of the material, x y z per plane (non-zero; normalised)"),
    _array("contact_stiffness", "Contact planes: environment stiffness k_e per plane [N/m] (> 0); "
           "empty = no contact"),
    _array("contact_damping", "Contact planes: damping per plane [N·s/m] (>= 0; empty = 0)"),
    _array("contact_friction", "Contact planes: Coulomb friction coefficient per plane (>= 0; "
           "empty = 0)"),
    Parameter("ft_force_noise", 0.0, "Standard deviation of the Gaussian noise on each force "
              "component of /ft_sensor/wrench", "N", 0.0, 1000.0, read_only=True),
    Parameter("ft_torque_noise", 0.0, "Standard deviation of the Gaussian noise on each torque "
              "component of /ft_sensor/wrench", "N·m", 0.0, 1000.0, read_only=True),
    Parameter("ft_noise_seed", 0, "Seed of the force sensor's noise generator", "", 0, 2**31 - 1,
              read_only=True),
    Parameter("publish_off_chain_joints", True, "Publish the URDF's movable joints off the base-tip "
              "chain (a gripper's fingers) in joint_states after the chain's, held at rest (0, or "
              "mid-range where 0 is within 10 % of a limit) and moved by ~/gripper_command",
              read_only=True),
    _array("disturbance_torque", "Effort interface: constant disturbance added to each joint's motor "
           "torque, in the model's joint order [N·m | N]; empty = none; may change at run time",
           read_only=False),
    _array("disturbance_wrench", "Effort interface: constant wrench the environment applies to the "
           "tool, fx fy fz nx ny nz in {B} about the tool origin [N, N·m]; empty = none; may change "
           "at run time", read_only=False),
)


def declare_driver_parameters(node):
    model = declare_robot(node)
    p = declare_parameters(node, PARAMETERS)
    q0 = checked_initial_positions(model, p.initial_positions)

    def values(name):
        value = getattr(p, name)
        return [] if value is None else list(value)
    planes = planes_from_parameters(*(values(f"contact_{k}") for k in
                                      ("plane_points", "plane_normals", "stiffness", "damping", "friction")))
    sensor = ForceSensor(p.ft_force_noise, p.ft_torque_noise, p.ft_noise_seed)
    return DriverParameters(model, p.publish_rate, p.physics_rate, p.command_interface, p.time_mode,
                            p.lockstep_period or 1.0 / p.publish_rate, p.command_timeout, q0, planes, sensor,
                            checked_disturbance("disturbance_torque", values("disturbance_torque"), model.n),
                            checked_disturbance("disturbance_wrench", values("disturbance_wrench"), 6),
                            held_joints(node.robot_urdf, model) if p.publish_off_chain_joints else None)


def held_joints(urdf, model):
    """The off-chain joints of the URDF the model came from; None when it has none."""
    held = HeldJoints(tree_from_urdf(urdf), model.joint_names)
    return held if len(held) else None


def checked_disturbance(name, values, size):
    """None for an empty list, else `size` finite values (ValueError naming the parameter)."""
    values = [] if values is None else list(values)
    if not values:
        return None
    if len(values) != size or not np.isfinite(values).all():
        raise ValueError(f"parameter {name!r} needs {size} finite values, got {values}")
    return np.array(values, dtype=float)


def checked_initial_positions(model, values):
    """[nan] = the default start pose; else one finite value per joint inside its limits
    (ValueError naming the parameter and the joint: the driver cannot start)."""
    values = np.array(values, dtype=float)
    if values.size == 1 and np.isnan(values[0]):
        return default_initial_positions(model)
    if values.size != model.n:
        raise ValueError(f"parameter 'initial_positions' needs {model.n} values (one per joint: "
                         f"{', '.join(model.joint_names)}) or [nan], got {values.size}")
    check_positions(model, values, "parameter 'initial_positions'")
    return values
