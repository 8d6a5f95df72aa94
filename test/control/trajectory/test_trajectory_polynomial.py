"""F42 cubic and quintic, F43 cubic splines through via points: textbook numbers, closed forms
and a second formulation (the boundary conditions solved as a linear system)."""
import numpy as np
import pytest

from arm_control.trajectory.polynomial import (
    PiecewisePolynomial,
    cubic_coefficients,
    cubic_trajectory,
    quintic_coefficients,
    quintic_trajectory,
    time_scale_for_limits,
)
from arm_control.trajectory.via_points import (
    cubic_via_continuous,
    cubic_via_heuristic,
    via_velocities_continuous_acceleration,
    via_velocities_heuristic,
)


def test_cubic_craig_example_7_1():
    """Craig, Introduction to Robotics (3rd ed.), Example 7.1: a single link from 15° to 75° in
    3 s, at rest at both ends: a0 = 15, a1 = 0, a2 = 20, a3 = −4.44 (degrees, seconds); the
    link passes the midpoint 45° at t = 1.5 s with the peak velocity 30 °/s."""
    a = cubic_coefficients(15.0, 75.0, 3.0)[:, 0]
    assert a[0] == pytest.approx(15.0, abs=1e-12)
    assert a[1] == pytest.approx(0.0, abs=1e-12)
    assert a[2] == pytest.approx(20.0, abs=1e-12)
    assert a[3] == pytest.approx(-4.44, abs=0.005)          # printed to two decimals
    p, v, acc = cubic_trajectory(15.0, 75.0, 3.0).evaluate([1.5])
    assert p[0, 0] == pytest.approx(45.0, abs=1e-12)
    assert v[0, 0] == pytest.approx(30.0, abs=1e-12)
    assert acc[0, 0] == pytest.approx(0.0, abs=1e-12)       # the inflection is at the midpoint


def test_cubic_multi_joint_in_radians_matches_example_7_1():
    theta_0 = np.radians([15.0, -15.0])
    theta_f = np.radians([75.0, -75.0])
    a = cubic_coefficients(theta_0, theta_f, 3.0)
    assert a.shape == (4, 2)
    np.testing.assert_allclose(a[2], np.radians([20.0, -20.0]), rtol=1e-14)
    np.testing.assert_allclose(a[3], np.radians([-40.0 / 9.0, 40.0 / 9.0]), rtol=1e-14)


def _boundary_solve(t_f, conditions):
    """Second formulation: solve the polynomial's boundary conditions as a linear system.
    conditions: list of (time, derivative order, value)."""
    k = len(conditions)
    A = np.zeros((k, k))
    b = np.zeros(k)
    for row, (t, order, value) in enumerate(conditions):
        for i in range(order, k):
            A[row, i] = np.prod(np.arange(i - order + 1, i + 1)) * t ** (i - order)
        b[row] = value
    return np.linalg.solve(A, b)


def test_cubic_and_quintic_against_boundary_value_systems():
    rng = np.random.default_rng(42)
    for _ in range(20):
        th0, thf, v0, vf, a0, af = rng.uniform(-2, 2, 6)
        T = rng.uniform(0.5, 4.0)
        cubic = _boundary_solve(T, [(0, 0, th0), (T, 0, thf), (0, 1, v0), (T, 1, vf)])
        np.testing.assert_allclose(cubic_coefficients(th0, thf, T, v0, vf)[:, 0], cubic,
                                   rtol=1e-10, atol=1e-12)
        quintic = _boundary_solve(T, [(0, 0, th0), (T, 0, thf), (0, 1, v0), (T, 1, vf),
                                      (0, 2, a0), (T, 2, af)])
        np.testing.assert_allclose(quintic_coefficients(th0, thf, T, v0, vf, a0, af)[:, 0], quintic,
                                   rtol=1e-9, atol=1e-11)


def test_quintic_end_conditions_and_derivatives_by_finite_differences():
    rng = np.random.default_rng(7)
    th0, thf, v0, vf, a0, af = (rng.uniform(-1, 1, 3) for _ in range(6))
    traj = quintic_trajectory(th0, thf, 2.0, v0, vf, a0, af)
    p, v, a = traj.evaluate([0.0, 2.0])
    np.testing.assert_allclose(p, [th0, thf], atol=1e-12)
    np.testing.assert_allclose(v, [v0, vf], atol=1e-12)
    np.testing.assert_allclose(a, [a0, af], atol=1e-11)
    t = rng.uniform(0.1, 1.9, 50)
    h = 1e-5
    p_plus, v_plus, _ = traj.evaluate(t + h)
    p_minus, v_minus, _ = traj.evaluate(t - h)
    _, v_mid, a_mid = traj.evaluate(t)
    np.testing.assert_allclose((p_plus - p_minus) / (2 * h), v_mid, atol=1e-8)
    np.testing.assert_allclose((v_plus - v_minus) / (2 * h), a_mid, atol=1e-7)


