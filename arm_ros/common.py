"""What every arm_suite node shares: parameter declaration, the robot model, joint-state parsing.

Thin ROS glue only; the math stays in the pure packages.
"""
import math
import textwrap
import time
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.parameter import Parameter as RosParameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from arm_kinematics.robot_files import DEFAULT_ROBOT, load_robot_source
from arm_ros.joint_state_cdr import JointStateReader, LazyJointState

# run_node and the --help helpers live in node_runner; every node imports them from here.
from arm_ros.node_runner import (  # noqa: F401
    RCLPY_OWN_PARAMETERS,
    check_declared,
    print_node_help,
    run_node,
    wants_help,
)


@dataclass(frozen=True)
class EmptyArray:
    """The default of an array parameter left unset: ROS declares an empty array only with its
    type. Shown as a user types it (`[]`), declared as its type."""
    type: RosParameter.Type

    def __repr__(self):
        return "[]"


@dataclass(frozen=True)
class Parameter:
    """One ROS parameter of a node: the single place its name, default, meaning, unit and range
    are written. The node declares it from here and `--help` prints it from here, so the two
    cannot drift. `choices` for a string parameter; `minimum`/`maximum` for numbers (each
    element of an array)."""
    name: str
    default: object
    description: str
    unit: str = ""
    minimum: float | None = None
    maximum: float | None = None
    choices: tuple = ()
    read_only: bool = False

    def __post_init__(self):
        if isinstance(self.default, RosParameter.Type):     # an empty array of that type
            object.__setattr__(self, "default", EmptyArray(self.default))

    def descriptor(self):
        """rcl_interfaces ParameterDescriptor. The unit and range are written into the
        description too, so `ros2 param describe` shows them even for types whose range ROS
        cannot express (strings, arrays)."""
        text = self.description
        if self.unit:
            text += f" [{self.unit}]"
        if self.choices:
            text += f" (one of: {', '.join(self.choices)})"
        descriptor = ParameterDescriptor(description=text, read_only=self.read_only)
        if self.minimum is not None or self.maximum is not None:
            lo = -math.inf if self.minimum is None else self.minimum
            hi = math.inf if self.maximum is None else self.maximum
            default = self.default
            if isinstance(default, bool) or not isinstance(default, (int, float)):
                descriptor.additional_constraints = f"each value in [{lo}, {hi}]"
            elif isinstance(default, int):
                descriptor.integer_range = [IntegerRange(from_value=int(max(lo, -2**63)),
                                                         to_value=int(min(hi, 2**63 - 1)), step=0)]
            else:
                descriptor.floating_point_range = [FloatingPointRange(from_value=float(lo),
                                                                      to_value=float(hi), step=0.0)]
        elif self.choices:
            descriptor.additional_constraints = "one of: " + ", ".join(self.choices)
        return descriptor

    def declare(self, node):
        """Declare on `node` (once; a second call returns the value) and return the value."""
        if node.has_parameter(self.name):
            return node.get_parameter(self.name).value
        default = self.default.type if isinstance(self.default, EmptyArray) else self.default
        value = node.declare_parameter(self.name, default, self.descriptor()).value
        if self.choices and value not in self.choices:
            raise ValueError(f"parameter {self.name!r} must be one of {', '.join(self.choices)}, "
                             f"got {value!r}")
        return value

    def help_text(self):
        """Two lines for --help: name, default, unit, range; then the description."""
        facts = [f"default {self.default!r}"]
        if self.unit:
            facts.append(f"unit {self.unit}")
        if self.minimum is not None or self.maximum is not None:
            lo = "-inf" if self.minimum is None else f"{self.minimum:g}"
            hi = "inf" if self.maximum is None else f"{self.maximum:g}"
            facts.append(f"range [{lo}, {hi}]")
        if self.choices:
            facts.append("one of " + ", ".join(self.choices))
        if self.read_only:
            facts.append("read-only")
        body = textwrap.fill(self.description, 96, initial_indent=" " * 6, subsequent_indent=" " * 6)
        return f"  {self.name} ({'; '.join(facts)})\n{body}"


