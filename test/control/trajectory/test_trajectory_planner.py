"""The plan() dispatcher: every method's properties (end conditions, continuity, limits), the
duration ordering Ruckig ≤ the others, sampling, and the error codes."""
import numpy as np
import pytest

from arm_control.trajectory import (
    JointLimits,
    JointState,
    TrajectoryError,
    TrajectoryRequest,
    check_limits,
    plan,
    plan_request,
    sample_times,
)
from arm_control.trajectory.polynomial import rest_to_rest_minimum_time

JOINT_METHODS = ("ruckig", "cubic", "quintic", "cubic_via", "cubic_via_continuous", "lspb", "lspb_via")
PASSES_THROUGH_WAYPOINTS = ("ruckig", "cubic", "quintic", "cubic_via", "cubic_via_continuous", "lspb")
ACCELERATION_CONTINUOUS = ("ruckig", "quintic", "cubic_via_continuous")


def _problem(seed, n=6, m=5, jerk=None):
    rng = np.random.default_rng(seed)
    names = tuple(f"joint_{i + 1}" for i in range(n))
    limits = JointLimits(-np.full(n, 2.5), np.full(n, 2.5), rng.uniform(1, 3, n), rng.uniform(3, 10, n),
                         rng.uniform(30, 100, n) if jerk is None else jerk, names)
    return limits, rng.uniform(-1.5, 1.5, n), rng.uniform(-1.5, 1.5, (m, n))


@pytest.mark.parametrize("method", JOINT_METHODS)
def test_fastest_plan_properties(method):
    for seed in range(3):
        limits, start, waypoints = _problem(seed)
        period = 0.002
        s = plan(method, start, waypoints, limits, sample_period=period)
        # sampled at the period, always ending at t = duration exactly
        assert s.times[0] == 0.0 and s.times[-1] == s.duration
        assert np.all(np.diff(s.times) <= period * (1 + 1e-9)) and np.all(np.diff(s.times) > 0)
        # end conditions: start and goal, at rest
        np.testing.assert_allclose(s.positions[0], start, atol=1e-12)
        np.testing.assert_allclose(s.positions[-1], waypoints[-1], atol=1e-9)
        np.testing.assert_allclose(s.velocities[[0, -1]], 0.0, atol=1e-9)
        if method in ACCELERATION_CONTINUOUS[:2]:
            np.testing.assert_allclose(s.accelerations[[0, -1]], 0.0, atol=1e-9)
        if method in PASSES_THROUGH_WAYPOINTS:
            index = np.searchsorted(s.times, s.waypoint_times[1:] - 1e-12)
            close = np.abs(s.times[index] - s.waypoint_times[1:]) < 1e-9
            np.testing.assert_allclose(s.positions[index[close]], waypoints[close], atol=1e-9)
        # limits never exceeded (independent check of the peaks) and fastest: some limit is tight
        v_ratio = np.max(np.abs(s.velocities) / limits.velocity)
        a_ratio = np.max(np.abs(s.accelerations) / limits.acceleration)
        assert v_ratio <= 1 + 1e-9 and a_ratio <= 1 + 1e-9
        assert np.all(s.positions >= limits.lower - 1e-12) and np.all(s.positions <= limits.upper + 1e-12)
        assert max(v_ratio, a_ratio) > 0.98
        # continuity: position increments bounded by v·dt, velocity increments by a·dt; the
        # velocities are the derivative of the positions (central differences, a second formulation)
        dt = np.diff(s.times)[:, None]
        assert np.all(np.abs(np.diff(s.positions, axis=0)) <= limits.velocity * dt * (1 + 1e-6) + 1e-12)
        assert np.all(np.abs(np.diff(s.velocities, axis=0)) <= limits.acceleration * dt * (1 + 1e-6) + 1e-12)
        fd = (s.positions[2:] - s.positions[:-2]) / (s.times[2:] - s.times[:-2])[:, None]
        assert np.max(np.abs(fd - s.velocities[1:-1])) < limits.acceleration.max() * period
        if method in ACCELERATION_CONTINUOUS:
            jumps = np.abs(np.diff(s.accelerations, axis=0))
            bound = (limits.jerk if method != "cubic_via_continuous" else 2e3) * dt
            assert np.all(jumps <= bound * (1 + 1e-6) + 1e-9)


def test_acceleration_continuity_at_the_via_points():
    limits, start, waypoints = _problem(10)
    period = 1e-4
    for method, continuous in (("cubic_via_continuous", True), ("cubic_via", False)):
        s = plan(method, start, waypoints, limits, sample_period=period)
        index = np.searchsorted(s.times, s.waypoint_times[1:-1])
        jump = np.max(np.abs(s.accelerations[index + 1] - s.accelerations[index - 1]))
        assert (jump < 0.05) == continuous            # 2 samples apart: |Δa| ≤ 2·jerk·1e-4


