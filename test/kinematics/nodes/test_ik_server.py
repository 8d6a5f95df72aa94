"""ik_server as a real process: /compute_ik solutions, its goal frames and every error code."""
import time

import numpy as np
import pytest
from arm_interfaces.msg import ErrorCode
from arm_interfaces.srv import ComputeIK
from builtin_interfaces.msg import Duration
from geometry_msgs.msg import PoseStamped
from robot_samples import S_B_T
from sensor_msgs.msg import JointState

from arm_kinematics import RobotModel
from arm_ros.common import RELIABLE
from arm_ros.conversions import pose_from_transform


@pytest.fixture
def ik(ros, robot_path):
    path = robot_path("puma560")
    ros.start("ik_server", {"robot": path})
    return RobotModel.from_yaml(path), ros.node.create_client(ComputeIK, "/compute_ik")


def goal_request(T, frame_id="", **fields):
    request = ComputeIK.Request(**fields)
    request.target = PoseStamped(pose=pose_from_transform(T))
    request.target.header.frame_id = frame_id
    return request


def test_all_solutions_reach_the_goal_and_include_the_original(ros, ik):
    model, client = ik
    q = np.array([0.4, -0.9, 0.3, 0.6, -0.8, 1.2])
    request = goal_request(model.fk(q), all_solutions=True)
    request.seed = JointState(name=model.joint_names, position=(q + 0.05).tolist())
    r = ros.call(client, request)
    assert r.error_code.val == ErrorCode.SUCCESS, r.message
    assert r.solver_used and r.solve_time > 0
    np.testing.assert_allclose(r.solution.position, q, atol=1e-9)   # nearest the seed
    assert len(r.solutions) >= 2
    for s in r.solutions:
        assert s.name == model.joint_names
        np.testing.assert_allclose(model.fk(np.array(s.position)), model.fk(q), atol=1e-9)
    assert r.position_error < 1e-9 and r.orientation_error < 1e-9


def test_numeric_solver_and_a_goal_in_the_station_frame(ros, ik):
    model, client = ik
    q = np.array([-0.3, -0.5, 0.2, -0.4, 0.7, 0.3])
    S_G_T = model.S_B_T @ model.fk(q)
    r = ros.call(client, goal_request(S_G_T, "station", solver="numeric",
                                      timeout=Duration(sec=0, nanosec=50_000_000)))
    assert r.error_code.val == ErrorCode.SUCCESS, r.message
    np.testing.assert_allclose(model.fk(np.array(r.solution.position)), model.fk(q), atol=2e-5)


def test_goals_in_a_turned_station_in_the_base_and_in_a_link_frame(ros, station_robot_path):
    """ik_server's own goal conversion (header.frame_id) on a robot whose station and tool are
    turned: ^S_B T and ^B_S T are the hand-typed matrices of robot_samples, not the model's."""
    model = RobotModel.from_yaml(station_robot_path)
    ros.start("ik_server", {"robot": station_robot_path})
    client = ros.node.create_client(ComputeIK, "/compute_ik")
    q = np.array([0.4, -0.9, 0.3, 0.6, -0.8, 1.2])
    B_G_T = model.fk(q)
    seed = JointState(name=model.joint_names, position=(q + 0.05).tolist())

    def solved(request, what):
        request.seed = seed
        r = ros.call(client, request)
        assert r.error_code.val == ErrorCode.SUCCESS, f"{what}: {r.message}"
        np.testing.assert_allclose(model.fk(np.array(r.solution.position)), B_G_T, rtol=0, atol=1e-8,
                                   err_msg=what)
        return r

    solved(goal_request(B_G_T), "goal in the base frame (empty frame_id)")
    solved(goal_request(B_G_T, model.base_frame), "goal in the base frame by name")
    solved(goal_request(S_B_T @ B_G_T, "station"), "goal in the station {S}")
    solved(goal_request(S_B_T @ B_G_T, "station", solver="numeric",
                        timeout=Duration(sec=0, nanosec=200_000_000)), "numeric, goal in {S}")

    # A goal in a moving link frame needs the arm's configuration from /joint_states.
    q_ref = np.array([0.2, -0.5, 0.4, 0.0, 0.3, 0.0])
    link_G_T = np.linalg.inv(model.fk(q_ref, "link_2")) @ B_G_T
    r = ros.call(client, goal_request(link_G_T, "link_2"))
    assert r.error_code.val == ErrorCode.FRAME_TRANSFORM_FAILURE, r.message
    assert r.message == ("target.header.frame_id 'link_2' moves with the arm and no /joint_states "
                         "has been received to place it")
    states = ros.node.create_publisher(JointState, "/joint_states", RELIABLE)
    ros.wait_for_subscriber(states)
    states.publish(JointState(name=model.joint_names, position=q_ref.tolist()))
    responses = []

    def placed():
        if not responses or responses[-1].error_code.val == ErrorCode.FRAME_TRANSFORM_FAILURE:
            request = goal_request(link_G_T, "link_2")
            request.seed = seed
            responses.append(ros.call(client, request))
        return responses[-1].error_code.val != ErrorCode.FRAME_TRANSFORM_FAILURE

    ros.spin_until(placed, 20.0, "ik_server to place link_2 from /joint_states")
    assert responses[-1].error_code.val == ErrorCode.SUCCESS, responses[-1].message
    np.testing.assert_allclose(model.fk(np.array(responses[-1].solution.position)), B_G_T,
                               rtol=0, atol=1e-8)


