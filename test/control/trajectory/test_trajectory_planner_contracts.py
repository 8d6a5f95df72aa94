"""validate_input() and plan_request(): every refusal with its exact code, message text and
details (field, joint, waypoint_index, value), the boundaries that are still accepted, and the
records returned for a request that needs no motion."""
import pathlib

import numpy as np
import pytest
from test_trajectory_cartesian import planar_ik, planar_pose

from arm_control.trajectory import (
    METHODS,
    JointLimits,
    JointState,
    TrajectoryError,
    TrajectoryRequest,
    plan,
    plan_request,
    validate_input,
)
from arm_control.trajectory.cartesian import CartesianLimits, cartesian_path
from arm_kinematics import RobotModel

NAMES = ("j_a", "j_b", "j_c")
LIMITS = JointLimits([-1.0, -2.0, -3.0], [1.0, 2.0, 3.0], [1.0, 2.0, 3.0], [2.0, 4.0, 6.0],
                     [20.0, 40.0, 60.0], NAMES)
START = np.array([0.1, -0.2, 0.3])
GOALS = np.array([[0.5, 0.5, 0.5], [-0.5, 1.0, -1.0]])


def _refused(method="cubic", start=START, waypoints=GOALS, **kwargs):
    with pytest.raises(TrajectoryError) as error:
        validate_input(TrajectoryRequest(method, start, waypoints, LIMITS, **kwargs))
    return error.value


def _check(error, code, message, **details):
    assert (error.code, error.message, error.details) == (code, message, details)


def test_method_and_numbers_are_refused_naming_the_field():
    _check(_refused("bspline"), "INVALID_REQUEST", "method must be one of ruckig, cubic, quintic, cubic_via, "
           "cubic_via_continuous, lspb, lspb_via, cartesian_line; got 'bspline'", field="method")
    for name in ("duration", "velocity_scaling", "acceleration_scaling", "sample_period"):
        for value in (np.nan, np.inf, "1"):
            _check(_refused(**{name: value}), "INVALID_REQUEST",
                   f"{name} must be a finite number, got {value!r}", field=name)
    _check(_refused(duration=-1.0), "INVALID_REQUEST", "duration must be >= 0 s (0 = fastest), got -1.0",
           field="duration")
    for period in (0.0, -0.5):
        _check(_refused(sample_period=period), "INVALID_REQUEST",
               f"sample_period must be > 0 s, got {period}", field="sample_period")
    for name in ("velocity_scaling", "acceleration_scaling"):
        for value in (0.0, -0.1, 1.0 + 1e-12):
            _check(_refused(**{name: value}), "INVALID_REQUEST", f"{name} must be in (0, 1], got {value}",
                   field=name)
    # the boundaries and numpy scalars are accepted
    for kwargs in ({"velocity_scaling": 1.0, "acceleration_scaling": 1.0}, {"duration": 0},
                   {"velocity_scaling": np.float32(0.5), "sample_period": np.int64(1)}):
        start, waypoints = validate_input(TrajectoryRequest("cubic", START, GOALS, LIMITS, **kwargs))
        np.testing.assert_array_equal(start.position, START)
        np.testing.assert_array_equal(waypoints, GOALS)


