"""Contracts of the trajectory records, sampling and limit check (records.py, sampling.py,
limits.py): every branch, boundary and message, pure numpy (closes mutation-test holes, issue 14)."""

from types import SimpleNamespace

import numpy as np
import pytest

from arm_control.trajectory.limits import JointLimits, LimitViolation, check_limits, peak_ratios
from arm_control.trajectory.records import (
    ERROR_CODES,
    JointState,
    JointTrajectorySamples,
    TrajectoryError,
)
from arm_control.trajectory.sampling import (
    ConcatenatedTrajectory,
    concatenate_samples,
    sample_times,
    sample_trajectory,
)


class Ramp:
    """q(t) = q0 + v·t per joint, a trajectory with duration and evaluate (the planner protocol)."""

    def __init__(self, q0, v, duration):
        self.q0, self.v, self.duration = np.asarray(q0, float), np.asarray(v, float), duration

    def evaluate(self, times):
        t = np.atleast_1d(np.asarray(times, float))[:, None]
        return self.q0 + self.v * t, self.v * np.ones_like(t), 2.0 * self.v * np.ones_like(t)


def _samples(times, positions, velocities=None, accelerations=None, names=()):
    P = np.asarray(positions, float)
    V = np.zeros_like(P) if velocities is None else np.asarray(velocities, float)
    A = np.zeros_like(P) if accelerations is None else np.asarray(accelerations, float)
    t = np.asarray(times, float)
    return JointTrajectorySamples(t, P, V, A, "test", float(t[-1]) if t.size else 0.0, tuple(names))


# ---------------------------------------------------------------- records


def test_trajectory_error_carries_code_message_and_details():
    e = TrajectoryError("JOINT_LIMIT_VIOLATED", "too fast", joint="j2", value=3.0)
    assert (e.code, e.message, str(e), e.details) == (
        "JOINT_LIMIT_VIOLATED",
        "too fast",
        "too fast",
        {"joint": "j2", "value": 3.0},
    )
    assert isinstance(e, ValueError)
    for code in ERROR_CODES:
        assert TrajectoryError(code, "m").code == code
    with pytest.raises(ValueError) as info:
        TrajectoryError("NOT_A_CODE", "m")
    assert str(info.value) == f"code must be one of {ERROR_CODES}, got 'NOT_A_CODE'"


def test_joint_state_fills_zero_derivatives_as_float_and_checks_sizes():
    s = JointState([[1, 2, 3]])
    assert s.position.shape == (3,) and s.position.dtype == float
    assert np.array_equal(s.velocity, np.zeros(3)) and np.array_equal(s.acceleration, np.zeros(3))
    assert s.velocity.dtype == float and s.acceleration.dtype == float and s.at_rest
    given = JointState([0, 0], velocity=[[1, 2]], acceleration=[3, 4])
    assert given.velocity.dtype == float and given.acceleration.dtype == float
    assert np.array_equal(given.velocity, [1.0, 2.0]) and np.array_equal(given.acceleration, [3.0, 4.0])
    assert not JointState([0.0, 0.0], velocity=[0.0, 1e-9]).at_rest
    assert not JointState([0.0, 0.0], acceleration=[-1e-9, 0.0]).at_rest
    assert JointState([0.0], [0.0], [0.0]).at_rest
    source = np.array([1.0, 2.0])
    JointState(source).position[0] = 5.0  # a copy: the caller's array is not aliased
    assert source[0] == 1.0
    for name in ("velocity", "acceleration"):
        with pytest.raises(ValueError) as info:
            JointState([0.0, 0.0], **{name: [1.0, 2.0, 3.0]})
        assert str(info.value) == f"JointState.{name} must have 2 entries, got 3"


def test_samples_record_sizes_and_defaults():
    s = _samples([0.0, 0.5, 1.0], np.zeros((3, 2)))
    assert s.n == 2 and len(s) == 3 and s.joint_names == ()
    assert s.waypoint_times.shape == (0,)


# ---------------------------------------------------------------- sampling


