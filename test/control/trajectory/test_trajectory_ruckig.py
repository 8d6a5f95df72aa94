"""Ruckig planner: time optimality against the closed-form trapezoid, synchronisation, jerk
limits, waypoints, online re-planning, and input validation."""
import numpy as np
import pytest

from arm_control.trajectory.limits import JointLimits, check_limits
from arm_control.trajectory.polynomial import rest_to_rest_minimum_time
from arm_control.trajectory.records import JointState, TrajectoryError
from arm_control.trajectory.ruckig_planner import (
    OnlineRuckig,
    RuckigInput,
    plan_ruckig,
    plan_ruckig_waypoints,
    replan_from,
    ruckig_input,
    via_velocities,
)
from arm_control.trajectory.sampling import sample_trajectory


def _limits(rng, n, jerk):
    return JointLimits(-np.full(n, 3.0), np.full(n, 3.0), rng.uniform(0.5, 3, n), rng.uniform(1, 10, n),
                       jerk if jerk is not None else rng.uniform(20, 200, n),
                       tuple(f"j{i}" for i in range(n)))


def test_infinite_jerk_duration_is_the_trapezoid_optimum_and_synchronised():
    rng = np.random.default_rng(1)
    for _ in range(20):
        n = 5
        limits = _limits(rng, n, np.inf)
        a, b = rng.uniform(-2, 2, n), rng.uniform(-2, 2, n)
        traj = plan_ruckig(ruckig_input(a, b, limits))
        optimum = rest_to_rest_minimum_time(b - a, limits.velocity, limits.acceleration)
        np.testing.assert_allclose(traj.independent_min_durations, optimum, rtol=1e-9, atol=1e-12)
        assert traj.duration == pytest.approx(np.max(optimum), rel=1e-9)
        # synchronised: every joint reaches its target at the common duration, not before
        p, v, _ = traj.evaluate(np.linspace(0, traj.duration, 401))
        np.testing.assert_allclose(p[-1], b, atol=1e-9)
        moving = np.abs(b - a) > 1e-3
        assert np.all(np.abs(v[-2, moving]) > 0.0)


def test_jerk_limited_trajectory_respects_all_limits_and_end_state():
    rng = np.random.default_rng(2)
    limits = _limits(rng, 6, None)
    start = JointState(rng.uniform(-1, 1, 6), rng.uniform(-0.3, 0.3, 6), rng.uniform(-0.5, 0.5, 6))
    target = JointState(rng.uniform(-1, 1, 6), rng.uniform(-0.2, 0.2, 6))
    traj = plan_ruckig(ruckig_input(start, target, limits))
    samples = sample_trajectory(traj, 0.001, "ruckig")
    assert check_limits(samples, limits.lower, limits.upper, limits.velocity, limits.acceleration,
                        limits.jerk) == []
    np.testing.assert_allclose(samples.positions[0], start.position, atol=1e-12)
    np.testing.assert_allclose(samples.velocities[0], start.velocity, atol=1e-12)
    np.testing.assert_allclose(samples.accelerations[0], start.acceleration, atol=1e-12)
    np.testing.assert_allclose(samples.positions[-1], target.position, atol=1e-9)
    np.testing.assert_allclose(samples.velocities[-1], target.velocity, atol=1e-9)


def test_minimum_duration_is_honoured():
    limits = JointLimits([-3.0] * 2, [3.0] * 2, [1.0, 1.0], [2.0, 2.0], [10.0, 10.0])
    traj = plan_ruckig(ruckig_input([0.0, 0.0], [1.0, -0.5], limits, minimum_duration=5.0))
    assert traj.duration == pytest.approx(5.0, rel=1e-9)


def test_waypoints_are_passed_and_duration_is_shared():
    rng = np.random.default_rng(3)
    limits = _limits(rng, 3, None)
    waypoints = rng.uniform(-1.5, 1.5, (4, 3))
    fastest = plan_ruckig_waypoints(np.zeros(3), waypoints, limits)
    p, v, _ = fastest.evaluate(fastest.starts[1:])
    np.testing.assert_allclose(p, waypoints, atol=1e-9)
    np.testing.assert_allclose(v[-1], 0.0, atol=1e-9)
    longer = plan_ruckig_waypoints(np.zeros(3), waypoints, limits, duration=1.5 * fastest.duration)
    assert longer.duration == pytest.approx(1.5 * fastest.duration, rel=1e-9)
    with pytest.raises(TrajectoryError, match="shorter than the fastest") as error:
        plan_ruckig_waypoints(np.zeros(3), waypoints, limits, duration=0.5 * fastest.duration)
    assert error.value.code == "JOINT_LIMIT_VIOLATED"
    assert error.value.details["joint"] in limits.names
    # the details carry the numbers a caller acts on: what was asked and the least feasible
    assert error.value.details["value"] == pytest.approx(0.5 * fastest.duration, rel=1e-15)
    assert error.value.details["minimum"] == pytest.approx(fastest.duration, rel=1e-9)