def test_exact_derivative_peaks_against_dense_sampling():
    rng = np.random.default_rng(3)
    breaks = np.concatenate(([0.0], np.cumsum(rng.uniform(0.3, 1.5, 4))))
    coefficients = rng.normal(size=(4, 6, 3))
    traj = PiecewisePolynomial(breaks, coefficients)
    v_peak, a_peak, j_peak = traj.derivative_peaks()
    # dense grid plus the left limits at the breaks (a segment's own end value)
    t = np.sort(np.concatenate((np.linspace(0.0, traj.duration, 200001), breaks[1:-1] - 1e-12)))
    _, v, a, j = traj.evaluate(t, order=3)
    for exact, dense in ((v_peak, v), (a_peak, a), (j_peak, j)):
        assert np.all(exact >= np.max(np.abs(dense), axis=0) - 1e-12)          # never underestimates
        np.testing.assert_allclose(exact, np.max(np.abs(dense), axis=0), rtol=1e-6)


def test_rest_to_rest_time_scale_puts_a_limit_exactly_at_its_bound():
    traj = cubic_trajectory([0.0, 0.0], [2.0, -1.0], 1.0)
    vmax, amax = np.array([1.0, 1.0]), np.array([3.0, 3.0])
    c = time_scale_for_limits(traj, vmax, amax)
    # cubic peaks 1.5Δ/T and 6Δ/T² give T = max(1.5·2/1, √(6·2/3)) = 3 s
    assert c == pytest.approx(3.0, rel=1e-12)