def test_sample_times_ends_exactly_at_the_duration():
    assert np.array_equal(sample_times(0.25, 0.1), [0.0, 0.1, 0.2, 0.25])
    assert np.allclose(sample_times(0.3, 0.1), [0.0, 0.1, 0.2, 0.3], rtol=0, atol=1e-15)
    assert sample_times(0.3, 0.1)[-1] == 0.3
    assert np.array_equal(sample_times(0.0, 0.1), [0.0])
    assert np.array_equal(sample_times(1.0, 0.25), [0.0, 0.25, 0.5, 0.75, 1.0])
    assert np.array_equal(sample_times(0.05, 0.1), [0.0, 0.05])
    # a regular sample within 1e-9·period of the end is replaced by the end, not kept twice
    t = sample_times(1.0 + 1e-12, 0.1)
    assert t.size == 11 and t[-1] == 1.0 + 1e-12 and np.all(np.diff(t) > 0.09)
    # a regular sample 1e-6·period before the end is kept
    t = sample_times(1.0 + 1e-7, 0.1)
    assert t.size == 12 and t[-2] == pytest.approx(1.0, abs=1e-12)
    assert sample_times(3, 1).dtype == float and sample_times(2.5, 0.5).size == 6
    # the end margin is 1e-9·period (not 1e-9/period): a sample 5e-10 s before the end is kept
    t = sample_times(1.0 + 5e-9, 0.1)
    assert t.size == 12 and t[-1] == 1.0 + 5e-9


@pytest.mark.parametrize("period", [0.0, -0.1, np.nan, np.inf])
def test_sample_times_rejects_a_bad_period(period):
    with pytest.raises(ValueError) as info:
        sample_times(1.0, period)
    assert str(info.value) == f"period must be a finite number > 0 s, got {float(period)}"


@pytest.mark.parametrize("duration", [-1e-9, np.nan, np.inf])
def test_sample_times_rejects_a_bad_duration(duration):
    with pytest.raises(ValueError) as info:
        sample_times(duration, 0.1)
    assert str(info.value) == f"duration must be a finite number >= 0 s, got {float(duration)}"


def test_sample_trajectory_fills_the_record():
    s = sample_trajectory(Ramp([1.0, 2.0], [0.5, -1.0], 0.25), 0.1, "ramp", ["a", "b"], [0, 1])
    assert np.array_equal(s.times, [0.0, 0.1, 0.2, 0.25])
    assert np.allclose(s.positions[:, 1], 2.0 - s.times) and np.allclose(s.velocities, [0.5, -1.0])
    assert np.allclose(s.accelerations, [1.0, -2.0])
    assert (s.method, s.duration, s.joint_names) == ("ramp", 0.25, ("a", "b"))
    assert isinstance(s.duration, float) and isinstance(s.joint_names, tuple)
    assert s.waypoint_times.dtype == float and np.array_equal(s.waypoint_times, [0.0, 1.0])
    plain = sample_trajectory(Ramp([0.0], [1.0], 1), 0.5, "ramp")
    assert (
        plain.joint_names == () and plain.waypoint_times.shape == (0,) and isinstance(plain.duration, float)
    )


def test_concatenated_samples_keep_the_shared_instant_once():
    a = sample_trajectory(Ramp([0.0], [1.0], 0.2), 0.1, "a")
    b = sample_trajectory(Ramp([0.2], [2.0], 0.3), 0.1, "b")
    c = sample_trajectory(Ramp([0.8], [-1.0], 0.1), 0.1, "c")
    s = concatenate_samples([a, b, c], "joined", ["j"])
    assert np.allclose(s.times, [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6], rtol=0, atol=1e-12)
    assert np.allclose(s.positions[:, 0], [0.0, 0.1, 0.2, 0.4, 0.6, 0.8, 0.7], rtol=0, atol=1e-12)
    assert np.allclose(s.velocities[:, 0], [1, 1, 1, 2, 2, 2, -1])
    assert np.allclose(s.accelerations[:, 0], [2, 2, 2, 4, 4, 4, -2])
    assert np.allclose(s.waypoint_times, [0.0, 0.2, 0.5, 0.6], rtol=0, atol=1e-12)
    assert s.duration == pytest.approx(0.6, abs=1e-12)
    assert (s.method, s.joint_names) == ("joined", ("j",))