def test_replan_from_keeps_the_state_continuous():
    rng = np.random.default_rng(4)
    limits = _limits(rng, 4, None)
    first = plan_ruckig(ruckig_input(np.zeros(4), rng.uniform(-2, 2, 4), limits))
    switch = 0.4 * first.duration
    new_target = rng.uniform(-2, 2, 4)
    second = replan_from(first, switch, new_target, limits)
    before = np.array(first.evaluate([switch]))[:, 0]
    after = np.array(second.evaluate([0.0]))[:, 0]
    np.testing.assert_allclose(after, before, atol=1e-12)            # p, v, a all continuous
    np.testing.assert_allclose(second.evaluate([second.duration])[0][0], new_target, atol=1e-9)
    slower = replan_from(first, switch, new_target, limits, minimum_duration=2.0 * second.duration)
    assert slower.duration == pytest.approx(2.0 * second.duration, rel=1e-9)


def test_online_generator_reaches_target_within_limits():
    limits = JointLimits([-3.0] * 2, [3.0] * 2, [1.0, 2.0], [2.0, 4.0], [20.0, 20.0])
    online = OnlineRuckig(limits, 0.001)
    state = JointState([0.0, 0.0])
    states = []
    result = None
    for _ in range(5000):
        result, state = online.step(state, [1.0, -0.5])
        states.append(state)
        if result.name == "Finished":
            break
    assert result.name == "Finished"
    np.testing.assert_allclose(state.position, [1.0, -0.5], atol=1e-9)
    V = np.array([s.velocity for s in states])
    A = np.array([s.acceleration for s in states])
    assert np.all(np.abs(V) <= limits.velocity * (1 + 1e-9))
    assert np.all(np.abs(A) <= limits.acceleration * (1 + 1e-9))
    # the reported velocity and acceleration are those of the positions (and reach the limits)
    P = np.array([s.position for s in states])
    np.testing.assert_allclose(np.diff(P, axis=0) / 0.001, 0.5 * (V[1:] + V[:-1]), rtol=0, atol=2e-3)
    np.testing.assert_allclose(np.diff(V, axis=0) / 0.001, 0.5 * (A[1:] + A[:-1]), rtol=0, atol=2e-2)
    assert np.abs(V[:, 0]).max() > 0.99 and np.abs(A[:, 0]).max() > 1.99
    # a JointState target is the same as its positions
    again = OnlineRuckig(limits, 0.001)
    _, first = again.step(JointState([0.0, 0.0]), JointState([1.0, -0.5]))
    np.testing.assert_allclose(first.position, states[0].position, rtol=0, atol=1e-15)
    with pytest.raises(ValueError) as error:
        OnlineRuckig(limits, 0.0)
    assert str(error.value) == "delta_time must be > 0 s, got 0.0"


def test_validate_names_field_and_joint():
    inp = RuckigInput([0.0, 0.0], [1.0, 1.0], [1.0, -1.0], [1.0, 1.0], [1.0, 1.0], names=("a", "b"))
    with pytest.raises(TrajectoryError, match="max_velocity of b") as error:
        plan_ruckig(inp)
    assert error.value.code == "INVALID_REQUEST"
    with pytest.raises(TrajectoryError, match="target_position must have 2 entries"):
        RuckigInput([0.0, 0.0], [1.0], [1.0, 1.0], [1.0, 1.0], [1.0, 1.0]).validate()


# --- through the waypoints without stopping (Craig F43 via velocities), on the PUMA 560 ---------

def _puma_request(seed, m=6):
    from arm_kinematics import RobotModel
    root = __import__("pathlib").Path(__file__).resolve().parents[3]
    limits = JointLimits.from_model(RobotModel.from_yaml(root / "config" / "robots" / "puma560.yaml"))
    rng = np.random.default_rng(seed)
    middle, half = (limits.upper + limits.lower) / 2, (limits.upper - limits.lower) / 2
    start = middle + 0.6 * half * rng.uniform(-1, 1, 6)
    return limits, start, middle + 0.6 * half * rng.uniform(-1, 1, (m, 6))


def _stop_at_every_waypoint(start, waypoints, limits):
    """The previous planner, as a second formulation: rest-to-rest Ruckig segments chained."""
    points = np.vstack((start, waypoints))
    pairs = zip(points[:-1], points[1:], strict=True)
    return sum(plan_ruckig(ruckig_input(a, b, limits)).duration for a, b in pairs)


