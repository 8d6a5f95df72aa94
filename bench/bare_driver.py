"""The reference driver for bench_control: the cheapest rclpy node that publishes a 6-joint
/joint_states (positions, velocities, efforts; no physics) and reads /joint_commands, on the
executor ARM_EXECUTOR names. Realtime: one state per timer tick at `publish_rate`. Lockstep: the
next state (1 ms of simulated time later) as soon as the command stamped like the last one
arrives; the last one is repeated every 0.1 s while nobody answers (start-up).

    python -m bench.bare_driver --ros-args -p time_mode:=lockstep
"""
from sensor_msgs.msg import JointState

from arm_ros.common import (
    RELIABLE,
    RELIABLE_PUBLISHER,
    Parameter,
    declare_parameters,
    run_node,
)

NAMES = [f"joint_{i}" for i in range(1, 7)]
STEP_NS = 1_000_000     # lockstep: 1 ms of simulated time per answered state
REPEAT = 0.1            # s

PARAMETERS = (
    Parameter("time_mode", "realtime", "Publish on a timer, or when the last state is answered",
              choices=("realtime", "lockstep")),
    Parameter("publish_rate", 1000.0, "Rate of /joint_states in realtime mode", "Hz", 1.0, 20000.0),
)


def _node_class():
    from rclpy.node import Node

    class BareDriver(Node):
        def __init__(self):
            super().__init__("bare_driver")
            p = declare_parameters(self, PARAMETERS)
            self.state = JointState(name=NAMES, position=[0.1] * 6, velocity=[0.0] * 6, effort=[0.0] * 6)
            self.pub = self.create_publisher(JointState, "/joint_states", RELIABLE_PUBLISHER)
            self.create_subscription(JointState, "/joint_commands", self.on_command, RELIABLE)
            self.lockstep = p.time_mode == "lockstep"
            self.sim_ns = 0
            if self.lockstep:
                self.create_timer(REPEAT, self.publish)
            else:
                self.create_timer(1.0 / p.publish_rate, self.tick)

        def tick(self):
            self.state.header.stamp = self.get_clock().now().to_msg()
            self.pub.publish(self.state)

        def publish(self):
            stamp = self.state.header.stamp
            stamp.sec, stamp.nanosec = divmod(self.sim_ns, 1_000_000_000)
            self.pub.publish(self.state)

        def on_command(self, msg):
            if self.lockstep and msg.header.stamp == self.state.header.stamp:
                self.sim_ns += STEP_NS
                self.publish()
    return BareDriver


if __name__ == "__main__":
    run_node(_node_class(), None, PARAMETERS)