def test_concatenated_trajectory_picks_the_segment_of_each_time():
    segments = [
        Ramp([0.0, 0.0], [1.0, 0.0], 1.0),
        Ramp([1.0, 0.0], [0.0, 2.0], 2.0),
        Ramp([1.0, 4.0], [-1.0, 0.0], 0.5),
    ]
    whole = ConcatenatedTrajectory(iter(segments))
    assert whole.duration == 3.5 and isinstance(whole.duration, float)
    assert np.array_equal(whole.starts, [0.0, 1.0, 3.0, 3.5])
    times = [-0.5, 0.0, 0.5, 1.0, 2.0, 3.0, 3.25, 3.5, 4.0]
    p, v, a = whole.evaluate(times)
    expected = [[-0.5, 0], [0, 0], [0.5, 0], [1, 0], [1, 2], [1, 4], [0.75, 4], [0.5, 4], [0.0, 4]]
    assert np.allclose(p, expected)
    assert np.allclose(v, [[1, 0]] * 3 + [[0, 2]] * 2 + [[-1, 0]] * 4)
    assert np.allclose(a, 2.0 * v)
    p1, _, _ = whole.evaluate(2)  # a scalar time, only the middle segment used
    assert np.allclose(p1, [[1.0, 2.0]])
    p2, _, _ = ConcatenatedTrajectory(segments[2:]).evaluate([0.1, 0.2])
    assert np.allclose(p2, [[0.9, 4.0], [0.8, 4.0]])


# ---------------------------------------------------------------- limits


def test_joint_limits_broadcast_name_and_freeze_their_values():
    lim = JointLimits([-1, -2], [1, 2], 3, [4, 5])
    assert lim.n == 2 and lim.names == ("joint 0", "joint 1")
    for name, want in (
        ("lower", [-1, -2]),
        ("upper", [1, 2]),
        ("velocity", [3, 3]),
        ("acceleration", [4, 5]),
        ("jerk", [np.inf, np.inf]),
    ):
        value = getattr(lim, name)
        assert value.dtype == float and np.array_equal(value, want), name
        with pytest.raises(ValueError):
            value[0] = 0.0  # read-only: a frozen record stays frozen
    one = JointLimits([[-1.0]], [1.0], [2.0], [3.0], [[4.0]], names=["q"])
    assert one.n == 1 and one.names == ("q",) and np.array_equal(one.jerk, [4.0])
    assert isinstance(one.names, tuple)


def test_joint_limits_errors_name_the_field_and_joint():
    def message(*args, **kwargs):
        with pytest.raises(ValueError) as info:
            JointLimits(*args, **kwargs)
        return str(info.value)

    assert message([0, 0], [1, 1, 1], 1, 1) == "JointLimits.upper must have 2 entries, got 3"
    assert message([0, 0], [1, 1], [1, 1, 1], 1) == "JointLimits.velocity must have 2 entries, got 3"
    assert message([0, 0], [1, 1], 1, [1, 1, 1]) == "JointLimits.acceleration must have 2 entries, got 3"
    assert message([0, 0], [1, 1], 1, 1, [1, 1, 1]) == "JointLimits.jerk must have 2 entries, got 3"
    assert message([0], [1], [1, 1], 1) == "JointLimits.velocity must have 1 entries, got 2"
    assert message([0, 0], [1, 1], 1, 1, names=["a"]) == "JointLimits.names must have 2 entries, got 1"
    names = ["a", "b"]
    assert message([0, 2], [1, 1], 1, 1, names=names) == "limits of b: lower 2.0 must be <= upper 1.0"
    assert message([0, np.nan], [1, 1], 1, 1, names=names) == "limits of b: lower nan must be <= upper 1.0"
    assert message([0, 0], [np.nan, 1], 1, 1, names=names) == "limits of a: lower 0.0 must be <= upper nan"
    assert (
        message([-np.inf, 0], [np.inf, 1], 1, 1, names=names)
        == "limits of a: lower -inf must be <= upper inf"
    )
    assert (
        message([0, 0], [1, 1], [1, 0], 1, names=names) == "limits of b: velocity limit must be > 0, got 0.0"
    )
    assert (
        message([0, 0], [1, 1], 1, [-1, 1], names=names)
        == "limits of a: acceleration limit must be > 0, got -1.0"
    )
    assert (
        message([0, 0], [1, 1], 1, 1, [1, 0], names=names) == "limits of b: jerk limit must be > 0, got 0.0"
    )
    assert (
        message([0, 0], [1, 1], 1, 1, [1, np.nan], names=names)
        == "limits of b: jerk limit must be > 0, got nan"
    )
    assert (
        message([0, 0], [1, 1], [1, np.inf], 1, names=names) == "limits of b: velocity limit must be finite"
    )
    assert (
        message([0, 0], [1, 1], 1, [np.inf, 1], names=names)
        == "limits of a: acceleration limit must be finite"
    )
    # equal bounds (a locked joint) and an infinite jerk are valid
    JointLimits([0.5, 0.0], [0.5, 1.0], 1, 1, [np.inf, 2.0], names)


