"""trajectory_server as a real process: /plan_trajectory answers and its errors."""
import time

import numpy as np
import pytest
from arm_interfaces.msg import ErrorCode
from arm_interfaces.srv import PlanTrajectory
from geometry_msgs.msg import PoseStamped
from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectoryPoint

from arm_kinematics import RobotModel
from arm_ros.conversions import pose_from_transform


@pytest.fixture
def planner(ros, robot_path):
    path = robot_path("puma560")
    ros.start("trajectory_server", {"robot": path})
    return RobotModel.from_yaml(path), ros.node.create_client(PlanTrajectory, "/plan_trajectory")


def seconds(duration):
    return duration.sec + duration.nanosec * 1e-9


def request_from(model, start, *waypoints, **fields):
    request = PlanTrajectory.Request(**fields)
    request.start_state = JointState(name=model.joint_names, position=list(start))
    request.joint_waypoints = [JointTrajectoryPoint(positions=list(w)) for w in waypoints]
    return request


def test_ruckig_plan_reaches_the_goal_within_the_limits(ros, planner):
    model, client = planner
    start, goal = np.zeros(6), np.array([0.5, -0.3, 0.4, 1.0, -0.5, 0.8])
    r = ros.call(client, request_from(model, start, goal, sample_period=0.005))
    assert r.error_code.val == ErrorCode.SUCCESS, r.message
    traj = r.trajectory
    assert traj.header.stamp.sec == 0 and traj.header.stamp.nanosec == 0
    assert traj.joint_names == model.joint_names
    P = np.array([p.positions for p in traj.points])
    V = np.array([p.velocities for p in traj.points])
    A = np.array([p.accelerations for p in traj.points])
    t = np.array([seconds(p.time_from_start) for p in traj.points])
    np.testing.assert_allclose(P[0], start, atol=1e-12)
    np.testing.assert_allclose(P[-1], goal, atol=1e-9)
    np.testing.assert_allclose(V[-1], 0.0, atol=1e-9)
    assert abs(t[-1] - r.duration) < 1e-9 and np.all(np.diff(t) > 0)
    assert np.all(np.abs(V) <= model.velocity_limits * (1 + 1e-9))
    assert np.all(np.abs(A) <= model.acceleration_limits * (1 + 1e-9))


def test_flat_samples_are_the_points_in_one_array(ros, planner):
    model, client = planner
    start, goal = np.zeros(6), np.array([0.5, -0.3, 0.4, 1.0, -0.5, 0.8])
    points = ros.call(client, request_from(model, start, goal, method="lspb"))
    flat = ros.call(client, request_from(model, start, goal, method="lspb", flat_samples=True))
    assert points.error_code.val == flat.error_code.val == ErrorCode.SUCCESS, flat.message
    assert flat.trajectory.points == [] and len(points.samples) == 0
    assert flat.trajectory.joint_names == model.joint_names and flat.duration == points.duration
    rows = np.array(flat.samples).reshape(-1, 1 + 3 * model.n)
    expected = np.array([[seconds(p.time_from_start), *p.positions, *p.velocities, *p.accelerations]
                         for p in points.trajectory.points])
    # time_from_start is rounded to whole nanoseconds in the points; the flat rows are exact.
    np.testing.assert_allclose(rows[:, 0], expected[:, 0], rtol=0, atol=1e-9)
    np.testing.assert_array_equal(rows[:, 1:], expected[:, 1:])


def test_ruckig_is_no_slower_than_the_jerk_limited_quintic(ros, planner):
    # Ruckig honours the jerk limit; lspb and cubic have unbounded jerk, so only the quintic
    # (which the planner also fits within the jerk limit) is a like-for-like comparison.
    model, client = planner
    goal = [0.5, -0.3, 0.4, 1.0, -0.5, 0.8]
    durations = {}
    for method in ("ruckig", "cubic", "quintic", "lspb"):
        r = ros.call(client, request_from(model, np.zeros(6), goal, method=method))
        assert r.error_code.val == ErrorCode.SUCCESS, (method, r.message)
        durations[method] = r.duration
    assert durations["ruckig"] <= durations["quintic"] + 1e-9, durations


