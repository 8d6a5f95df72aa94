"""numpy ↔ ROS message conversions. ROS quaternions are (x, y, z, w); ours are (w, x, y, z)."""
import math

import numpy as np
from geometry_msgs.msg import Pose, Twist, Wrench
from sensor_msgs.msg import JointState


class PoseError(ValueError):
    """A pose message that does not describe a rigid transform; the message names the field."""


def xyz_quat_xyzw_from_transform(T):
    """(x, y, z, qx, qy, qz, qw), Python floats, of a 4×4 transform whose rotation part is a
    rotation (ours, from FK): the ROS order.

    The quaternion is quaternions.quaternion_wxyz_from_matrix's (Shepperd's method, η ≥ 0) in
    plain floats and without its input check: on every /joint_states fk_publisher converts one
    pose per link and per moving joint, and the numpy version's checks cost ~40 µs a pose.
    """
    (r11, r12, r13, px), (r21, r22, r23, py), (r31, r32, r33, pz) = T[:3].tolist()
    s0, s1, s2, s3 = (1.0 + r11 + r22 + r33, 1.0 + r11 - r22 - r33, 1.0 - r11 + r22 - r33,
                      1.0 - r11 - r22 + r33)
    largest = max(s0, s1, s2, s3)
    root = math.sqrt(largest)           # = 2 |component|, at least 1
    d = 0.5 / root
    if largest == s0:
        w, x, y, z = 0.5 * root, (r32 - r23) * d, (r13 - r31) * d, (r21 - r12) * d
    elif largest == s1:
        w, x, y, z = (r32 - r23) * d, 0.5 * root, (r12 + r21) * d, (r13 + r31) * d
    elif largest == s2:
        w, x, y, z = (r13 - r31) * d, (r12 + r21) * d, 0.5 * root, (r23 + r32) * d
    else:
        w, x, y, z = (r21 - r12) * d, (r13 + r31) * d, (r23 + r32) * d, 0.5 * root
    norm = math.sqrt(w * w + x * x + y * y + z * z)
    if w < 0.0:
        norm = -norm
    return px, py, pz, x / norm, y / norm, z / norm, w / norm


def pose_from_transform(T):
    """geometry_msgs/Pose of a 4×4 transform (see xyz_quat_xyzw_from_transform)."""
    pose = Pose()
    p, o = pose.position, pose.orientation
    p.x, p.y, p.z, o.x, o.y, o.z, o.w = xyz_quat_xyzw_from_transform(T)
    return pose


def pose_from_xyz_quat_xyzw(xyz_quat):
    """geometry_msgs/Pose of [x, y, z, qx, qy, qz, qw] (Pinocchio's SE3ToXYZQUAT order = ROS order)."""
    pose = Pose()
    pose.position.x, pose.position.y, pose.position.z = (float(v) for v in xyz_quat[:3])
    o = pose.orientation
    o.x, o.y, o.z, o.w = (float(v) for v in xyz_quat[3:])
    return pose


def transform_from_pose(pose, field="pose", unit_tolerance=1e-6):
    """4×4 transform of a geometry_msgs/Pose; PoseError for NaN, zero or non-unit quaternions.

    A quaternion within unit_tolerance of unit norm is renormalised (float32 round trips in other
    tools produce such); anything further off is an error, never a silent guess.
    """
    p, o = pose.position, pose.orientation
    px, py, pz, w, x, y, z = p.x, p.y, p.z, o.w, o.x, o.y, o.z
    # plain floats: a request's pose is 7 numbers, and numpy calls cost more than the arithmetic
    if not math.isfinite(px + py + pz):
        raise PoseError(f"{field}.position is not finite: {[px, py, pz]}")
    if not math.isfinite(w + x + y + z):
        raise PoseError(f"{field}.orientation is not finite: (x, y, z, w) = {[x, y, z, w]}")
    norm = math.sqrt(w * w + x * x + y * y + z * z)
    if abs(norm - 1.0) > unit_tolerance:
        raise PoseError(f"{field}.orientation must be a unit quaternion (x, y, z, w), norm is {norm:.6g}")
    w, x, y, z = w / norm, x / norm, y / norm, z / norm
    # F9, R_ε(η) as in quaternions.matrix_from_quaternion_wxyz
    return np.array([
        [2.0 * (w * w + x * x) - 1.0, 2.0 * (x * y - w * z), 2.0 * (x * z + w * y), px],
        [2.0 * (x * y + w * z), 2.0 * (w * w + y * y) - 1.0, 2.0 * (y * z - w * x), py],
        [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 2.0 * (w * w + z * z) - 1.0, pz],
        [0.0, 0.0, 0.0, 1.0]])


def twist_from_vector(v_omega):
    twist = Twist()
    twist.linear.x, twist.linear.y, twist.linear.z = (float(v) for v in v_omega[:3])
    twist.angular.x, twist.angular.y, twist.angular.z = (float(v) for v in v_omega[3:])
    return twist


def vector_from_wrench(wrench):
    """[fx, fy, fz, nx, ny, nz] of a geometry_msgs/Wrench."""
    f, n = wrench.force, wrench.torque
    return np.array([f.x, f.y, f.z, n.x, n.y, n.z])


def wrench_from_vector(f_n):
    wrench = Wrench()
    wrench.force.x, wrench.force.y, wrench.force.z = (float(v) for v in f_n[:3])
    wrench.torque.x, wrench.torque.y, wrench.torque.z = (float(v) for v in f_n[3:])
    return wrench


def joint_state_message(names, position, velocity=(), effort=(), stamp=None):
    msg = JointState(name=list(names), position=[float(v) for v in position],
                     velocity=[float(v) for v in velocity], effort=[float(v) for v in effort])
    if stamp is not None:
        msg.header.stamp = stamp
    return msg
