"""One conversation with the suite of one namespace: the client's node, its deadline, the robot.

Every name here is relative (``compute_ik``, ``joint_states``, ``arm_controller/set_mode``), as the
nodes' own are: the client's node lives in ``--namespace``, so with none it reaches ``/compute_ik``
and with ``--namespace left`` it reaches ``/left/compute_ik``. The robot the suite drives comes
from its ``robot_description`` (std_msgs/String, transient local, published by fk_publisher) unless
``--robot FILE`` names it; a URDF's chain is ``--base-link`` → ``--tip-link``.
"""
import os
import time
from contextlib import contextmanager

from arm_control.cli.common import UNAVAILABLE, USAGE, CliError

# /robot_description's QoS (robot_state_publisher's): a late reader still gets the one message.
DESCRIPTION_TOPIC = "robot_description"


def qualified(name, namespace):
    """The absolute name a relative `name` resolves to from `namespace` ("/" or "/left")."""
    return namespace.rstrip("/") + "/" + name


def normalize_namespace(text):
    """'/' for '' or '/', '/left' for 'left', '/left/' or '/left'; CliError (exit 2) if invalid."""
    from rclpy.validate_namespace import validate_namespace
    namespace = "/" + (text or "").strip("/")
    try:
        validate_namespace(namespace)
    except Exception as e:   # InvalidNamespaceException: its message points at the character
        raise CliError(f"--namespace: {text!r} is not a valid ROS namespace ({str(e).splitlines()[0]})",
                       USAGE) from None
    return namespace


def where():
    domain = os.environ.get("ROS_DOMAIN_ID", "0 (unset)")
    scope = os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "SUBNET (unset)")
    return f"ROS_DOMAIN_ID={domain} (ROS_AUTOMATIC_DISCOVERY_RANGE={scope})"


class Session:
    """The CLI's node in `namespace` and what it learns; every wait ends at `deadline`."""

    def __init__(self, node, executor, namespace, timeout, args=None):
        self.node, self.executor, self.namespace, self.timeout = node, executor, namespace, timeout
        self.deadline = time.monotonic() + timeout
        self.args = args
        self._model = None

    def name(self, relative):
        return qualified(relative, self.namespace)

    def spin_until(self, done, message, deadline=None):
        """Spin until done() or the deadline (then CliError exit 3 with message() or `message`)."""
        while not done():
            if time.monotonic() >= (self.deadline if deadline is None else deadline):
                raise CliError(message() if callable(message) else message, UNAVAILABLE)
            self.executor.spin_once(timeout_sec=0.05)

    # ---- what is missing, and where it is instead ----------------------------------------
    def unavailable(self, relative, executable, kind="service"):
        """The "nobody answered" message, with the namespaces where the name does exist."""
        name = self.name(relative)
        text = (f"no {name} {kind} answered within {self.timeout:g} s on {where()}"
                f"{self.in_namespace()}. Start the suite with `arm_bringup` (or `{executable}` alone; "
                f"`ros2 run arm_suite {executable}` on a full ROS install) with the same ROS_DOMAIN_ID"
                f"{' and namespace' if self.namespace != '/' else ''}, or raise --timeout. See "
                "docs/cli.md, troubleshooting.")
        return text + self.elsewhere(relative, kind)

    def in_namespace(self):
        return f" in namespace {self.namespace}" if self.namespace != "/" else ""

    def elsewhere(self, relative, kind):
        """' It exists elsewhere: /right/compute_ik (--namespace /right).' when another namespace has it."""
        if kind == "service":
            names = [n for n, _ in self.node.get_service_names_and_types()]
        elif kind == "action":
            suffix = "/_action/send_goal"
            names = [n[:-len(suffix)] for n, _ in self.node.get_service_names_and_types()
                     if n.endswith(suffix)]
        else:
            names = [n for n, _ in self.node.get_topic_names_and_types()]
        found = sorted(n for n in names if n.endswith("/" + relative) and n != self.name(relative))
        if not found:
            return ""
        hints = ", ".join(f"{n} (--namespace {n[:-len(relative) - 1] or '/'})" for n in found[:4])
        return f" It exists elsewhere: {hints}."

    # ---- calls ------------------------------------------------------------------------------
    def call(self, srv_type, relative, request, executable, resend_after=3.0, settle=0.0):
        """Send `request` to service `relative` and return the response (see common.call_service)."""
        name = self.name(relative)
        client = self.node.create_client(srv_type, relative)
        self.spin_until(client.service_is_ready, lambda: self.unavailable(relative, executable))
        settled = time.monotonic() + settle
        self.spin_until(lambda: time.monotonic() >= settled, "", self.deadline + settle)
        while True:
            future = client.call_async(request)
            sent = time.monotonic()
            while not future.done():
                if time.monotonic() >= self.deadline:
                    raise CliError(f"{name} did not answer within {self.timeout:g} s (raise --timeout)",
                                   UNAVAILABLE)
                if resend_after is not None and time.monotonic() - sent > resend_after:
                    client.remove_pending_request(future)
                    break
                self.executor.spin_once(timeout_sec=0.05)
            else:
                return future.result()

    # ---- the robot ----------------------------------------------------------------------------
    def robot(self):
        """The loaded robot (arm_kinematics LoadedRobot) of --robot FILE, else of robot_description."""
        if self._model is None:
            args = self.args
            if getattr(args, "robot", None):
                self._model = load_robot_file(args.robot, args.base_link, args.tip_link)
            else:
                urdf = self.robot_description()
                self._model = load_robot_text(urdf, self.name(DESCRIPTION_TOPIC), args.base_link,
                                              args.tip_link)
        return self._model

    def robot_description(self):
        """The URDF on `robot_description` of this namespace; CliError (exit 3) when none comes."""
        from sensor_msgs.msg import JointState
        from std_msgs.msg import String

        from arm_ros.common import LATCHED
        received, states = [], []
        self.node.create_subscription(String, DESCRIPTION_TOPIC, lambda m: received.append(m.data), LATCHED)
        # Only to say what is there when robot_description is not: a driver without fk_publisher.
        self.node.create_subscription(JointState, "joint_states", lambda m: states.append(m), 1)
        self.spin_until(lambda: received, lambda: self.no_description(bool(states)))
        return received[0]

    def no_description(self, states_seen):
        topic = self.name(DESCRIPTION_TOPIC)
        text = (f"no suite answered{self.in_namespace() or ' in the root namespace'}: nothing on "
                f"{topic} within {self.timeout:g} s on {where()}.")
        if states_seen:
            text += (f" {self.name('joint_states')} is published, so a driver runs, but no fk_publisher "
                     "(which publishes robot_description): start it, or give --robot FILE (the file the "
                     "suite runs on).")
        else:
            text += (" Start the suite (`arm_bringup`) with the same ROS_DOMAIN_ID and namespace, check "
                     "--namespace, raise --timeout, or give --robot FILE to name the joints yourself.")
        return text + self.elsewhere(DESCRIPTION_TOPIC, "topic")


