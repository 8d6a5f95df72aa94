"""Hostile /compute_dynamics and /plan_trajectory requests against the real dynamics_server
and trajectory_server (issue 22): answered within a bound, the right code, a message naming
the field, the node alive, and a valid request right after equal to the pure function's
answer. Counts and outcomes go to docs/robustness.md."""
import math

import numpy as np
import pytest
from arm_interfaces.msg import ErrorCode
from arm_interfaces.srv import ComputeDynamics, PlanTrajectory
from fuzz_driver import HOSTILE, Case, fuzz_node, refusal, rng_from, within
from geometry_msgs.msg import PoseStamped
from hypothesis import strategies as st
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectoryPoint

from arm_dynamics import forward_dynamics, inverse_dynamics
from arm_kinematics import RobotModel
from arm_ros.conversions import pose_from_transform

DYNAMICS_EXAMPLES, PLANNING_EXAMPLES = 700, 500
FIELDS = ("position", "velocity", "acceleration", "effort")


@pytest.fixture
def puma(robot_path):
    return robot_path("puma560"), RobotModel.from_yaml(robot_path("puma560"))


# ---- /compute_dynamics ---------------------------------------------------------------------
def dynamics_request(model, rng, mode=""):
    q, qd, qdd = within(model, rng), rng.uniform(-2, 2, model.n), rng.uniform(-5, 5, model.n)
    effort = rng.uniform(-50, 50, model.n)
    return ComputeDynamics.Request(position=q.tolist(), velocity=qd.tolist(), acceleration=qdd.tolist(),
                                   effort=effort.tolist(), mode=mode)


def dynamics_makers(model):
    def valid(data):
        rng = rng_from(data)
        mode = data.draw(st.sampled_from(("", "inverse", "forward")))
        method = data.draw(st.sampled_from(("", "newton_euler", "lagrange", "pinocchio")))
        request = dynamics_request(model, rng, mode)
        request.method = method
        order = data.draw(st.permutations(range(model.n)))
        names = [model.joint_names[i] for i in order]
        arrays = {f: np.array(getattr(request, f)) for f in FIELDS}
        request.joint_names = names
        for f in FIELDS:              # the request's arrays in its own joint order
            setattr(request, f, arrays[f][list(order)].tolist())

        def check(r):
            q, qd = arrays["position"], arrays["velocity"]
            if mode == "forward":
                expected, got = forward_dynamics(model, q, qd, arrays["effort"]), r.acceleration
            else:
                expected, got = inverse_dynamics(model, q, qd, arrays["acceleration"]), r.effort
            np.testing.assert_allclose(got, expected[list(order)], rtol=1e-7, atol=1e-7)
            assert r.joint_names == names
        return Case("valid state, any joint order, every method and mode", request, (ErrorCode.SUCCESS,),
                    "SUCCESS, = inverse/forward_dynamics", check=check)

    def non_finite(data):
        request = dynamics_request(model, rng_from(data), data.draw(st.sampled_from(("", "forward"))))
        field = data.draw(st.sampled_from(FIELDS + ("tool_wrench",)))
        value = data.draw(st.sampled_from((math.nan, math.inf, -math.inf)))
        if field == "tool_wrench":
            setattr(request.tool_wrench.force, data.draw(st.sampled_from("xyz")), value)
        else:
            values = list(getattr(request, field))
            values[data.draw(st.integers(0, model.n - 1))] = value
            setattr(request, field, values)
        return refusal("NaN/inf in a field (also one the mode does not read)", request,
                       ErrorCode.INVALID_REQUEST, field,
                       "INVALID_REQUEST naming the field")

    def overflow(data):
        request = dynamics_request(model, rng_from(data), data.draw(st.sampled_from(("", "forward"))))
        request.compute_terms = data.draw(st.booleans())
        field = data.draw(st.sampled_from(("velocity", "acceleration", "effort")))
        values = list(getattr(request, field))
        values[data.draw(st.integers(0, model.n - 1))] = data.draw(st.sampled_from(HOSTILE[3:6]))
        setattr(request, field, values)

        def check(r):
            assert all(math.isfinite(v) for v in (*r.effort, *r.acceleration, *r.mass_matrix,
                                                  *r.velocity_terms, *r.gravity_terms)), "SUCCESS with NaN"
        return Case("finite absurd value (1e300, DBL_MAX)", request,
                    (ErrorCode.SUCCESS, ErrorCode.INVALID_REQUEST),
                    "finite SUCCESS, or INVALID_REQUEST naming the non-finite result", "not finite", check)

    def bad_shape(data):
        request = dynamics_request(model, rng_from(data), "forward")
        field = data.draw(st.sampled_from(FIELDS[:2] + ("effort",)))
        setattr(request, field, [0.0] * data.draw(st.sampled_from((1, model.n - 1, model.n + 1, 100))))
        return refusal("wrong joint count", request, ErrorCode.INVALID_REQUEST, field,
                       "INVALID_REQUEST naming the field")

    def bad_names(data):
        request = dynamics_request(model, rng_from(data))
        names = list(model.joint_names)
        kind = data.draw(st.sampled_from(("unknown", "missing", "duplicate")))
        if kind == "unknown":
            names[data.draw(st.integers(0, model.n - 1))] = "joint_99"
        elif kind == "missing":
            names = names[:-1]
        else:
            names[0] = names[1]
        request.joint_names = names
        return refusal("joint_names unknown, missing or repeated", request, ErrorCode.INVALID_REQUEST,
                       "joint_names")

    def bad_option(data):
        request = dynamics_request(model, rng_from(data))
        field = data.draw(st.sampled_from(("method", "mode")))
        setattr(request, field, data.draw(st.sampled_from(("rnea", "Inverse", " ", "forward_dynamics"))))
        return refusal("unknown method or mode", request, ErrorCode.INVALID_REQUEST, field,
                       "INVALID_REQUEST naming the field")

    return [valid, non_finite, overflow, bad_shape, bad_names, bad_option]


