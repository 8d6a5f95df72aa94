"""Contracts of lspb.py (F44, F45) that test_trajectory_lspb.py leaves open: every input check
with its exact message and details, the roundoff margins of the acceleration and overlap
checks, joints at rest and collinear via points, and the segment durations of the fastest LSPB
through via points against their closed forms (issue 14's mutation holes)."""
import numpy as np
import pytest
from test_trajectory_lspb import _textbook_lspb_via

from arm_control.trajectory.lspb import LSPB, LSPBVia, fastest_lspb, fastest_lspb_via, lspb_blend_time
from arm_control.trajectory.records import TrajectoryError


@pytest.mark.parametrize("t_f", [0.0, -1.0, np.inf, np.nan])
def test_lspb_duration_must_be_finite_and_positive(t_f):
    # a plain ValueError (not the JOINT_LIMIT_VIOLATED a division by t_f² would bring)
    with pytest.raises(ValueError) as error:
        lspb_blend_time(0.0, 1.0, t_f, 100.0)
    assert type(error.value) is ValueError
    assert str(error.value) == f"t_f must be a finite duration > 0 s, got {t_f}"


def test_lspb_minimum_acceleration_margin_and_a_joint_at_rest():
    # 4|Δ|/t_f² = 8: roundoff below it (1e-12 relative) is the bang–bang move, more is an error
    assert lspb_blend_time(0.0, 2.0, 1.0, 8.0 * (1.0 - 1e-12))[0] == pytest.approx(0.5, abs=1e-6)
    with pytest.raises(TrajectoryError):
        lspb_blend_time(0.0, 2.0, 1.0, 8.0 * (1.0 - 1e-11))
    # a joint that does not move needs no acceleration and has no blend
    t_b = lspb_blend_time([1.0, 0.0], [1.0, 3.0], 1.0, [0.0, 20.0])
    assert t_b[0] == 0.0
    assert t_b[1] == pytest.approx(0.5 - np.sqrt(400.0 - 240.0) / 40.0, rel=1e-14)


def test_lspb_acceleration_error_message_and_details():
    with pytest.raises(TrajectoryError) as error:
        LSPB([0.0, 0.0], [1.0, 2.0], 1.0, [10.0, 7.0])
    assert error.value.code == "JOINT_LIMIT_VIOLATED"
    assert str(error.value) == ("LSPB of joint 1: blend acceleration 7 is below the minimum "
                                "4|θf − θ0|/t_f² = 8 for t_f = 1 s")
    assert error.value.details == {"joint": "joint 1", "joint_index": 1, "value": 7.0, "minimum": 8.0}
    with pytest.raises(TrajectoryError) as error:
        LSPB([0.0, 0.0], [1.0, 2.0], 2.0, [10.0, 1.9], names=("shoulder", "elbow"))
    assert error.value.details == {"joint": "elbow", "joint_index": 1, "value": 1.9, "minimum": 2.0}


def test_fastest_lspb_without_motion_is_refused():
    with pytest.raises(ValueError) as error:
        fastest_lspb([1.0, 2.0], [1.0, 2.0], 1.0, 1.0)
    assert str(error.value) == "fastest_lspb: theta_0 equals theta_f; there is no motion to time"


@pytest.mark.parametrize("thetas, durations, shapes", [
    ([[0.0]], [], "(1, 1) and (0,)"),                          # one point
    ([[0.0], [1.0], [2.0]], [1.0], "(3, 1) and (1,)"),         # a duration missing
    ([[0.0], [1.0], [2.0]], [1.0, 0.0], "(3, 1) and (2,)"),    # zero, negative, not finite
    ([[0.0], [1.0], [2.0]], [-1.0, 1.0], "(3, 1) and (2,)"),
    ([[0.0], [1.0], [2.0]], [1.0, np.inf], "(3, 1) and (2,)"),
    ([[0.0], [1.0], [2.0]], [np.nan, 1.0], "(3, 1) and (2,)"),
])
def test_lspb_via_point_and_duration_checks(thetas, durations, shapes):
    with pytest.raises(ValueError) as error:
        LSPBVia(thetas, durations, 10.0)
    assert str(error.value) == f"LSPBVia needs m >= 2 via points and m − 1 durations > 0, got {shapes}"


