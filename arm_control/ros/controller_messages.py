"""Filling arm_controller's per-cycle messages in place (preallocated: building a new
ControllerState with its nested points every cycle costs more than the control law)."""
from arm_control.controllers import JointReference
from arm_ros.conversions import pose_from_transform, wrench_from_vector


def fill_point(point, q, qd, qdd=None):
    point.positions = q.tolist()
    point.velocities = qd.tolist()
    if qdd is not None:
        point.accelerations = qdd.tolist()


def fill_controller_state(msg, stamp, mode, q, qd, result, wrench_T):
    """arm_interfaces/ControllerState of one cycle; `result` is the loop's CycleResult, `stamp`
    (sec, nanosec) the state's."""
    r = result.reference
    msg.header.stamp.sec, msg.header.stamp.nanosec = stamp
    msg.mode = mode
    fill_point(msg.feedback, q, qd)
    if isinstance(r, JointReference):
        fill_point(msg.reference, r.q, r.qd, r.qdd)
        fill_point(msg.error, r.q - q, r.qd - qd)
    else:
        msg.tool_pose_reference = pose_from_transform(r.T_B_T)
        msg.wrench_reference = wrench_from_vector(r.wrench_C)
    if wrench_T is not None:
        msg.wrench_feedback = wrench_from_vector(wrench_T)
    msg.output = result.command.tolist()
    return msg
