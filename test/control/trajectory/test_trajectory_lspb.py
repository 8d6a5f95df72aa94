"""F44 LSPB between two points and F45 LSPB through via points: the textbook's example, its
closed forms written out independently here, the minimum-acceleration checks, and the fastest
LSPB within limits."""
import numpy as np
import pytest

from arm_control.trajectory.lspb import LSPB, LSPBVia, fastest_lspb, fastest_lspb_via, lspb_blend_time
from arm_control.trajectory.records import TrajectoryError


def test_lspb_blend_time_satisfies_the_textbook_blend_condition():
    """Craig eq. 7.16–7.18 (the seed's own derivation): the blend's end velocity equals the
    slope to the half-way point, θ̈ t_b = (θ_h − θ_b)/(t_h − t_b) with θ_b = θ0 + ½θ̈t_b²,
    t_h = t_f/2, θ_h = (θ0 + θf)/2; here Example 7.1's move (15° → 75° in 3 s)."""
    theta_0, theta_f, t_f = 15.0, 75.0, 3.0
    for acc in (4 * 60 / 9 * 1.0001, 30.0, 50.0, 80.0, 200.0):
        t_b = float(lspb_blend_time(theta_0, theta_f, t_f, acc)[0])
        theta_b = theta_0 + 0.5 * acc * t_b**2
        t_h, theta_h = t_f / 2, (theta_0 + theta_f) / 2
        assert acc * t_b == pytest.approx((theta_h - theta_b) / (t_h - t_b), rel=1e-12)
        assert acc * t_b**2 - acc * t_f * t_b + (theta_f - theta_0) == pytest.approx(0.0, abs=1e-11)
        assert 0.0 < t_b <= t_f / 2     # the smaller root: the blends meet at most half-way


def test_lspb_trajectory_against_its_closed_form_pieces():
    acc = 80.0
    traj = LSPB(15.0, 75.0, 3.0, acc)
    t_b = 1.5 - np.sqrt(acc**2 * 9 - 4 * acc * 60) / (2 * acc)
    t = np.linspace(0.0, 3.0, 301)
    p, v, a = traj.evaluate(t)
    expected = np.where(t < t_b, 15 + 0.5 * acc * t**2,
                        np.where(t > 3 - t_b, 75 - 0.5 * acc * (3 - t)**2, 15 + 0.5 * acc * t_b**2
                                 + acc * t_b * (t - t_b)))
    np.testing.assert_allclose(p[:, 0], expected, atol=1e-12)
    assert np.max(np.abs(v)) == pytest.approx(acc * t_b, rel=1e-12)
    assert set(np.unique(np.abs(a))) <= {0.0, acc}
    np.testing.assert_allclose(traj.evaluate([0.0, 3.0])[1], 0.0, atol=1e-12)


def test_lspb_minimum_acceleration_is_checked_and_named():
    # 4(θf − θ0)/t_f² for joint_b: 4·2/1 = 8
    with pytest.raises(TrajectoryError, match=r"joint_b.*minimum 4\|θf − θ0\|/t_f² = 8") as error:
        LSPB([0.0, 0.0], [0.5, -2.0], 1.0, [10.0, 7.9], names=("joint_a", "joint_b"))
    assert error.value.code == "JOINT_LIMIT_VIOLATED"
    assert error.value.details["minimum"] == pytest.approx(8.0)
    # exactly the minimum: the blends meet in the middle (no linear part)
    assert lspb_blend_time(0.0, 2.0, 1.0, 8.0)[0] == pytest.approx(0.5, abs=1e-12)


def test_fastest_lspb_within_limits_is_the_trapezoid_optimum():
    rng = np.random.default_rng(21)
    for _ in range(30):
        n = 4
        theta_0, theta_f = rng.uniform(-2, 2, n), rng.uniform(-2, 2, n)
        vmax, amax = rng.uniform(0.5, 3, n), rng.uniform(1, 10, n)
        traj = fastest_lspb(theta_0, theta_f, vmax, amax)
        # independent optimum: bang–coast–bang per joint, synchronised to the slowest
        delta = np.abs(theta_f - theta_0)
        T_joint = np.where(delta > vmax**2 / amax, delta / vmax + vmax / amax, 2 * np.sqrt(delta / amax))
        assert traj.duration == pytest.approx(np.max(T_joint), rel=1e-12)
        t = np.linspace(0, traj.duration, 2001)
        p, v, a = traj.evaluate(t)
        assert np.all(np.abs(v) <= vmax * (1 + 1e-12))
        assert np.all(np.abs(a) <= amax * (1 + 1e-12))
        np.testing.assert_allclose(p[[0, -1]], [theta_0, theta_f], atol=1e-12)
        assert np.max(np.abs(v) / vmax) > 0.999 or np.max(np.abs(a) / amax) > 0.999


