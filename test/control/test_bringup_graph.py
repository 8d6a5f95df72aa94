"""Every node of a full arm_bringup is on the ROS graph, once each (issue 20: `ros2 node list
--no-daemon` showed 4 of the 7). The graph is read as ros2cli reads it, from rclpy's
get_node_names_and_namespaces, by the test's node and by a fresh participant created after the
suite is up (the situation of a `--no-daemon` call: ros2cli's DirectNode lists what it has
discovered within its 0.5 s spin, see docs/robot-stack.md)."""
import time
from collections import Counter

import rclpy

from arm_control.bringup import installed_nodes

# executable -> node name (docs/design.md, ROS interfaces)
NODE_NAMES = {"sim_driver": "sim_driver", "fk_publisher": "forward_kinematics",
              "robot_markers": "robot_markers", "ik_server": "inverse_kinematics",
              "dynamics_server": "dynamics", "trajectory_server": "trajectory_planner",
              "arm_controller": "arm_controller"}


def suite_names(node):
    return Counter(name for name, ns in node.get_node_names_and_namespaces()
                   if ns == "/" and name in NODE_NAMES.values())


def test_every_node_of_the_bringup_is_listed_once(ros, robot_path):
    executables = installed_nodes()
    assert set(executables) == set(NODE_NAMES), "a new node: name it in NODE_NAMES"
    expected = Counter(NODE_NAMES[e] for e in executables)
    ros.start("arm_bringup", args=["--robot", robot_path("planar_3r")])
    ros.spin_until(lambda: suite_names(ros.node) == expected, 120.0, f"every node of the suite: {expected}")

    # A participant that joins a running suite sees all of it too, each name once.
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=ros.domain_id)
    try:
        late = rclpy.create_node("late_observer", context=context)
        start = time.monotonic()
        ros.spin_until(lambda: suite_names(late) == expected, 60.0, "every node, seen by a late participant")
        print(f"a late participant listed the {len(expected)} nodes after {time.monotonic() - start:.2f} s")
        late.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