def test_start_is_refused_naming_the_field_and_joint():
    text = "could not convert string to float: 'home'"
    _check(_refused(start="home"), "INVALID_REQUEST", f"start: {text}", field="start")
    _check(_refused(start=[0.0, 0.0]), "INVALID_REQUEST",
           "start must have 3 joint positions (j_a, j_b, j_c), got 2", field="start")
    for kind in ("position", "velocity", "acceleration"):
        for j, bad in ((1, np.nan), (2, np.inf)):
            values = {"position": START.copy(), "velocity": np.zeros(3), "acceleration": np.zeros(3)}
            values[kind][j] = bad
            state = JointState(values["position"], values["velocity"], values["acceleration"])
            _check(_refused("ruckig", state), "INVALID_REQUEST", f"start {kind} of {NAMES[j]} is not finite",
                   field="start", joint=NAMES[j])
    for j, p, text in ((0, -1.0 - 2e-9, "-1"), (2, 3.0 + 2e-9, "3")):
        position = START.copy()
        position[j] = p
        _check(_refused(start=position), "START_STATE_INVALID",
               f"start position of {NAMES[j]} = {text} is outside "
               f"[{LIMITS.lower[j]:.6g}, {LIMITS.upper[j]:.6g}]", joint=NAMES[j])
    velocity = np.array([0.0, 2.0 * (1 + 2e-9), 0.0])
    _check(_refused("ruckig", JointState(START, velocity)), "START_STATE_INVALID",
           "start velocity of j_b = 2 exceeds its limit 2", joint="j_b")
    # on the bounds (and within their 1e-9 allowance) the start is accepted
    for position, velocity in ((LIMITS.lower - 0.5e-9, -LIMITS.velocity),
                               (LIMITS.upper + 0.5e-9, LIMITS.velocity),
                               (LIMITS.lower, LIMITS.velocity * (1 + 0.5e-9))):
        start, _ = validate_input(TrajectoryRequest("ruckig", JointState(position, velocity), GOALS, LIMITS))
        np.testing.assert_array_equal(start.velocity, velocity)


def test_a_moving_start_is_refused_by_the_methods_that_start_at_rest():
    moving = JointState(START, [0.0, 0.1, 0.0])
    for method in ("lspb", "lspb_via", "cartesian_line"):
        _check(_refused(method, moving), "INVALID_REQUEST", f"method {method} starts at rest; the start "
               "velocity must be zero (use ruckig or cubic to start from a moving state)",
               field="start.velocity")
    accelerating = JointState(START, np.zeros(3), [0.0, 0.0, -0.1])
    for method in ("cubic", "cubic_via", "cubic_via_continuous", "lspb", "lspb_via", "cartesian_line"):
        _check(_refused(method, accelerating), "INVALID_REQUEST", f"method {method} cannot match a start "
               "acceleration; it must be zero (use ruckig or quintic)", field="start.acceleration")
    for method in ("ruckig", "quintic"):
        start, _ = validate_input(TrajectoryRequest(method, accelerating, GOALS, LIMITS))
        np.testing.assert_array_equal(start.acceleration, [0.0, 0.0, -0.1])
    for method in ("ruckig", "cubic", "quintic", "cubic_via", "cubic_via_continuous"):
        start, _ = validate_input(TrajectoryRequest(method, moving, GOALS, LIMITS))
        np.testing.assert_array_equal(start.velocity, [0.0, 0.1, 0.0])


def test_options_are_refused_unless_the_method_takes_them():
    _check(_refused(options={"zeta": 1, "alpha": 2}), "INVALID_REQUEST",
           "unknown option(s) alpha, zeta for method cubic", field="options")
    _check(_refused(options={"max_joint_step": 0.1}), "INVALID_REQUEST",
           "unknown option(s) max_joint_step for method cubic", field="options")
    _check(_refused("cartesian_line", options={"max_joint_step": 0.1, "jacobian": None, "tol": 1}),
           "INVALID_REQUEST", "unknown option(s) tol for method cartesian_line", field="options")
    # plan() passes the record's own fields through, not as options
    s = plan("cubic", START, GOALS, LIMITS, time_scaling="cubic", cartesian_limits=None, model=None, ik=None)
    assert s.method == "cubic"


