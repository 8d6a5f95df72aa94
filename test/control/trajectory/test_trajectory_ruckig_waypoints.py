"""plan_ruckig_waypoints against a second formulation of its documented search, built on Ruckig
called directly: the stop-at-every-waypoint chain; chains through Craig's via velocities (F43)
scaled by each of VIA_VELOCITY_SCALES and through the continuous-acceleration spline's (x1, x0.5),
a via velocity Ruckig refuses halved; the fastest kept (the first of equals); then one sweep of
coordinate descent, LOCAL_FACTORS on a waypoint's velocity (all joints, then each joint), a step
kept when it shortens the two segments it joins. Then a requested duration: the fastest chain
stretched (times x c, via velocities / c), else stopping at every waypoint, else refused."""
import numpy as np
import pytest
import ruckig

from arm_control.trajectory.limits import JointLimits
from arm_control.trajectory.records import JointState, TrajectoryError
from arm_control.trajectory.ruckig_planner import LOCAL_FACTORS, VIA_VELOCITY_SCALES, plan_ruckig_waypoints
from arm_control.trajectory.via_points import via_velocities_continuous_acceleration


def _segment(p, v, a, target, target_velocity, limits, minimum=None):
    """Ruckig's time-optimal profile, or None where it refuses the input."""
    n = len(p)
    inp = ruckig.InputParameter(n)
    inp.current_position, inp.current_velocity, inp.current_acceleration = list(p), list(v), list(a)
    inp.target_position, inp.target_velocity = list(target), list(target_velocity)
    inp.target_acceleration = [0.0] * n
    inp.max_velocity, inp.max_acceleration = list(limits.velocity), list(limits.acceleration)
    inp.max_jerk = list(limits.jerk)
    if minimum:
        inp.minimum_duration = float(minimum)
    trajectory = ruckig.Trajectory(n)
    if not np.all(np.isfinite(target_velocity)):
        return None
    try:
        result = ruckig.Ruckig(n).calculate(inp, trajectory)
    except ruckig.RuckigError:
        return None
    return trajectory if result in (ruckig.Result.Working, ruckig.Result.Finished) else None


def _chain(start, points, velocities, limits, minimum=None):
    velocities = np.array(velocities, float)
    state, durations = (start.position, start.velocity, start.acceleration), []
    for k in range(1, len(points)):
        for halving in range(12):
            target = velocities[k] * 0.5 ** halving if halving < 11 else np.zeros(points.shape[1])
            seg = _segment(*state, points[k], target, limits, None if minimum is None else minimum[k - 1])
            if seg is not None:
                velocities[k] = target
                break
        durations.append(seg.duration)
        state = (points[k], velocities[k], np.zeros(points.shape[1]))
    return np.array(durations), velocities


def _craig(points, h, vmax):
    out = np.zeros_like(points)
    for k in range(1, len(points) - 1):
        s0, s1 = (points[k] - points[k - 1]) / h[k - 1], (points[k + 1] - points[k]) / h[k]
        out[k] = np.where(s0 * s1 > 0.0, np.clip(0.5 * (s0 + s1), -vmax, vmax), 0.0)
    return out


def _fastest(start, waypoints, limits):
    """(segment durations, via velocities) of the documented search, step by step."""
    points = np.vstack((start.position, waypoints))
    zero = np.zeros(points.shape[1])
    states = [(start.position, start.velocity, start.acceleration)] + [(w, zero, zero) for w in waypoints]
    stopping = np.array([_segment(*states[k], points[k + 1], zero, limits).duration
                         for k in range(len(waypoints))])
    best = (stopping, np.vstack((start.velocity, np.zeros_like(waypoints))))
    if len(points) < 3:
        return best
    h = np.maximum(stopping, 1e-12)
    heuristic = _craig(points, h, limits.velocity)
    times = np.concatenate(([0.0], np.cumsum(h)))
    spline = np.clip(via_velocities_continuous_acceleration(points, times, start.velocity, 0.0),
                     -limits.velocity, limits.velocity)
    for base, scale in [(heuristic, c) for c in VIA_VELOCITY_SCALES] + [(spline, 1.0), (spline, 0.5)]:
        velocities = base.copy()
        velocities[1:] *= scale
        candidate = _chain(start, points, velocities, limits)
        if candidate[0].sum() < best[0].sum():
            best = candidate
    durations, velocities = best[0].copy(), best[1].copy()
    n = points.shape[1]
    for k in range(1, len(points) - 1):
        before = states[0] if k == 1 else (points[k - 1], velocities[k - 1], zero)
        for mask in [np.ones(n, bool)] + [np.arange(n) == j for j in range(n)]:
            for factor in LOCAL_FACTORS:
                trial = velocities[k].copy()
                trial[mask] = np.clip(trial[mask] * factor, -limits.velocity[mask], limits.velocity[mask])
                if np.array_equal(trial, velocities[k]):
                    continue
                first = _segment(*before, points[k], trial, limits)
                second = first and _segment(points[k], trial, zero, points[k + 1], velocities[k + 1], limits)
                joined = durations[k - 1] + durations[k]
                if second and first.duration + second.duration < joined * (1 - 1e-12):
                    durations[k - 1], durations[k], velocities[k] = first.duration, second.duration, trial
    return durations, velocities