@pytest.mark.parametrize("acc", [0.0, -5.0, np.inf, np.nan, [10.0, 0.0, 10.0]])
def test_lspb_via_acceleration_checks(acc):
    with pytest.raises(ValueError) as error:
        LSPBVia([[0.0], [1.0], [2.0]], [1.0, 1.0], np.reshape(acc, (-1, 1)))
    assert str(error.value) == "LSPBVia: blend accelerations |θ̈_k| must be finite and > 0"


def test_lspb_via_durations_as_a_scalar_or_a_column():
    reference = LSPBVia([[0.0], [2.0], [3.0]], [2.0, 1.0], 20.0)
    column = LSPBVia([[0.0], [2.0], [3.0]], [[2.0], [1.0]], 20.0)
    np.testing.assert_array_equal(column.blend_times, reference.blend_times)
    np.testing.assert_array_equal(LSPBVia([[0.0], [2.0]], 2.0, 3.0).blend_times,
                                  LSPBVia([[0.0], [2.0]], [2.0], 3.0).blend_times)


def test_lspb_via_end_blend_errors_name_the_via_point_and_segment():
    # first segment: 2|Δθ|/t_d² = 2·2/2² = 1 > 0.9, at via point 0
    with pytest.raises(TrajectoryError) as error:
        LSPBVia([[0.0], [2.0], [3.0], [3.5]], [2.0, 1.0, 1.0], 0.9)
    assert str(error.value) == ("LSPB via points, joint 0: blend acceleration 0.9 at via point 0 is "
                                "below the minimum 2|Δθ|/t_d² = 1 for segment 0 (t_d = 2 s)")
    assert error.value.details == {"joint": "joint 0", "joint_index": 0, "segment": 0, "minimum": 1.0}
    # last segment (2): 2·1.5/0.5² = 12 > 11 at via point 3, for the second joint only
    thetas = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.5], [3.0, 2.0]]
    acc = [[20.0, 20.0], [20.0, 20.0], [20.0, 20.0], [20.0, 11.0]]
    with pytest.raises(TrajectoryError) as error:
        LSPBVia(thetas, [1.0, 1.0, 0.5], acc, names=("a", "b"))
    assert str(error.value) == ("LSPB via points, b: blend acceleration 11 at via point 3 is below the "
                                "minimum 2|Δθ|/t_d² = 12 for segment 2 (t_d = 0.5 s)")
    assert error.value.details == {"joint": "b", "joint_index": 1, "segment": 2, "minimum": 12.0}
    # the least accelerations of the two end segments, 2|Δθ|/t_d²
    via = LSPBVia(thetas, [1.0, 1.0, 0.5], 20.0)
    np.testing.assert_allclose(via.minimum_end_accelerations, [[2.0, 0.0], [8.0, 12.0]], rtol=1e-15)
    # the second joint rests on the first segment: no blend, no velocity there
    assert via.blend_times[0, 1] == 0.0 and via.velocities[0, 1] == 0.0


def test_lspb_via_overlap_error_names_the_one_segment():
    # joint 1's last blend (t_4 = 1, Δθ = −2 at exactly 2|Δθ|/t_d² = 4) meets the one at via
    # point 2 (|θ̇_34 − θ̇_23|/4 = |−4 − 0.5|/4 = 1.125): t_34 = 1 − 1 − 1.125/2 = −0.5625
    thetas = [[0.0, 0.0], [1.0, 1.0], [2.0, 2.0], [3.0, 0.0]]
    with pytest.raises(TrajectoryError) as error:
        LSPBVia(thetas, [1.0, 2.0, 1.0], [10.0, 4.0])
    assert str(error.value) == (
        "LSPB via points, joint 1: the blends at via points 2 and 3 overlap (linear time t_jk = "
        "-0.5625 s < 0); raise the blend acceleration or lengthen segment 2 (t_d = 1 s)")
    assert error.value.details == {"joint": "joint 1", "joint_index": 1, "segment": 2, "value": -0.5625}


