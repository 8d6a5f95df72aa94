"""Contracts of polynomial.py and via_points.py: exact derivative peaks against dense sampling
(random seeded piecewise polynomials, a joint at rest, lower-degree segments), the
piecewise-polynomial record, and every input check with its message (issue 14's mutation holes)."""

import numpy as np
import pytest

from arm_control.trajectory.polynomial import (
    PiecewisePolynomial,
    _roots_in_interval,
    cubic_coefficients,
    quintic_coefficients,
    quintic_trajectory,
    rest_to_rest_minimum_time,
    time_scale_for_limits,
)
from arm_control.trajectory.via_points import (
    _solve_tridiagonal,
    cubic_spline,
    via_velocities_continuous_acceleration,
    via_velocities_heuristic,
)


def dense_peaks(pp, count=40001):
    t = np.linspace(0.0, pp.duration, count)
    t = np.union1d(t, np.nextafter(pp.breaks, -np.inf))  # each segment's own end, too
    _, v, a, j = pp.evaluate(t, order=3)
    return [np.max(np.abs(x), axis=0) for x in (v, a, j)]


def test_derivative_peaks_match_dense_sampling_of_random_piecewise_polynomials():
    rng = np.random.default_rng(14)
    for trial in range(12):
        S, n, k = rng.integers(1, 4), rng.integers(1, 4), rng.integers(3, 7)
        coefficients = rng.normal(size=(S, k, n)) * 0.3
        if trial % 3 == 0:
            coefficients[:, -1, :] = 0.0  # a zero leading coefficient: a lower degree
        if trial % 4 == 1:
            coefficients[:, 1:, 0] = 0.0  # a joint at rest
        breaks = np.concatenate(([0.0], np.cumsum(rng.uniform(0.5, 2.0, S))))
        pp = PiecewisePolynomial(breaks, coefficients)
        for exact, sampled in zip(pp.derivative_peaks(), dense_peaks(pp), strict=True):
            assert np.all(exact >= sampled - 1e-12), trial
            assert np.allclose(exact, sampled, rtol=1e-6, atol=1e-12), trial


def test_derivative_peaks_of_one_quintic_joint_are_the_textbook_values():
    # rest to rest, Δ = 0.2 over T = 1: peaks 1.875Δ/T, (10/√3)Δ/T², 60Δ/T³ all inside the segment
    pp = quintic_trajectory([0.0], [0.2], 1.0)
    v, a, j = pp.derivative_peaks()
    assert (
        v == pytest.approx([0.375])
        and a == pytest.approx([2.0 / np.sqrt(3.0)])
        and j == pytest.approx([12.0])
    )
    # small peaks (< 1) are not lifted by the NaN padding of the candidates
    v, a, j = quintic_trajectory([0.0, 1.0], [0.01, 1.0], 2.0).derivative_peaks()
    assert v == pytest.approx([1.875 * 0.01 / 2.0, 0.0]) and np.all(v < 0.01)
    assert a == pytest.approx([10.0 / np.sqrt(3.0) * 0.01 / 4.0, 0.0]) and j == pytest.approx(
        [60 * 0.01 / 8.0, 0.0]
    )
    # a straight line: constant velocity, no acceleration, no jerk
    line = PiecewisePolynomial([0.0, 2.0], [[[1.0], [0.5], [0.0], [0.0]]])
    assert [float(x[0]) for x in line.derivative_peaks()] == [0.5, 0.0, 0.0]


