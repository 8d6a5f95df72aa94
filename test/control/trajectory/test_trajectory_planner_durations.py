"""plan(): how the polynomial and LSPB methods choose their duration. The fastest is tight (the
binding limit used to within its 1e-9 allowance, never beyond), a requested duration is met,
a too-short one is refused with the exact cause; the peaks come from a second formulation (the
boundary conditions solved as a linear system, peaks at the roots of the next derivative)."""
import numpy as np
import pytest

from arm_control.trajectory import JointLimits, JointState, TrajectoryError, check_limits, lspb, plan

NAMES = ("j_a", "j_b", "j_c")


def _limits(seed, jerk=(np.inf,) * 3, bound=3.0):
    rng = np.random.default_rng(seed)
    return JointLimits(-np.full(3, bound), np.full(3, bound), rng.uniform(0.5, 2.0, 3),
                       rng.uniform(1.0, 4.0, 3), jerk, NAMES)


def _peaks(q0, q1, T, v0, a0, quintic):
    """Per joint, max |θ̇|, |θ̈|, |θ⃛| over [0, T] of the polynomial with θ(0)=q0, θ̇(0)=v0
    (θ̈(0)=a0 for the quintic) and θ(T)=q1 at rest."""
    degree = 5 if quintic else 3
    peaks = np.zeros((3, len(q0)))
    for j in range(len(q0)):
        rows, rhs = [], []
        for t, order, value in ((0.0, 0, q0[j]), (0.0, 1, v0[j]), (T, 0, q1[j]), (T, 1, 0.0)) + (
                ((0.0, 2, a0[j]), (T, 2, 0.0)) if quintic else ()):
            row = [np.prod(range(i - order + 1, i + 1)) * t ** (i - order) if i >= order else 0.0
                   for i in range(degree + 1)]
            rows.append(row)
            rhs.append(value)
        c = np.linalg.solve(np.array(rows, float), np.array(rhs))         # ascending powers
        poly = np.poly1d(c[::-1])
        for k in range(3):
            d = np.polyder(poly, k + 1)
            candidates = [0.0, T] + [r.real for r in np.atleast_1d(np.polyder(d).roots)
                                     if abs(r.imag) < 1e-12 and 0.0 < r.real < T]
            peaks[k, j] = max(abs(d(t)) for t in candidates)
    return peaks


def _ratio(peaks, limits):
    return np.max(peaks / np.vstack((limits.velocity, limits.acceleration, limits.jerk)))


@pytest.mark.parametrize("method", ["cubic", "quintic"])
def test_fastest_from_a_moving_start_uses_the_binding_limit(method):
    """From a moving (and, for the quintic, accelerating) start the time is found by bisection:
    the binding limit is reached to 1e-10 and never exceeded beyond the 1e-9 allowance, toward
    the goal (faster than the rest-to-rest time) as well as away from it."""
    quintic = method == "quintic"
    for seed in range(4):
        rng = np.random.default_rng(seed)
        limits = _limits(seed, rng.uniform(5.0, 20.0, 3) if quintic else (np.inf,) * 3)
        q0, q1 = rng.uniform(-1, 1, 3), rng.uniform(-1, 1, 3)
        toward = 1.0 if seed % 2 else -1.0
        v0 = toward * np.sign(q1 - q0) * rng.uniform(0.2, 0.8, 3) * limits.velocity
        a0 = rng.uniform(-0.5, 0.5, 3) * limits.acceleration if quintic else np.zeros(3)
        s = plan(method, JointState(q0, v0, a0), [q1], limits)
        ratio = _ratio(_peaks(q0, q1, s.duration, v0, a0, quintic), limits)
        assert 1.0 - 1e-10 <= ratio <= 1.0 + 1e-9 + 1e-12, (seed, ratio)
        np.testing.assert_array_equal(s.waypoint_times, [0.0, s.duration])


def test_a_requested_duration_is_met_from_rest_and_from_a_moving_start():
    limits = _limits(1)
    for method in ("cubic", "quintic", "cubic_via", "cubic_via_continuous", "lspb", "lspb_via"):
        s = plan(method, [0.0, 0.0, 0.0], [[0.1, -0.05, 0.02]], limits, duration=0.8)
        assert s.duration == pytest.approx(0.8, rel=1e-12) and s.times[-1] == s.duration
    moving = JointState([0.0, 0.0, 0.0], [0.05, 0.0, -0.05])
    for method in ("cubic", "quintic"):
        s = plan(method, moving, [[0.1, -0.05, 0.02], [0.2, 0.0, 0.0]], limits, duration=0.9)
        assert s.duration == pytest.approx(0.9, rel=1e-12)
        np.testing.assert_allclose(s.velocities[0], moving.velocity, rtol=0, atol=1e-12)