def _craig_example():
    """Craig (3rd ed.) §7.3, the LSPB via-point example (Example 7.3): path points 10°, 35°,
    25°, 10°; segment durations 2, 1, 3 s; blend accelerations of magnitude 50 °/s²."""
    return np.array([10.0, 35.0, 25.0, 10.0]), np.array([2.0, 1.0, 3.0]), 50.0


def test_lspb_via_craig_example_closed_form():
    th, td, acc = _craig_example()
    via = LSPBVia(th[:, None], td, acc)
    # the textbook's first / interior / last segment formulas, written out for this example
    a1 = np.sign(th[1] - th[0]) * acc
    t1 = td[0] - np.sqrt(td[0]**2 - 2 * (th[1] - th[0]) / a1)
    v12 = (th[1] - th[0]) / (td[0] - 0.5 * t1)
    v23 = (th[2] - th[1]) / td[1]
    a4 = np.sign(th[2] - th[3]) * acc
    t4 = td[2] - np.sqrt(td[2]**2 + 2 * (th[3] - th[2]) / a4)
    v34 = (th[3] - th[2]) / (td[2] - 0.5 * t4)
    a2 = np.sign(v23 - v12) * acc
    t2 = (v23 - v12) / a2
    a3 = np.sign(v34 - v23) * acc
    t3 = (v34 - v23) / a3
    t12 = td[0] - t1 - 0.5 * t2
    t23 = td[1] - 0.5 * t2 - 0.5 * t3
    t34 = td[2] - t4 - 0.5 * t3
    np.testing.assert_allclose(via.accelerations[:, 0], [a1, a2, a3, a4], rtol=1e-12)
    np.testing.assert_allclose(via.blend_times[:, 0], [t1, t2, t3, t4], rtol=1e-12)
    np.testing.assert_allclose(via.velocities[:, 0], [v12, v23, v34], rtol=1e-12)
    np.testing.assert_allclose(via.linear_times[:, 0], [t12, t23, t34], rtol=1e-12)
    # the textbook's printed (rounded) solution
    np.testing.assert_allclose([t1, t2, t3, t4], [0.27, 0.47, 0.10, 0.10], atol=0.005)
    np.testing.assert_allclose([v12, v23, v34], [13.40, -10.0, -5.09], atol=0.005)
    np.testing.assert_allclose([t12, t23, t34], [1.50, 0.72, 2.85], atol=0.005)
    assert (a1, a2, a3, a4) == (50.0, -50.0, 50.0, 50.0)


def test_lspb_via_craig_example_positions_follow_the_lines():
    th, td, acc = _craig_example()
    via = LSPBVia(th[:, None], td, acc)
    T = via.via_times                                      # 0, 2, 3, 6
    t1, t2, t3, t4 = via.blend_times[:, 0]
    v12, v23, v34 = via.velocities[:, 0]
    # each linear segment lies on the textbook's line: the first through θ_2 at T_2, the
    # interior one through θ_2 at T_2 and θ_3 at T_3, the last through θ_3 at T_3
    for lo, hi, line in ((t1, T[1] - t2 / 2, lambda t: th[1] + v12 * (t - T[1])),
                         (T[1] + t2 / 2, T[2] - t3 / 2, lambda t: th[1] + v23 * (t - T[1])),
                         (T[2] + t3 / 2, T[3] - t4, lambda t: th[2] + v34 * (t - T[2]))):
        t = np.linspace(lo, hi, 50)[1:-1]
        np.testing.assert_allclose(via.evaluate(t)[0][:, 0], line(t), atol=1e-12)
    # starts and ends at rest exactly on the first and last points
    p, v, _ = via.evaluate([0.0, 6.0])
    np.testing.assert_allclose(p[:, 0], [10.0, 10.0], atol=1e-12)
    np.testing.assert_allclose(v[:, 0], [0.0, 0.0], atol=1e-12)
    # the first blend is the parabola from rest at θ_1
    t = np.linspace(0, t1, 20)
    np.testing.assert_allclose(via.evaluate(t)[0][:, 0], 10.0 + 0.5 * 50.0 * t**2, atol=1e-12)