def test_joint_waypoints_are_refused_naming_the_waypoint_and_joint():
    for shape in ((2, 2), (0, 3), (2, 3, 1), (2,)):
        _check(_refused(waypoints=np.zeros(shape)), "INVALID_REQUEST",
               f"waypoints must be (m >= 1, 3) joint positions, got shape {shape}", field="waypoints")
    for k, j in ((0, 2), (1, 0)):
        bad = GOALS.copy()
        bad[k, j] = np.nan
        bad[1, 2] = np.inf
        first = (k, j) if (k, j) < (1, 2) else (1, 2)
        _check(_refused(waypoints=bad), "INVALID_REQUEST", f"waypoint {first[0]}: {NAMES[first[1]]} is not "
               "finite", field="waypoints", waypoint_index=first[0])
    for k, j, value in ((1, 1, -2.0 - 2e-9), (0, 2, 3.0 + 2e-9)):
        bad = GOALS.copy()
        bad[k, j] = value
        _check(_refused(waypoints=bad), "GOAL_STATE_INVALID", f"waypoint {k}: {NAMES[j]} = {value:.6g} is "
               f"outside its limits [{LIMITS.lower[j]:.6g}, {LIMITS.upper[j]:.6g}]", waypoint_index=k,
               joint=NAMES[j], value=value)
    # one waypoint may be given flat, and the bounds (± 1e-9) are accepted
    _, waypoints = validate_input(TrajectoryRequest("cubic", START, [0.5, 0.5, 0.5], LIMITS))
    assert waypoints.shape == (1, 3)
    on_bounds = np.vstack((LIMITS.lower - 0.5e-9, LIMITS.upper + 0.5e-9))
    np.testing.assert_array_equal(validate_input(TrajectoryRequest("cubic", START, on_bounds, LIMITS))[1],
                                  on_bounds)


def test_cartesian_poses_are_refused_naming_the_waypoint():
    _check(_refused("cartesian_line", waypoints=[np.eye(4)]), "INVALID_REQUEST",
           "cartesian_line needs the robot model (request.model)", field="model")
    model = object()
    _check(_refused("cartesian_line", waypoints=[], model=model), "INVALID_REQUEST",
           "waypoints must hold at least one 4×4 pose", field="waypoints")
    bad = np.eye(4)
    bad[0, 3] = np.nan
    for k, poses, shape in ((0, [np.eye(3)], (3, 3)), (0, [bad], (4, 4)), (1, [np.eye(4), bad], (4, 4))):
        _check(_refused("cartesian_line", waypoints=poses, model=model), "INVALID_REQUEST",
               f"waypoint {k} must be a finite 4×4 pose, got shape {shape}", field="waypoints",
               waypoint_index=k)
    # one pose given alone is one waypoint; a list of poses is kept in order
    single = np.diag([1.0, 1.0, 1.0, 1.0])
    single[:3, 3] = [0.1, 0.2, 0.3]
    _, poses = validate_input(TrajectoryRequest("cartesian_line", START, single, LIMITS, model=model))
    assert len(poses) == 1 and poses[0].dtype == float
    np.testing.assert_array_equal(poses[0], single)
    request = TrajectoryRequest("cartesian_line", START, [np.eye(4), single], LIMITS, model=model)
    _, poses = validate_input(request)
    assert len(poses) == 2
    np.testing.assert_array_equal(poses[1], single)


def test_plan_request_returns_the_error_record_or_the_samples():
    bad = GOALS.copy()
    bad[1, 1] = 2.5
    result = plan_request(TrajectoryRequest("cubic", START, bad, LIMITS))
    assert (result.code, result.success, result.samples) == ("GOAL_STATE_INVALID", False, None)
    assert result.message == "waypoint 1: j_b = 2.5 is outside its limits [-2, 2]"
    assert result.details == {"waypoint_index": 1, "joint": "j_b", "value": 2.5}
    # anything else that goes wrong is a PLANNING_FAILED value, not an exception
    broken = plan_request(TrajectoryRequest("quintic", START, GOALS, None))
    assert (broken.code, broken.samples, broken.details) == ("PLANNING_FAILED", None, {})
    assert broken.message == "quintic: AttributeError: 'NoneType' object has no attribute 'names'"
    ok = plan_request(TrajectoryRequest("lspb", START, GOALS, LIMITS, sample_period=0.05))
    assert ok.success and ok.code == "SUCCESS" and ok.details == {}
    assert ok.message == f"lspb: {len(ok.samples)} samples over {ok.samples.duration:.6g} s"
    assert len(ok.samples) == int(np.ceil(ok.samples.duration / 0.05 - 1e-9)) + 1


def test_plan_samples_at_its_default_period():
    s = plan("lspb", [0.0], [[1.0]], JointLimits([-3.0], [3.0], [1.0], [2.0]))
    assert s.duration == 1.5 and len(s) == 151
    np.testing.assert_allclose(np.diff(s.times), 0.01, rtol=1e-9)


