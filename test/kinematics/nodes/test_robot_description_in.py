"""Every node runs on a URDF given as the `robot_description` string (as launch files pass it),
and waits for /robot_description when given `robot_description_topic` (as ros2_control does)."""
import numpy as np
import pytest
import yaml
from arm_interfaces.msg import ErrorCode
from arm_interfaces.srv import ComputeFK
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from robot_samples import ROBOTS
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from arm_control.bringup import installed_nodes
from arm_kinematics.robot_files import load_robot_source
from arm_ros.conversions import transform_from_pose

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
# What each node offers once it has loaded its robot (nodes not listed: see below).
OFFERS = {"sim_driver": ("topic", "/joint_states"), "fk_publisher": ("topic", "/tf"),
          "ik_server": ("service", "/compute_ik"), "dynamics_server": ("service", "/compute_dynamics"),
          "trajectory_server": ("service", "/plan_trajectory")}
CASES = {   # robot_description text, extra parameters
    "ur5.urdf": ((ROBOTS / "ur5.urdf").read_text(), {"tip_link": "tool0"}),
    "rrp_arm.urdf.xacro": ((ROBOTS / "rrp_arm.urdf.xacro").read_text(),
                           {"xacro_arguments": "tool_length:=0.2",
                            "joint_limits": str(ROBOTS.parent / "joint_limits" / "rrp_arm.yaml")}),
}


NODE_NAMES = {"fk_publisher": "forward_kinematics", "ik_server": "inverse_kinematics",
              "dynamics_server": "dynamics", "trajectory_server": "trajectory_planner"}


def node_name(proc):
    """The ROS node name an executable runs (its log lines carry it)."""
    return NODE_NAMES.get(proc.name, proc.name)


def offered(ros, kind, name):
    if kind == "topic":
        return any(n == name for n, _ in ros.node.get_topic_names_and_types())
    return any(n == name for n, _ in ros.node.get_service_names_and_types())


@pytest.mark.parametrize("case", list(CASES))
def test_every_node_runs_on_a_robot_description_string(ros, tmp_path, case):
    text, extra = CASES[case]
    params = {"robot": "no/such/file.yaml", "robot_description": text, **extra}   # the string wins
    params_file = tmp_path / "params.yaml"
    params_file.write_text(yaml.safe_dump({"/**": {"ros__parameters": params}}))
    model = load_robot_source(robot_description=text, tip_link=extra.get("tip_link", ""),
                              xacro_arguments=extra.get("xacro_arguments", "")).model
    nodes = installed_nodes()
    assert set(OFFERS) <= set(nodes)
    for name in nodes:
        ros.start(name, ros_args=["--params-file", str(params_file)])
    for name, (kind, interface) in OFFERS.items():
        ros.spin_until(lambda kind=kind, interface=interface: offered(ros, kind, interface), 60.0,
                       f"{name}'s {interface}")
    # Every node up, read from its own log (each ends its start-up with "<robot>: ..."; the graph
    # of the domain may still list an earlier case's names): one stopped while still starting
    # exits 128 + SIGINT ("the node did not run"), which the teardown rightly fails.
    for p in ros.processes:
        ros.spin_until(lambda p=p: f"] [{node_name(p)}]: {model.name}: " in p.log(), 60.0,
                       f"{p.name} to finish its start-up")
    # The nodes run the robot of the string: FK of a joint state matches the model's.
    q = np.linspace(0.1, 0.3, model.n)
    client = ros.node.create_client(ComputeFK, "/compute_fk")
    response = ros.call(client, ComputeFK.Request(robot_state=JointState(
        name=model.joint_names, position=q.tolist())))
    assert response.error_code.val == ErrorCode.SUCCESS, response.message
    assert list(response.joint_names) == model.joint_names
    np.testing.assert_allclose(transform_from_pose(response.pose_stamped[0].pose), model.fk(q), atol=1e-12)
    for p in ros.processes:
        assert p.alive(), f"{p.name} stopped:\n{p.log()}"


def test_nodes_wait_for_the_robot_description_topic(ros):
    text = (ROBOTS / "rrp_arm.urdf.xacro").read_text()
    proc = ros.start("fk_publisher", {"robot": "no/such/file.yaml",
                                      "robot_description_topic": "/robot_description"})
    ros.spin_until(lambda: "waiting for the robot's URDF on /robot_description" in proc.log(), 30.0,
                   "the waiting message")
    assert proc.alive()
    publisher = ros.node.create_publisher(String, "/robot_description", LATCHED)
    publisher.publish(String(data=text))      # latched: fk_publisher may subscribe after this
    client = ros.node.create_client(ComputeFK, "/compute_fk")
    response = ros.call(client, ComputeFK.Request(robot_state=JointState(
        name=["joint_1", "joint_2", "joint_3"], position=[0.0, 0.0, 0.0])), timeout=40.0)
    assert response.error_code.val == ErrorCode.SUCCESS, response.message
    np.testing.assert_allclose(response.pose_stamped[0].pose.position.z, 0.35, atol=1e-12)


def test_waiting_for_the_topic_gives_up_with_a_clear_message(ros):
    proc = ros.start("ik_server", {"robot_description_topic": "/nobody_publishes_this",
                                   "robot_description_timeout": 2.0})
    assert proc.popen.wait(timeout=40) == 2
    assert "nothing received on /nobody_publishes_this within 2 s" in proc.log()