def test_lspb_via_errors_name_joint_and_segment():
    th = np.array([[0.0, 0.0], [1.0, 4.0], [2.0, 0.0]])
    with pytest.raises(TrajectoryError, match="joint_2.*minimum 2\\|Δθ\\|/t_d² = 8"):
        LSPBVia(th, [1.0, 1.0], [10.0, 7.0], names=("joint_1", "joint_2"))
    with pytest.raises(TrajectoryError, match="joint_2: the blends at via points") as error:
        LSPBVia(th, [1.0, 1.0], [10.0, 9.0], names=("joint_1", "joint_2"))
    assert error.value.code == "JOINT_LIMIT_VIOLATED"


def test_lspb_via_two_points_is_f44():
    via = LSPBVia(np.array([[0.0], [2.0]]), [2.0], 3.0)
    single = LSPB(0.0, 2.0, 2.0, 3.0)
    t = np.linspace(0, 2, 101)
    for x, y in zip(via.evaluate(t), single.evaluate(t), strict=True):
        np.testing.assert_allclose(x, y, atol=1e-12)


def test_fastest_lspb_via_respects_limits_and_is_continuous():
    rng = np.random.default_rng(4)
    for _ in range(5):
        thetas = rng.uniform(-2, 2, (7, 3))
        vmax, amax = rng.uniform(0.5, 2, 3), rng.uniform(2, 8, 3)
        via = fastest_lspb_via(thetas, vmax, amax)
        assert np.all(via.linear_times >= -1e-12)
        dt = 1e-4
        t = np.arange(0, via.duration, dt)
        p, v, a = via.evaluate(t)
        assert np.all(np.abs(v) <= vmax * (1 + 1e-9))
        assert np.all(np.abs(a) <= amax * (1 + 1e-12))
        # position and velocity continuous: increments bounded by the limits
        assert np.all(np.abs(np.diff(p, axis=0)) <= vmax * dt * (1 + 1e-6))
        assert np.all(np.abs(np.diff(v, axis=0)) <= amax * dt * (1 + 1e-6))
        np.testing.assert_allclose(via.evaluate([0.0, via.duration])[0], thetas[[0, -1]], atol=1e-12)
        # at least one segment runs at its velocity limit (fastest)
        assert np.max(np.abs(via.velocities) / vmax) > 0.999


def test_fastest_lspb_via_end_segments_stay_within_the_velocity_limit():
    """The end segments' lower bound |Δθ|/v + v/(2a) makes θ̇_12 = 2Δθ/(t_d + √(t_d² − 2Δθ/θ̈))
    exactly v (here 3 rad in 3.25 s at v = 1, a = 2: t_1 = 0.5, θ̇_12 = 3/(3.25 − 0.25) = 1);
    shorter end segments are repaired for overlap and stay below v."""
    vmax, amax = np.array([1.0]), np.array([2.0])
    via = fastest_lspb_via(np.array([[0.0], [3.0], [5.0], [8.0]]), vmax, amax)
    assert via.durations[0] == pytest.approx(3.25, rel=1e-12)
    assert via.blend_times[0, 0] == pytest.approx(0.5, rel=1e-12)
    assert via.velocities[0, 0] == pytest.approx(1.0, rel=1e-12)
    for first in (0.05, 0.2, 1.0):
        thetas = np.array([[0.0], [first], [first + 2.0], [2.0]])
        via = fastest_lspb_via(thetas, vmax, amax)
        assert np.all(via.linear_times >= -1e-12)
        t = np.linspace(0, via.duration, 20001)
        assert np.all(np.abs(via.evaluate(t)[1]) <= vmax * (1 + 1e-9))
        np.testing.assert_allclose(via.evaluate([via.duration])[0], [[2.0]], atol=1e-12)