def test_compute_dynamics_under_hostile_requests(ros, puma):
    path, model = puma
    q, qd, qdd = np.full(model.n, 0.2), np.full(model.n, -0.3), np.full(model.n, 0.5)

    def probe(client):
        r = ros.call(client, ComputeDynamics.Request(position=q.tolist(), velocity=qd.tolist(),
                                                     acceleration=qdd.tolist()))
        assert r.error_code.val == ErrorCode.SUCCESS, r.message
        np.testing.assert_allclose(r.effort, inverse_dynamics(model, q, qd, qdd), rtol=1e-12, atol=1e-12)
    fuzz_node(ros, "dynamics_server", path, ComputeDynamics, "/compute_dynamics", dynamics_makers(model),
              DYNAMICS_EXAMPLES, probe, "fuzz-compute-dynamics", "test_fuzz_dynamics_planning.py")


# ---- /plan_trajectory ----------------------------------------------------------------------
JOINT_METHODS = ("", "ruckig", "cubic", "quintic", "cubic_via", "cubic_via_continuous", "lspb", "lspb_via")


def plan_request(model, rng, **fields):
    start, goal = within(model, rng), within(model, rng)
    request = PlanTrajectory.Request(**fields)
    request.start_state = JointState(name=list(model.joint_names), position=start.tolist())
    request.joint_waypoints = [JointTrajectoryPoint(positions=goal.tolist())]
    return request, start, goal