def test_ruckig_duration_is_least_with_infinite_jerk():
    """Same velocity and acceleration limits (jerk unlimited): Ruckig equals the time-optimal
    trapezoid (fastest LSPB, closed form here) and is never slower than the cubic or quintic."""
    for seed in range(5):
        limits, start, waypoints = _problem(seed, m=1, jerk=np.inf)
        durations = {m: plan(m, start, waypoints, limits, sample_period=0.01).duration
                     for m in ("ruckig", "lspb", "cubic", "quintic")}
        delta = waypoints[0] - start
        optimum = np.max(rest_to_rest_minimum_time(delta, limits.velocity, limits.acceleration))
        assert durations["ruckig"] == pytest.approx(optimum, rel=1e-9)
        assert durations["lspb"] == pytest.approx(optimum, rel=1e-9)
        assert all(durations["ruckig"] <= d * (1 + 1e-9) for d in durations.values())
        # cubic peaks 1.5Δ/T and 6Δ/T²: its fastest duration in closed form
        delta = np.abs(waypoints[0] - start)
        cubic = np.max(np.maximum(1.5 * delta / limits.velocity, np.sqrt(6 * delta / limits.acceleration)))
        assert durations["cubic"] == pytest.approx(cubic, rel=1e-9)


def test_ruckig_duration_is_least_among_stop_at_waypoint_methods():
    for seed in range(3):
        limits, start, waypoints = _problem(seed, m=4, jerk=np.inf)
        ruckig = plan("ruckig", start, waypoints, limits).duration
        for method in ("lspb", "cubic", "quintic"):
            assert ruckig <= plan(method, start, waypoints, limits).duration * (1 + 1e-9)


def test_ruckig_is_faster_than_the_jerk_limited_quintic():
    for seed in range(5):
        limits, start, waypoints = _problem(seed, m=1)
        ruckig = plan("ruckig", start, waypoints, limits)
        quintic = plan("quintic", start, waypoints, limits)
        assert ruckig.duration <= quintic.duration
        assert check_limits(quintic, limits.lower, limits.upper, limits.velocity, limits.acceleration,
                            limits.jerk) == []


@pytest.mark.parametrize("method", JOINT_METHODS)
def test_given_duration_and_scaling(method):
    limits, start, waypoints = _problem(20, m=3)
    fastest = plan(method, start, waypoints, limits).duration
    s = plan(method, start, waypoints, limits, duration=1.25 * fastest)
    assert s.duration == pytest.approx(1.25 * fastest, rel=1e-12) and s.times[-1] == s.duration
    slow = plan(method, start, waypoints, limits, velocity_scaling=0.5, acceleration_scaling=0.25)
    assert np.all(np.abs(slow.velocities) <= 0.5 * limits.velocity * (1 + 1e-9))
    assert np.all(np.abs(slow.accelerations) <= 0.25 * limits.acceleration * (1 + 1e-9))
    with pytest.raises(TrajectoryError, match="duration") as error:
        plan(method, start, waypoints, limits, duration=0.5 * fastest)
    assert error.value.code == "JOINT_LIMIT_VIOLATED"


def test_start_velocity_is_continued_by_ruckig_and_cubic():
    limits, start, waypoints = _problem(30, m=2)
    moving = JointState(start, 0.5 * limits.velocity)
    for method in ("ruckig", "cubic", "quintic", "cubic_via", "cubic_via_continuous"):
        s = plan(method, moving, waypoints, limits)
        np.testing.assert_allclose(s.velocities[0], moving.velocity, atol=1e-9)
        assert np.all(np.abs(s.velocities) <= limits.velocity * (1 + 1e-9))
    with pytest.raises(TrajectoryError, match="start velocity must be zero") as error:
        plan("lspb", moving, waypoints, limits)
    assert error.value.code == "INVALID_REQUEST"


def test_errors_name_field_joint_and_waypoint():
    limits, start, waypoints = _problem(40, m=3)
    outside = waypoints.copy()
    outside[1, 3] = 3.0
    with pytest.raises(TrajectoryError, match="waypoint 1: joint_4 = 3 is outside") as error:
        plan("ruckig", start, outside, limits)
    assert error.value.code == "GOAL_STATE_INVALID" and error.value.details["waypoint_index"] == 1
    with pytest.raises(TrajectoryError, match="method must be one of") as error:
        plan("bspline", start, waypoints, limits)
    assert error.value.code == "INVALID_REQUEST"
    for field, kwargs in (("sample_period", {"sample_period": 0.0}),
                          ("velocity_scaling", {"velocity_scaling": 1.5}),
                          ("duration", {"duration": -1.0}), ("waypoints", {"waypoints": np.zeros((2, 5))})):
        args = {"waypoints": waypoints, **kwargs}
        with pytest.raises(TrajectoryError) as error:
            plan("cubic", start, args.pop("waypoints"), limits, **args)
        assert error.value.code == "INVALID_REQUEST" and error.value.details["field"] == field
    bad_start = start.copy()
    bad_start[0] = -2.6
    with pytest.raises(TrajectoryError, match="start position of joint_1") as error:
        plan("cubic", bad_start, waypoints, limits)
    assert error.value.code == "START_STATE_INVALID"
    # an LSPB given too little time needs more acceleration than the limit: F44's check
    with pytest.raises(TrajectoryError, match="shorter than the fastest"):
        plan("lspb", start, waypoints[:1], limits, duration=0.1)


