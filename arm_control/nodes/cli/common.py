"""What every arm-suite command shares: errors and exit codes, joint arguments, service calls.

Exit codes: 0 success; 1 the suite answered with an error (or the robot file is bad);
2 bad arguments; 3 the service is not there or did not answer in time; 130 interrupted.
"""
import math
import os
import time
from contextlib import contextmanager
from dataclasses import dataclass, field

OK, FAILED, USAGE, UNAVAILABLE = 0, 1, 2, 3
DEFAULT_TIMEOUT = 10.0   # s for discovery and the answer; a loaded 2-core machine needs a few


class CliError(Exception):
    """A clear, expected failure: the message is printed as is, exit_code is returned."""

    def __init__(self, message, exit_code=FAILED):
        super().__init__(message)
        self.exit_code = exit_code


@dataclass
class Result:
    data: dict = field(default_factory=dict)   # what --json prints (plus "ok": true)
    text: str = ""                             # what a person reads


# ---- arguments ------------------------------------------------------------------------------
def add_robot_argument(parser):
    parser.add_argument("--robot", default=None,
                        help="robot file whose joint names label the values you give (default: "
                             "config/robots/puma560.yaml, as the nodes)")


def add_timeout_argument(parser):
    parser.add_argument("--timeout", type=float, default=DEFAULT_TIMEOUT, metavar="S",
                        help=f"seconds to wait for the service and its answer (default {DEFAULT_TIMEOUT:g})")


def load_model(path):
    """The RobotModel of `path` (the nodes' default when None); CliError naming the problem."""
    from arm_kinematics.robot_description import RobotDescriptionError
    from arm_kinematics.robot_files import DEFAULT_ROBOT, load_robot
    try:
        return load_robot(path or DEFAULT_ROBOT)
    except (RobotDescriptionError, OSError, ValueError) as e:
        raise CliError(f"--robot: {e}", USAGE) from None


def joint_values(words, option, joint_names):
    """(names, values) of `--q 0.1 0.2 ...` (model order) or `--q joint_1=0.1 joint_3=0.2`."""
    if all("=" in w for w in words):
        pairs = [w.split("=", 1) for w in words]
        names, texts = [p[0] for p in pairs], [p[1] for p in pairs]
        unknown = [n for n in names if n not in joint_names]
        if unknown:
            raise CliError(f"{option}: unknown joint(s) {', '.join(unknown)} "
                           f"(joints: {', '.join(joint_names)})", USAGE)
    elif any("=" in w for w in words):
        raise CliError(f"{option}: give either every value in joint order or name=value pairs, "
                       "not a mix", USAGE)
    else:
        names, texts = list(joint_names), words
        if len(words) != len(joint_names):
            raise CliError(f"{option}: needs {len(joint_names)} values ({', '.join(joint_names)}), "
                           f"got {len(words)}", USAGE)
    return names, [finite_float(t, option) for t in texts]


def finite_float(text, option):
    try:
        value = float(text)
    except ValueError:
        raise CliError(f"{option}: {text!r} is not a number", USAGE) from None
    if not math.isfinite(value):
        raise CliError(f"{option}: {text!r} is not finite", USAGE)
    return value


def numbers(values):
    return "  ".join(f"{v:+.6f}" for v in values)


# ---- talking to the suite -------------------------------------------------------------------
def error_name(val):
    """Symbolic name of an arm_interfaces/ErrorCode value (MoveIt's names where shared)."""
    from arm_interfaces.msg import ErrorCode
    for name in dir(ErrorCode):
        if name.isupper() and getattr(ErrorCode, name) == val:
            return name
    return str(val)


def check_answer(response, service):
    """CliError (exit 1) when the service's error_code is not SUCCESS; its code and message."""
    from arm_interfaces.msg import ErrorCode
    code = response.error_code
    if code.val != ErrorCode.SUCCESS:
        message = code.message or getattr(response, "message", "") or "no message"
        raise CliError(f"{service} answered {error_name(code.val)} ({code.val}): {message}", FAILED)


def unavailable_message(service, executable, timeout, kind="service"):
    domain = os.environ.get("ROS_DOMAIN_ID", "0 (unset)")
    scope = os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "SUBNET (unset)")
    return (f"no {service} {kind} answered within {timeout:g} s on ROS_DOMAIN_ID={domain} "
            f"(ROS_AUTOMATIC_DISCOVERY_RANGE={scope}). Start the suite with `arm_bringup` (or "
            f"`{executable}` alone; `ros2 run arm_suite {executable}` on a full ROS install) with the "
            "same ROS_DOMAIN_ID, or raise --timeout. See docs/cli.md, troubleshooting.")


@contextmanager
def cli_node():
    """(node, executor) in the CLI's own rclpy context, shut down on exit."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    context = rclpy.Context()
    # No rclpy signal handler: Ctrl-C stays Python's KeyboardInterrupt, which main() reports.
    rclpy.init(args=[], context=context, signal_handler_options=SignalHandlerOptions.NO)
    node = None
    try:
        node = rclpy.create_node(f"arm_suite_cli_{os.getpid()}", context=context,
                                 start_parameter_services=False)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        yield node, executor
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown(context=context)


def spin_until(executor, done, deadline, message):
    """Spin until done() or the monotonic deadline (then CliError exit 3 with `message`)."""
    while not done():
        if time.monotonic() >= deadline:
            raise CliError(message, UNAVAILABLE)
        executor.spin_once(timeout_sec=0.05)


def call_service(srv_type, service, request, timeout, executable, resend_after=3.0, settle=0.0):
    """Send `request` to `service` and return the response; CliError (exit 3) if nobody answers.

    A request sent right after discovery can lose its response (rmw_fastrtps drops it when the
    client's reader has not matched yet, ros2/rmw_fastrtps#467); the suite's services are pure
    computations, so the request is re-sent after `resend_after` s of silence (None = never).
    A service whose answer depends on what it did before (set_mode's previous mode) is called
    with resend_after=None and `settle` s of spinning after discovery, so the reader matches.
    """
    with cli_node() as (node, executor):
        client = node.create_client(srv_type, service)
        deadline = time.monotonic() + timeout
        spin_until(executor, client.service_is_ready, deadline,
                   unavailable_message(service, executable, timeout))
        settled = time.monotonic() + settle
        spin_until(executor, lambda: time.monotonic() >= settled, deadline + settle, "")
        while True:
            future = client.call_async(request)
            sent = time.monotonic()
            while not future.done():
                if time.monotonic() >= deadline:
                    raise CliError(f"{service} did not answer within {timeout:g} s (raise --timeout)",
                                   UNAVAILABLE)
                if resend_after is not None and time.monotonic() - sent > resend_after:
                    client.remove_pending_request(future)
                    break
                executor.spin_once(timeout_sec=0.05)
            else:
                return future.result()