def planning_makers(model):
    def valid(data):
        rng = rng_from(data)
        request, start, goal = plan_request(model, rng, method=data.draw(st.sampled_from(JOINT_METHODS)),
                                            velocity_scaling=data.draw(st.sampled_from((0.0, 0.3, 1.0))),
                                            acceleration_scaling=data.draw(st.sampled_from((0.0, 0.5, 1.0))),
                                            flat_samples=data.draw(st.booleans()))

        def check(r):
            n = model.n
            rows = (np.reshape(r.samples, (-1, 1 + 3 * n))[:, 1:1 + n] if request.flat_samples
                    else np.array([p.positions for p in r.trajectory.points]))
            np.testing.assert_allclose(rows[0], start, atol=1e-9)
            np.testing.assert_allclose(rows[-1], goal, atol=1e-6)
            assert np.all(rows >= model.lower - 1e-9) and np.all(rows <= model.upper + 1e-9)
        return Case("valid start, goal, method, scalings", request, (ErrorCode.SUCCESS,),
                    "SUCCESS, from start to goal within limits", check=check)

    def huge_sample_count(data):
        rng = rng_from(data)
        kind = data.draw(st.sampled_from(("sample_period", "duration", "velocity_scaling",
                                          "acceleration_scaling")))
        value = {"sample_period": st.floats(1e-300, 1e-5), "duration": st.floats(1e4, 1e300),
                 "velocity_scaling": st.floats(1e-300, 1e-7),
                 "acceleration_scaling": st.floats(1e-300, 1e-9)}[kind]
        request, start, goal = plan_request(model, rng, method=data.draw(st.sampled_from(JOINT_METHODS)),
                                            **{kind: data.draw(value)})
        request.joint_waypoints[0].positions = np.clip(start + 0.5, model.lower, model.upper).tolist()
        return refusal("huge sample count (tiny period or scaling, long duration; issue 22)", request,
                       ErrorCode.INVALID_REQUEST, "max_samples", "INVALID_REQUEST naming sample_period, "
                       "max_samples")

    def bad_number(data):
        rng = rng_from(data)
        field = data.draw(st.sampled_from(("duration", "velocity_scaling", "acceleration_scaling",
                                           "sample_period")))
        value = data.draw(st.sampled_from((math.nan, math.inf, -math.inf, -1.0, -1e-300))
                          | (st.floats(1.0, 1e300, exclude_min=True) if "scaling" in field else st.nothing()))
        request, _, _ = plan_request(model, rng, method=data.draw(st.sampled_from(JOINT_METHODS)),
                                     **{field: value})
        return refusal("NaN/inf/negative duration, scaling or period", request, ErrorCode.INVALID_REQUEST,
                       field, "INVALID_REQUEST naming the field")

    def bad_start(data):
        rng = rng_from(data)
        request, _, _ = plan_request(model, rng)
        position = list(request.start_state.position)
        kind = data.draw(st.sampled_from(("nan", "short", "unknown")))
        if kind == "nan":
            position[data.draw(st.integers(0, model.n - 1))] = data.draw(st.sampled_from(HOSTILE[:3]))
            request.start_state.position = position
        elif kind == "short":
            request.start_state.position = position[:-1]
        else:
            request.start_state.name = ["joint_x"] + list(model.joint_names[1:])
        return refusal("start_state unreadable", request, ErrorCode.START_STATE_INVALID, "start_state")

    def bad_waypoint(data):
        rng = rng_from(data)
        request, _, goal = plan_request(model, rng, method=data.draw(st.sampled_from(JOINT_METHODS)))
        kind = data.draw(st.sampled_from(("count", "nan", "outside")))
        j = data.draw(st.integers(0, model.n - 1))
        if kind == "count":
            request.joint_waypoints[0].positions = goal.tolist()[:j] + goal.tolist()[j + 1:]
            return refusal("waypoint with a wrong joint count", request, ErrorCode.INVALID_REQUEST,
                           "joint_waypoints")
        values = goal.tolist()
        values[j] = data.draw(st.sampled_from(HOSTILE[:3])) if kind == "nan" else model.upper[j] + 1.0
        request.joint_waypoints[0].positions = values
        code = ErrorCode.INVALID_REQUEST if kind == "nan" else ErrorCode.GOAL_STATE_INVALID
        return Case("waypoint NaN/inf or outside the limits", request, (code,),
                    "INVALID_REQUEST (NaN) / GOAL_STATE_INVALID (outside) naming the waypoint", "waypoint")

    def bad_pose(data):
        rng = rng_from(data)
        request, start, _ = plan_request(model, rng, method="cartesian_line")
        request.joint_waypoints = []
        pose = PoseStamped(pose=pose_from_transform(model.fk(start)))
        o = pose.pose.orientation
        kind = data.draw(st.sampled_from(("zero quaternion", "non-unit", "nan")))
        if kind == "zero quaternion":
            o.x = o.y = o.z = o.w = 0.0
        elif kind == "non-unit":
            o.w *= 1.5
        else:
            pose.pose.position.y = math.nan
        request.pose_waypoints = [pose]
        return refusal("pose waypoint NaN, zero or non-unit quaternion", request,
                       ErrorCode.GOAL_STATE_INVALID, "pose_waypoints")

    def bad_option(data):
        request, _, _ = plan_request(model, rng_from(data))
        if data.draw(st.booleans()):
            request.method = data.draw(st.sampled_from(("magic", "RUCKIG", "cubic ", "spline")))
            return refusal("unknown method", request, ErrorCode.INVALID_REQUEST, "method")
        request.joint_names = list(model.joint_names[:-1]) + [model.joint_names[0]]
        return refusal("joint_names repeated or missing", request, ErrorCode.INVALID_REQUEST, "joint_names")

    return [valid, huge_sample_count, bad_number, bad_start, bad_waypoint, bad_pose, bad_option]


def test_plan_trajectory_under_hostile_requests(ros, puma):
    path, model = puma
    request, start, goal = plan_request(model, np.random.default_rng(3))

    def probe(client):
        r = ros.call(client, request)
        assert r.error_code.val == ErrorCode.SUCCESS, r.message
        np.testing.assert_allclose(r.trajectory.points[-1].positions, goal, atol=1e-9)
    fuzz_node(ros, "trajectory_server", path, PlanTrajectory, "/plan_trajectory", planning_makers(model),
              PLANNING_EXAMPLES, probe, "fuzz-plan-trajectory", "test_fuzz_dynamics_planning.py")