def test_a_duration_within_the_allowance_of_the_fastest_is_accepted():
    """1e-9 relative below the fastest is still 'the fastest' (the limits' own allowance)."""
    limits = _limits(2)
    for method in ("cubic", "quintic"):
        fastest = plan(method, np.zeros(3), [[0.05, -0.04, 0.03]], limits).duration
        s = plan(method, np.zeros(3), [[0.05, -0.04, 0.03]], limits, duration=fastest * (1 - 0.9e-9))
        assert s.duration == pytest.approx(fastest * (1 - 0.9e-9), rel=1e-15)


@pytest.mark.parametrize("method, jerk, kind", [("cubic", np.inf, "velocity"),
                                                ("cubic", np.inf, "acceleration"), ("quintic", 2.0, "jerk")])
def test_too_short_a_polynomial_names_the_worst_peak(method, jerk, kind):
    limits = JointLimits(-np.full(3, 3.0), np.full(3, 3.0), [1.0, 0.5, 2.0], [2.0, 4.0, 1.0], jerk, NAMES)
    q0 = np.zeros(3)
    q1 = {"velocity": np.array([2.0, 2.0, 1.0]), "acceleration": np.array([0.01, 0.02, 0.2]),
          "jerk": np.array([0.1, 0.3, 0.1])}[kind]
    fastest = plan(method, q0, [q1], limits).duration
    duration = 0.7 * fastest
    with pytest.raises(TrajectoryError) as error:
        plan(method, q0, [q1], limits, duration=duration)
    peaks = _peaks(q0, q1, duration, np.zeros(3), np.zeros(3), method == "quintic")
    ratios = peaks / np.vstack((limits.velocity, limits.acceleration, limits.jerk))
    k, j = np.unravel_index(np.argmax(ratios), ratios.shape)
    assert ("velocity", "acceleration", "jerk")[k] == kind
    bound = (limits.velocity, limits.acceleration, limits.jerk)[k][j]
    assert error.value.code == "JOINT_LIMIT_VIOLATED"
    assert error.value.message == (f"{method}: duration {duration:.6g} s is shorter than the fastest within "
                                   f"the limits, {fastest:.6g} s: its peak {kind} of {NAMES[j]} is "
                                   f"{peaks[k, j]:.6g}, beyond the limit {bound:.6g}")
    assert error.value.details.keys() == {"joint", "value", "minimum"}
    assert error.value.details["joint"] == NAMES[j] and error.value.details["value"] == duration
    assert error.value.details["minimum"] == pytest.approx(fastest, rel=1e-12)


def test_a_start_acceleration_beyond_its_limit_cannot_be_planned():
    limits = _limits(3, (10.0,) * 3)
    start = JointState(np.zeros(3), np.zeros(3), [0.0, 1.5 * limits.acceleration[1], 0.0])
    with pytest.raises(TrajectoryError) as error:
        plan("quintic", start, [[0.1, 0.1, 0.1]], limits)
    assert (error.value.code, error.value.details) == ("PLANNING_FAILED", {})
    assert error.value.message == "quintic: no duration brings the start velocity within the limits"


def test_a_broken_position_limit_is_reported_with_its_sample():
    """A cubic from a start moving toward the upper bound overshoots it: the planner's final
    check names the joint, kind, time, value and limit of the worst sample."""
    wide = JointLimits(np.full(3, -5.0), np.full(3, 5.0), [1.0, 1.0, 1.0], [2.0, 2.0, 2.0], None, NAMES)
    narrow = JointLimits(np.full(3, -1.0), np.full(3, 1.0), [1.0, 1.0, 1.0], [2.0, 2.0, 2.0], None, NAMES)
    start = JointState([0.0, 0.9, 0.0], [0.0, 0.9, 0.0])
    samples = plan("cubic", start, [[0.1, 1.0, 0.0]], wide, sample_period=0.01)
    worst = check_limits(samples, narrow.lower, narrow.upper, narrow.velocity, narrow.acceleration, None,
                         NAMES)[0]
    with pytest.raises(TrajectoryError) as error:
        plan("cubic", start, [[0.1, 1.0, 0.0]], narrow, sample_period=0.01)
    assert (worst.kind, worst.joint_name) == ("position", "j_b")
    assert error.value.code == "JOINT_LIMIT_VIOLATED" and error.value.message == f"cubic: {worst.describe()}"
    assert error.value.details == {"joint": "j_b", "kind": "position", "time": worst.time,
                                   "value": worst.value, "limit": 1.0}