def _textbook_lspb_via(th, td, acc):
    """Craig eq. 7.24–7.32 for one joint, |θ̈_k| per via point (acc (m,)); a via point whose
    two slopes are equal has no blend (t_k = 0, θ̈_k = 0)."""
    m = len(th)
    a, t, v = np.zeros(m), np.zeros(m), np.diff(th) / td
    a[0] = np.sign(th[1] - th[0]) * acc[0]
    t[0] = td[0] - np.sqrt(td[0]**2 - 2 * (th[1] - th[0]) / a[0])
    v[0] = (th[1] - th[0]) / (td[0] - 0.5 * t[0])
    a[-1] = np.sign(th[-2] - th[-1]) * acc[-1]
    t[-1] = td[-1] - np.sqrt(td[-1]**2 + 2 * (th[-1] - th[-2]) / a[-1])
    v[-1] = (th[-1] - th[-2]) / (td[-1] - 0.5 * t[-1])
    for k in range(1, m - 1):
        a[k] = np.sign(v[k] - v[k - 1]) * acc[k]
        t[k] = (v[k] - v[k - 1]) / a[k] if a[k] else 0.0
    share = np.full(m, 0.5)
    share[[0, -1]] = 1.0
    return a, t, v, td - share[:-1] * t[:-1] - share[1:] * t[1:]


def test_lspb_via_with_its_own_acceleration_at_every_via_point_and_joint():
    """A different |θ̈_k| per via point and per joint (a mutation run found them all equal in
    the tests, so acc[0] for acc[1] passed), against the textbook formulas written out above."""
    th = np.array([[10.0, -5.0], [35.0, 20.0], [25.0, 30.0], [40.0, 12.0], [10.0, 0.0]])
    td = np.array([2.0, 1.0, 1.5, 3.0])
    acc = np.array([[50.0, 40.0], [80.0, 120.0], [60.0, 90.0], [70.0, 45.0], [55.0, 65.0]])
    via = LSPBVia(th, td, acc)
    for j in range(2):
        a, t, v, lin = _textbook_lspb_via(th[:, j], td, acc[:, j])
        np.testing.assert_allclose(via.accelerations[:, j], a, rtol=1e-12, err_msg=f"joint {j}")
        np.testing.assert_allclose(via.blend_times[:, j], t, rtol=1e-12, err_msg=f"joint {j}")
        np.testing.assert_allclose(via.velocities[:, j], v, rtol=1e-12, err_msg=f"joint {j}")
        np.testing.assert_allclose(via.linear_times[:, j], lin, rtol=1e-12, atol=1e-12, err_msg=f"joint {j}")
    np.testing.assert_allclose(via.via_times, [0.0, 2.0, 3.0, 4.5, 7.5], rtol=0, atol=1e-15)
    p, v, _ = via.evaluate([0.0, via.duration])
    np.testing.assert_allclose(p, th[[0, -1]], rtol=0, atol=1e-12)
    np.testing.assert_allclose(v, 0.0, rtol=0, atol=1e-12)
    # in the first blend joint 2 accelerates at its own |θ̈_1| = 40 from rest
    t = np.linspace(0.0, via.blend_times[0, 1], 7)
    np.testing.assert_allclose(via.evaluate(t)[0][:, 1], -5.0 + 0.5 * 40.0 * t**2, rtol=0, atol=1e-12)


def test_fastest_lspb_via_between_two_points_is_the_fastest_lspb():
    thetas = np.array([[0.0, 1.0], [2.0, -1.0]])
    via = fastest_lspb_via(thetas, [1.0, 3.0], [2.0, 4.0], names=("a", "b"))
    single = fastest_lspb(thetas[0], thetas[1], [1.0, 3.0], [2.0, 4.0])
    assert via.duration == single.duration == pytest.approx(2.0 / 1.0 + 1.0 / 2.0, rel=1e-15)
    assert via.names == ("a", "b")
    t = np.linspace(0.0, via.duration, 41)
    # positions and velocities (the acceleration jumps at the blend ends, where the two
    # evaluate() may take either side)
    for x, y in zip(via.evaluate(t)[:2], single.evaluate(t)[:2], strict=True):
        np.testing.assert_allclose(x, y, rtol=0, atol=1e-12)