def test_error_codes(ros, ik):
    model, client = ik
    T = model.fk(np.zeros(6))
    far = T.copy()
    far[:3, 3] = [5.0, 0.0, 0.0]
    r = ros.call(client, goal_request(far))
    assert r.error_code.val == ErrorCode.NO_IK_SOLUTION, r.message
    r = ros.call(client, goal_request(far, solver="numeric", timeout=Duration(sec=5, nanosec=0)))
    assert r.error_code.val == ErrorCode.NO_IK_SOLUTION and "out of reach" in r.message, \
        "a goal beyond the reach bound is refused at once, not searched for 5 s"
    near = T.copy()
    near[:3, 3] = [0.885, 0.0, 0.0]      # inside the PUMA's reach ball (0.889 m), beyond its reach (0.877 m)
    r = ros.call(client, goal_request(near, solver="numeric", timeout=Duration(sec=0, nanosec=2_000_000)))
    assert r.error_code.val == ErrorCode.TIMED_OUT, "a numeric search that ran out of time says so"
    r = ros.call(client, goal_request(T, tip_frame="gripper_finger"))
    assert r.error_code.val == ErrorCode.INVALID_LINK_NAME and "gripper_finger" in r.message
    r = ros.call(client, goal_request(T, "moon"))
    assert r.error_code.val == ErrorCode.FRAME_TRANSFORM_FAILURE and "moon" in r.message
    bad_seed = goal_request(T)
    bad_seed.seed = JointState(name=["joint_1"], position=[0.0])
    r = ros.call(client, bad_seed)
    assert r.error_code.val == ErrorCode.INVALID_ROBOT_STATE and "seed" in r.message
    for bad in ((float("nan"), 0.0, 0.0, 1.0), (0.0, 0.0, 0.0, 0.0)):
        request = goal_request(T)
        o = request.target.pose.orientation
        o.x, o.y, o.z, o.w = bad
        r = ros.call(client, request)
        assert r.error_code.val == ErrorCode.GOAL_STATE_INVALID and "orientation" in r.message
    r = ros.call(client, goal_request(T, solver="magic"))
    assert r.error_code.val == ErrorCode.INVALID_REQUEST and "solver" in r.message


