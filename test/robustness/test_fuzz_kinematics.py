"""Hostile /compute_fk and /compute_ik requests against the real fk_publisher and ik_server
(issue 22): every input is answered within a bound with the right code and a message naming
the field, the node survives, and a valid request right after gets the pure function's answer.
The counts and outcomes go to docs/robustness.md."""
import math

import numpy as np
import pytest
from arm_interfaces.msg import ErrorCode
from arm_interfaces.srv import ComputeFK, ComputeIK
from builtin_interfaces.msg import Duration
from fuzz_driver import Case, fuzz_node, hostile_number, refusal, rng_from, within
from geometry_msgs.msg import PoseStamped
from hypothesis import strategies as st
from sensor_msgs.msg import JointState

from arm_kinematics import RobotModel
from arm_kinematics.ik import solve_ik
from arm_ros.conversions import pose_from_transform, transform_from_pose

FK_EXAMPLES, IK_EXAMPLES = 700, 700
# names a client may send: any UTF-8 text without NUL (ROS strings are C strings on the wire)
NAMES = st.text(st.characters(codec="utf-8", exclude_characters="\x00"), min_size=1, max_size=40)


@pytest.fixture
def puma(robot_path):
    return robot_path("puma560"), RobotModel.from_yaml(robot_path("puma560"))


def state_of(model, q):
    return JointState(name=list(model.joint_names), position=[float(v) for v in q])


def bad_state(data, model, rng):
    """A JointState that cannot be read: a hostile value, a joint left out, lengths that differ,
    or an unknown name."""
    q = within(model, rng).tolist()
    names = list(model.joint_names)
    kind = data.draw(st.sampled_from(("hostile value", "joint left out", "lengths differ", "unknown name")))
    if kind == "hostile value":
        q[data.draw(st.integers(0, model.n - 1))] = data.draw(st.sampled_from((math.nan, math.inf,
                                                                               -math.inf)))
    elif kind == "joint left out":
        k = data.draw(st.integers(0, model.n - 1))
        del names[k], q[k]
    elif kind == "lengths differ":
        q = q[:data.draw(st.integers(0, model.n - 1))]
    else:
        names[data.draw(st.integers(0, model.n - 1))] = data.draw(st.sampled_from(("joint_0", "", "ǰoint_1",
                                                                                  "joint_1 ", "x" * 300)))
    return JointState(name=names, position=q)


# ---- /compute_fk ---------------------------------------------------------------------------
def fk_makers(model):
    frames = [f for f in model.frame_names]
    linked = [f for f in frames if f != "station"]

    def valid(data):
        rng = rng_from(data)
        q = within(model, rng)
        jacobian = data.draw(st.booleans())
        names = data.draw(st.lists(st.sampled_from(linked if jacobian else frames), min_size=0, max_size=4))
        frame_id = data.draw(st.sampled_from(["", *frames]))
        request = ComputeFK.Request(robot_state=state_of(model, q), fk_link_names=names, frame_id=frame_id,
                                    compute_jacobian=jacobian)

        def check(r):
            wanted = names or ["tool"]
            F_B_T = np.linalg.inv(model.fk(q, frame_id or "base") if frame_id != "station" else model.B_S_T)
            for name, pose in zip(wanted, r.pose_stamped, strict=True):
                B_X_T = model.B_S_T if name == "station" else model.fk(q, name)
                np.testing.assert_allclose(transform_from_pose(pose.pose), F_B_T @ B_X_T, atol=1e-9)
            if jacobian:
                J = np.array(r.jacobians).reshape(len(wanted), 6, model.n)
                for name, J_k in zip(wanted, J, strict=True):
                    np.testing.assert_allclose(J_k, model.jacobian(q, frame=frame_id or "base", tip=name),
                                               atol=1e-9)
        return Case("valid state, frames and frame_id", request, (ErrorCode.SUCCESS,), "SUCCESS, = model.fk",
                    check=check)

    def hostile_state(data):
        return refusal("robot_state unreadable (NaN/inf, missing, lengths, names)",
                       ComputeFK.Request(robot_state=bad_state(data, model, rng_from(data))),
                       ErrorCode.INVALID_ROBOT_STATE, "robot_state")

    def unknown_link(data):
        name = data.draw(st.sampled_from(("link_99", "", "TOOL", "tool/", "world", "link_-1"))
                         | NAMES.filter(lambda s: s not in model.frame_names))
        request = ComputeFK.Request(robot_state=state_of(model, np.zeros(model.n)),
                                    fk_link_names=["tool", name])
        return refusal("unknown frame in fk_link_names", request, ErrorCode.INVALID_LINK_NAME,
                       "fk_link_names")

    def unknown_frame_id(data):
        frame = data.draw(st.sampled_from(("nowhere", "Base", " base", "link_7", "tool0/"))
                          | NAMES.filter(lambda s: s not in model.frame_names))
        request = ComputeFK.Request(robot_state=state_of(model, np.zeros(model.n)), frame_id=frame)
        return refusal("unknown frame_id", request, ErrorCode.FRAME_TRANSFORM_FAILURE, "frame_id")

    def station_jacobian(data):
        request = ComputeFK.Request(robot_state=state_of(model, within(model, rng_from(data))),
                                    compute_jacobian=True,
                                    fk_link_names=data.draw(st.permutations(["station", "tool"])),
                                    frame_id=data.draw(st.sampled_from(("", "station", "link_2"))))
        return refusal("station with compute_jacobian (issue 22: killed the node)", request,
                       ErrorCode.INVALID_LINK_NAME, "station")

    return [valid, hostile_state, unknown_link, unknown_frame_id, station_jacobian]


