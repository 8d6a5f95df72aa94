"""Inverse kinematics: joint values that place the tool (or --tip) at a goal pose (/compute_ik).

The goal is --xyz (m) with --rpy (rad, URDF roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll)) or
--quat-xyzw (the ROS order). The seed defaults to the server's latest /joint_states.
ros2 CLI equivalent: ros2 service call /compute_ik arm_interfaces/srv/ComputeIK "{target: ...}"
"""
from arm_control.cli._suite import call_with_state
from arm_control.cli.common import (
    USAGE,
    CliError,
    Result,
    add_robot_argument,
    add_timeout_argument,
    numbers,
)

EXAMPLES = """\
  arm-suite ik --xyz 0.5 0.15 0.3 --rpy 0 3.1416 0 --all   # every PUMA 560 solution within the limits
  arm-suite ik --xyz 0.4 0 0.4 --quat-xyzw 0 1 0 0 --solver numeric --solve-timeout 0.05
  arm-suite ik --xyz 0.45 0.15 -0.2 --rpy 3.1416 0 0 --frame station --seed 0 -0.5 0.3 0 0.4 0 --json"""


def add_arguments(parser):
    parser.add_argument("--xyz", nargs=3, type=float, required=True, metavar=("X", "Y", "Z"),
                        help="goal position (m)")
    orientation = parser.add_mutually_exclusive_group(required=True)
    orientation.add_argument("--rpy", nargs=3, type=float, metavar=("ROLL", "PITCH", "YAW"),
                             help="goal orientation, URDF roll-pitch-yaw (rad)")
    orientation.add_argument("--quat-xyzw", nargs=4, type=float, metavar=("X", "Y", "Z", "W"),
                             help="goal orientation as a unit quaternion (x, y, z, w)")
    parser.add_argument("--frame", default="", metavar="NAME",
                        help="frame the goal is given in: base (default), station or a model frame")
    parser.add_argument("--tip", default="", metavar="NAME",
                        help="frame to place at the goal: tool (default), wrist or link_i")
    parser.add_argument("--seed", nargs="+", metavar="Q",
                        help="seed / preferred configuration (rad | m), like fk --q")
    parser.add_argument("--all", action="store_true", help="every solution (analytic solvers)")
    parser.add_argument("--solver", choices=("auto", "analytic", "numeric"), default="auto")
    parser.add_argument("--solve-timeout", type=float, default=0.0, metavar="S",
                        help="solver budget (s); 0 = the server's default")
    add_robot_argument(parser)
    add_timeout_argument(parser)


def run(args):
    from arm_interfaces.srv import ComputeIK
    from geometry_msgs.msg import PoseStamped

    from arm_kinematics.transforms import transform_from_xyz_rpy
    from arm_ros.conversions import pose_from_transform

    if args.solve_timeout < 0:
        raise CliError("--solve-timeout: must be >= 0", USAGE)
    target = PoseStamped()
    target.header.frame_id = args.frame
    if args.rpy is not None:
        target.pose = pose_from_transform(transform_from_xyz_rpy(args.xyz, args.rpy))
    else:   # sent as given: the server rejects a non-unit quaternion, naming the field
        o = target.pose.orientation
        o.x, o.y, o.z, o.w = args.quat_xyzw
        target.pose.position.x, target.pose.position.y, target.pose.position.z = args.xyz
    request = ComputeIK.Request(target=target, tip_frame=args.tip, all_solutions=args.all,
                                solver=args.solver)
    request.timeout.sec = int(args.solve_timeout)
    request.timeout.nanosec = int(round((args.solve_timeout % 1.0) * 1e9)) % 1_000_000_000
    response = call_with_state(args, ComputeIK, "compute_ik", request, "ik_server", args.seed, "--seed",
                               "seed")
    solutions = [list(s.position) for s in response.solutions] or [list(response.solution.position)]
    data = {"joint_names": list(response.solution.name), "solution": list(response.solution.position),
            "solutions": solutions, "solver_used": response.solver_used,
            "position_error": response.position_error,
            "orientation_error": response.orientation_error, "solve_time": response.solve_time}
    lines = [f"{len(solutions)} solution(s) by {response.solver_used} in "
             f"{response.solve_time * 1e3:.3f} ms (position error {response.position_error:.2e} m, "
             f"orientation error {response.orientation_error:.2e} rad)",
             "joints: " + " ".join(response.solution.name)]
    lines += [f"  {'*' if k == 0 else ' '} {numbers(q)}" for k, q in enumerate(solutions)]
    if len(solutions) > 1:
        lines.append("  (* = nearest the seed)")
    return Result(data, "\n".join(lines))