def test_via_velocities_follow_craigs_heuristic():
    """F43 by hand: slopes 1, 2, -1 (h = 1): average 1.5 where the sign holds, 0 where it changes."""
    points = np.array([[0.0, 0.0], [1.0, -1.0], [3.0, -2.0], [2.0, -2.5]])
    v = via_velocities(points, [1.0, 1.0, 1.0], [10.0, 1.2], start_velocity=[0.3, 0.0])
    np.testing.assert_allclose(v, [[0.3, 0.0], [1.5, -1.0], [0.0, -0.75], [0.0, 0.0]])
    clipped = via_velocities(points, [0.1, 0.1, 0.1], [10.0, 1.2])
    assert clipped[1, 1] == -1.2                                   # within the velocity limit


@pytest.mark.parametrize("seed", range(4))
def test_through_waypoints_without_stopping_on_the_puma(seed):
    limits, start, waypoints = _puma_request(seed)
    traj = plan_ruckig_waypoints(start, waypoints, limits)
    # passes every waypoint exactly, at the segment joins
    p, v, a = traj.evaluate(traj.starts[1:])
    np.testing.assert_allclose(p, waypoints, atol=1e-9)
    np.testing.assert_allclose(v[-1], 0.0, atol=1e-9)                  # ends at rest
    np.testing.assert_allclose(a[-1], 0.0, atol=1e-9)
    samples = sample_trajectory(traj, 0.001, "ruckig", limits.names)
    assert check_limits(samples, limits.lower, limits.upper, limits.velocity, limits.acceleration,
                        limits.jerk) == []
    # continuous in p, v, a: the two sides of every join agree
    joins = traj.starts[1:-1]
    for eps_side in (-1e-9, 1e-9):
        q = np.array(traj.evaluate(joins + eps_side))
        np.testing.assert_allclose(q, np.array(traj.evaluate(joins)), atol=1e-6)
    # continuity on the dense samples: |Δv| ≤ amax·dt (|Δa| ≤ jerk·dt is check_limits' jerk test)
    dt = np.diff(samples.times)[:, None]
    dv = np.abs(np.diff(samples.velocities, axis=0))
    assert np.all(dv <= limits.acceleration * dt * (1 + 1e-6) + 1e-12)
    # no slower than stopping at every waypoint, nor than the cubic splines through them
    from arm_control.trajectory import plan
    durations = {m: plan(m, start, waypoints, limits).duration for m in ("cubic_via", "cubic_via_continuous")}
    durations["stop_at_every_waypoint"] = _stop_at_every_waypoint(start, waypoints, limits)
    assert all(traj.duration <= d * (1 + 1e-9) for d in durations.values()), (traj.duration, durations)


def test_a_monotone_path_does_not_stop_and_is_faster_than_stopping():
    """Every joint moving one way through 5 waypoints: F43 gives non-zero via velocities, and
    keeping them beats the rest-to-rest chain (whose time is the sum of closed-form segments)."""
    limits, start, _ = _puma_request(11)
    rng = np.random.default_rng(11)
    steps = rng.uniform(0.05, 0.15, (5, 6)) * (limits.upper - limits.lower) / 2
    waypoints = limits.lower + 0.05 * (limits.upper - limits.lower) + np.cumsum(steps, axis=0)
    start = limits.lower + 0.05 * (limits.upper - limits.lower)
    traj = plan_ruckig_waypoints(start, waypoints, limits)
    v = traj.evaluate(traj.starts[1:-1])[1]
    assert np.all(np.any(np.abs(v) > 1e-3, axis=1))                  # moving at every interior waypoint
    assert traj.duration < 0.9 * _stop_at_every_waypoint(start, waypoints, limits)


def test_through_waypoints_honours_start_velocity_and_duration():
    limits, start, waypoints = _puma_request(7, m=4)
    moving = JointState(start, 0.4 * limits.velocity * np.sign(waypoints[0] - start))
    fastest = plan_ruckig_waypoints(moving, waypoints, limits)
    p, v, a = fastest.evaluate([0.0])
    np.testing.assert_allclose(v[0], moving.velocity, atol=1e-12)
    for factor in (1.0, 1.3, 2.0):
        longer = plan_ruckig_waypoints(moving, waypoints, limits, duration=factor * fastest.duration)
        assert longer.duration == pytest.approx(factor * fastest.duration, rel=1e-12)
        np.testing.assert_allclose(longer.evaluate(longer.starts[1:])[0], waypoints, atol=1e-9)
        samples = sample_trajectory(longer, 0.002, "ruckig", limits.names)
        np.testing.assert_allclose(samples.velocities[0], moving.velocity, atol=1e-12)
        assert check_limits(samples, limits.lower, limits.upper, limits.velocity, limits.acceleration,
                            limits.jerk) == []
    with pytest.raises(TrajectoryError, match="shorter than the fastest") as error:
        plan_ruckig_waypoints(moving, waypoints, limits, duration=0.9 * fastest.duration)
    assert error.value.code == "JOINT_LIMIT_VIOLATED"