def test_a_request_timeout_is_capped_by_max_timeout(ros, robot_path):
    """Issue 22: a request's timeout had no cap; one unreachable numeric goal held the server for
    its whole budget (3-4 s) while other callers waited. Now max_timeout cuts it, and says so."""
    from service_probes import get_parameters, set_parameters, value_of
    path = robot_path("puma560")
    proc = ros.start("ik_server", {"robot": path, "max_timeout": 0.1})
    model = RobotModel.from_yaml(path)
    client = ros.node.create_client(ComputeIK, "/compute_ik")
    near = model.fk(np.zeros(6))
    near[:3, 3] = [0.885, 0.0, 0.0]      # inside the reach ball, beyond the reach: searched to the end
    r = ros.call(client, goal_request(near, solver="numeric", timeout=Duration(sec=5, nanosec=0)))
    assert r.error_code.val == ErrorCode.TIMED_OUT, r.message
    assert "timeout: 5 s capped to max_timeout 0.1 s" in r.message
    assert r.solve_time < 1.0, f"searched {r.solve_time:.3f} s of a 0.1 s cap"
    print(f"unreachable numeric goal, timeout 5 s, max_timeout 0.1 s: answered after {r.solve_time:.3f} s")

    # a run-time change acts; a default above the cap is refused and changes nothing
    assert set_parameters(ros, "inverse_kinematics", {"max_timeout": value_of("double", 0.02)})[0].successful
    r = ros.call(client, goal_request(model.fk(np.full(6, 0.3)), timeout=Duration(sec=1, nanosec=0)))
    assert r.error_code.val == ErrorCode.SUCCESS and "capped to max_timeout 0.02 s" in r.message, r.message
    result, = set_parameters(ros, "inverse_kinematics", {"default_timeout": value_of("double", 0.5)})
    assert not result.successful and "default_timeout" in result.reason and "max_timeout" in result.reason
    assert get_parameters(ros, "inverse_kinematics", ["default_timeout", "max_timeout"]) == {
        "default_timeout": 0.005, "max_timeout": 0.02}
    assert proc.alive()


def test_all_solutions_of_a_redundant_arm_is_refused(ros, robot_path):
    """Issue 20: `ik --all` on a 7-joint arm printed "92 solutions" after 337 ms: the numeric
    search collected distinct points of a continuous self-motion set until its deadline. The
    server refuses the question; one solution is still answered."""
    path = robot_path("panda")
    ros.start("ik_server", {"robot": path})
    model = RobotModel.from_yaml(path)
    client = ros.node.create_client(ComputeIK, "/compute_ik")
    q = 0.5 * (model.lower + model.upper) + 0.2
    r = ros.call(client, goal_request(model.fk(q), all_solutions=True))
    assert r.error_code.val == ErrorCode.INVALID_REQUEST, r.message
    assert r.message.startswith("all_solutions: 7 joints of panda move 'tool'") and "self-motion" in r.message
    assert not r.solutions and r.solve_time < 0.1
    seed = JointState(name=model.joint_names, position=q.tolist())
    r = ros.call(client, goal_request(model.fk(q), seed=seed))
    assert r.error_code.val == ErrorCode.SUCCESS, r.message
    np.testing.assert_allclose(model.fk(np.array(r.solution.position)), model.fk(q), atol=1e-4)


def test_a_caller_behind_an_unreachable_goal_waits_at_most_max_timeout(ros, ik):
    """Issue 22: other callers waited behind one unreachable numeric request for its whole
    budget. Two clients at once: the first asks 60 s for a goal it cannot reach, the second a
    reachable goal; the second's wait (printed) is bounded by the default max_timeout (0.25 s)."""
    model, first = ik
    second = ros.node.create_client(ComputeIK, "/compute_ik")
    ros.wait_for_service(first)
    ros.wait_for_service(second)
    near = model.fk(np.zeros(6))
    near[:3, 3] = [0.885, 0.0, 0.0]      # inside the reach ball, beyond the reach: searched to the end
    q = np.array([0.3, -0.6, 0.2, 0.9, -0.4, 1.0])
    ros.call(second, goal_request(model.fk(q)))             # discovery and caches: not timed
    began = time.monotonic()
    stuck = first.call_async(goal_request(near, solver="numeric", timeout=Duration(sec=60, nanosec=0)))
    waiting = second.call_async(goal_request(model.fk(q), seed=JointState(name=model.joint_names,
                                                                         position=q.tolist())))
    ros.spin_until(waiting.done, 20.0, "the second caller's answer")
    waited = time.monotonic() - began
    ros.spin_until(stuck.done, 20.0, "the first caller's answer")
    print(f"second caller answered {waited:.3f} s after both were sent (first: {stuck.result().message})")
    assert stuck.result().error_code.val == ErrorCode.TIMED_OUT
    assert "capped to max_timeout 0.25 s" in stuck.result().message
    assert waiting.result().error_code.val == ErrorCode.SUCCESS
    np.testing.assert_allclose(waiting.result().solution.position, q, atol=1e-9)
    assert waited < 5.0, "bounded by max_timeout, not by the first caller's 60 s"