def declare(node, name, default, description, unit="", minimum=None, maximum=None, choices=None,
            read_only=False):
    """Declare one parameter outside a table (kept for nodes that have none yet)."""
    return Parameter(name, default, description, unit, minimum, maximum, tuple(choices or ()),
                     read_only).declare(node)


def declare_parameters(node, table):
    """Declare every Parameter of `table` on `node`; their values by name."""
    return SimpleNamespace(**{p.name: p.declare(node) for p in table})


ROBOT_PARAMETERS = (
    Parameter("robot", DEFAULT_ROBOT, "Robot description file: YAML of docs/design.md, URDF, or xacro "
              "(.xacro, .urdf.xacro)", read_only=True),
    Parameter("robot_description", "", "URDF XML of the robot (xacro markup is expanded); overrides "
              "`robot` when set", read_only=True),
    Parameter("robot_description_topic", "", "Wait for the URDF on this topic (std_msgs/String, "
              "transient local, e.g. /robot_description) when robot_description is empty; '' = use "
              "`robot`", read_only=True),
    Parameter("robot_description_timeout", 60.0, "How long to wait on robot_description_topic "
              "before giving up", "s", minimum=0.0, read_only=True),
    Parameter("base_link", "", "Base link of the chain in a URDF", read_only=True),
    Parameter("tip_link", "", "Tip link of the chain in a URDF", read_only=True),
    Parameter("xacro_arguments", "", "Arguments of a xacro robot, 'name:=value name2:=value2'",
              read_only=True),
    Parameter("joint_limits", "", "MoveIt joint_limits.yaml with acceleration/jerk limits (a URDF has "
              "none); '' = defaults scaled by the velocity limits, with a warning", read_only=True),
    Parameter("strict", False, "Refuse doubtful robot data (zero link mass, inertia breaking the "
              "triangle inequality) instead of loading it with a warning", read_only=True),
)


FRAME_PREFIX = Parameter("frame_prefix", "", "Prefix of every frame id the node publishes (/tf, /tf_static, "
                         "the headers of its topics), as robot_state_publisher's frame_prefix: "
                         "'left/' keeps two arms apart on the one global /tf", read_only=True)


def declare_robot(node):
    """Declare the robot parameters, load the model once; node.robot_urdf = its URDF.

    The robot comes from `robot_description` (URDF XML), else from the /robot_description topic
    when `robot_description_topic` is set (waited for, transient local, as ros2_control does),
    else from the `robot` file (YAML, URDF or xacro). Each loader warning is logged once.
    """
    p = declare_parameters(node, ROBOT_PARAMETERS)
    urdf = p.robot_description
    if not urdf and p.robot_description_topic:
        urdf = wait_for_robot_description(node, p.robot_description_topic, p.robot_description_timeout)
    loaded = load_robot_source(p.robot, urdf, p.base_link, p.tip_link, p.xacro_arguments,
                               p.joint_limits, p.strict)
    for note in loaded.notes:
        node.get_logger().warn(note)
    node.robot_urdf = loaded.urdf
    return loaded.model


# /robot_description as robot_state_publisher publishes it.
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


def wait_for_robot_description(node, topic, timeout):
    """The first std_msgs/String on `topic` (transient local); ValueError after `timeout` s."""
    import rclpy
    received = []
    sub = node.create_subscription(String, topic, lambda msg: received.append(msg.data), LATCHED)
    start = last_note = time.monotonic()
    node.get_logger().info(f"waiting for the robot's URDF on {topic}")
    try:
        while not received:
            rclpy.spin_once(node, timeout_sec=0.1)
            now = time.monotonic()
            if now - start > timeout:
                raise ValueError(f"robot_description_topic: nothing received on {topic} within "
                                 f"{timeout:g} s (is robot_state_publisher or fk_publisher running?)")
            if now - last_note > 5.0:
                node.get_logger().info(f"still waiting for the robot's URDF on {topic}")
                last_note = now
    finally:
        node.destroy_subscription(sub)
    return received[0]


