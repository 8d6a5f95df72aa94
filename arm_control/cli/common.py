"""What every arm-suite command shares: errors and exit codes, joint arguments, service calls.

Exit codes: 0 success; 1 the suite answered with an error (or the robot file is bad);
2 bad arguments; 3 the service is not there or did not answer in time; 130 interrupted.
"""
import math
import os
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
    parser.add_argument("--robot", default=None, metavar="FILE",
                        help="robot file (YAML, URDF, xacro) whose joint names label the values you give "
                             "(default: the robot_description the running suite publishes in --namespace)")
    parser.add_argument("--base-link", default="", metavar="LINK",
                        help="base link of the URDF chain, when the suite runs with base_link")
    parser.add_argument("--tip-link", default="", metavar="LINK",
                        help="tip link of the URDF chain (needed when the URDF has several leaves a "
                             "movable joint moves, e.g. an arm with fingers), as the suite's tip_link")


def add_timeout_argument(parser):
    parser.add_argument("--timeout", type=float, default=DEFAULT_TIMEOUT, metavar="S",
                        help=f"seconds to wait for the suite and its answer (default {DEFAULT_TIMEOUT:g})")


def joint_words(words, option):
    """(names or None, values) of `--q 0.1 0.2 ...` or `--q joint_1=0.1 ...`: the checks that need
    no robot (numbers, no mix), so a typo fails at once instead of after the suite's answer."""
    if all("=" in w for w in words):
        pairs = [w.split("=", 1) for w in words]
        return [p[0] for p in pairs], [finite_float(p[1], option) for p in pairs]
    if any("=" in w for w in words):
        raise CliError(f"{option}: give either every value in joint order or name=value pairs, "
                       "not a mix", USAGE)
    return None, [finite_float(t, option) for t in words]


def joint_values(words, option, joint_names):
    """(names, values) of `--q 0.1 0.2 ...` (model order) or `--q joint_1=0.1 joint_3=0.2`."""
    names, values = joint_words(words, option)
    if names is not None:
        unknown = [n for n in names if n not in joint_names]
        if unknown:
            raise CliError(f"{option}: unknown joint(s) {', '.join(unknown)} "
                           f"(joints: {', '.join(joint_names)})", USAGE)
        return names, values
    if len(values) != len(joint_names):
        raise CliError(f"{option}: needs {len(joint_names)} values ({', '.join(joint_names)}), "
                       f"got {len(values)}", USAGE)
    return list(joint_names), values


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


@contextmanager
def cli_node(namespace="/"):
    """(node, executor) in the CLI's own rclpy context and `namespace`, shut down on exit."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    context = rclpy.Context()
    # No rclpy signal handler: Ctrl-C stays Python's KeyboardInterrupt, which main() reports.
    rclpy.init(args=[], context=context, signal_handler_options=SignalHandlerOptions.NO)
    node = None
    try:
        node = rclpy.create_node(f"arm_suite_cli_{os.getpid()}", namespace=namespace, context=context,
                                 start_parameter_services=False)
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        yield node, executor
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown(context=context)


def call_service(srv_type, service, request, timeout, executable, resend_after=3.0, settle=0.0,
                 namespace="/"):
    """Send `request` to the relative `service` of `namespace`; the response, or CliError (exit 3).

    A request sent right after discovery can lose its response (rmw_fastrtps drops it when the
    client's reader has not matched yet, ros2/rmw_fastrtps#467); the suite's services are pure
    computations, so the request is re-sent after `resend_after` s of silence (None = never).
    A service whose answer depends on what it did before (set_mode's previous mode) is called
    with resend_after=None and `settle` s of spinning after discovery, so the reader matches.
    """
    from arm_control.cli._suite import Session
    with cli_node(namespace) as (node, executor):
        return Session(node, executor, namespace, timeout).call(srv_type, service, request, executable,
                                                                resend_after, settle)
