"""The sim_driver's per-step messages, preallocated and filled in place.

/joint_states is kept serialized (arm_ros.joint_state_cdr.JointStateWriter): each step writes
the stamp and the arrays into the same buffer and publishes its bytes, so no Python message is
built or converted per step (measured in process on this 2-core machine: filling a kept
JointState's fields from lists and letting rclpy convert it ~20 µs a publish, the buffer ~2 µs).
Joints outside the chain that the driver only holds (``held_names``) follow the chain's in the
message, at the positions and velocities given to :meth:`StateMessages.hold`, with zero effort.
"""
from geometry_msgs.msg import WrenchStamped

from arm_ros.joint_state_cdr import JointStateWriter


class StateMessages:
    """One /joint_states buffer and one /ft_sensor/wrench message, names and frame set once."""

    def __init__(self, model, with_effort, held_names=()):
        names = list(model.joint_names) + list(held_names)
        self.n = model.n
        sizes = (len(names), len(names), len(names) if with_effort else 0)
        self.state = JointStateWriter(names, sizes)
        self.with_effort = with_effort
        self.wrench_msg = WrenchStamped()
        self.wrench_msg.header.frame_id = model.tool_frame

    def hold(self, positions, velocities=None):
        """Positions (and velocities, else 0) of the held joints, in the order of held_names."""
        self.state.position[self.n:] = positions
        self.state.velocity[self.n:] = 0.0 if velocities is None else velocities

    def joint_state(self, sec, nanosec, state):
        """The serialized /joint_states of `state` (simulation.JointState) at this stamp."""
        chain, w = slice(0, self.n), self.state
        w.position[chain] = state.position
        w.velocity[chain] = state.velocity
        if self.with_effort:
            w.effort[chain] = state.effort
        return w.write(sec, nanosec)

    def wrench(self, sec, nanosec, wrench_T):
        msg = self.wrench_msg
        f, m = msg.wrench.force, msg.wrench.torque
        f.x, f.y, f.z, m.x, m.y, m.z = wrench_T.tolist()
        msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
        return msg