def test_default_start_is_the_latest_joint_state(ros, planner, robot_path):
    model, client = planner
    r = ros.call(client, PlanTrajectory.Request(joint_waypoints=[JointTrajectoryPoint(positions=[0.1] * 6)]))
    assert r.error_code.val == ErrorCode.START_STATE_INVALID and "joint_states" in r.message
    ros.start("sim_driver", {"robot": robot_path("puma560"), "initial_positions": [0.2] * 6})
    states = []
    ros.node.create_subscription(JointState, "/joint_states", states.append, 10)
    ros.spin_until(lambda: states, 20.0, "/joint_states")
    request = PlanTrajectory.Request(joint_waypoints=[JointTrajectoryPoint(positions=[0.1] * 6)])
    deadline = time.monotonic() + 20.0     # until the server has discovered the driver
    while time.monotonic() < deadline:
        r = ros.call(client, request)
        if r.error_code.val != ErrorCode.START_STATE_INVALID:
            break
        ros.executor.spin_once(timeout_sec=0.1)
    assert r.error_code.val == ErrorCode.SUCCESS, r.message
    np.testing.assert_allclose(r.trajectory.points[0].positions, [0.2] * 6, atol=1e-12)


def test_errors_name_the_field(ros, planner):
    model, client = planner
    outside = model.upper + 0.1
    r = ros.call(client, request_from(model, np.zeros(6), np.zeros(6), outside))
    assert r.error_code.val == ErrorCode.GOAL_STATE_INVALID and "1" in r.message, r.message
    r = ros.call(client, request_from(model, np.zeros(6), np.ones(6) * 0.1, method="warp_drive"))
    assert r.error_code.val == ErrorCode.INVALID_REQUEST and "method" in r.message
    r = ros.call(client, request_from(model, np.zeros(6), [0.1] * 5))
    assert r.error_code.val == ErrorCode.INVALID_REQUEST and "joint_waypoints[0]" in r.message
    far = np.clip(np.full(6, 1.0), model.lower, model.upper)
    r = ros.call(client, request_from(model, np.zeros(6), far, method="cubic", duration=0.05))
    assert r.error_code.val == ErrorCode.JOINT_LIMIT_VIOLATED, r.message
    r = ros.call(client, request_from(model, np.zeros(6), far, velocity_scaling=1.5))
    assert r.error_code.val == ErrorCode.INVALID_REQUEST and "velocity_scaling" in r.message


def test_cartesian_line_and_an_unreachable_goal(ros, planner):
    model, client = planner
    q0 = np.array([0.0, -0.6, 0.4, 0.0, 0.6, 0.0])
    T0 = model.fk(q0)
    T1 = T0.copy()
    T1[:3, 3] += [0.05, 0.05, -0.05]
    request = request_from(model, q0, method="cartesian_line", sample_period=0.02)
    request.pose_waypoints = [PoseStamped(pose=pose_from_transform(T1))]
    r = ros.call(client, request, timeout=60.0)
    assert r.error_code.val == ErrorCode.SUCCESS, r.message
    q_end = np.array(r.trajectory.points[-1].positions)
    np.testing.assert_allclose(model.fk(q_end), T1, atol=1e-6)
    far = T0.copy()
    far[:3, 3] = [3.0, 0.0, 0.0]    # 3 m away: beyond the PUMA's reach
    request.pose_waypoints = [PoseStamped(pose=pose_from_transform(far))]
    r = ros.call(client, request, timeout=60.0)
    assert r.error_code.val == ErrorCode.NO_IK_SOLUTION, r.message


def test_fast_points_equal_the_constructor_built_messages():
    """joint_trajectory_points skips the message constructors: it must build the same messages."""
    from builtin_interfaces.msg import Duration
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    from arm_control.nodes.trajectory_server import joint_trajectory_points
    rng = np.random.default_rng(3)
    times = np.array([0.0, 0.01, 0.9999999999, 1.5, 12.25])
    P, V, A = (rng.normal(size=(5, 6)) for _ in range(3))
    fast = joint_trajectory_points(times, P, V, A)
    for k, point in enumerate(fast):
        sec = int(np.floor(times[k]))
        nanosec = min(int(round((times[k] - sec) * 1e9)), 999_999_999)
        expected = JointTrajectoryPoint(positions=P[k].tolist(), velocities=V[k].tolist(),
                                        accelerations=A[k].tolist(),
                                        time_from_start=Duration(sec=sec, nanosec=nanosec))
        assert point == expected and repr(point) == repr(expected)
    message = JointTrajectory(points=fast)
    assert serialize_message(message) == serialize_message(JointTrajectory(points=[
        JointTrajectoryPoint(positions=p.positions.tolist(), velocities=p.velocities.tolist(),
                             accelerations=p.accelerations.tolist(), time_from_start=p.time_from_start)
        for p in fast]))
    assert joint_trajectory_points(np.zeros(0), np.zeros((0, 6)), np.zeros((0, 6)), np.zeros((0, 6))) == []


