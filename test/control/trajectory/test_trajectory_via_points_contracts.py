"""Contracts of via_points.py (F43) that the other polynomial tests leave open: the clamped end
velocities default to rest, the time check's message for integer clocks, and the size of the
via velocities handed to cubic_spline (issue 14's mutation holes)."""
import numpy as np
import pytest

from arm_control.trajectory.via_points import (
    cubic_spline,
    cubic_via_continuous,
    via_velocities_continuous_acceleration,
    via_velocities_heuristic,
)


def test_continuous_acceleration_spline_starts_and_ends_at_rest_by_default():
    # Craig §7.3, two equal segments from rest: θ̇_v = 3(θ_g − θ_0)/(4T) = 3
    velocities = via_velocities_continuous_acceleration([0.0, 2.0, 4.0], [0.0, 1.0, 2.0])
    np.testing.assert_allclose(velocities[:, 0], [0.0, 3.0, 0.0], rtol=1e-15, atol=0)
    _, v, _ = cubic_via_continuous([[0.0], [2.0], [1.0], [4.0]], [0.0, 1.0, 3.0, 4.0]).evaluate([0.0, 4.0])
    np.testing.assert_allclose(v, 0.0, rtol=0, atol=1e-12)


def test_times_check_reports_the_times_in_seconds():
    # integer clocks are converted: the message shows the seconds as floats
    with pytest.raises(ValueError) as error:
        via_velocities_heuristic([0.0, 1.0, 2.0], [0, 1, 1])
    assert str(error.value) == "times must increase: times[2] = 1.0 <= times[1] = 1.0"


def test_cubic_spline_takes_one_velocity_per_via_point_and_joint():
    thetas, times = [[0.0, 1.0], [1.0, 0.0], [3.0, 2.0]], [0.0, 1.0, 2.0]
    velocities = [[0.0, 0.0], [1.0, -1.0], [0.0, 0.0]]
    reference = cubic_spline(thetas, times, velocities)
    # the same m·n values flat are the same spline; m values for n = 2 joints are an error
    np.testing.assert_array_equal(cubic_spline(thetas, times, np.ravel(velocities)).coefficients,
                                  reference.coefficients)
    with pytest.raises(ValueError):
        cubic_spline(thetas, times, [0.0, 1.0, 0.0])
