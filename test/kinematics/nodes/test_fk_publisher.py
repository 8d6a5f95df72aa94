"""fk_publisher as a real process next to a real sim_driver: topics, /compute_fk, bad input."""
import numpy as np
import pinocchio as pin
import pytest
from arm_interfaces.msg import ErrorCode
from arm_interfaces.srv import ComputeFK
from geometry_msgs.msg import PoseArray, PoseStamped, TwistStamped
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from robot_samples import N_T_T, S_B_T
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from arm_kinematics import RobotModel
from arm_ros.conversions import transform_from_pose

RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


@pytest.fixture
def puma(robot_path):
    return robot_path("puma560"), RobotModel.from_yaml(robot_path("puma560"))


def test_tool_pose_and_compute_fk_follow_the_driver(ros, puma):
    path, model = puma
    ros.start("sim_driver", {"robot": path, "publish_rate": 100.0})
    ros.start("fk_publisher", {"robot": path})
    poses, states, twists, links = [], [], [], []
    ros.node.create_subscription(PoseStamped, "/tool_pose", poses.append, RELIABLE)
    ros.node.create_subscription(TwistStamped, "/tool_twist", twists.append, RELIABLE)
    ros.node.create_subscription(PoseArray, "/link_poses", links.append, RELIABLE)
    ros.node.create_subscription(JointState, "/joint_states", states.append, RELIABLE)
    commands = ros.node.create_publisher(JointState, "/joint_commands", RELIABLE)
    ros.spin_until(lambda: len(poses) >= 3, 30.0, "/tool_pose")
    ros.wait_for_subscriber(commands)

    target = np.array([0.5, -0.4, 0.3, 0.8, -0.6, 1.1])
    commands.publish(JointState(name=model.joint_names, position=target.tolist()))
    ros.spin_until(lambda: states and np.allclose(states[-1].position, target, atol=1e-9) and poses
                   and np.allclose(transform_from_pose(poses[-1].pose), model.fk(target), rtol=0, atol=1e-12),
                   20.0, "/tool_pose at the commanded configuration")
    assert poses[-1].header.frame_id == model.base_frame
    # Each twist is J(q) q̇ of the joint state with the same stamp: check those taken while moving.
    by_stamp = {(m.header.stamp.sec, m.header.stamp.nanosec): m for m in states}
    checked = 0
    for twist in twists:
        state = by_stamp.get((twist.header.stamp.sec, twist.header.stamp.nanosec))
        if state is None or not np.any(state.velocity):
            continue
        v = twist.twist
        expected = model.jacobian(np.array(state.position)) @ np.array(state.velocity)
        np.testing.assert_allclose([v.linear.x, v.linear.y, v.linear.z, v.angular.x, v.angular.y,
                                    v.angular.z], expected, atol=1e-12)
        checked += 1
    assert checked >= 3, "twists of the moving arm were published and checked"
    np.testing.assert_allclose(len(links[-1].poses), model.n + 1)
    np.testing.assert_allclose(transform_from_pose(links[-1].poses[3]), model.fk(target, "link_3"),
                               atol=1e-12)

    client = ros.node.create_client(ComputeFK, "/compute_fk")
    request = ComputeFK.Request(fk_link_names=["link_2", "tool", "wrist"], frame_id="link_1",
                                compute_jacobian=True)
    request.robot_state = JointState(name=model.joint_names, position=[0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
    response = ros.call(client, request)
    assert response.error_code.val == ErrorCode.SUCCESS, response.message
    q = np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
    B_1_T = model.fk(q, "link_1")
    for name, pose in zip(["link_2", "tool", "wrist"], response.pose_stamped, strict=True):
        expected = np.linalg.inv(B_1_T) @ model.fk(q, name)
        np.testing.assert_allclose(transform_from_pose(pose.pose), expected, atol=1e-12)
    J = np.array(response.jacobians).reshape(3, 6, model.n)
    np.testing.assert_allclose(J[1], model.jacobian(q, frame="link_1", tip="tool"), atol=1e-12)

    # Empty robot_state = the latest joint state.
    response = ros.call(client, ComputeFK.Request())
    assert response.error_code.val == ErrorCode.SUCCESS
    latest = transform_from_pose(response.pose_stamped[0].pose)
    np.testing.assert_allclose(latest, model.fk(target), atol=1e-12)


def test_compute_fk_errors_name_the_field(ros, puma):
    path, model = puma
    ros.start("fk_publisher", {"robot": path})
    client = ros.node.create_client(ComputeFK, "/compute_fk")
    r = ros.call(client, ComputeFK.Request())
    assert r.error_code.val == ErrorCode.INVALID_ROBOT_STATE and "joint_states" in r.message
    state = JointState(name=model.joint_names, position=[0.0] * 6)
    r = ros.call(client, ComputeFK.Request(robot_state=state, fk_link_names=["link_99"]))
    assert r.error_code.val == ErrorCode.INVALID_LINK_NAME and "link_99" in r.message
    r = ros.call(client, ComputeFK.Request(robot_state=state, frame_id="nowhere"))
    assert r.error_code.val == ErrorCode.FRAME_TRANSFORM_FAILURE and "nowhere" in r.message
    short = JointState(name=model.joint_names[:5], position=[0.0] * 5)
    r = ros.call(client, ComputeFK.Request(robot_state=short))
    assert r.error_code.val == ErrorCode.INVALID_ROBOT_STATE and model.joint_names[5] in r.message


def test_bad_joint_states_give_no_output_and_no_crash(ros, puma):
    """Bad /joint_states are skipped with a warning. No fixed wait: a good state published after
    them comes out as the first and only /tool_pose, so the bad ones (delivered in order before
    it) produced nothing."""
    path, model = puma
    proc = ros.start("fk_publisher", {"robot": path})
    poses, descriptions = [], []
    tool_poses = ros.node.create_subscription(PoseStamped, "/tool_pose", poses.append, RELIABLE)
    ros.node.create_subscription(String, "/robot_description", descriptions.append, LATCHED)
    states = ros.node.create_publisher(JointState, "/joint_states", RELIABLE)
    ros.wait_for_subscriber(states)
    ros.spin_until(lambda: tool_poses.get_publisher_count() > 0, 20.0, "the /tool_pose publisher")
    ros.spin_until(lambda: descriptions, 20.0, "/robot_description (transient local)")
    urdf_model = pin.buildModelFromXML(descriptions[0].data)
    assert urdf_model.nq == model.n
    names = model.joint_names
    for bad in (JointState(name=["nope"] + names[1:], position=[0.0] * 6),
                JointState(name=names[:5], position=[0.0] * 5),
                JointState(name=names, position=[0.0] * 5),
                JointState(name=names, position=[float("nan")] + [0.0] * 5)):
        states.publish(bad)
    good = np.array([0.3, -0.2, 0.1, 0.4, -0.5, 0.6])
    states.publish(JointState(name=names, position=good.tolist()))
    ros.spin_until(lambda: poses, 20.0, "/tool_pose after a good joint state")
    assert len(poses) == 1 and proc.alive()
    np.testing.assert_allclose(transform_from_pose(poses[0].pose), model.fk(good), rtol=0, atol=1e-12)
    # the warning is throttled (2 s): the first bad state's is the one logged
    warning = f"ignored /joint_states: unknown joint 'nope' (model joints: {', '.join(names)})"
    assert any(line.endswith(warning) for line in proc.log().splitlines()), proc.log()


def test_station_and_turned_tool_in_poses_and_compute_fk(ros, station_robot_path):
    """/tool_pose carries the turned tool ^N_T T and /compute_fk answers in the station {S}
    through ^S_B T; both matrices are typed by hand in robot_samples."""
    model = RobotModel.from_yaml(station_robot_path)
    ros.start("fk_publisher", {"robot": station_robot_path})
    poses = []
    tool_poses = ros.node.create_subscription(PoseStamped, "/tool_pose", poses.append, RELIABLE)
    states = ros.node.create_publisher(JointState, "/joint_states", RELIABLE)
    ros.wait_for_subscriber(states)
    ros.spin_until(lambda: tool_poses.get_publisher_count() > 0, 20.0, "the /tool_pose publisher")
    q = np.array([0.4, -0.9, 0.3, 0.6, -0.8, 1.2])
    state = JointState(name=model.joint_names, position=q.tolist())
    state.header.stamp.sec = 77
    # Re-sent until its /tool_pose comes back (by stamp): a state published while fk_publisher's
    # reader has not matched this writer yet is lost, and at load 4 that window is long.
    ros.spin_until(lambda: any(p.header.stamp.sec == 77 for p in poses) or states.publish(state), 20.0,
                   "/tool_pose of the published state")
    poses = [p for p in poses if p.header.stamp.sec == 77]
    B_W_T = model.fk(q, "wrist")
    np.testing.assert_allclose(transform_from_pose(poses[-1].pose), B_W_T @ N_T_T, rtol=0, atol=1e-12)

    client = ros.node.create_client(ComputeFK, "/compute_fk")
    request = ComputeFK.Request(fk_link_names=["tool", "link_3", "base"], frame_id="station")
    request.robot_state = JointState(name=model.joint_names, position=q.tolist())
    r = ros.call(client, request)
    assert r.error_code.val == ErrorCode.SUCCESS, r.message
    expected = [S_B_T @ B_W_T @ N_T_T, S_B_T @ model.fk(q, "link_3"), S_B_T]
    for name, pose, T in zip(request.fk_link_names, r.pose_stamped, expected, strict=True):
        assert pose.header.frame_id == "station"
        np.testing.assert_allclose(transform_from_pose(pose.pose), T, rtol=0, atol=1e-12, err_msg=name)


def test_station_with_a_jacobian_is_refused_and_the_node_lives(ros, puma):
    """Issue 22: compute_jacobian for the station frame killed fk_publisher (the Jacobian's
    ValueError escaped the service). {S} is fixed to the base: it has no Jacobian to give."""
    path, model = puma
    proc = ros.start("fk_publisher", {"robot": path})
    client = ros.node.create_client(ComputeFK, "/compute_fk")
    q = np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
    state = JointState(name=model.joint_names, position=q.tolist())
    for frame_id in ("", "station", "link_2"):
        r = ros.call(client, ComputeFK.Request(robot_state=state, fk_link_names=["tool", "station"],
                                               frame_id=frame_id, compute_jacobian=True))
        assert r.error_code.val == ErrorCode.INVALID_LINK_NAME, r.message
        assert r.message.startswith("fk_link_names[1]: 'station'") and "compute_jacobian" in r.message
        assert not r.pose_stamped and not r.jacobians, "nothing half-answered"
    r = ros.call(client, ComputeFK.Request(robot_state=state, fk_link_names=["station", "tool"]))
    assert r.error_code.val == ErrorCode.SUCCESS, "without a Jacobian the station pose is answered"
    np.testing.assert_allclose(transform_from_pose(r.pose_stamped[0].pose), model.B_S_T, atol=1e-12)
    r = ros.call(client, ComputeFK.Request(robot_state=state, frame_id="station", compute_jacobian=True))
    assert r.error_code.val == ErrorCode.SUCCESS and proc.alive(), r.message
    np.testing.assert_allclose(np.reshape(r.jacobians, (6, model.n)),
                               model.jacobian(q, frame="station", tip="tool"), atol=1e-12)


def test_publish_link_poses_set_at_run_time_acts(ros, puma):
    """A run-time parameter change acts (it used to be read once at start-up and then ignored):
    with publish_link_poses false a joint state gives /tf but no /link_poses; set back to true,
    the next one gives both. /link_poses is one writer: had the first state produced one, it
    would have arrived before the second's."""
    from service_probes import get_parameters, set_parameters, value_of
    from tf2_msgs.msg import TFMessage
    path, model = puma
    ros.start("fk_publisher", {"robot": path})
    links, tf = [], []
    ros.node.create_subscription(PoseArray, "/link_poses", links.append, RELIABLE)
    ros.node.create_subscription(TFMessage, "/tf", tf.append, RELIABLE)
    states = ros.node.create_publisher(JointState, "/joint_states", RELIABLE)
    ros.wait_for_subscriber(states)

    def publish_until(stamp_sec, received, what):
        state = JointState(name=model.joint_names, position=[0.1 * stamp_sec] * 6)
        state.header.stamp.sec = stamp_sec
        ros.spin_until(lambda: any(stamps_sec(m) == stamp_sec for m in received) or states.publish(state),
                       20.0, what)

    def set_link_poses(value):
        result, = set_parameters(ros, "forward_kinematics", {"publish_link_poses": value_of("bool", value)})
        assert result.successful, result.reason
        read_back = get_parameters(ros, "forward_kinematics", ["publish_link_poses"])
        assert read_back["publish_link_poses"] is value

    set_link_poses(False)
    publish_until(1, tf, "/tf of the first state")
    set_link_poses(True)
    publish_until(2, links, "/link_poses of the second state")
    assert not any(stamps_sec(m) == 1 for m in links), "publish_link_poses false still published"


def stamps_sec(msg):
    header = msg.transforms[0].header if hasattr(msg, "transforms") else msg.header
    return header.stamp.sec


def test_pose_from_transform_is_the_textbook_quaternion():
    """conversions.pose_from_transform (plain floats, no input check: fk_publisher's hot path)
    equals quaternions.quaternion_wxyz_from_matrix, also near 180° turns where Shepperd's
    method switches branches."""
    from arm_kinematics.quaternions import matrix_from_quaternion_wxyz, quaternion_wxyz_from_matrix
    from arm_ros.conversions import pose_from_transform
    rng = np.random.default_rng(7)
    for k in range(3000):
        q_wxyz = rng.normal(size=4)
        q_wxyz[:k % 4] *= 1e-9 if k % 3 == 0 else 1.0      # near-π turns about every axis
        q_wxyz /= np.linalg.norm(q_wxyz)
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = matrix_from_quaternion_wxyz(q_wxyz), rng.normal(size=3)
        pose = pose_from_transform(T)
        o = pose.orientation
        np.testing.assert_allclose([o.w, o.x, o.y, o.z], quaternion_wxyz_from_matrix(T[:3, :3]),
                                   rtol=0, atol=1e-15)
        assert [pose.position.x, pose.position.y, pose.position.z] == T[:3, 3].tolist()


def test_transform_from_pose_is_the_quaternion_formula_and_names_bad_fields():
    import pytest
    from geometry_msgs.msg import Pose

    from arm_kinematics.quaternions import matrix_from_quaternion_wxyz
    from arm_ros.conversions import PoseError
    rng = np.random.default_rng(31)
    for _ in range(200):
        q_wxyz = rng.normal(size=4)
        q_wxyz /= np.linalg.norm(q_wxyz)
        p = rng.normal(size=3)
        pose = Pose()
        pose.position.x, pose.position.y, pose.position.z = p.tolist()
        o = pose.orientation
        o.w, o.x, o.y, o.z = (q_wxyz * (1.0 + 5e-7)).tolist()          # renormalised within 1e-6
        T = transform_from_pose(pose)
        assert np.abs(T[:3, :3] - matrix_from_quaternion_wxyz(q_wxyz)).max() < 1e-14
        assert np.array_equal(T[:3, 3], p) and np.array_equal(T[3], [0.0, 0.0, 0.0, 1.0])
    for attr, value, match in (("position.y", float("nan"), "target.position is not finite"),
                               ("orientation.z", float("inf"), "target.orientation is not finite"),
                               ("orientation.w", 2.0, "unit quaternion")):
        pose = Pose()
        part, name = attr.split(".")
        setattr(getattr(pose, part), name, value)
        with pytest.raises(PoseError, match=match):
            transform_from_pose(pose, "target")


def test_max_rate_caps_the_updates_and_zero_answers_every_state(ros, puma):
    """max_rate (robot_state_publisher's publish_frequency): at most max_rate updates per second
    of the node's own time, whatever the state rate. The node's work lies between the first
    state the test sent and the last pose it received, so that span bounds the count on any
    machine load. Set to 0 at run time, each state gets its pose again."""
    import time

    from service_probes import set_parameters, value_of
    path, model = puma
    rate = 20.0
    ros.start("fk_publisher", {"robot": path, "max_rate": rate})
    poses = []
    ros.node.create_subscription(PoseStamped, "/tool_pose", lambda m: poses.append((time.monotonic(), m)),
                                 RELIABLE)
    states = ros.node.create_publisher(JointState, "/joint_states", RELIABLE)
    ros.wait_for_subscriber(states)
    state = JointState(name=model.joint_names, position=[0.1] * 6)
    first = time.monotonic()
    for k in range(1, 601):          # 600 states, one every 2 ms or slower (200 Hz and less)
        state.header.stamp.sec = k
        states.publish(state)
        due = first + 0.002 * k
        ros.spin_until(lambda due=due: time.monotonic() >= due, 10.0, "the next state's time")
    ros.spin_until(lambda: poses and time.monotonic() - poses[-1][0] > 0.5, 30.0, "the poses to stop")
    span = poses[-1][0] - first
    assert 2 <= len(poses) <= rate * span + 1, f"{len(poses)} poses in {span:.2f} s at max_rate {rate:g}"

    result, = set_parameters(ros, "forward_kinematics", {"max_rate": value_of("double", 0.0)})
    assert result.successful, result.reason
    for k in (1001, 1002, 1003):
        state.header.stamp.sec = k
        ros.spin_until(lambda k=k: any(m.header.stamp.sec == k for _, m in poses) or states.publish(state),
                       20.0, f"the pose of state {k}")