def test_plan_request_returns_a_result_value():
    limits, start, waypoints = _problem(50, m=2)
    ok = plan_request(TrajectoryRequest("ruckig", JointState(start), waypoints, limits))
    assert ok.success and ok.samples.positions.shape[1] == 6
    outside = waypoints.copy()
    outside[0, 0] = 9.0
    failed = plan_request(TrajectoryRequest("ruckig", JointState(start), outside, limits))
    assert not failed.success and failed.code == "GOAL_STATE_INVALID" and failed.samples is None
    assert "joint_1" in failed.message


def test_no_motion_and_duplicate_waypoints():
    limits, start, waypoints = _problem(60, m=2)
    still = plan("lspb", start, [start], limits)
    assert still.duration == 0.0 and len(still) == 1
    doubled = plan("lspb_via", start, np.vstack((waypoints[0], waypoints[0], waypoints[1])), limits)
    np.testing.assert_allclose(doubled.positions[-1], waypoints[1], atol=1e-12)


def test_sample_times_always_end_at_duration():
    rng = np.random.default_rng(70)
    for _ in range(200):
        duration, period = rng.uniform(0, 5), rng.choice([0.001, 0.01, 0.02, 0.1, 0.3])
        t = sample_times(duration, period)
        assert t[0] == 0.0 and t[-1] == duration
        assert np.all(np.diff(t) > 0) and np.all(np.diff(t) <= period * (1 + 1e-9))
    assert sample_times(1.0, 0.1)[-1] == 1.0 and len(sample_times(1.0, 0.1)) == 11


def test_unknown_options_are_rejected_not_ignored():
    limits, start, waypoints = _problem(80, m=1)
    with pytest.raises(TrajectoryError, match="unknown option") as error:
        plan("cubic", start, waypoints, limits, max_joint_step=0.1)
    assert error.value.code == "INVALID_REQUEST" and error.value.details["field"] == "options"


def test_moving_start_returns_to_a_goal_equal_to_the_start():
    limits = JointLimits([-3.0] * 2, [3.0] * 2, [1.0, 1.0], [2.0, 2.0], [10.0, 10.0])
    moving = JointState([0.0, 0.0], [0.5, -0.2])
    for method in ("ruckig", "cubic", "quintic"):
        s = plan(method, moving, [[0.0, 0.0]], limits, sample_period=0.001)
        np.testing.assert_allclose(s.velocities[0], moving.velocity, atol=1e-12)
        np.testing.assert_allclose(s.positions[-1], [0.0, 0.0], atol=1e-9)
        assert s.duration > 0.0 and np.max(np.abs(s.positions[:, 0])) > 0.01   # it overshoots and comes back
    # the cubic's fastest here is its acceleration limit at t = 0: |θ̈(0)| = 4|θ̇0|/T = 2 → T = 1 s
    assert plan("cubic", moving, [[0.0, 0.0]], limits).duration == pytest.approx(1.0, rel=1e-6)


def test_quintic_from_an_accelerating_start_stops_at_every_waypoint():
    """The start's acceleration belongs to the first segment only; every later segment leaves
    its waypoint at rest (a mutation run found both unchecked: all starts had θ̈ = 0)."""
    limits, start, waypoints = _problem(31, m=3)
    moving = JointState(start, 0.1 * limits.velocity, 0.1 * limits.acceleration)
    s = plan("quintic", moving, waypoints, limits, sample_period=0.001)
    np.testing.assert_allclose(s.velocities[0], moving.velocity, rtol=0, atol=1e-9)
    np.testing.assert_allclose(s.accelerations[0], moving.acceleration, rtol=0, atol=1e-9)
    # at each waypoint, at rest: the nearest sample is within half a period (1 ms) of it, so
    # its acceleration is within jerk_max · 0.5 ms ≤ 0.05 of 0 (the start's θ̈ is ≥ 0.3 here)
    assert np.all(0.1 * limits.acceleration >= 0.3)
    for k, w in enumerate(waypoints):
        i = int(np.argmin(np.abs(s.positions - w).max(axis=1)))
        np.testing.assert_allclose(s.positions[i], w, rtol=0, atol=1e-6, err_msg=f"waypoint {k}")
        np.testing.assert_allclose(s.velocities[i], 0.0, rtol=0, atol=1e-4, err_msg=f"waypoint {k}")
        np.testing.assert_allclose(s.accelerations[i], 0.0, rtol=0, atol=0.05, err_msg=f"waypoint {k}")
