"""RuckigInput, plan_ruckig, the trajectory record, Craig's via velocities and the segment
chain: exact refusals (field, joint, message), the conversion to Ruckig's own record, and
the results compared with Ruckig called directly (the pip package, the independent reference)."""
import numpy as np
import pytest
import ruckig

from arm_control.trajectory.limits import JointLimits
from arm_control.trajectory.records import JointState, TrajectoryError
from arm_control.trajectory.ruckig_planner import (
    RuckigInput,
    _chain,
    plan_ruckig,
    ruckig_input,
    via_velocities,
)

NAMES = ("a", "b")
GOOD = {"current_position": [0.0, 0.1], "target_position": [1.0, -0.5], "max_velocity": [1.0, 2.0],
        "max_acceleration": [2.0, 3.0], "max_jerk": [10.0, np.inf]}


def _refusal(**fields):
    with pytest.raises(TrajectoryError) as error:
        plan_ruckig(RuckigInput(**{**GOOD, **fields}))
    assert error.value.code == "INVALID_REQUEST"
    return error.value.message, error.value.details


def _direct(fields, n=2):
    """Ruckig's own offline calculation of the same input (missing derivatives zero)."""
    inp = ruckig.InputParameter(n)
    for name, value in fields.items():
        setattr(inp, name, [float(x) for x in np.reshape(value, -1)] if name != "minimum_duration" else value)
    trajectory = ruckig.Trajectory(n)
    return ruckig.Ruckig(n).calculate(inp, trajectory), trajectory


def test_every_field_is_checked_for_size_and_value():
    fields = ("current_position", "target_position", "max_velocity", "max_acceleration", "max_jerk",
              "current_velocity", "current_acceleration", "target_velocity", "target_acceleration")
    for field in fields:
        assert _refusal(**{field: [1.0, 1.0, 1.0]} if field != "current_position" else
                        {"target_position": [1.0]}) == (
            (f"{field} must have 2 entries, got 3", {"field": field}) if field != "current_position" else
            ("target_position must have 2 entries, got 1", {"field": "target_position"}))
        for bad in (np.nan, np.inf, -np.inf):
            if field == "max_jerk" and bad == np.inf:
                continue                                   # an infinite jerk limit means not limited
            problem = "limits must be > 0" if field.startswith("max_") else "must be finite"
            names = {"names": NAMES}
            assert _refusal(**{field: [0.5, bad]}, **names) == (f"{field} of b is {bad}; {problem}",
                                                                  {"field": field, "joint": "b"})
    for field in ("max_velocity", "max_acceleration", "max_jerk"):
        for bad in (0.0, -1.0):
            assert _refusal(**{field: [bad, 1.0]}) == (f"{field} of joint 0 is {bad}; limits must be > 0",
                                                         {"field": field, "joint": "joint 0"})
    # an absent derivative does not end the checks of the fields after it
    assert _refusal(current_velocity=None, target_velocity=[0.0]) == (
        "target_velocity must have 2 entries, got 1", {"field": "target_velocity"})
    # None is no number (read as NaN)
    assert _refusal(current_velocity=[None, 0.0], names=NAMES) == (
        "current_velocity of a is nan; must be finite", {"field": "current_velocity", "joint": "a"})
    # a (1, n) array holds n entries
    assert _refusal(max_velocity=[[1.0, -2.0]], names=NAMES) == (
        "max_velocity of b is -2.0; limits must be > 0", {"field": "max_velocity", "joint": "b"})


def test_position_limits_and_minimum_duration_are_checked():
    for field in ("min_position", "max_position"):
        for value in ([0.0], [0.0, np.nan], [None, 1.0], [0.0, 1.0, 2.0]):
            assert _refusal(**{field: value}) == (f"{field} must hold 2 numbers, got {value}",
                                                  {"field": field})
    for value in (-1.0, -1e-300, np.nan):
        assert _refusal(minimum_duration=value) == (f"minimum_duration must be >= 0 s, got {value}",
                                                    {"field": "minimum_duration"})
    for value in (0.0, 0.5, 3.0):
        traj = plan_ruckig(RuckigInput(**GOOD, minimum_duration=value, min_position=[[-2.0, -2.0]],
                                       max_position=[2.0, 2.0]))
        _, direct = _direct({**GOOD, "minimum_duration": value})
        assert traj.duration == pytest.approx(max(value, direct.duration), rel=1e-12)


def test_the_input_record_is_ruckigs_own():
    """Missing derivatives are zero; a (1, n) array is read as n entries; the result, duration,
    per-joint minimum times and states are those of Ruckig called directly."""
    rest = {k: v for k, v in GOOD.items() if k != "current_position"}
    traj = plan_ruckig(RuckigInput(np.array([[0.0, 0.1]]), **rest))
    result, direct = _direct(GOOD)
    assert traj.result == result == ruckig.Result.Working
    assert traj.duration == direct.duration and traj.n == 2
    np.testing.assert_array_equal(traj.independent_min_durations, direct.independent_min_durations)
    assert traj.names == ("joint 0", "joint 1")
    assert traj.limiting_joint == f"joint {int(np.argmax(direct.independent_min_durations))}"
    for t in (0.0, 0.3 * direct.duration, direct.duration):
        state = traj.state_at(t)
        assert isinstance(state, JointState)
        got = (state.position, state.velocity, state.acceleration)
        for value, expected in zip(got, direct.at_time(t), strict=True):
            np.testing.assert_array_equal(value, expected)
    np.testing.assert_array_equal(traj.state_at(0.0).velocity, [0.0, 0.0])
    p, v, a = traj.evaluate([0, 1])                     # integer times are times too
    np.testing.assert_array_equal(np.array([p[1], v[1], a[1]]), np.array(direct.at_time(1.0)))
    named = plan_ruckig(RuckigInput(**GOOD, names=NAMES))
    assert named.names == NAMES
    assert named.limiting_joint == NAMES[int(np.argmax(direct.independent_min_durations))]