LSPB_LIMITS = JointLimits(np.full(3, -3.0), np.full(3, 3.0), [1.0, 0.5, 2.0], [2.0, 4.0, 1.0], None, NAMES)
LSPB_POINTS = np.array([[0.0, 0.0, 0.0], [0.2, 1.0, 0.3], [0.5, 2.0, 0.6]])


def _too_short(method, duration, fastest, cause, joint):
    return (f"{method}: duration {duration:.6g} s is shorter than the fastest within the limits, "
            f"{fastest:.6g} s: {cause}", {"joint": joint, "value": duration, "minimum": fastest})


def _refusal(method, duration):
    with pytest.raises(TrajectoryError) as error:
        plan(method, LSPB_POINTS[0], LSPB_POINTS[1:], LSPB_LIMITS, duration=duration)
    assert error.value.code == "JOINT_LIMIT_VIOLATED"
    return error.value.message, error.value.details


def test_too_short_an_lspb_names_the_segment_and_the_cause():
    segments = [lspb.fastest_lspb(a, b, LSPB_LIMITS.velocity, LSPB_LIMITS.acceleration)
                for a, b in zip(LSPB_POINTS[:-1], LSPB_POINTS[1:], strict=True)]
    fastest = sum(s.duration for s in segments)
    s = plan("lspb", LSPB_POINTS[0], LSPB_POINTS[1:], LSPB_LIMITS)
    assert s.duration == pytest.approx(fastest, rel=1e-12)
    for factor in (0.95, 0.3):
        duration = factor * fastest
        shares = [s.duration * factor for s in segments]
        for k, h in enumerate(shares):            # the first segment that cannot be flown in its share
            try:
                segment = lspb.LSPB(LSPB_POINTS[k], LSPB_POINTS[k + 1], h, LSPB_LIMITS.acceleration, NAMES)
            except TrajectoryError as cause:
                expected = _too_short("lspb", duration, fastest, f"segment {k}: {cause}",
                                      cause.details["joint"])
                break
            ratio = np.abs(segment.velocity) / LSPB_LIMITS.velocity
            if np.any(ratio > 1 + 1e-9):
                j = int(np.argmax(ratio))
                expected = _too_short("lspb", duration, fastest, f"segment {k}: the velocity of {NAMES[j]} "
                                      f"is {abs(segment.velocity[j]):.6g}, beyond its limit "
                                      f"{LSPB_LIMITS.velocity[j]:.6g}", NAMES[j])
                break
        message, details = _refusal("lspb", duration)
        assert (message, details["joint"], details["value"]) == (expected[0], expected[1]["joint"], duration)
        assert details["minimum"] == pytest.approx(fastest, rel=1e-12)
        assert ("velocity of" in message) == (factor == 0.95)


def test_too_short_lspb_via_points_name_the_segment_and_the_cause():
    fastest = lspb.fastest_lspb_via(LSPB_POINTS, LSPB_LIMITS.velocity, LSPB_LIMITS.acceleration, NAMES)
    for factor in (0.95, 0.3):
        duration = factor * fastest.duration
        durations = fastest.durations * factor
        try:
            via = lspb.LSPBVia(LSPB_POINTS, durations, LSPB_LIMITS.acceleration, NAMES)
        except TrajectoryError as cause:
            expected = _too_short("lspb_via", duration, fastest.duration, str(cause), cause.details["joint"])
        else:
            ratio = np.abs(via.velocities) / LSPB_LIMITS.velocity
            k, j = np.unravel_index(np.argmax(ratio), ratio.shape)
            expected = _too_short("lspb_via", duration, fastest.duration, f"segment {k}: the velocity of "
                                  f"{NAMES[j]} is {abs(via.velocities[k, j]):.6g}, beyond its limit "
                                  f"{LSPB_LIMITS.velocity[j]:.6g}", NAMES[j])
        message, details = _refusal("lspb_via", duration)
        assert (message, details["joint"], details["value"]) == (expected[0], expected[1]["joint"], duration)
        assert details["minimum"] == pytest.approx(fastest.duration, rel=1e-12)
        assert ("velocity of" in message) == (factor == 0.95)
    # a longer duration shares the time as the fastest does
    s = plan("lspb_via", LSPB_POINTS[0], LSPB_POINTS[1:], LSPB_LIMITS, duration=1.5 * fastest.duration)
    np.testing.assert_allclose(s.waypoint_times, 1.5 * fastest.via_times, rtol=1e-12)