def test_via_velocity_heuristic_is_the_textbook_rule():
    """Craig §7.3: connect the via points by straight lines; zero velocity where the slope
    changes sign, else the average of the two slopes."""
    thetas = np.array([[0.0, 5.0], [1.0, 4.0], [3.0, 4.5], [2.0, 4.0], [2.5, 3.0]])
    times = np.array([0.0, 1.0, 2.0, 4.0, 5.0])
    v = via_velocities_heuristic(thetas, times, [0.1, 0.0], [0.0, -0.2])
    # joint 0 slopes: 1, 2, −0.5, 0.5; joint 1: −1, 0.5, −0.25, −1
    np.testing.assert_allclose(v[:, 0], [0.1, 1.5, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(v[:, 1], [0.0, 0.0, 0.0, -0.625, -0.2])


def test_two_segment_continuous_spline_craig_worked_example():
    """Craig §7.3 worked example: two cubics joined at a via point θv with continuous
    acceleration, each of duration t_f, at rest at θ0 and θg. The textbook's closed form:
    a10 = θ0, a11 = 0, a12 = (12θv − 3θg − 9θ0)/(4t_f²), a13 = (−8θv + 3θg + 5θ0)/(4t_f³),
    a20 = θv, a21 = (3θg − 3θ0)/(4t_f), a22 = (−12θv + 6θg + 6θ0)/(4t_f²),
    a23 = (8θv − 5θg − 3θ0)/(4t_f³)."""
    rng = np.random.default_rng(11)
    for _ in range(10):
        th0, thv, thg = rng.uniform(-3, 3, 3)
        tf = rng.uniform(0.5, 3.0)
        spline = cubic_via_continuous([th0, thv, thg], [0.0, tf, 2 * tf])
        expected = np.array([
            [th0, 0.0, (12 * thv - 3 * thg - 9 * th0) / (4 * tf**2),
             (-8 * thv + 3 * thg + 5 * th0) / (4 * tf**3)],
            [thv, (3 * thg - 3 * th0) / (4 * tf), (-12 * thv + 6 * thg + 6 * th0) / (4 * tf**2),
             (8 * thv - 5 * thg - 3 * th0) / (4 * tf**3)]])
        np.testing.assert_allclose(spline.coefficients[:, :, 0], expected, rtol=1e-12, atol=1e-12)


def _acceleration_jumps(spline, times):
    _, _, a_left = spline.evaluate(times[1:-1] - 1e-9)
    _, _, a_right = spline.evaluate(times[1:-1] + 1e-9)
    return np.abs(a_right - a_left)


def test_continuous_spline_against_dense_solve_and_continuity():
    rng = np.random.default_rng(5)
    m, n = 8, 4
    thetas = rng.uniform(-2, 2, (m, n))
    times = np.concatenate(([0.0], np.cumsum(rng.uniform(0.4, 2.0, m - 1))))
    v_start, v_end = rng.uniform(-0.5, 0.5, n), rng.uniform(-0.5, 0.5, n)
    velocities = via_velocities_continuous_acceleration(thetas, times, v_start, v_end)
    # second formulation: θ̈ continuity at every interior knot, written out and solved densely
    h = np.diff(times)
    A = np.zeros((m - 2, m - 2))
    for r in range(m - 2):
        A[r, r] = 4 / h[r] + 4 / h[r + 1]
        if r > 0:
            A[r, r - 1] = 2 / h[r]
        if r < m - 3:
            A[r, r + 1] = 2 / h[r + 1]
    rhs = 6 * (np.diff(thetas, axis=0)[:-1] / h[:-1, None]**2 + np.diff(thetas, axis=0)[1:] / h[1:, None]**2)
    rhs[0] -= 2 / h[0] * v_start
    rhs[-1] -= 2 / h[-1] * v_end
    np.testing.assert_allclose(velocities[1:-1], np.linalg.solve(A, rhs), rtol=1e-10, atol=1e-12)
    spline = cubic_via_continuous(thetas, times, v_start, v_end)
    assert np.max(_acceleration_jumps(spline, times)) < 1e-6
    p, v, _ = spline.evaluate(times)
    np.testing.assert_allclose(p, thetas, atol=1e-12)
    np.testing.assert_allclose(v[[0, -1]], [v_start, v_end], atol=1e-12)


def test_heuristic_spline_passes_via_points_with_continuous_velocity():
    rng = np.random.default_rng(8)
    thetas = rng.uniform(-2, 2, (6, 3))
    times = np.concatenate(([0.0], np.cumsum(rng.uniform(0.5, 1.5, 5))))
    spline = cubic_via_heuristic(thetas, times)
    p, v, _ = spline.evaluate(times)
    np.testing.assert_allclose(p, thetas, atol=1e-12)
    np.testing.assert_allclose(v, via_velocities_heuristic(thetas, times), atol=1e-12)
    _, v_left, _ = spline.evaluate(times[1:-1] - 1e-9)
    _, v_right, _ = spline.evaluate(times[1:-1] + 1e-9)
    assert np.max(np.abs(v_right - v_left)) < 1e-7
    # the heuristic does not promise continuous acceleration, and in general it is not
    assert np.max(_acceleration_jumps(spline, times)) > 1e-3


def test_bad_arguments_raise_value_errors_naming_them():
    with pytest.raises(ValueError, match="t_f"):
        cubic_coefficients(0.0, 1.0, 0.0)
    with pytest.raises(ValueError, match="times must increase"):
        cubic_via_heuristic([0.0, 1.0, 2.0], [0.0, 1.0, 1.0])
    with pytest.raises(ValueError, match="one entry per via point"):
        via_velocities_heuristic([0.0, 1.0, 2.0], [0.0, 1.0])


def test_cubic_trajectory_passes_both_end_velocities_on():
    """A mutation run found the end velocities of cubic_trajectory untested (both were 0)."""
    traj = cubic_trajectory([1.0, -2.0], [3.0, 0.5], 2.0, thetadot_0=[0.5, -1.0], thetadot_f=[-0.25, 2.0])
    p, v, _ = traj.evaluate([0.0, 2.0])
    np.testing.assert_allclose(p, [[1.0, -2.0], [3.0, 0.5]], rtol=0, atol=1e-14)
    np.testing.assert_allclose(v, [[0.5, -1.0], [-0.25, 2.0]], rtol=0, atol=1e-14)


def test_heuristic_stops_next_to_a_flat_segment_and_honours_an_offset_clock():
    """Mutation survivors: a zero slope next to a rising one (the rule says θ̇ = 0 there, the
    mutant averaged), via times that do not start at 0, and the end velocity of the heuristic."""
    thetas, times = [0.0, 1.0, 1.0, 2.0], [5.0, 6.0, 7.0, 8.0]        # slopes 1, 0, 1
    np.testing.assert_allclose(via_velocities_heuristic(thetas, times)[:, 0], [0.0, 0.0, 0.0, 0.0],
                               rtol=0, atol=0)
    spline = cubic_via_heuristic(thetas, times, thetadot_start=0.5, thetadot_end=-0.25)
    p, v, _ = spline.evaluate([0.0, 1.0, 3.0])           # the spline's clock starts at the first via
    np.testing.assert_allclose(p[:, 0], [0.0, 1.0, 2.0], rtol=0, atol=1e-14)
    np.testing.assert_allclose(v[[0, -1], 0], [0.5, -0.25], rtol=0, atol=1e-14)