def test_joint_limits_from_a_model_and_scaled():
    model = SimpleNamespace(
        lower=[-1.0, -2.0],
        upper=[1.0, 2.0],
        velocity_limits=[3.0, 4.0],
        acceleration_limits=[5.0, 6.0],
        jerk_limits=[7.0, 8.0],
        joint_names=["a", "b"],
    )
    lim = JointLimits.from_model(model)
    assert np.array_equal(lim.lower, [-1, -2]) and np.array_equal(lim.upper, [1, 2])
    assert np.array_equal(lim.velocity, [3, 4]) and np.array_equal(lim.acceleration, [5, 6])
    assert np.array_equal(lim.jerk, [7, 8]) and lim.names == ("a", "b")
    s = lim.scaled(0.5, 0.25)
    assert np.array_equal(s.velocity, [1.5, 2.0]) and np.array_equal(s.acceleration, [1.25, 1.5])
    assert np.array_equal(s.jerk, [7, 8]) and np.array_equal(s.lower, [-1, -2])
    assert np.array_equal(s.upper, [1, 2]) and s.names == ("a", "b")
    d = lim.scaled()
    assert np.array_equal(d.velocity, lim.velocity) and np.array_equal(d.acceleration, lim.acceleration)
    assert np.array_equal(lim.scaled(1.0, 1.0).velocity, [3, 4])
    for v, a, name, bad in (
        (0.0, 1.0, "velocity_scaling", 0.0),
        (1.5, 1.0, "velocity_scaling", 1.5),
        (1.0, 0.0, "acceleration_scaling", 0.0),
        (1.0, 1.0001, "acceleration_scaling", 1.0001),
        (1.0, -0.5, "acceleration_scaling", -0.5),
    ):
        with pytest.raises(ValueError) as info:
            lim.scaled(v, a)
        assert str(info.value) == f"{name} must be in (0, 1], got {bad}"


def test_limit_violation_describes_itself():
    v = LimitViolation("velocity", 1, "elbow", 0.25, 3.1234567, 3.0)
    assert v.describe() == "velocity of elbow is 3.12346 at t = 0.25 s, beyond its limit 3"


def test_check_limits_reports_the_worst_sample_per_kind_and_joint():
    t = [0.0, 0.1, 0.2, 0.3]
    P = [[0.0, 0.0], [0.5, -1.5], [1.2, -2.5], [0.9, 0.0]]
    V = [[0.0, 0.0], [2.5, 0.0], [-3.5, 0.0], [0.0, 0.0]]
    A = [[0.0, 0.0], [0.0, 0.0], [0.0, -9.0], [0.0, 0.0]]
    s = _samples(t, P, V, A, names=("s1", "s2"))
    found = check_limits(s, [-1.0, -2.0], [1.0, 2.0], [2.0, 2.0], [5.0, 5.0])
    got = [(x.kind, x.joint_index, x.joint_name, x.time, x.value, x.limit) for x in found]
    assert got == [
        ("position", 0, "s1", 0.2, 1.2, 1.0),
        ("position", 1, "s2", 0.2, -2.5, -2.0),
        ("velocity", 0, "s1", 0.2, -3.5, 2.0),
        ("acceleration", 1, "s2", 0.2, -9.0, 5.0),
    ]
    assert all(isinstance(x.joint_index, int) and isinstance(x.time, float) for x in found)
    # names: given ones win, then the record's, then "joint i"
    assert [x.joint_name for x in check_limits(s, -1, 1, 9, 9, names=["x", "y"])] == ["x", "y"]
    bare = _samples(t, P)
    assert [x.joint_name for x in check_limits(bare, -1, 1, 9, 9)] == ["joint 0", "joint 1"]
    assert check_limits(s, -3, 3, 4, 10) == []


