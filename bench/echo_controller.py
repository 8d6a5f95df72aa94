"""The reference for bench_control: the cheapest possible rclpy loop node. It answers every
/joint_states with a zero-effort /joint_commands stamped like the state (no model, no law, no
~/controller_state), so what it costs is rclpy's executor and DDS alone.

    python -m bench.echo_controller
"""
from sensor_msgs.msg import JointState

from arm_ros.common import RELIABLE, run_node


def _node_class():
    from rclpy.node import Node

    class EchoController(Node):
        def __init__(self):
            super().__init__("echo_controller")
            self.pub = self.create_publisher(JointState, "/joint_commands", RELIABLE)
            self.create_subscription(JointState, "/joint_states", self.on_state, RELIABLE)

        def on_state(self, msg):
            self.pub.publish(JointState(header=msg.header, name=msg.name, effort=[0.0] * len(msg.name)))
    return EchoController


if __name__ == "__main__":
    run_node(_node_class())