def _problem(seed, n=3, m=4, fast=False):
    rng = np.random.default_rng(seed)
    scale = 4.0 if fast else 1.0
    jerk = np.full(n, np.inf) if seed % 4 == 3 else rng.uniform(5, 40, n) * scale
    limits = JointLimits(-np.full(n, 3.0), np.full(n, 3.0), rng.uniform(0.5, 2.0, n) * scale,
                         rng.uniform(1.0, 4.0, n) * scale, jerk)
    velocity = rng.uniform(-0.5, 0.5, n) * limits.velocity if seed % 2 else np.zeros(n)
    acceleration = rng.uniform(-0.3, 0.3, n) * limits.acceleration if seed % 3 == 1 else np.zeros(n)
    start = JointState(rng.uniform(-1, 1, n), velocity, acceleration)
    # a mostly monotone path (moving through the via points pays) with some turns
    waypoints = start.position + np.cumsum(rng.uniform(-0.4, 1.0, (m, n)) * rng.choice([-1, 1], n), axis=0)
    return start, np.clip(waypoints, -2.9, 2.9), limits


def _via(trajectory):
    return trajectory.evaluate(trajectory.starts)[1]


# (18, 39: a spline velocity beyond -v_max is clipped and it matters; m = 2: a single via point)
CASES = [(seed, n, m, fast) for seed in range(8) for n, m, fast in ((3, 4, False), (2, 3, True))] + [
    (18, 3, 4, False), (39, 3, 4, False), (0, 2, 2, False), (1, 3, 2, True)]


@pytest.mark.parametrize("seed, n, m, fast", CASES)
def test_fastest_chain_is_the_documented_search(seed, n, m, fast):
    start, waypoints, limits = _problem(seed, n, m, fast)
    trajectory = plan_ruckig_waypoints(start, waypoints, limits)
    durations, velocities = _fastest(start, waypoints, limits)
    np.testing.assert_allclose(np.diff(trajectory.starts), durations, rtol=1e-12, atol=0)
    np.testing.assert_allclose(_via(trajectory)[1:-1], velocities[1:-1], rtol=0, atol=1e-9)
    np.testing.assert_allclose(trajectory.evaluate(trajectory.starts[1:])[0], waypoints, rtol=0, atol=1e-9)


@pytest.mark.parametrize("seed", range(4))
def test_a_requested_duration_stretches_the_fastest_chain(seed):
    """Segment times x c, via velocities / c (the time-scaled path), total met to 1e-12."""
    start, waypoints, limits = _problem(2 * seed, fast=seed % 2 == 1)
    fastest = plan_ruckig_waypoints(start, waypoints, limits)
    for duration in (1.3 * fastest.duration, fastest.duration + 0.2):
        stretched = plan_ruckig_waypoints(start, waypoints, limits, duration)
        c = duration / fastest.duration
        assert abs(stretched.duration - duration) <= 1e-12 * duration
        np.testing.assert_allclose(np.diff(stretched.starts), c * np.diff(fastest.starts), rtol=1e-9)
        np.testing.assert_allclose(_via(stretched)[1:-1], _via(fastest)[1:-1] / c, rtol=0, atol=1e-9)
    assert plan_ruckig_waypoints(start, waypoints, limits, None).duration == fastest.duration
    assert plan_ruckig_waypoints(start, waypoints, limits, -1.0).duration == fastest.duration