def test_compute_fk_under_hostile_requests(ros, puma):
    path, model = puma
    q = np.array([0.3, -0.6, 0.2, 0.9, -0.4, 1.0])

    def probe(client):
        r = ros.call(client, ComputeFK.Request(robot_state=state_of(model, q)))
        assert r.error_code.val == ErrorCode.SUCCESS, r.message
        np.testing.assert_allclose(transform_from_pose(r.pose_stamped[0].pose), model.fk(q), atol=1e-12)
    fuzz_node(ros, "fk_publisher", path, ComputeFK, "/compute_fk", fk_makers(model), FK_EXAMPLES, probe,
              "fuzz-compute-fk", "test_fuzz_kinematics.py")


# ---- /compute_ik ---------------------------------------------------------------------------
def ik_request(T, frame_id="", **fields):
    request = ComputeIK.Request(**fields)
    request.target = PoseStamped(pose=pose_from_transform(T))
    request.target.header.frame_id = frame_id
    return request


def reaches(model, T, tolerance=1e-5):
    def check(r):
        np.testing.assert_allclose(model.fk(np.array(r.solution.position)), T, atol=10 * tolerance)
        q = np.array(r.solution.position)
        assert np.all(q >= model.lower - 1e-9) and np.all(q <= model.upper + 1e-9)
    return check


def ik_makers(model):
    def goal(data):
        rng = rng_from(data)
        q = within(model, rng, 0.1)
        return q, model.fk(q)

    def valid(data):
        q, T = goal(data)
        solver = data.draw(st.sampled_from(("", "auto", "analytic", "numeric")))
        request = ik_request(T, solver=solver, all_solutions=data.draw(st.booleans()),
                             seed=state_of(model, q + 0.02),
                             timeout=Duration(sec=0, nanosec=200_000_000 if solver == "numeric" else 0))

        def check(r):
            reaches(model, T)(r)
            closed = solve_ik(model, T, seed=q + 0.02) if solver != "numeric" else None
            if closed is not None:    # the closed form is deterministic: the same nearest solution
                np.testing.assert_allclose(r.solution.position, closed.q, atol=1e-9)
        return Case("valid goal and seed", request, (ErrorCode.SUCCESS,), "SUCCESS, FK(solution) = goal",
                    check=check)

    def absurd_timeout(data):
        q, T = goal(data)
        request = ik_request(T, seed=state_of(model, q + 0.02),
                             solver=data.draw(st.sampled_from(("", "numeric"))),
                             timeout=Duration(sec=data.draw(st.integers(1, 2**31 - 1)),
                                              nanosec=data.draw(st.integers(0, 999_999_999))))

        def check(r):
            reaches(model, T)(r)
            assert "capped to max_timeout" in r.message, r.message
        return Case("absurd timeout (1 s .. 68 years)", request, (ErrorCode.SUCCESS,),
                    "SUCCESS, timeout capped (said in message)", check=check)

    def hostile_pose(data):
        _, T = goal(data)
        request = ik_request(T)
        part = data.draw(st.sampled_from(("position", "orientation")))
        axis = data.draw(st.sampled_from(("x", "y", "z", "w") if part == "orientation" else ("x", "y", "z")))
        setattr(getattr(request.target.pose, part), axis, data.draw(hostile_number().filter(
            lambda v: not math.isfinite(v) or part == "orientation")))
        return refusal("NaN / inf / huge pose value", request, ErrorCode.GOAL_STATE_INVALID, "target.pose")

    def bad_quaternion(data):
        _, T = goal(data)
        request = ik_request(T)
        o = request.target.pose.orientation
        scale = data.draw(st.sampled_from((0.0, 0.5, 0.999, 1.001, 2.0, -3.0, 1e-200)))
        o.x, o.y, o.z, o.w = o.x * scale, o.y * scale, o.z * scale, o.w * scale
        return refusal("zero or non-unit quaternion", request, ErrorCode.GOAL_STATE_INVALID, "orientation")

    def unknown_goal_frame(data):
        _, T = goal(data)
        request = ik_request(T, data.draw(st.sampled_from(("moon", "world", "link_9", "Tool"))
                                          | NAMES.filter(
                                              lambda s: s not in model.frame_names and s != "base")))
        return refusal("unknown target.header.frame_id", request, ErrorCode.FRAME_TRANSFORM_FAILURE,
                       "target.header.frame_id")

    def bad_tip(data):
        _, T = goal(data)
        request = ik_request(T, tip_frame=data.draw(st.sampled_from(("gripper", "station", "base", "link_0",
                                                                     "link_7", "base_link"))))
        return refusal("tip_frame not placeable", request, ErrorCode.INVALID_LINK_NAME, "tip_frame")

    def bad_seed(data):
        rng = rng_from(data)
        request = ik_request(model.fk(within(model, rng)), seed=bad_state(data, model, rng))
        return refusal("seed unreadable (NaN/inf, missing, lengths, names)", request,
                       ErrorCode.INVALID_ROBOT_STATE, "seed")

    def bad_option(data):
        _, T = goal(data)
        field = data.draw(st.sampled_from(("solver", "timeout", "position_tolerance",
                                           "orientation_tolerance")))
        if field == "solver":
            request = ik_request(T, solver=data.draw(st.sampled_from(("magic", "AUTO", " numeric",
                                                                      "ikfast"))))
        elif field == "timeout":
            request = ik_request(T, timeout=Duration(sec=data.draw(st.integers(-2**31, -1)), nanosec=0))
        else:
            request = ik_request(T, **{field: data.draw(st.sampled_from((math.nan, -1.0, math.inf, -1e-9)))})
        return refusal("bad solver / negative timeout / bad tolerance", request, ErrorCode.INVALID_REQUEST,
                       field, "INVALID_REQUEST naming the field")

    def out_of_reach(data):
        _, T = goal(data)
        T = T.copy()
        T[:3, 3] *= data.draw(st.sampled_from((3.0, 10.0, 1e6, 1e150)))
        request = ik_request(T, solver=data.draw(st.sampled_from(("", "numeric"))),
                             timeout=Duration(sec=30, nanosec=0))
        return refusal("goal beyond the reach", request, ErrorCode.NO_IK_SOLUTION, "out of reach")

    return [valid, absurd_timeout, hostile_pose, bad_quaternion, unknown_goal_frame, bad_tip, bad_seed,
            bad_option, out_of_reach]