def test_roots_in_interval_are_real_inside_and_padded():
    c = np.array([[-1.0, 0.0, 1.0], [1.0, 1.0, 0.0], [2.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.25, -1.0, 1.0]])
    r = _roots_in_interval(c, np.array([2.0, 2.0, 2.0, 2.0, 2.0]))
    assert r.shape == (5, 2)
    assert sorted(r[0][~np.isnan(r[0])]) == pytest.approx([1.0])  # t² − 1: only +1 is in [0, 2]
    assert np.all(np.isnan(r[1])) and np.all(np.isnan(r[2])) and np.all(np.isnan(r[3]))
    assert r[4][~np.isnan(r[4])] == pytest.approx([0.5, 0.5], abs=1e-6)  # a double root
    assert _roots_in_interval(np.ones((3, 1)), np.ones(3)).shape == (3, 1)
    assert np.all(np.isnan(_roots_in_interval(np.ones((3, 1)), np.ones(3))))
    # a tiny leading coefficient (below 1e-12 of the largest) does not count
    tiny = _roots_in_interval(np.array([[-1.0, 2.0, 1e-14]]), np.array([10.0]))
    assert tiny[0][~np.isnan(tiny[0])] == pytest.approx([0.5])
    small = _roots_in_interval(np.array([[-1e-10, 2e-10]]), np.array([1.0]))  # significance is relative
    assert small[0][~np.isnan(small[0])] == pytest.approx([0.5])
    big = _roots_in_interval(np.array([[-1e3, 2e3, 1e-8]]), np.array([10.0]))
    assert big[0][~np.isnan(big[0])] == pytest.approx([0.5])


def test_piecewise_polynomial_record_and_its_checks():
    c = np.zeros((2, 3, 1))
    c[0, :, 0] = [0.0, 1.0, 0.0]
    c[1, :, 0] = [1.0, 1.0, 1.0]
    pp = PiecewisePolynomial([1, 2, 4], c)
    assert pp.breaks.dtype == float and pp.duration == 3.0 and isinstance(pp.duration, float) and pp.n == 1
    assert np.array_equal(pp.durations, [1.0, 2.0])
    p, v, a, j = pp.evaluate([0.0, 1.0, 1.5, 2.0, 3.0, 5.0], order=3)
    assert np.allclose(p[:, 0], [-1.0, 0.0, 0.5, 1.0, 3.0, 13.0])  # extrapolated outside
    assert np.allclose(v[:, 0], [1, 1, 1, 1, 3, 7]) and np.allclose(a[:, 0], [0, 0, 0, 2, 2, 2])
    assert np.allclose(j, 0.0)
    assert len(pp.evaluate(1.5)) == 3 and len(pp.evaluate(1.5, order=0)) == 1
    for breaks, coefficients in (([0.0, 1.0], np.zeros((2, 2, 1))), ([[0.0, 1.0]], np.zeros((1, 2, 1)))):
        with pytest.raises(ValueError, match=r"^breaks must be \(S\+1,\) and coefficients \(S, k\+1, n\)$"):
            PiecewisePolynomial(breaks, coefficients)
    for breaks in ([0.0, 1.0, 1.0], [0.0, 2.0, 1.0]):
        with pytest.raises(ValueError, match="^breaks must be strictly increasing$"):
            PiecewisePolynomial(breaks, np.zeros((2, 2, 1)))


@pytest.mark.parametrize("t_f", [0.0, -1.0, np.nan, np.inf])
def test_a_duration_must_be_finite_and_positive(t_f):
    for make in (cubic_coefficients, quintic_coefficients):
        with pytest.raises(ValueError) as info:
            make(0.0, 1.0, t_f)
        assert str(info.value) == f"t_f must be a finite duration > 0 s, got {float(t_f)}"


def test_coefficients_are_float_and_broadcast():
    a = cubic_coefficients([0, 1], 2, 1)
    assert a.shape == (4, 2) and a.dtype == float
    q = quintic_coefficients(0, [1, 2], 1, 0, 0, 1, 0)
    assert q.shape == (6, 2) and q.dtype == float and np.allclose(q[2], 0.5)
    assert rest_to_rest_minimum_time([1, 4], [2, 2], [1, 1]).dtype == float
    # the boundary |Δ| = v²/a: both formulas agree
    assert rest_to_rest_minimum_time(4.0, 2.0, 1.0) == pytest.approx(4.0)
    assert rest_to_rest_minimum_time(-4.0, 2.0, 1.0) == pytest.approx(4.0)


def test_quintic_defaults_are_rest_to_rest():
    # θ(t) = 10t³ − 15t⁴ + 6t⁵ from 0 to 1 in 1 s: zero end velocities and accelerations
    np.testing.assert_allclose(quintic_coefficients(0.0, 1.0, 1.0)[:, 0], [0, 0, 0, 10, -15, 6],
                               rtol=1e-14, atol=1e-14)


