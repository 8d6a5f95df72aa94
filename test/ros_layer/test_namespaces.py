"""Many arms on one machine (issue 20): every name of a suite moves with its namespace.

Two suites started as a user would (`arm_bringup --namespace left --frame-prefix left/`, and the
same for right) share nothing but the global /tf, /tf_static, /parameter_events and /rosout: a
goal sent to the left controller moves the left arm only, and each arm's frames carry its prefix.
"""
from builtin_interfaces.msg import Duration
from control_msgs.action import FollowJointTrajectory
from rclpy.action import ActionClient
from sensor_msgs.msg import JointState
from tf2_msgs.msg import TFMessage
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from arm_ros.common import RELIABLE

NODES = "sim_driver,fk_publisher,arm_controller"
SHARED = {"/tf", "/tf_static", "/parameter_events", "/rosout"}
GOAL = [0.3, -0.2, 0.25]          # planar_3r, rad


def start_suite(ros, robot_path, side):
    return ros.start("arm_bringup", args=["--nodes", NODES, "--robot", robot_path("planar_3r"),
                                          "--namespace", side, "--frame-prefix", f"{side}/"])


def outside_names(ros):
    """{node: [names]} of each suite node's publishers, subscriptions and services that lie
    outside its own namespace (and are not the shared /tf, /tf_static, ...). Asked per node: the
    graph of the domain may still list endpoints of an earlier test's nodes for a while."""
    node = ros.node

    def suite_nodes():
        return [(name, ns) for name, ns in node.get_node_names_and_namespaces() if ns in ("/left", "/right")]
    ros.spin_until(lambda: len(suite_nodes()) == 2 * len(NODES.split(",")), 30.0,
                   "every node of both suites on the graph")
    suites = suite_nodes()
    outside = {}
    for name, ns in suites:
        names = [n for query in (node.get_publisher_names_and_types_by_node,
                                 node.get_subscriber_names_and_types_by_node,
                                 node.get_service_names_and_types_by_node)
                 for n, _ in query(name, ns)]
        wrong = sorted(n for n in names if not n.startswith(ns + "/") and n not in SHARED)
        if wrong:
            outside[f"{ns}/{name}"] = wrong
    return outside


class Watch:
    """The newest joint state of each arm and every frame seen on /tf."""

    def __init__(self, ros):
        self.states = {"left": [], "right": []}
        self.frames = set()
        for side in self.states:
            ros.node.create_subscription(JointState, f"/{side}/joint_states",
                                         self.states[side].append, RELIABLE)
        ros.node.create_subscription(TFMessage, "/tf", self.on_tf, 100)

    def on_tf(self, msg):
        self.frames.update(t.child_frame_id for t in msg.transforms)
        self.frames.update(t.header.frame_id for t in msg.transforms)


def test_two_suites_in_two_namespaces_share_only_tf_and_a_goal_moves_one_arm(ros, robot_path):
    for side in ("left", "right"):
        start_suite(ros, robot_path, side)
    watch = Watch(ros)
    ros.spin_until(lambda: all(len(s) > 5 for s in watch.states.values()), 60.0,
                   "/left/joint_states and /right/joint_states")
    ros.spin_until(lambda: {"left/link_1", "right/link_1"} <= watch.frames, 30.0,
                   "each arm's prefixed frames on /tf")
    assert not {f for f in watch.frames if not f.startswith(("left/", "right/"))}, watch.frames

    action = ActionClient(ros.node, FollowJointTrajectory, "/left/arm_controller/follow_joint_trajectory")
    ros.spin_until(lambda: action.server_is_ready(), 30.0, "the left controller's action server")
    assert not outside_names(ros), "names of a suite outside its namespace"

    right_before = list(watch.states["right"][-1].position)
    point = JointTrajectoryPoint(positions=GOAL, time_from_start=Duration(sec=1))
    goal = FollowJointTrajectory.Goal(trajectory=JointTrajectory(
        joint_names=["joint_1", "joint_2", "joint_3"], points=[point]))
    sent = action.send_goal_async(goal)
    ros.spin_until(sent.done, 30.0, "the goal to be accepted")
    assert sent.result().accepted
    done = sent.result().get_result_async()
    ros.spin_until(done.done, 60.0, "the left goal's result")
    assert done.result().result.error_code == FollowJointTrajectory.Result.SUCCESSFUL, \
        done.result().result.error_string
    n_left = len(watch.states["left"])
    ros.spin_until(lambda: len(watch.states["left"]) > n_left + 2, 20.0, "left states after the goal")
    left_after = watch.states["left"][-1].position
    assert max(abs(a - b) for a, b in zip(left_after, GOAL, strict=True)) < 0.01
    right_after = watch.states["right"][-1].position
    assert max(abs(a - b) for a, b in zip(right_after, right_before, strict=True)) < 1e-4


def test_a_node_remapped_into_a_namespace_publishes_there(ros, robot_path):
    ros.start("sim_driver", {"robot": robot_path("planar_3r")}, ros_args=["-r", "__ns:=/left"])
    seen = []
    ros.node.create_subscription(JointState, "/left/joint_states", seen.append, RELIABLE)
    ros.spin_until(lambda: len(seen) >= 3, 30.0, "/left/joint_states")
    topics = {n for n, _ in ros.node.get_topic_names_and_types()}
    assert "/joint_states" not in topics
