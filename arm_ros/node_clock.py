"""The node clock's time in nanoseconds, at the cost of the system clock's when it is one.

rclpy's ``node.get_clock().now()`` costs 5-25 µs a call on this 2-core machine (a Time object
built behind a lock; ``time.time_ns()`` is 0.1 µs), and the 1 kHz loop reads it every cycle:
the driver stamps each state, the controller ages each one. Without ``use_sim_time`` the node's
ROS clock is the system clock (rcl's RCL_ROS_TIME reads CLOCK_REALTIME while no /clock drives
it), so that is read directly; with it, rclpy's clock answers. The parameter is followed at run
time.
"""
import time


class NodeClock:
    def __init__(self, node):
        self.clock = node.get_clock()
        self.sim_time = bool(node.get_parameter("use_sim_time").value)
        node.add_post_set_parameters_callback(self.on_parameters)

    def on_parameters(self, parameters):
        for p in parameters:
            if p.name == "use_sim_time":
                self.sim_time = bool(p.value)

    def nanoseconds(self):
        """Now on the node's clock, ns."""
        return self.clock.now().nanoseconds if self.sim_time else time.time_ns()