class JointStateError(ValueError):
    """A JointState that cannot be mapped onto the model; the message says why."""


def positions_from_joint_state(model, msg, field="position", require_all=True, ignore_unknown=False):
    """Values of `field` (position, velocity, effort) in the model's joint order.

    `msg`: a JointState, or a JointStateView of its bytes (arm_ros.joint_state_cdr).
    require_all: every model joint must be present; otherwise missing joints are NaN and the
    caller decides. ignore_unknown: names that are not model joints are skipped (a whole
    robot's /joint_states also carry the joints off the chain, e.g. a gripper's fingers, and a
    MoveIt robot state every joint of the robot); otherwise they raise. Repeated names, wrong
    lengths and non-finite values (of the model's joints) raise JointStateError naming the field.
    """
    values, names = getattr(msg, field), msg.name
    if len(values) != len(names):
        raise JointStateError(f"{field} has {len(values)} entries for {len(names)} names")
    layouts = _layouts(model)
    n = len(layouts.names)
    if (names == layouts.names_list or names == layouts.names
            or (ignore_unknown and len(names) > n and tuple(names[:n]) == layouts.names
                and layouts.index.keys().isdisjoint(names[n:]))):
        # the usual message: every joint once, in the model's order, maybe followed by the whole
        # robot's others (one copy, one sum to check)
        out = np.array(values[:n], dtype=float)
        if not math.isfinite(sum(out.tolist())):
            i = int(np.flatnonzero(~np.isfinite(out))[0])
            raise JointStateError(f"{field} of {names[i]!r} is not finite ({out[i]})")
        return out
    names = tuple(names)
    entry = layouts.get((names, ignore_unknown))
    if entry is None:
        entry = layouts.add(names, ignore_unknown)
    index, source = entry
    chosen = np.asarray(values, dtype=float)
    if source is not None:
        chosen = chosen[source]
    out = np.full(model.n, np.nan)
    if index.size:
        out[index] = chosen
    if not math.isfinite(sum(chosen.tolist())):
        bad = int(np.flatnonzero(~np.isfinite(chosen))[0])
        name = names[bad if source is None else source[bad]]
        raise JointStateError(f"{field} of {name!r} is not finite ({chosen[bad]})")
    if require_all and index.size != model.n:
        missing = [layouts.names[i] for i in np.flatnonzero(np.isnan(out))]
        raise JointStateError(f"missing joint(s) {', '.join(missing)} in {field}")
    return out


class _Layouts(dict):
    """Per model: {(names tuple of a message, ignore_unknown): (index array into the model's
    joints, index array of those names in the message or None for all)}, checked once per layout
    (unknown names raise unless ignored, repeated ones always), for messages not in the model's
    own order."""

    MAX = 64        # layouts kept per model (a stream has one or two; a bad publisher many)

    def __init__(self, model):
        super().__init__()
        self.model = model
        self.names = tuple(model.joint_names)
        self.names_list = list(self.names)
        self.index = {name: i for i, name in enumerate(self.names)}

    def add(self, names, ignore_unknown=False):
        seen, source = set(), []
        for k, name in enumerate(names):
            if name in seen:
                raise JointStateError(f"name: joint {name!r} appears twice")
            seen.add(name)
            if name in self.index:
                source.append(k)
            elif not ignore_unknown:
                raise JointStateError(f"unknown joint {name!r} (model joints: {', '.join(self.names)})")
        if len(self) >= self.MAX:
            self.clear()
        index = np.array([self.index[names[k]] for k in source], dtype=np.intp)
        entry = self[(names, ignore_unknown)] = (
            index, None if len(source) == len(names) else np.array(source, dtype=np.intp))
        return entry