@pytest.mark.parametrize("method", [m for m in METHODS if m != "cartesian_line"])
def test_no_motion_is_one_sample_at_the_start(method):
    for waypoints in ([START], [START, START + 1e-13]):
        s = plan(method, START, waypoints, LIMITS)
        assert (s.method, s.duration, s.joint_names) == (method, 0.0, NAMES)
        np.testing.assert_array_equal(s.times, [0.0])
        np.testing.assert_array_equal(s.positions, [START])
        np.testing.assert_array_equal(s.velocities, np.zeros((1, 3)))
        np.testing.assert_array_equal(s.accelerations, np.zeros((1, 3)))
        np.testing.assert_array_equal(s.waypoint_times, [0.0])


def test_repeated_waypoints_are_passed_once():
    """A waypoint equal to the one before (to 1e-12) adds no segment: the same plan as without it."""
    for method in ("ruckig", "cubic", "quintic", "cubic_via", "lspb", "lspb_via"):
        once = plan(method, START, GOALS, LIMITS)
        twice = plan(method, START, [START, GOALS[0], GOALS[0] + 1e-13, GOALS[1]], LIMITS)
        assert twice.duration == once.duration
        np.testing.assert_array_equal(twice.waypoint_times, once.waypoint_times)


def test_cartesian_line_passes_the_request_through():
    """plan('cartesian_line') is cartesian_path with the scaled joint limits, the Cartesian limits,
    duration, period, time scaling, scaling factors and options of the request."""
    model = RobotModel.from_yaml(pathlib.Path(__file__).parents[3] / "config" / "robots"
                                 / "planar_3r.yaml")
    limits = JointLimits.from_model(model)
    q0 = np.array([0.3, 1.2, -0.8])
    poses = [planar_pose(0.4, 0.6, 1.5), planar_pose(0.15, 0.75, 2.0)]
    slow = CartesianLimits(0.2, 0.8, 0.8, 2.5)
    request = {"velocity_scaling": 0.5, "acceleration_scaling": 0.7, "sample_period": 0.05, "model": model,
               "ik": planar_ik, "cartesian_limits": slow, "time_scaling": "lspb"}
    fastest = cartesian_path(model, q0, poses, planar_ik, limits.scaled(0.5, 0.7), slow, 0.0, 0.05, "lspb",
                             (0.5, 0.7))
    for duration in (0.0, 1.5 * fastest.duration):
        s = plan("cartesian_line", q0, poses, limits, duration, **request)
        expected = cartesian_path(model, q0, poses, planar_ik, limits.scaled(0.5, 0.7), slow, duration, 0.05,
                                  "lspb", (0.5, 0.7))
        assert (s.method, s.duration, s.joint_names) == (expected.method, expected.duration, limits.names)
        for name in ("times", "positions", "velocities", "accelerations", "waypoint_times"):
            np.testing.assert_array_equal(getattr(s, name), getattr(expected, name), err_msg=name)
    default = plan("cartesian_line", q0, poses, limits, sample_period=0.05, model=model, ik=planar_ik)
    assert fastest.duration > 1.01 * default.duration          # the slow limits and scaling bind
    one = plan("cartesian_line", q0, poses[0], limits, **request)
    np.testing.assert_allclose(model.fk(one.positions[-1]), poses[0], atol=1e-9)
    with pytest.raises(TrajectoryError) as error:
        plan("cartesian_line", q0, poses, limits, **request, max_joint_step=1e-6)
    assert error.value.code == "NO_IK_SOLUTION"


def test_a_value_error_deeper_down_is_an_invalid_request_naming_the_method():
    """Poses of different shapes fail in numpy (not in the pose check): still the request's
    fault, INVALID_REQUEST with the method and numpy's words, no details."""
    with pytest.raises(TrajectoryError) as error:
        plan("cartesian_line", START, [np.eye(4), np.eye(3)], LIMITS, model=object())
    assert error.value.code == "INVALID_REQUEST" and error.value.details == {}
    assert error.value.message.startswith("cartesian_line: setting an array element with a sequence")
