"""The arm without meshes: marker geometry matches the model's FK, as a builder and as a node."""
import numpy as np
import pytest
from robot_samples import ROBOT_FILES, load, sample
from sensor_msgs.msg import JointState
from visualization_msgs.msg import Marker, MarkerArray

from arm_kinematics import RobotModel
from arm_kinematics.markers import arm_primitives
from arm_kinematics.quaternions import matrix_from_quaternion_wxyz


def origins(model, q):
    frames = model.link_frames(q)
    return [T[:3, 3] for T in frames] + [model.fk(q)[:3, 3]]


@pytest.mark.parametrize("path", ROBOT_FILES)
def test_spheres_sit_on_the_link_origins_and_cylinders_join_them(path):
    model = load(path)
    rng = np.random.default_rng(13)
    for q in sample(model, rng, 5):
        prims = arm_primitives(model, q, link_radius=0.01)
        spheres = [p.B_P_T[:3, 3] for p in prims if p.kind == "sphere"]
        np.testing.assert_allclose(spheres, origins(model, q), atol=1e-12)
        points = origins(model, q)
        expected = [(a, b) for a, b in zip(points[:-1], points[1:], strict=True)
                    if np.linalg.norm(b - a) > 1e-9]
        cylinders = [p for p in prims if p.kind == "cylinder"]
        assert len(cylinders) == len(expected)
        for c, (a, b) in zip(cylinders, expected, strict=True):
            half = 0.5 * c.scale_xyz[2] * c.B_P_T[:3, 2]
            np.testing.assert_allclose(c.B_P_T[:3, 3] - half, a, atol=1e-12)
            np.testing.assert_allclose(c.B_P_T[:3, 3] + half, b, atol=1e-12)
            assert c.scale_xyz[:2] == (0.02, 0.02)
        T = model.fk(q)
        arrows = [p for p in prims if p.kind == "arrow"]
        for axis, arrow in enumerate(arrows):   # arrow x axis = tool x, y, z
            np.testing.assert_allclose(arrow.B_P_T[:3, 0], T[:3, axis], atol=1e-12)
            np.testing.assert_allclose(arrow.B_P_T[:3, 3], T[:3, 3], atol=1e-12)


def test_node_publishes_markers_at_the_fk_origins_of_the_joint_state(ros, robot_path):
    path = robot_path("puma560")
    model = RobotModel.from_yaml(path)
    q = np.array([0.3, -0.6, 0.4, 0.2, -0.5, 0.7])
    ros.start("robot_markers", {"robot": path, "max_rate": 0.0})
    received = []
    ros.node.create_subscription(MarkerArray, "/robot_markers", received.append, 10)
    from arm_ros.common import RELIABLE
    pub = ros.node.create_publisher(JointState, "/joint_states", RELIABLE)
    ros.wait_for_subscriber(pub)
    state = JointState(name=model.joint_names, position=q.tolist())

    def sent_and_received():
        pub.publish(state)
        return bool(received)

    ros.spin_until(sent_and_received, 30.0, "a MarkerArray on /robot_markers")
    assert received[-1].markers[0].action == Marker.DELETEALL
    markers = [m for m in received[-1].markers if m.action == Marker.ADD]
    spheres = [m for m in markers if m.type == Marker.SPHERE]
    assert all(m.header.frame_id == model.base_frame for m in markers)
    np.testing.assert_allclose([[m.pose.position.x, m.pose.position.y, m.pose.position.z] for m in spheres],
                               origins(model, q), atol=1e-9)
    assert len({(m.ns, m.id) for m in markers}) == len(markers), "unique (ns, id): RViz keeps them all"
    arrows = [m for m in markers if m.type == Marker.ARROW]
    o = arrows[2].pose.orientation
    R = matrix_from_quaternion_wxyz([o.w, o.x, o.y, o.z])
    np.testing.assert_allclose(R[:, 0], model.fk(q)[:3, 2], atol=1e-9)   # the z arrow = tool z