def _rest_to_rest(delta, vmax, amax):
    """The trapezoid's (or triangle's) minimum time, closed form."""
    delta = np.abs(delta)
    return np.where(delta >= vmax**2 / amax, delta / vmax + vmax / amax, 2.0 * np.sqrt(delta / amax))


def test_the_time_is_shared_as_the_rest_to_rest_minimum_times():
    """Segment durations are proportional to the slowest joint's rest-to-rest minimum time (a
    moving start adds its stopping time |θ̇0|/θ̈max to the first), for every polynomial method."""
    limits = JointLimits(np.full(3, -3.0), np.full(3, 3.0), [0.5, 1.0, 2.0], [4.0, 2.0, 1.0], None, NAMES)
    points = np.array([[0.0, 0.0, 0.0], [2.0, 0.5, 0.1], [2.1, 0.4, 2.0], [0.0, -0.5, 1.0]])
    velocity = np.array([0.2, 0.0, -0.3])
    for method in ("cubic", "quintic", "cubic_via", "cubic_via_continuous"):
        for v0 in (np.zeros(3), velocity):
            nominal = _rest_to_rest(np.diff(points, axis=0), limits.velocity, limits.acceleration).max(axis=1)
            nominal[0] += np.max(np.abs(v0) / limits.acceleration)
            s = plan(method, JointState(points[0], v0), points[1:], limits)
            shares = np.diff(s.waypoint_times)
            np.testing.assert_allclose(shares / shares.sum(), nominal / nominal.sum(), rtol=1e-9,
                                       err_msg=method)


def test_point_to_point_stops_at_every_waypoint_after_a_moving_start():
    limits = _limits(4)
    start = JointState([0.0, 0.0, 0.0], [0.3, -0.2, 0.1])
    for method in ("cubic", "quintic"):
        s = plan(method, start, [[0.4, -0.3, 0.2], [0.0, 0.2, -0.2], [0.3, 0.3, 0.3]], limits,
                 sample_period=1e-3)
        for t in s.waypoint_times[1:-1]:
            around = np.searchsorted(s.times, t) + np.array([-1, 0, 1])
            bound = 2e-3 * limits.acceleration.max()          # two periods at the acceleration limit
            np.testing.assert_allclose(s.velocities[around], 0.0, rtol=0, atol=bound, err_msg=method)


@pytest.mark.parametrize("method", ["cubic_via", "cubic_via_continuous"])
def test_via_point_splines_ignore_the_jerk_limit_and_name_themselves_when_too_short(method):
    """A cubic spline's jerk is piecewise constant and not limited (only cubic's peaks in velocity
    and acceleration are fitted): a tight jerk limit leaves the fastest spline as it is. A too-short
    duration is refused naming the method asked for."""
    points = [[0.5, -0.2, 0.3], [1.0, 0.4, 0.0]]
    free = JointLimits(-np.full(3, 3.0), np.full(3, 3.0), [1.0, 0.5, 2.0], [2.0, 4.0, 1.0], np.inf, NAMES)
    tight = JointLimits(-np.full(3, 3.0), np.full(3, 3.0), [1.0, 0.5, 2.0], [2.0, 4.0, 1.0], 1e-3, NAMES)
    fastest = plan(method, np.zeros(3), points, free).duration
    assert plan(method, np.zeros(3), points, tight).duration == fastest
    with pytest.raises(TrajectoryError) as error:
        plan(method, np.zeros(3), points, free, duration=0.5 * fastest)
    assert error.value.message.startswith(f"{method}: duration {0.5 * fastest:.6g} s is shorter than the "
                                          "fastest")
