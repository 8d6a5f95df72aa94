"""Forward kinematics: poses of frames for a joint configuration (/compute_fk of fk_publisher).

Without --q the server uses the latest /joint_states it has seen. Poses are printed as
position (m), quaternion (x, y, z, w) as on the ROS wire, and URDF roll-pitch-yaw (rad,
R = Rz(yaw) Ry(pitch) Rx(roll)).
ros2 CLI equivalent: ros2 service call /compute_fk arm_interfaces/srv/ComputeFK "{...}"
"""
from arm_control.cli._suite import call_with_state
from arm_control.cli.common import (
    Result,
    add_robot_argument,
    add_timeout_argument,
    numbers,
)

EXAMPLES = """\
  arm-suite fk --q 0 -0.5 0.3 0 0.4 0                  # tool {T} in base {B}, PUMA 560
  arm-suite fk --q joint_1=0.3 joint_2=-0.5 joint_3=0.2 joint_4=0 joint_5=0.4 joint_6=0 \
               --frame wrist --frame link_3 --in station
  arm-suite fk --jacobian --json                       # at the latest /joint_states"""


def add_arguments(parser):
    parser.add_argument("--q", nargs="+", metavar="Q",
                        help="joint positions (rad | m): all in joint order, or NAME=VALUE for each joint")
    parser.add_argument("--frame", action="append", metavar="NAME",
                        help="frame to report (repeatable): tool, wrist, base, link_i, station or a "
                             "name of the robot file (default tool)")
    parser.add_argument("--in", dest="in_frame", default="", metavar="NAME",
                        help="frame the poses are expressed in (default the base {B})")
    parser.add_argument("--jacobian", action="store_true",
                        help="also the 6 x n geometric Jacobian (rows v; omega) of each frame")
    add_robot_argument(parser)
    add_timeout_argument(parser)


def run(args):
    from arm_interfaces.srv import ComputeFK

    from arm_kinematics.rotations import fixed_xyz_from_matrix
    from arm_ros.conversions import transform_from_pose

    request = ComputeFK.Request(fk_link_names=args.frame or [], frame_id=args.in_frame,
                                compute_jacobian=args.jacobian)
    response = call_with_state(args, ComputeFK, "compute_fk", request, "fk_publisher", args.q, "--q",
                               "robot_state")
    n = len(response.joint_names)
    frames, lines = [], []
    for k, (name, pose) in enumerate(zip(response.fk_link_names, response.pose_stamped, strict=True)):
        p, o = pose.pose.position, pose.pose.orientation
        roll, pitch, yaw = fixed_xyz_from_matrix(transform_from_pose(pose.pose)[:3, :3])
        frame = {"name": name, "frame_id": pose.header.frame_id, "position": [p.x, p.y, p.z],
                 "orientation_xyzw": [o.x, o.y, o.z, o.w], "rpy": [float(roll), float(pitch), float(yaw)]}
        lines += [f"{name} in {pose.header.frame_id}:",
                  f"  position [m]        {numbers(frame['position'])}",
                  f"  quaternion (x,y,z,w) {numbers(frame['orientation_xyzw'])}",
                  f"  rpy [rad]           {numbers(frame['rpy'])}"]
        if args.jacobian:
            block = response.jacobians[6 * n * k: 6 * n * (k + 1)]
            frame["jacobian"] = [list(block[r * n:(r + 1) * n]) for r in range(6)]
            lines.append("  jacobian (rows vx vy vz wx wy wz; one column per joint):")
            lines += ["    " + numbers(row) for row in frame["jacobian"]]
        frames.append(frame)
    return Result({"joint_names": list(response.joint_names), "frames": frames}, "\n".join(lines))
