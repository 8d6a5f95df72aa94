"""Per-cycle cost of sim_driver's and arm_controller's callbacks in process (issue 19: the hot
path without per-message waste). Each node is built in this process and its callback is called
with prepared messages, the way its executor would, so the figure is the node's own work per
cycle (conversions, the law, the simulation step, filling and publishing its messages; DDS
serialises, no reader but the optional in-process one), without the executor's wait. Run it
with ROS_DOMAIN_ID set apart from a running suite. PUMA 560, effort
interface; the driver in lockstep at 2 ms (two 1 ms physics steps per command).

A node whose subscription takes the serialized message (raw=True, since issue 19) is handed
the bytes, as its executor does; one taking Python messages is handed messages, and what rclpy
spends deserialising each one before its callback runs is printed beside: compare the sums."""
import os
import time

import numpy as np

CYCLES = 3000
PUMA = "config/robots/puma560.yaml"
Q0 = [0.0, -0.5, 0.3, 0.0, 0.4, 0.0]


def timed(callback, messages, chunk=100):
    """CPU µs of this thread per call (thread_time: the machine is shared, wall time would
    count the other processes' slices; DDS threads delivering to a reader are not counted): 5
    passes over `messages`, timed in chunks of `chunk` calls, the lower decile of the chunks.
    On a loaded 2-core machine even a thread's CPU time swings 2-3x with the others' cache and
    memory traffic; the chunks that ran undisturbed give the figure of a quiet machine."""
    runs = []
    for _ in range(5):
        for first in range(0, len(messages), chunk):
            part = messages[first:first + chunk]
            start = time.thread_time()
            for msg in part:
                callback(msg)
            runs.append((time.thread_time() - start) / len(part) * 1e6)
    return float(np.percentile(runs, 10))


def as_delivered(node, topic, messages):
    """`messages` as the node's subscription of `topic` receives them: bytes if it is raw."""
    from rclpy.serialization import serialize_message
    raw = any(s.raw for s in node.subscriptions if s.topic_name.endswith(topic))
    return [serialize_message(m) for m in messages] if raw else messages


def take_cost(messages):
    """µs rclpy spends turning one serialized message into a Python message (a non-raw take)."""
    from rclpy.serialization import deserialize_message, serialize_message
    data = [serialize_message(m) for m in messages]
    kind = type(messages[0])
    return timed(lambda d: deserialize_message(d, kind), data)


def with_node(node_class, parameters, measure):
    """measure(node) with `node_class` built in this process with `parameters`."""
    import rclpy
    rclpy.init(args=["--ros-args"] + [w for k, v in parameters.items() for w in ("-p", f"{k}:={v}")])
    node = node_class()
    try:
        return measure(node)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def driver_cost():
    from sensor_msgs.msg import JointState

    from arm_control.nodes.sim_driver import SimDriver
    from arm_dynamics import gravity_torques
    from arm_kinematics import RobotModel

    def measure(node):
        model = RobotModel.from_yaml(PUMA)
        tau = gravity_torques(model, np.array(Q0)).tolist()
        messages = []
        for k in range(CYCLES):
            msg = JointState(name=list(model.joint_names), effort=tau)
            msg.header.stamp.sec, msg.header.stamp.nanosec = 0, 2_000_000 * (k + 1)
            messages.append(msg)
        whole = timed(node.on_command, as_delivered(node, "joint_commands", messages))
        physics = timed(lambda _: node.sim.run(node.lockstep_period, node.dt), range(CYCLES))
        return whole, physics
    return with_node(SimDriver, {"robot": PUMA, "command_interface": "effort", "time_mode": "lockstep",
                                 "lockstep_period": 0.002, "initial_positions": "[" + ",".join(
                                     map(str, Q0)) + "]"}, measure)


def controller_cost(with_reader):
    """µs per on_state; with_reader: a reader of ~/controller_state matched (it is published only
    for a reader)."""
    import rclpy
    from arm_interfaces.msg import ControllerState
    from sensor_msgs.msg import JointState

    from arm_control.nodes.arm_controller import ArmController
    from arm_kinematics import RobotModel

    def measure(node):
        model = RobotModel.from_yaml(PUMA)
        messages = []
        for k in range(5 * CYCLES + 1):
            msg = JointState(name=list(model.joint_names), position=Q0, velocity=[0.0] * 6,
                             effort=[1.0] * 6)
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(2_000_000 * (k + 1), 1_000_000_000)
            messages.append(msg)
        if with_reader:
            node.create_subscription(ControllerState, "/arm_controller/controller_state", lambda _: None, 10)
            deadline = time.monotonic() + 10.0
            while not node.state_pub.get_subscription_count() and time.monotonic() < deadline:
                rclpy.spin_once(node, timeout_sec=0.05)
        messages = as_delivered(node, "joint_states", messages)
        node.on_state(messages[0])
        it = iter(messages[1:])
        return timed(lambda _: node.on_state(next(it)), range(CYCLES))
    return with_node(ArmController, {"robot": PUMA, "command_interface": "effort", "match_timeout": 0.0},
                     measure)


def run():
    import arm_control
    print(f"in process, CPU time of the calling thread, {CYCLES} cycles x 5 runs (lower decile of "
          "100-call chunks), PUMA 560, effort; code from "
          f"{os.path.dirname(os.path.dirname(arm_control.__file__))}")
    whole, physics = driver_cost()
    print(f"sim_driver on_command (lockstep 2 ms): {whole:.1f} us per cycle, of which physics "
          f"(2 x 1 ms steps) {physics:.1f} us")
    print(f"arm_controller on_state: {controller_cost(False):.1f} us per cycle, "
          f"{controller_cost(True):.1f} us with a reader of ~/controller_state")
    from sensor_msgs.msg import JointState
    state = JointState(name=[f"joint_{i}" for i in range(1, 7)], position=Q0, velocity=[0.0] * 6,
                       effort=[1.0] * 6)
    print(f"a non-raw subscription's take (rclpy deserialises the 6-joint JointState): "
          f"{take_cost([state] * CYCLES):.1f} us per message, before its callback")


if __name__ == "__main__":
    run()