def test_check_limits_tolerance_is_relative_plus_absolute():
    def broken(value, limit, rtol=1e-7, atol=1e-12):
        s = _samples([0.0, 1.0], [[0.0], [0.0]], [[0.0], [value]])
        return [x.kind for x in check_limits(s, -1, 1, limit, 100.0, rtol=rtol, atol=atol)]

    assert broken(2.0 * (1 + 0.9e-7), 2.0) == [] and broken(2.0 * (1 + 1.1e-7), 2.0) == ["velocity"]
    assert broken(-2.0 * (1 + 0.9e-7), 2.0) == [] and broken(-2.0 * (1 + 1.1e-7), 2.0) == ["velocity"]
    assert broken(2.0 + 0.9e-3, 2.0, rtol=0.0, atol=1e-3) == []
    assert broken(2.0 + 1.1e-3, 2.0, rtol=0.0, atol=1e-3) == ["velocity"]
    assert broken(-2.0 - 0.9e-3, 2.0, rtol=0.0, atol=1e-3) == []  # atol widens the lower side too
    assert broken(-2.0 - 1.1e-3, 2.0, rtol=0.0, atol=1e-3) == ["velocity"]
    assert broken(1.0 + 0.5e-12, 1.0, rtol=0.0) == [] and broken(1.0 + 2e-12, 1.0, rtol=0.0) == ["velocity"]
    assert broken(np.nan, 2.0) == ["velocity"]  # NaN is never within a limit
    # the position bounds are tolerant on both sides, relative to each bound
    s = _samples([0.0, 1.0], [[-4.0 * (1 + 0.9e-7)], [4.0 * (1 + 0.9e-7)]])
    assert check_limits(s, -4.0, 4.0, 1, 1) == []
    s = _samples([0.0, 1.0], [[-4.0 * (1 + 1.1e-7)], [0.0]])
    assert [(x.kind, x.limit) for x in check_limits(s, -4.0, 4.0, 1, 1)] == [("position", -4.0)]


def test_check_limits_estimates_jerk_by_differences_and_skips_a_final_sliver():
    t = [0.0, 0.1, 0.2, 0.2 + 1e-5]
    A = [[0.0], [1.0], [1.5], [2.0]]  # jerks 10, 5 and 5e4 over the sliver
    s = _samples(t, np.zeros((4, 1)), accelerations=A)
    assert check_limits(s, -1, 1, 1, 10) == []
    assert check_limits(s, -1, 1, 1, 10, jmax=None) == []
    assert check_limits(s, -1, 1, 1, 10, jmax=10.0 * (1 + 1e-9)) == []
    found = check_limits(s, -1, 1, 1, 10, jmax=6.0)
    assert [(x.kind, x.value, x.limit) for x in found] == [("jerk", pytest.approx(10.0), 6.0)]
    assert found[0].time == 0.1
    # jerk at the second interval only: its time is the end of that interval
    s2 = _samples([0.0, 0.1, 0.3], np.zeros((3, 1)), accelerations=[[0.0], [0.0], [-2.0]])
    found = check_limits(s2, -1, 1, 1, 10, jmax=5.0)
    assert [(x.kind, x.time, x.value, x.limit) for x in found] == [("jerk", 0.3, pytest.approx(-10.0), 5.0)]
    # a sliver of 1e-3 of the longest step or more is still checked
    s3 = _samples([0.0, 0.1, 0.1 + 2e-4], np.zeros((3, 1)), accelerations=[[0.0], [0.0], [1.0]])
    assert [x.kind for x in check_limits(s3, -1, 1, 1, 10, jmax=100.0)] == ["jerk"]
    # two samples: one jerk estimate, checked
    two = _samples([0.0, 0.5], np.zeros((2, 1)), accelerations=[[0.0], [1.0]])
    assert [(x.kind, x.time) for x in check_limits(two, -1, 1, 1, 10, jmax=1.0)] == [("jerk", 0.5)]
    # one sample: no jerk, but its position is checked
    one = _samples([0.0], [[2.0]])
    assert [x.kind for x in check_limits(one, -1, 1, 1, 1, jmax=1.0)] == ["position"]
    empty = JointTrajectorySamples(
        np.zeros(0), np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((0, 2)), "empty", 0.0
    )
    assert check_limits(empty, -1, 1, 1, 1) == []


def test_peak_ratios_use_the_largest_magnitude_per_joint():
    s = _samples(
        [0.0, 1.0, 2.0],
        np.zeros((3, 2)),
        [[1.0, -3.0], [-2.0, 1.0], [0.5, 0.0]],
        [[0.0, 4.0], [-6.0, 0.0], [0.0, 1.0]],
    )
    lim = JointLimits([-1, -1], [1, 1], [4.0, 6.0], [3.0, 8.0])
    v, a = peak_ratios(s, lim)
    assert np.allclose(v, [0.5, 0.5]) and np.allclose(a, [2.0, 0.5])