def test_compute_ik_under_hostile_requests(ros, puma):
    path, model = puma
    q = np.array([0.3, -0.6, 0.2, 0.9, -0.4, 1.0])

    def probe(client):
        r = ros.call(client, ik_request(model.fk(q), seed=state_of(model, q + 0.01)))
        assert r.error_code.val == ErrorCode.SUCCESS, r.message
        np.testing.assert_allclose(r.solution.position, q, atol=1e-9)
    fuzz_node(ros, "ik_server", path, ComputeIK, "/compute_ik", ik_makers(model), IK_EXAMPLES, probe,
              "fuzz-compute-ik", "test_fuzz_kinematics.py")


def test_a_joint_named_twice_is_refused_by_every_service_reading_a_state(ros, puma):
    """Issue 22: `{name: [joint_1, joint_1, ...], position: [1e300, 0.5, ...]}` was read as
    joint_1 = 0.5 (the last value won): a state naming a joint twice is refused by /compute_fk
    (robot_state), /compute_ik (seed) and /plan_trajectory (start_state). Passes once
    ros_common.positions_from_joint_state refuses repeated names (the `loop` engineer's change)."""
    from arm_interfaces.srv import PlanTrajectory
    from trajectory_msgs.msg import JointTrajectoryPoint
    path, model = puma
    for executable in ("fk_publisher", "ik_server", "trajectory_server"):
        ros.start(executable, {"robot": path})
    names = [model.joint_names[0], *model.joint_names]
    twice = JointState(name=names, position=[1e300] + [0.5] * model.n)
    checks = ((ComputeFK, "/compute_fk", ComputeFK.Request(robot_state=twice), ErrorCode.INVALID_ROBOT_STATE),
              (ComputeIK, "/compute_ik", ik_request(model.fk(np.full(6, 0.5)), seed=twice),
               ErrorCode.INVALID_ROBOT_STATE),
              (PlanTrajectory, "/plan_trajectory", PlanTrajectory.Request(
                  start_state=twice, joint_waypoints=[JointTrajectoryPoint(positions=[0.1] * model.n)]),
               ErrorCode.START_STATE_INVALID))
    for service_type, service, request, code in checks:
        r = ros.call(ros.node.create_client(service_type, service), request)
        assert r.error_code.val == code and "twice" in r.message, f"{service}: {r.error_code.val} {r.message}"