def test_lspb_via_overlap_margin_is_relative_to_the_segment():
    # 0 → 10 → 0 in 10 s each: bisect |θ̈| to an overlap t_12 of −5e-12 s (5e-13 of t_d,
    # inside the 1e-12 margin) and of −5e-11 s (outside it)
    thetas, durations = [[0.0], [10.0], [0.0]], [10.0, 10.0]

    def acc_for(linear_time):
        lo, hi = 0.2, 0.5             # 2|Δθ|/t_d² = 0.2: the end blends fill the segments
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            lt = LSPBVia(thetas, durations, mid, check=False).linear_times[0, 0]
            lo, hi = (mid, hi) if lt < linear_time else (lo, mid)
        return hi

    inside, outside = acc_for(-5e-12), acc_for(-5e-11)
    linear_time = LSPBVia(thetas, durations, inside, check=False).linear_times[0, 0]
    assert linear_time == pytest.approx(-5e-12, abs=1e-13)
    assert LSPBVia(thetas, durations, inside).duration == 20.0
    with pytest.raises(TrajectoryError, match="overlap"):
        LSPBVia(thetas, durations, outside)


def test_lspb_via_at_the_minimum_acceleration_is_bang_bang():
    # 2|Δθ|/t_d² = 2 on both segments: the blends fill them, no linear time, the same slope
    via = LSPBVia([[0.0], [1.0], [2.0]], [1.0, 1.0], 2.0)
    np.testing.assert_array_equal(via.blend_times[:, 0], [1.0, 0.0, 1.0])
    np.testing.assert_array_equal(via.linear_times[:, 0], [0.0, 0.0])
    t = np.array([0.0, 0.5, 1.0, 1.5, 2.0])
    p, v, _ = via.evaluate(t)
    np.testing.assert_allclose(p[:, 0], np.where(t <= 1.0, t**2, 2.0 - (2.0 - t)**2), rtol=0, atol=1e-15)
    np.testing.assert_allclose(v[:, 0], np.where(t <= 1.0, 2.0 * t, 2.0 * (2.0 - t)), rtol=0, atol=1e-15)


def test_lspb_via_unit_slope_steps_collinear_points_and_small_accelerations():
    """Interior slope changes of exactly 1 (1 → 2 → 3 rad/s), a collinear via point (no blend)
    and end blends at |θ̈| < 1, against the textbook formulas; positions on the lines."""
    th = np.array([0.0, 0.25, 1.25, 3.25, 6.25, 9.25, 9.5])
    td = np.ones(6)
    acc = np.array([0.8, 20.0, 20.0, 20.0, 20.0, 20.0, 0.9])
    via = LSPBVia(th[:, None], td, acc[:, None])
    a, t, v, lin = _textbook_lspb_via(th, td, acc)
    np.testing.assert_allclose(via.accelerations[:, 0], a, rtol=1e-12)
    np.testing.assert_allclose(via.blend_times[:, 0], t, rtol=1e-12)
    assert via.blend_times[4, 0] == 0.0 and via.accelerations[4, 0] == 0.0
    np.testing.assert_allclose(via.velocities[:, 0], v, rtol=1e-12)
    np.testing.assert_allclose(via.linear_times[:, 0], lin, rtol=1e-12)
    # through the collinear via point 4 (t = 4 s) on the line of slope 3
    times = np.linspace(3.0 + t[3] / 2, 5.0 - t[5] / 2, 9)
    np.testing.assert_allclose(via.evaluate(times)[0][:, 0], 3.25 + 3.0 * (times - 3.0), rtol=0, atol=1e-12)
    # just before 0 (a caller's roundoff) the first blend is extrapolated, not the last
    np.testing.assert_allclose(via.evaluate([-1e-3])[0][0, 0], 0.5 * 0.8 * 1e-6, rtol=1e-12)


