"""The Newton–Euler tracer's edges (found by mutation testing, docs/mutation/arm_dynamics.md):
the snapping of the model's constants to 0 and ±1 (tolerance 1e-15 of the unit, or of the
array's scale for lengths) and the folding and compiling of a trace. Pure, no model needed."""
import numpy as np

from arm_dynamics.newton_euler import _snapped


def test_snapping_is_relative_to_the_unit_or_to_the_array_s_scale():
    # lengths (unit 0): the tolerance is 1e-15 of the largest entry, here 1e-17
    np.testing.assert_array_equal(_snapped([0.01, 5e-18, 5e-16, -5e-18], 0.0), [0.01, 0.0, 5e-16, 0.0])
    # at a scale of exactly 1 the tolerance is 1e-15, and a strict bound: 1e-15 itself stays
    np.testing.assert_array_equal(_snapped([1.0, 1e-15, -1e-15, 9e-16], 0.0), [1.0, 1e-15, -1e-15, 0.0])
    # rotations (unit 1): 1e-15 whatever the scale, near 0 and near ±1
    snapped = _snapped([3.0, 2e-15, 1.0 - 4e-16, -(1.0 - 4e-16), 6e-17, 1.0 + 3e-15], 1.0)
    np.testing.assert_array_equal(snapped, [3.0, 2e-15, 1.0, -1.0, 0.0, 1.0 + 3e-15])
    # a copy as floats; empty and all-zero arrays come back as they are
    ints = np.array([1, 0])
    assert _snapped(ints, 1.0).dtype == float and ints.dtype != float
    assert _snapped(np.zeros(0), 0.0).shape == (0,)
    np.testing.assert_array_equal(_snapped(np.zeros(3), 0.0), np.zeros(3))