def test_a_short_fastest_chain_is_stretched_to_under_a_second():
    start, waypoints, limits = _problem(0, 2, 3, True)
    limits = JointLimits(limits.lower, limits.upper, 10 * limits.velocity, 10 * limits.acceleration,
                         10 * limits.jerk)
    fastest = plan_ruckig_waypoints(start, waypoints, limits)
    assert fastest.duration < 0.8
    stretched = plan_ruckig_waypoints(start, waypoints, limits, 0.9)
    assert abs(stretched.duration - 0.9) <= 1e-12
    np.testing.assert_allclose(np.diff(stretched.starts), np.diff(fastest.starts) * 0.9 / fastest.duration,
                               rtol=1e-9)


# A moving start cannot be time-scaled: its first segment, 28 ms in the fastest chain, cannot be
# stretched with the start velocity kept, so a longer duration stops at every waypoint instead.
MOVING = JointState([-0.72], [0.8])
PATH = np.array([[-0.7], [1.24], [1.38], [0.5]])
ONE = JointLimits([-3.0], [3.0], [1.86], [2.55], [np.inf])


def _stopping(duration=None):
    zero = [0.0]
    states = [(MOVING.position, MOVING.velocity, zero)] + [(w, zero, zero) for w in PATH[:-1]]
    stopping = np.array([_segment(*s, w, zero, ONE).duration for s, w in zip(states, PATH, strict=True)])
    if duration is None:
        return stopping
    shares = stopping * (duration / stopping.sum())
    shares[-1] = duration - shares[:-1].sum()
    return np.array([_segment(*s, w, zero, ONE, h).duration
                     for s, w, h in zip(states, PATH, shares, strict=True)])


def test_a_moving_start_that_cannot_be_stretched_stops_at_every_waypoint():
    fastest = plan_ruckig_waypoints(MOVING, PATH, ONE)
    rest = _stopping().sum()
    assert fastest.duration < rest < 1.6 * fastest.duration
    for duration in (1.6 * fastest.duration, 3.0 * fastest.duration):
        slow = plan_ruckig_waypoints(MOVING, PATH, ONE, duration)
        assert abs(slow.duration - duration) <= 1e-12 * duration
        np.testing.assert_allclose(np.diff(slow.starts), _stopping(duration), rtol=1e-12)
        np.testing.assert_allclose(_via(slow)[1:], 0.0, atol=1e-12)
        np.testing.assert_allclose(_via(slow)[0], MOVING.velocity, atol=1e-12)
        np.testing.assert_allclose(slow.evaluate(slow.starts[1:])[0], PATH, atol=1e-9)
    # between the fastest and stopping at every waypoint there is no chain: refused, with both times
    duration = 0.5 * (fastest.duration + rest)
    with pytest.raises(TrajectoryError) as error:
        plan_ruckig_waypoints(MOVING, PATH, ONE, duration)
    assert (error.value.code, error.value.details) == ("PLANNING_FAILED", {"value": duration})
    assert error.value.message == (f"ruckig found no chain through the waypoints lasting {duration:.6g} s "
                                   f"(the fastest takes {fastest.duration:.6g} s)")
    # within the 1e-9 allowance below stopping at every waypoint: that chain
    close = plan_ruckig_waypoints(MOVING, PATH, ONE, rest * (1 - 0.5e-9))
    np.testing.assert_allclose(np.diff(close.starts), _stopping(), rtol=1e-9)
    with pytest.raises(TrajectoryError) as error:
        plan_ruckig_waypoints(MOVING, PATH, ONE, fastest.duration * (1 - 2e-9))
    assert error.value.code == "JOINT_LIMIT_VIOLATED"


def test_a_duration_within_the_allowance_below_the_fastest_is_the_fastest():
    """Up to 1e-9 below the fastest is not 'too short', and Ruckig has nothing faster to stretch:
    the fastest chain is the answer (it was refused as PLANNING_FAILED, 'no chain lasting
    5.06287 s (the fastest takes 5.06287 s)', before the fix)."""
    for start, waypoints, limits in (_problem(0), _problem(4), (MOVING, PATH, ONE)):
        fastest = plan_ruckig_waypoints(start, waypoints, limits)
        for eps in (1e-12, 0.5e-9):
            close = plan_ruckig_waypoints(start, waypoints, limits, fastest.duration * (1 - eps))
            np.testing.assert_array_equal(close.starts, fastest.starts)
