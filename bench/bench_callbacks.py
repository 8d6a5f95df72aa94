"""Per-cycle cost of sim_driver's and arm_controller's callbacks in process (issue 19: the hot
path without per-message waste). Each node is built in this process and its callback is called
with prepared messages, the way its executor would, so the figure is the node's own work per
cycle (conversions, the law, the simulation step, filling and publishing its messages; DDS
serialises, no reader but the optional in-process one), without the executor's wait. Run it
with ROS_DOMAIN_ID set apart from a running suite. PUMA 560, effort
interface; the driver in lockstep at 2 ms (two 1 ms physics steps per command)."""
import os
import time

import numpy as np

CYCLES = 3000
PUMA = "config/robots/puma560.yaml"
Q0 = [0.0, -0.5, 0.3, 0.0, 0.4, 0.0]


def timed(callback, messages):
    """CPU µs of this thread per call (thread_time: the machine is shared, wall time would
    count the other processes' slices; DDS threads delivering to a reader are not counted), the
    median of 5 runs of len(messages) calls."""
    runs = []
    for _ in range(5):
        start = time.thread_time()
        for msg in messages:
            callback(msg)
        runs.append((time.thread_time() - start) / len(messages) * 1e6)
    return float(np.median(runs))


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
        whole = timed(node.on_command, messages)
        start = time.thread_time()
        for _ in range(CYCLES):
            node.sim.run(node.lockstep_period, node.dt)
        physics = (time.thread_time() - start) / CYCLES * 1e6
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
        node.on_state(messages[0])
        it = iter(messages[1:])
        return timed(lambda _: node.on_state(next(it)), range(CYCLES))
    return with_node(ArmController, {"robot": PUMA, "command_interface": "effort", "match_timeout": 0.0},
                     measure)


def run():
    import arm_control
    print(f"in process, CPU time of the calling thread, {CYCLES} cycles x 5 runs (median), PUMA 560, "
          "effort; code from "
          f"{os.path.dirname(os.path.dirname(arm_control.__file__))}")
    whole, physics = driver_cost()
    print(f"sim_driver on_command (lockstep 2 ms): {whole:.1f} us per cycle, of which physics "
          f"(2 x 1 ms steps) {physics:.1f} us")
    print(f"arm_controller on_state: {controller_cost(False):.1f} us per cycle, "
          f"{controller_cost(True):.1f} us with a reader of ~/controller_state")


if __name__ == "__main__":
    run()
