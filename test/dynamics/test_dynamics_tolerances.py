"""The tolerances of the inertia checks, at their edges (found by mutation testing,
docs/mutation/arm_dynamics.md: only far-off inputs were refused, so a tenfold looser bound or
numpy's default rtol passed): a tensor is symmetric to 1e-12 of max(1, its largest entry), with
no relative part; a rotation is orthonormal to 1e-9 off the diagonal of R Rᵀ. Pure."""
import numpy as np
import pytest

from arm_dynamics.inertia import parallel_axis_tensor, rotate_inertia_tensor


def _tensor(diagonal, off_diagonal, asymmetry):
    tensor = np.diag([diagonal] * 3)
    tensor[0, 1], tensor[1, 0] = off_diagonal, off_diagonal + asymmetry
    return tensor


@pytest.mark.parametrize("diagonal, off_diagonal, asymmetry, inside", [
    (1000.0, 1.0, 1e-6, 5e-10),      # 1e-6 relative to the entry: refused, no relative part
    (1000.0, 1.0, 5e-9, 5e-10),      # five times the bound of 1e-12 × 1000
    (1.5, 0.1, 1.8e-12, 1e-12),      # below a scale of 1 the bound is 1e-12 (not 1e-12 × 2)
])
def test_a_tensor_is_refused_just_beyond_its_symmetry_bound(diagonal, off_diagonal, asymmetry, inside):
    with pytest.raises(ValueError, match="^C_I must be symmetric"):
        parallel_axis_tensor(_tensor(diagonal, off_diagonal, asymmetry), 1.0, np.zeros(3))
    within = _tensor(diagonal, off_diagonal, inside)
    np.testing.assert_array_equal(parallel_axis_tensor(within, 1.0, np.zeros(3)), within)


@pytest.mark.parametrize("skew", [5e-9, 0.5])
def test_a_rotation_is_refused_just_beyond_its_orthonormality_bound(skew):
    R = np.eye(3)
    R[0, 1] = skew                        # (R Rᵀ)[0, 1] = skew; the diagonal moves by skew²
    with pytest.raises(ValueError, match="^A_B_R must be a 3×3 rotation matrix"):
        rotate_inertia_tensor(R, np.diag([1.0, 2.0, 3.0]))
    R[0, 1] = 5e-10
    rotate_inertia_tensor(R, np.diag([1.0, 2.0, 3.0]))
