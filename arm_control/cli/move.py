"""Move the arm: a FollowJointTrajectory goal to arm_controller (/arm_controller/follow_joint_trajectory).

The goal is one point, --to at --duration s, which the controller joins from its current state
(with --via, intermediate points evenly spaced in time before it). The command waits for the
result and prints its code (SUCCESSFUL, INVALID_GOAL, PATH_TOLERANCE_VIOLATED, ...; any code
but SUCCESSFUL exits 1) and the final error: the target minus the measured /joint_states after
the result. --no-wait only sends the goal and exits once it is accepted. Ctrl-C cancels the goal
(the controller holds where the arm is).
ros2 CLI equivalent: ros2 action send_goal /arm_controller/follow_joint_trajectory
    control_msgs/action/FollowJointTrajectory "{trajectory: {joint_names: [joint_1, ...],
    points: [{positions: [...], time_from_start: {sec: 2}}]}}"
"""
import time

from arm_control.cli._suite import session
from arm_control.cli.common import (
    FAILED,
    USAGE,
    CliError,
    Result,
    add_robot_argument,
    add_timeout_argument,
    joint_values,
    joint_words,
    numbers,
)

ACTION = "arm_controller/follow_joint_trajectory"   # relative, as the nodes' names
EXAMPLES = """\
  arm-suite move --to 0.5 -0.8 0.5 0.3 0.6 0.4 --duration 2
  arm-suite move --via 0.2 -0.5 0.3 0 0.4 0 --to 0.5 -0.8 0.5 0.3 0.6 0.4 --duration 4
  arm-suite move --to joint_1=0.3 joint_2=-0.5 joint_3=0.3 joint_4=0 joint_5=0.4 joint_6=0 --no-wait"""


def add_arguments(parser):
    parser.add_argument("--to", nargs="+", required=True, metavar="Q",
                        help="target joint positions (rad | m): all in joint order, or NAME=VALUE for each")
    parser.add_argument("--via", nargs="+", action="append", metavar="Q",
                        help="an intermediate point (repeatable), same form as --to")
    parser.add_argument("--duration", type=float, default=3.0, metavar="S",
                        help="time_from_start of the target (default 3 s)")
    parser.add_argument("--no-wait", action="store_true", help="exit once the goal is accepted")
    add_robot_argument(parser)
    add_timeout_argument(parser)


def full_point(words, option, joint_names):
    """Every joint's value in model order (a name=value point must name them all)."""
    names, values = joint_values(words, option, joint_names)
    if sorted(names) != sorted(joint_names):
        missing = [n for n in joint_names if n not in names]
        raise CliError(f"{option}: a trajectory point needs every joint; missing {', '.join(missing)}",
                       USAGE)
    by_name = dict(zip(names, values, strict=True))
    return [by_name[n] for n in joint_names]


def seconds_message(t):
    from builtin_interfaces.msg import Duration
    return Duration(sec=int(t // 1), nanosec=min(999_999_999, int(round((t % 1) * 1e9))))


def check_limits(option, q, model):
    for name, value, low, high in zip(model.joint_names, q, model.lower, model.upper, strict=True):
        if not low <= value <= high:
            raise CliError(f"{option}: {name} = {value:g} is outside its limits [{low:g}, {high:g}] "
                           "(the controller rejects such a goal)", FAILED)


def result_name(code):
    from control_msgs.action import FollowJointTrajectory
    for name in dir(FollowJointTrajectory.Result):
        if name.isupper() and getattr(FollowJointTrajectory.Result, name) == code:
            return name
    return str(code)


def run(args):
    from control_msgs.action import FollowJointTrajectory
    from rclpy.action import ActionClient
    from sensor_msgs.msg import JointState
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    if not (args.duration > 0 and args.duration < 1e6):
        raise CliError(f"--duration: {args.duration:g} s must be > 0", USAGE)
    for words in args.via or []:   # numbers checked before the suite is asked for the joints
        joint_words(words, "--via")
    joint_words(args.to, "--to")
    with session(args) as suite:
        action = suite.name(ACTION)
        model = suite.robot().model
        names = list(model.joint_names)
        points = [full_point(v, "--via", names) for v in args.via or []]
        points.append(full_point(args.to, "--to", names))
        for option, q in zip(["--via"] * (len(points) - 1) + ["--to"], points, strict=True):
            check_limits(option, q, model)      # the controller would reject it; say which joint here
        times = [args.duration * (k + 1) / len(points) for k in range(len(points))]
        trajectory = JointTrajectory(joint_names=names, points=[   # stamp 0: start now
            JointTrajectoryPoint(positions=q, time_from_start=seconds_message(t))
            for q, t in zip(points, times, strict=True)])
        target = points[-1]
        measured = {}
        suite.node.create_subscription(JointState, "joint_states",
                                       lambda m: measured.update(dict(zip(m.name, m.position, strict=False))),
                                       10)
        client = ActionClient(suite.node, FollowJointTrajectory, ACTION)
        suite.spin_until(client.server_is_ready,
                         lambda: suite.unavailable(ACTION, "arm_controller", "action"))
        sent = client.send_goal_async(FollowJointTrajectory.Goal(trajectory=trajectory))
        suite.spin_until(sent.done, f"{action} did not accept the goal within {args.timeout:g} s "
                                    "(raise --timeout)")
        handle = sent.result()
        if not handle.accepted:
            raise CliError(f"{action} rejected the goal (its log says why)", FAILED)
        if args.no_wait:
            return Result({"accepted": True, "target": target, "duration": args.duration},
                          f"goal accepted: {numbers(target)} in {args.duration:g} s (not waiting)")
        result = handle.get_result_async()
        try:
            # Lockstep simulation can run slower than real time: a generous bound, not a budget.
            bound = args.timeout + 10 * args.duration
            suite.spin_until(result.done, f"{action} sent no result within {bound:g} s",
                             time.monotonic() + bound)
        except KeyboardInterrupt:
            cancel = handle.cancel_goal_async()
            until = time.monotonic() + 2.0   # report the interrupt even if the cancel is not confirmed
            while not cancel.done() and time.monotonic() < until:
                suite.executor.spin_once(timeout_sec=0.05)
            raise
        answer = result.result().result
        measured.clear()          # a state measured after the result (none: no final error)
        # Up to 5 s (or --timeout): a loaded machine can hold the next state back for seconds.
        until = time.monotonic() + min(args.timeout, 5.0)
        while answer.error_code == 0 and len(measured) < len(names) and time.monotonic() < until:
            suite.executor.spin_once(timeout_sec=0.05)
    error = None
    if all(n in measured for n in names):
        error = [t - measured[n] for t, n in zip(target, names, strict=True)]
    code = result_name(answer.error_code)
    data = {"error_code": answer.error_code, "result": code, "error_string": answer.error_string,
            "target": target, "final_error": error}
    if answer.error_code != 0:
        message = answer.error_string or "no message"
        raise CliError(f"{action} answered {code} ({answer.error_code}): {message}", FAILED)
    text = f"{code}: {answer.error_string or 'reached'}"
    if error is not None:
        text += f"\nfinal error (target - measured) [rad | m]  {numbers(error)}"
        text += f"\nlargest |error| {max(abs(e) for e in error):.3g}"
    return Result(data, text)
