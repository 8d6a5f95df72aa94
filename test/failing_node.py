"""A node whose service fails on purpose, run by the suite's run_node (test_node_runner.py).

~/fail raises a ValueError of the node's own; ~/echo answers; a 50 Hz timer publishes its tick
count on ~/ticks: the test sees timers, services and parameter services work after a failure.
With message_info, the node also reads ~/ticks with a callback taking a MessageInfo (which the
EventsExecutor of rclpy 7.1.6 cannot deliver) and ~/echo says how many it got.
"""

from rclpy.node import Node
from std_msgs.msg import Int64
from std_srvs.srv import Trigger

from arm_ros.common import Parameter, declare_parameters, run_node

PARAMETERS = (Parameter("rate", 50.0, "Rate of ~/ticks", "Hz", 1.0, 1000.0),
              Parameter("message_info", False, "Also read ~/ticks with a MessageInfo callback"))


class FailingNode(Node):
    def __init__(self):
        super().__init__("failing_node")
        p = declare_parameters(self, PARAMETERS)
        self.ticks = self.seen = 0
        self.publisher = self.create_publisher(Int64, "~/ticks", 10)
        self.create_timer(1.0 / p.rate, self.tick)
        if p.message_info:
            self.create_subscription(Int64, "~/ticks", self.on_tick_seen, 10)
        self.create_service(Trigger, "~/fail", self.fail)
        self.create_service(Trigger, "~/echo", self.echo)

    def tick(self):
        self.ticks += 1
        self.publisher.publish(Int64(data=self.ticks))

    def on_tick_seen(self, msg, info):
        self.seen += info["received_timestamp"] > 0

    def fail(self, request, response):
        raise ValueError("made to fail")

    def echo(self, request, response):
        response.success, response.message = True, f"tick {self.ticks} seen {self.seen}"
        return response


if __name__ == "__main__":
    run_node(FailingNode, None, PARAMETERS)