@pytest.mark.parametrize("fields", [{"method": "cubic", "acceleration_scaling": 1e-9},
                                    {"method": "ruckig", "sample_period": 1e-9},
                                    {"method": "lspb", "duration": 1e6}],
                         ids=["cubic-acceleration_scaling-1e-9", "ruckig-sample_period-1e-9",
                              "lspb-duration-1e6"])
def test_requests_implying_huge_sample_counts_are_refused_at_once(ros, planner, fields):
    """Issue 22: these never answered and grew without bound (1.2 GB in 12 s, 6.8 GB in 60 s).
    They are refused before sampling, naming sample_period and max_samples; the time to refuse
    (round trip, printed) is measured here, and the next request is answered."""
    model, client = planner
    start, goal = np.zeros(6), np.array([0.5, -0.3, 0.4, 1.0, -0.5, 0.8])
    ros.call(client, request_from(model, start, goal))          # discovery, caches: not timed
    began = time.monotonic()
    r = ros.call(client, request_from(model, start, goal, **fields))
    elapsed = time.monotonic() - began
    print(f"{fields}: refused in {elapsed * 1e3:.1f} ms round trip, "
          f"planning_time {r.planning_time * 1e3:.2f} ms")
    assert r.error_code.val == ErrorCode.INVALID_REQUEST, r.message
    assert r.message.startswith("sample_period: ") and "more than max_samples 20000" in r.message, r.message
    assert elapsed < 5.0 and not r.trajectory.points
    r = ros.call(client, request_from(model, start, goal))
    assert r.error_code.val == ErrorCode.SUCCESS
    np.testing.assert_allclose(r.trajectory.points[-1].positions, goal, atol=1e-9)


def test_max_samples_set_at_run_time_acts(ros, planner):
    from service_probes import get_parameters, set_parameters, value_of
    model, client = planner
    start, goal = np.zeros(6), np.array([0.5, -0.3, 0.4, 1.0, -0.5, 0.8])
    r = ros.call(client, request_from(model, start, goal))
    assert r.error_code.val == ErrorCode.SUCCESS and len(r.trajectory.points) > 50
    assert set_parameters(ros, "trajectory_planner", {"max_samples": value_of("integer", 50)})[0].successful
    assert get_parameters(ros, "trajectory_planner", ["max_samples"]) == {"max_samples": 50}
    r = ros.call(client, request_from(model, start, goal))
    assert r.error_code.val == ErrorCode.INVALID_REQUEST and "more than max_samples 50" in r.message
    r = ros.call(client, request_from(model, start, goal, sample_period=0.1))
    assert r.error_code.val == ErrorCode.SUCCESS and len(r.trajectory.points) <= 50
    result, = set_parameters(ros, "trajectory_planner", {"max_samples": value_of("integer", 0)})
    assert not result.successful, "below the declared range"


def test_max_samples_bounds_waypoint_counts_and_whole_cartesian_paths(ros, robot_path):
    """Every waypoint needs a sample, and every cartesian sample an IK solve: max_samples bounds
    the waypoint count and the whole cartesian path (each line gets what the earlier ones left),
    not just one segment."""
    path = robot_path("puma560")
    ros.start("trajectory_server", {"robot": path, "max_samples": 40})
    model = RobotModel.from_yaml(path)
    client = ros.node.create_client(PlanTrajectory, "/plan_trajectory")
    start = np.array([0.1, -0.5, 0.3, 0.2, 0.4, 0.1])
    many = [start + 0.001 * (k + 1) for k in range(40)]
    r = ros.call(client, request_from(model, start, *many, method="cubic_via"))
    assert r.error_code.val == ErrorCode.INVALID_REQUEST, r.message
    assert r.message.startswith("waypoints: 40 waypoints") and "max_samples 40" in r.message
    poses = [PoseStamped(pose=pose_from_transform(model.fk(start + d))) for d in (0.05, 0.1)]
    r = ros.call(client, request_from(model, start, method="cartesian_line", pose_waypoints=poses,
                                      sample_period=0.05))
    assert r.error_code.val == ErrorCode.SUCCESS, r.message
    short = len(r.trajectory.points)
    assert short <= 40
    r = ros.call(client, request_from(model, start, method="cartesian_line", pose_waypoints=poses,
                                      sample_period=0.05 * short / 50))
    assert r.error_code.val == ErrorCode.INVALID_REQUEST and "max_samples" in r.message, r.message
    assert r.message.startswith("waypoint 1: ")     # the first line fits: the budget ran out in the second
