"""fk_publisher's /tf and /tf_static, as robot_state_publisher publishes them.

A real fk_publisher process gets joint states from this test; the test composes base → tip from
the transforms received, walking child → parent as a tf2 buffer does, and compares with FK.
"""
import numpy as np
import pytest
import yaml
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from robot_samples import ROBOTS, sample
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from tf2_msgs.msg import TFMessage

from arm_kinematics import RobotModel
from arm_kinematics.robot_files import load_robot_source
from arm_ros.conversions import transform_from_pose

RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


def matrix(transform):
    """4×4 of a geometry_msgs/Transform (through the Pose conversion the suite already tests)."""
    from geometry_msgs.msg import Pose
    pose = Pose()
    t = transform.translation
    pose.position.x, pose.position.y, pose.position.z = t.x, t.y, t.z
    pose.orientation = transform.rotation
    return transform_from_pose(pose)


def lookup(edges, target, source):
    """^target_source T from {child: (parent, T)}: both walk up to their common ancestor."""
    def to_root(frame):
        T = np.eye(4)
        while frame in edges:
            parent, edge = edges[frame]
            T = edge @ T
            frame = parent
        return frame, T

    root_t, root_T_target = to_root(target)
    root_s, root_T_source = to_root(source)
    assert root_t == root_s, f"{target} (root {root_t}) and {source} (root {root_s}) are not connected"
    return np.linalg.inv(root_T_target) @ root_T_source


def tool_rotated_puma(tmp_path):
    """The PUMA 560 with a tool frame that is neither identity nor a pure translation."""
    tree = yaml.safe_load((ROBOTS / "puma560.yaml").read_text())
    tree["tool"] = {"xyz": [0.01, -0.02, 0.15], "rpy": [0.3, -0.2, 0.5]}
    path = tmp_path / "puma_tool.yaml"
    path.write_text(yaml.safe_dump(tree))
    return str(path)


@pytest.mark.parametrize("robot", ["puma_tool", "stanford.yaml", "ur5.urdf"])
def test_tf_composes_to_fk(ros, tmp_path, robot):
    path = tool_rotated_puma(tmp_path) if robot == "puma_tool" else str(ROBOTS / robot)
    params = {"robot": path}
    if robot.endswith(".urdf"):
        params["tip_link"] = "tool0"
    model = load_robot_source(path, tip_link=params.get("tip_link", "")).model
    assert not np.allclose(model.N_T_T[:3, :3], np.eye(3)) or robot != "puma_tool"
    ros.start("fk_publisher", params)
    tf = []
    ros.node.create_subscription(TFMessage, "/tf", tf.append, RELIABLE)
    joints = ros.node.create_publisher(JointState, "/joint_states", RELIABLE)
    ros.wait_for_subscriber(joints, timeout=30.0)
    # /tf_static is latched: a subscriber that joins late still gets it.
    static, description = [], []
    ros.node.create_subscription(TFMessage, "/tf_static", static.append, LATCHED)
    ros.node.create_subscription(String, "/robot_description", description.append, LATCHED)
    ros.spin_until(lambda: static and description, 20.0, "/tf_static and /robot_description")

    rng = np.random.default_rng(11)
    for k, q in enumerate(sample(model, rng, 4)):
        msg = JointState(name=model.joint_names, position=q.tolist())
        msg.header.stamp.sec, msg.header.stamp.nanosec = 1000 + k, 250_000_000

        def answered(msg=msg):
            return [m for m in tf if m.transforms and m.transforms[0].header.stamp == msg.header.stamp]
        ros.spin_until(lambda msg=msg: answered() or joints.publish(msg), 20.0, f"/tf of joint state {k}")
        message = answered()[0]
        assert len(message.transforms) == model.n, "one transform per moving joint"
        for t in message.transforms:    # every one stamped with the joint state's stamp
            assert (t.header.stamp.sec, t.header.stamp.nanosec) == (1000 + k, 250_000_000)
        edges = {t.child_frame_id: (t.header.frame_id, matrix(t.transform))
                 for m in (static[-1], message) for t in m.transforms}
        np.testing.assert_allclose(lookup(edges, model.base_frame, model.tool_frame), model.fk(q),
                                   atol=1e-9)
        if not robot.endswith(".urdf"):
            for i in range(1, model.n + 1):
                np.testing.assert_allclose(lookup(edges, model.base_frame, f"link_{i}"),
                                           model.fk(q, f"link_{i}"), atol=1e-9)
    # The published description names the same links the transforms do.
    published = RobotModel.from_urdf(description[-1].data, model.base_frame, model.tool_frame)
    frames = {c for c in edges} | {p for p, _ in edges.values()}
    for name in (model.base_frame, model.tool_frame):
        assert name in frames
    np.testing.assert_allclose(published.fk(q), model.fk(q), atol=1e-9)
