"""Plan a joint trajectory through waypoints (/plan_trajectory of trajectory_server).

Plans only: nothing moves. The start defaults to the server's latest /joint_states. Joint
waypoints are --to (repeatable, joint order or NAME=VALUE); Cartesian waypoints for
--method cartesian_line are --pose X Y Z QX QY QZ QW (repeatable, base frame {B}).
ros2 CLI equivalent: ros2 service call /plan_trajectory arm_interfaces/srv/PlanTrajectory "{...}"
"""
from arm_control.cli._suite import session
from arm_control.cli.common import (
    USAGE,
    CliError,
    Result,
    add_robot_argument,
    add_timeout_argument,
    check_answer,
    joint_values,
    joint_words,
    numbers,
)

METHODS = ("ruckig", "cubic", "quintic", "cubic_via", "cubic_via_continuous", "lspb", "lspb_via",
           "cartesian_line")
EXAMPLES = """\
  arm-suite plan --from 0 0 0 0 0 0 --to 0.5 -0.3 0.2 0 0.4 0            # Ruckig, fastest
  arm-suite plan --to 0.5 -0.3 0.2 0 0.4 0 --to 0 0 0 0 0 0 --method lspb_via --duration 4
  arm-suite plan --method cartesian_line --from 0 -0.5 0.3 0 0.4 0 --pose 0.45 0.15 -0.3 1 0 0 0 --json"""


def add_arguments(parser):
    parser.add_argument("--from", dest="start", nargs="+", metavar="Q",
                        help="start positions (rad | m); default the latest /joint_states")
    parser.add_argument("--to", action="append", nargs="+", metavar="Q", default=[],
                        help="joint waypoint (repeatable)")
    parser.add_argument("--pose", action="append", nargs=7, type=float, default=[],
                        metavar=("X", "Y", "Z", "QX", "QY", "QZ", "QW"),
                        help="tool pose waypoint in {B} for cartesian_line (repeatable)")
    parser.add_argument("--method", choices=METHODS, default="ruckig")
    parser.add_argument("--duration", type=float, default=0.0, metavar="S",
                        help="total duration (s); 0 = the fastest within the limits")
    parser.add_argument("--velocity-scaling", type=float, default=1.0, metavar="F",
                        help="fraction (0, 1] of the velocity limits")
    parser.add_argument("--acceleration-scaling", type=float, default=1.0, metavar="F",
                        help="fraction (0, 1] of the acceleration limits")
    parser.add_argument("--sample-period", type=float, default=0.0, metavar="S",
                        help="sampling period of the answer (s); 0 = the server's default")
    parser.add_argument("--points", action="store_true",
                        help="list every sample (text) / include them (--json)")
    add_robot_argument(parser)
    add_timeout_argument(parser)


def run(args):
    from arm_interfaces.srv import PlanTrajectory
    from geometry_msgs.msg import PoseStamped
    from sensor_msgs.msg import JointState
    from trajectory_msgs.msg import JointTrajectoryPoint

    if not args.to and not args.pose:
        raise CliError("give at least one waypoint: --to Q ... or --pose X Y Z QX QY QZ QW", USAGE)
    request = PlanTrajectory.Request(method=args.method, duration=args.duration,
                                     velocity_scaling=args.velocity_scaling,
                                     acceleration_scaling=args.acceleration_scaling,
                                     sample_period=args.sample_period)
    for x, y, z, qx, qy, qz, qw in args.pose:
        pose = PoseStamped()
        pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = x, y, z
        o = pose.pose.orientation
        o.x, o.y, o.z, o.w = qx, qy, qz, qw
        request.pose_waypoints.append(pose)
    for k, words in enumerate(args.to):   # numbers checked before the suite is asked for the joints
        joint_words(words, f"--to #{k + 1}")
    if args.start:
        joint_words(args.start, "--from")
    with session(args) as suite:
        joint_names = suite.robot().model.joint_names if (args.start or args.to) else None
        if args.start:
            names, q = joint_values(args.start, "--from", joint_names)
            request.start_state = JointState(name=names, position=q)
        for k, words in enumerate(args.to):
            names, q = joint_values(words, f"--to #{k + 1}", joint_names)
            if k == 0:
                request.joint_names = names
            elif names != list(request.joint_names):
                raise CliError(f"--to #{k + 1}: name the same joints in the same order as --to #1", USAGE)
            request.joint_waypoints.append(JointTrajectoryPoint(positions=q))
        response = suite.call(PlanTrajectory, "plan_trajectory", request, "trajectory_server")
    check_answer(response, suite.name("plan_trajectory"))
    trajectory = response.trajectory
    points = trajectory.points
    times = [p.time_from_start.sec + p.time_from_start.nanosec * 1e-9 for p in points]
    data = {"method": args.method, "duration": response.duration,
            "planning_time": response.planning_time, "joint_names": list(trajectory.joint_names),
            "samples": len(points), "start": list(points[0].positions),
            "end": list(points[-1].positions)}
    lines = [f"{args.method}: {response.duration:.4f} s, {len(points)} samples, planned in "
             f"{response.planning_time * 1e3:.2f} ms",
             "joints: " + " ".join(trajectory.joint_names),
             f"  start {numbers(points[0].positions)}",
             f"  end   {numbers(points[-1].positions)}"]
    if args.points:
        data["points"] = [{"t": t, "positions": list(p.positions), "velocities": list(p.velocities),
                           "accelerations": list(p.accelerations)}
                          for t, p in zip(times, points, strict=True)]
        lines += [f"  t={t:8.4f}  {numbers(p.positions)}" for t, p in zip(times, points, strict=True)]
    return Result(data, "\n".join(lines))