_LAYOUTS = {}


def _layouts(model):
    entry = _LAYOUTS.get(id(model))
    if entry is None or entry.model is not model:
        entry = _LAYOUTS[id(model)] = _Layouts(model)
    return entry


# /joint_states and /joint_commands are reliable (docs/design.md: MoveIt and robot_state_publisher
# read it), keep-last 10 for a reader: a controller wants the newest states, not a backlog.
RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
# What the suite's publishers offer: reliable with a deeper history. A reliable keep-last writer
# can resend only what is still in its history: a sample a reader missed (it had not matched the
# writer yet, or it was not scheduled when the sample came) is lost once `depth` newer ones are
# written. Depth 10 lost a ~/controller_state sample 1 run in 8 in the demo; 1,000 samples are
# 1-2 s of a 1-2 ms real-time loop, more in lockstep. (Measured: 10 publishers of
# ControllerState, depth 100 vs 1,000: the same 72 MB resident, 22-24 µs per publish.)
RELIABLE_PUBLISHER = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)


def _read_state(model, reader, data):
    """(msg, q, q̇ or None) of serialized JointState `data`; msg a LazyJointState."""
    view = reader.read(data)          # a whole robot's joints off the chain are skipped
    q = positions_from_joint_state(model, view, "position", ignore_unknown=True)
    qd = (positions_from_joint_state(model, view, "velocity", ignore_unknown=True)
          if len(view.velocity) else None)
    return LazyJointState(data), q, qd


def subscribe_joint_states(node, model, on_state, min_period=0.0):
    """Subscribe /joint_states; on_state(msg, q, q̇ or None) for every usable message, in the
    model's joint order. An unusable one gets a throttled warning and is skipped: never guessed
    at, never fatal.

    The subscription takes the serialized message (raw): q and q̇ are read from its bytes, and
    msg (a LazyJointState) is deserialised only if on_state reads a field of it (rclpy's
    deserialisation into a Python message costs more than most callbacks' own work at 1 kHz:
    docs/bench.md). min_period (s, or a function returning it, read per message: a live
    parameter): at most one state per that much wall clock reaches on_state, and a state
    skipped costs the take alone."""
    period = min_period if callable(min_period) else (lambda: min_period)
    last, reader = [-math.inf], JointStateReader()

    def callback(data):
        now = time.monotonic()
        if now - last[0] < period():
            return
        try:
            state = _read_state(model, reader, data)
        except ValueError as e:       # JointStateError, or bytes that are no JointState
            node.get_logger().warn(f"ignored /joint_states: {e}", throttle_duration_sec=2.0)
            return
        last[0] = now
        on_state(*state)

    return node.create_subscription(JointState, "joint_states", callback, RELIABLE, raw=True)


class LatestJointState:
    """The newest /joint_states, kept as it came (serialized) and converted only when asked
    for: a node that needs the arm's state now and then (a seed, a start state) takes every
    state at 1 kHz for the price of the take alone. A newest state that does not fit the model
    gets the throttled warning subscribe_joint_states gives, and the last usable one answers."""

    def __init__(self, node, model, topic="joint_states"):
        self.node, self.model = node, model
        self.data, self.reader = None, JointStateReader()
        self.usable = (None, None)        # (the bytes last converted, their (msg, q, q̇))
        node.create_subscription(JointState, topic, self.on_message, RELIABLE, raw=True)

    def on_message(self, data):
        self.data = data

    def positions(self):
        """(msg, q, q̇ or None) of the newest usable state in the model's joint order (msg a
        LazyJointState); None before the first one."""
        data = self.data
        if data is None or data is self.usable[0]:
            return self.usable[1]
        try:
            state = _read_state(self.model, self.reader, data)
        except ValueError as e:
            self.node.get_logger().warn(f"ignored /joint_states: {e}", throttle_duration_sec=2.0)
            self.data = self.usable[0]
            return self.usable[1]
        self.usable = (data, state)
        return state