def test_lspb_via_between_two_points_with_an_acceleration_per_point():
    via = LSPBVia([[0.0], [2.0]], [2.0], [[3.0], [5.0]])
    p, v, _ = via.evaluate([0.0, 1.0, 2.0])
    np.testing.assert_allclose(p[[0, 2], 0], [0.0, 2.0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(v[[0, 2], 0], 0.0, rtol=0, atol=1e-12)
    assert p[1, 0] == pytest.approx(1.0, abs=1e-12)               # symmetric about the middle
    with pytest.raises(TrajectoryError, match="LSPB of wrist: ") as error:
        LSPBVia([[0.0], [2.0]], [1.0], 7.0, names=("wrist",))
    assert error.value.details["joint"] == "wrist"


def test_fastest_lspb_via_end_segments_take_their_closed_form_bounds():
    # short ends (|Δθ| = 2 < v²/(2a) = 2.53): t_d = √(2|Δθ|/a) = 1, the blends fill the segments
    via = fastest_lspb_via(np.array([[0.0], [2.0], [4.0]]), 4.5, 4.0)
    np.testing.assert_allclose(via.durations, [1.0, 1.0], rtol=1e-12)
    np.testing.assert_allclose(via.velocities[:, 0], [4.0, 4.0], rtol=1e-12)
    # long ends (|Δθ| ≥ v²/(2a) = 1.125): |Δθ|/v + v/(2a), each its own; the interior |Δθ|/v
    via = fastest_lspb_via(np.array([[0.0], [1.25], [4.25], [5.75]]), 1.5, 1.0, names=("slide",))
    assert via.names == ("slide",)
    np.testing.assert_allclose(via.durations, [1.25 / 1.5 + 0.75, 2.0, 1.0 + 0.75], rtol=1e-12)
    np.testing.assert_allclose(via.velocities[:, 0], 1.5, rtol=1e-12)
    # two points, one joint: the fastest F44 LSPB; three points, two joints: one duration each
    assert fastest_lspb_via([[0.0], [4.0]], 2.0, 1.0).duration == pytest.approx(4.0, rel=1e-15)
    assert fastest_lspb_via([[0.0, 0.0], [1.0, 2.0], [0.0, 1.0]], 1.0, 1.0).durations.shape == (2,)


def test_fastest_lspb_via_repair_lengthens_only_the_overlapping_segment():
    # the first end (0.1 < v²/(2a)) starts at √0.2 and its blends then overlap by (1.5 − √0.2)/2
    via = fastest_lspb_via(np.array([[0.0], [0.1], [3.1], [4.6]]), 1.5, 1.0)
    assert via.durations[0] == pytest.approx((np.sqrt(0.2) + 1.5) / 2, rel=1e-8)
    np.testing.assert_allclose(via.durations[1:], [2.0, 1.75], rtol=1e-15)
    assert np.all(via.linear_times >= 0.0)
    with pytest.raises(TrajectoryError) as error:
        fastest_lspb_via(np.array([[0.0], [0.1], [3.1], [4.6]]), 1.5, 1.0, max_iterations=1)
    assert error.value.code == "PLANNING_FAILED"
    assert str(error.value) == "fastest_lspb_via: blends still overlap after 1 iterations"


def test_fastest_lspb_via_names_the_duplicate_via_points():
    with pytest.raises(ValueError) as error:
        fastest_lspb_via([[0.0], [0.5], [0.7], [0.7], [1.0]], 1.0, 1.0)
    assert str(error.value) == "fastest_lspb_via: via points 2 and 3 are equal; remove the duplicate"