def load_robot_file(path, base_link="", tip_link=""):
    """LoadedRobot of a robot file; CliError (exit 2) naming the file, key and problem."""
    from arm_kinematics.robot_description import RobotDescriptionError
    from arm_kinematics.robot_files import DEFAULT_ROBOT, load_robot_source
    try:
        return load_robot_source(path or DEFAULT_ROBOT, "", base_link or "", tip_link or "")
    except (RobotDescriptionError, OSError, ValueError) as e:
        raise CliError(f"--robot: {e}", USAGE) from None


def load_robot_text(urdf, topic, base_link="", tip_link=""):
    """LoadedRobot of the URDF received on `topic`; CliError (exit 2) saying which option helps."""
    from arm_kinematics.robot_description import RobotDescriptionError
    from arm_kinematics.robot_files import load_robot_source
    try:
        return load_robot_source("", urdf, base_link or "", tip_link or "")
    except (RobotDescriptionError, ValueError) as e:
        raise CliError(f"the URDF on {topic}: {e} (choose the chain the suite runs with --base-link / "
                       "--tip-link, or give --robot FILE)", USAGE) from None


def call_with_state(args, srv_type, service, request, executable, words, option, field):
    """Call `service` with `request.<field>` = the JointState of `--option words` (if given), its
    names from the suite's robot; CliError (exit 1) unless the answer is SUCCESS."""
    from sensor_msgs.msg import JointState

    from arm_control.cli.common import check_answer, joint_values, joint_words
    if words:
        joint_words(words, option)     # a typo fails before any wait
    with session(args) as suite:
        if words:
            names, q = joint_values(words, option, suite.robot().model.joint_names)
            setattr(request, field, JointState(name=names, position=q))
        response = suite.call(srv_type, service, request, executable)
    check_answer(response, suite.name(service))
    return response


@contextmanager
def session(args, timeout=None):
    """A Session in args.namespace (the CLI's own rclpy context), shut down on exit."""
    from arm_control.cli.common import cli_node
    namespace = getattr(args, "namespace", "/") or "/"
    with cli_node(namespace) as (node, executor):
        yield Session(node, executor, namespace, args.timeout if timeout is None else timeout, args)