def test_a_moving_target_state_is_reached():
    limits = JointLimits([-3.0] * 2, [3.0] * 2, [1.0, 2.0], [2.0, 3.0], [10.0, 20.0], NAMES)
    target = JointState([1.0, -0.5], [0.3, -0.2], [0.4, 0.5])
    traj = plan_ruckig(ruckig_input(JointState([0.0, 0.1], [0.1, 0.0], [0.2, 0.0]), target, limits))
    end = traj.state_at(traj.duration)
    for got, expected in ((end.position, target.position), (end.velocity, target.velocity),
                          (end.acceleration, target.acceleration)):
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-9)


def test_an_input_ruckig_rejects_is_an_invalid_request_with_ruckigs_words():
    fields = {**GOOD, "target_velocity": [0.0, 2.5]}
    with pytest.raises(ruckig.RuckigError) as direct:
        _direct(fields)
    with pytest.raises(TrajectoryError) as error:
        plan_ruckig(RuckigInput(**fields))
    assert (error.value.code, error.value.details) == ("INVALID_REQUEST", {})
    assert error.value.message == f"ruckig rejected the input: {str(direct.value).strip()}"
    assert error.value.message.startswith("ruckig rejected the input: [ruckig] target velocity")


def _craig(points, h, vmax):
    """F43 by hand, per joint and interior point: 0 on a sign change or a zero slope, else the mean slope."""
    slopes = [(points[k + 1] - points[k]) / h[k] for k in range(len(h))]
    out = np.zeros_like(points)
    for k in range(1, len(points) - 1):
        for j in range(points.shape[1]):
            s0, s1 = slopes[k - 1][j], slopes[k][j]
            out[k, j] = 0.0 if s0 * s1 <= 0.0 else min(max(0.5 * (s0 + s1), -vmax[j]), vmax[j])
    return out


def test_via_velocities_are_craigs_heuristic():
    rng = np.random.default_rng(5)
    cases = [np.array([[0.0, 0.0], [1.0, 1.0], [1.0, 2.0], [3.0, 2.0], [2.0, 0.0]]),      # zero slopes
             np.array([[0.0, 0.0], [-1.0, 1.0], [1.0, 3.0], [2.0, 5.0]]),                   # -1, 2, 1
             np.cumsum(rng.uniform(-1, 1, (7, 2)), axis=0)]
    for points in cases:
        h = rng.uniform(0.2, 2.0, len(points) - 1)
        vmax = np.array([0.8, 5.0])
        got = via_velocities(points, h, vmax, start_velocity=[0.25, -0.5])
        expected = _craig(points, h, vmax)
        expected[0] = [0.25, -0.5]
        np.testing.assert_array_equal(got, expected)
    # clipped on both sides, and integer input is numbers too
    v = via_velocities(np.array([[0, 0], [4, -4], [8, -8]]), [1, 1], [1.5, 2.0])
    np.testing.assert_array_equal(v, [[0.0, 0.0], [1.5, -2.0], [0.0, 0.0]])


LIMITS = JointLimits([-3.0] * 2, [3.0] * 2, [1.0, 2.0], [2.0, 3.0], [10.0, 20.0], NAMES)
POINTS = np.array([[0.0, 0.0], [0.5, 0.4], [1.0, 1.0]])


def _ends(segments):
    return np.array([s.state_at(s.duration).position for s in segments])


def test_chain_halves_an_infeasible_via_velocity():
    """3·v_max at the via point is refused by Ruckig; halved twice it is 0.75·v_max and kept."""
    segments, used = _chain(JointState(POINTS[0]), POINTS, [[0, 0], [3, 6], [0, 0]], LIMITS)   # ints too
    np.testing.assert_array_equal(used, [[0.0, 0.0], [0.75, 1.5], [0.0, 0.0]])
    np.testing.assert_allclose(_ends(segments), POINTS[1:], rtol=0, atol=1e-12)
    np.testing.assert_allclose(segments[0].state_at(segments[0].duration).velocity, [0.75, 1.5], atol=1e-12)


def test_chain_stops_at_a_via_point_no_velocity_can_reach():
    segments, used = _chain(JointState(POINTS[0]), POINTS, [[0.0, 0.0], [np.inf, 0.5], [0.0, 0.0]], LIMITS)
    np.testing.assert_array_equal(used, np.zeros((3, 2)))
    np.testing.assert_allclose(_ends(segments), POINTS[1:], rtol=0, atol=1e-12)


def test_chain_segments_last_the_durations_asked():
    velocities = np.array([[0.0, 0.0], [0.3, 0.5], [0.0, 0.0]])
    fastest, _ = _chain(JointState(POINTS[0]), POINTS, velocities, LIMITS)
    asked = [1.7 * s.duration for s in fastest]
    segments, used = _chain(JointState(POINTS[0]), POINTS, velocities, LIMITS, asked)
    np.testing.assert_allclose([s.duration for s in segments], asked, rtol=1e-12)
    np.testing.assert_array_equal(used, velocities)