def test_time_scale_for_limits_with_and_without_jerk():
    pp = quintic_trajectory([0.0, 0.0], [1.0, -2.0], 1.0)
    v, a, j = pp.derivative_peaks()
    c = time_scale_for_limits(pp, [1.0, 1.0], [100.0, 100.0])
    assert c == pytest.approx(max(np.max(v), np.sqrt(np.max(a) / 100.0))) and isinstance(c, float)
    cj = time_scale_for_limits(pp, [100.0, 100.0], [1e3, 1e3], jmax=[1, 2])
    assert cj == pytest.approx(np.cbrt(max(j[0] / 1.0, j[1] / 2.0)))
    cj = time_scale_for_limits(pp, 100.0, 1e3, jmax=1)
    assert cj == pytest.approx(np.cbrt(np.max(j)))


def test_via_point_checks_name_the_problem():
    def message(thetas, times):
        with pytest.raises(ValueError) as info:
            via_velocities_heuristic(thetas, times)
        return str(info.value)

    assert message([1.0], [0.0]) == "thetas must be (m >= 2, n) via points, got shape (1, 1)"
    assert (
        message(np.zeros((2, 2, 2)), [0.0, 1.0])
        == "thetas must be (m >= 2, n) via points, got shape (2, 2, 2)"
    )
    assert message([0.0, 1.0], [0.0, 1.0, 2.0]) == "times must have one entry per via point (2), got 3"
    assert message([0.0, np.nan], [0.0, 1.0]) == "thetas and times must be finite"
    assert message([0.0, 1.0], [0.0, np.inf]) == "thetas and times must be finite"
    assert (
        message([0.0, 1.0, 2.0, 3.0], [0.0, 1.0, 1.0, 2.0])
        == "times must increase: times[2] = 1.0 <= times[1] = 1.0"
    )
    assert (
        message([0.0, 1.0, 2.0], [0.0, 1.0, 0.5]) == "times must increase: times[2] = 0.5 <= times[1] = 1.0"
    )
    v = via_velocities_heuristic([[0, 0], [1, 2]], [[0], [1]])  # times as a column are flattened
    assert v.shape == (2, 2) and v.dtype == float


def test_end_velocities_and_the_tridiagonal_solve():
    v = via_velocities_heuristic([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]], [0, 1, 2], [1, 2], [3, 4])
    assert np.array_equal(v, [[1, 2], [1, 0], [3, 4]])
    v = via_velocities_heuristic([0.0, 1.0], [0, 1], None, None)
    assert np.array_equal(v, [[0.0], [0.0]])
    v = via_velocities_continuous_acceleration([[0.0, 1.0], [2.0, 1.0]], [0, 1], [1, 2], 3)
    assert np.array_equal(v, [[1, 2], [3, 3]]) and v.dtype == float
    rng = np.random.default_rng(3)
    for size in (1, 2, 5):
        lower, upper = rng.uniform(0.1, 1, size), rng.uniform(0.1, 1, size)
        diag = 2.0 + rng.uniform(0, 1, size)
        rhs = rng.normal(size=(size, 2))
        A = np.diag(diag) + np.diag(lower[1:], -1) + np.diag(upper[:-1], 1)
        assert np.allclose(_solve_tridiagonal(lower, diag, upper, rhs), np.linalg.solve(A, rhs))
    # the continuous-acceleration velocities make θ̈ continuous with uneven segments and given ends
    thetas = np.array([[0.0, 1.0], [1.0, -1.0], [0.5, 2.0], [2.0, 0.0], [1.0, 1.0]])
    times = np.array([0.0, 0.7, 2.0, 2.5, 4.0])
    vel = via_velocities_continuous_acceleration(thetas, times, [0.3, -0.2], [0.1, 0.4])
    pp = cubic_spline(thetas, times, vel)
    _, v_end, a_end = pp.evaluate(times[1:-1] - 1e-9)
    _, v_start, a_start = pp.evaluate(times[1:-1] + 1e-9)
    assert np.allclose(a_end, a_start, atol=1e-6) and np.allclose(v_end, v_start, atol=1e-6)
    assert np.allclose(vel[0], [0.3, -0.2]) and np.allclose(vel[-1], [0.1, 0.4])
    p, v, _ = pp.evaluate(times - times[0])
    assert np.allclose(p, thetas) and np.allclose(v, vel)
