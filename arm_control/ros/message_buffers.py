"""The sim_driver's per-step messages, preallocated and filled in place.

Measured (in process, this 2-core machine): building a 6-joint JointState with its names each
step costs ~4 µs, filling a kept one ~1 µs; a list from ``ndarray.tolist()`` is as cheap as any
other way into a message field (rclpy copies whatever it gets into its own array.array).
"""
from geometry_msgs.msg import WrenchStamped
from sensor_msgs.msg import JointState


class StateMessages:
    """One /joint_states and one /ft_sensor/wrench message, names and frame set once."""

    def __init__(self, model, with_effort):
        self.state = JointState(name=list(model.joint_names))
        self.with_effort = with_effort
        self.wrench_msg = WrenchStamped()
        self.wrench_msg.header.frame_id = model.tool_frame

    def joint_state(self, stamp, state):
        msg = self.state
        msg.header.stamp = stamp
        msg.position = state.position.tolist()
        msg.velocity = state.velocity.tolist()
        if self.with_effort:
            msg.effort = state.effort.tolist()
        return msg

    def wrench(self, stamp, wrench_T):
        msg = self.wrench_msg
        f, m = msg.wrench.force, msg.wrench.torque
        f.x, f.y, f.z, m.x, m.y, m.z = wrench_T.tolist()
        msg.header.stamp = stamp
        return msg
