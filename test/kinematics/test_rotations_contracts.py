"""Contracts of rotations.py and quaternions.py that the formula tests do not pin down (issue 14's
mutation holes): every bad argument is refused with a ValueError whose text names that argument
exactly as the signature spells it, the tolerances hold at their edges, and the checks return
float arrays."""

import numpy as np
import pytest

from arm_kinematics import quaternions as quat
from arm_kinematics import rotations as rot

NAN3 = [np.nan, 0.0, 0.0]
NAN4 = [np.nan, 0.0, 0.0, 0.0]
NAN33 = [[np.nan, 0, 0], [0, 1, 0], [0, 0, 1]]
I3, Z3, W1 = np.eye(3), np.zeros(3), [1.0, 0.0, 0.0, 0.0]
NORM_2 = "norm is 2, not 1 (normalise it explicitly first)"
REFLECTION = "determinant is -1, not +1 (a reflection?)"

# (call, exact message): a wrong shape gives "<name>: expected shape (…), got (…)", a NaN or
# infinity "<name>: contains NaN or infinity"; the name is the parameter's own.
SHAPE_AND_FINITE = [
    (lambda: rot.vee(np.zeros((3, 2))), "S: expected shape (3, 3), got (3, 2)"),
    (lambda: rot.vee(NAN33), "S: contains NaN or infinity"),
    (lambda: rot.check_unit_vector([0.0, 1.0]), "axis: expected shape (3,), got (2,)"),
    (lambda: rot.check_rotation_matrix(np.eye(2)), "R: expected shape (3, 3), got (2, 2)"),
    (lambda: rot.matrix_from_euler([0.1, 0.2], "zyx", False), "angles: expected shape (3,), got (2,)"),
    (lambda: rot.euler_other_branch(NAN3, "zyx"), "angles: contains NaN or infinity"),
    (lambda: rot.euler_from_matrix(NAN33, "zyx", False), "R: contains NaN or infinity"),
    (lambda: rot.matrix_from_axis_angle(NAN3, 0.1), "axis: contains NaN or infinity"),
    (lambda: rot.axis_angle_from_matrix(np.eye(4)), "R: expected shape (3, 3), got (4, 4)"),
    (lambda: rot.rotation_distance(NAN33, I3), "R1: contains NaN or infinity"),
    (lambda: rot.rotation_distance(I3, NAN33), "R2: contains NaN or infinity"),
    (lambda: rot.angular_velocity_from_rotation_derivative(NAN33, I3), "A_B_R: contains NaN or infinity"),
    (lambda: rot.angular_velocity_from_rotation_derivative(I3, NAN33), "A_B_R_dot: contains NaN or infinity"),
    (lambda: rot.angular_velocity_from_rotation_derivative(I3, Z3),
     "A_B_R_dot: expected shape (3, 3), got (3,)"),
    (lambda: rot.add_angular_velocities(NAN3, I3, Z3), "A_Omega_B: contains NaN or infinity"),
    (lambda: rot.add_angular_velocities(Z3, NAN33, Z3), "A_B_R: contains NaN or infinity"),
    (lambda: rot.add_angular_velocities(Z3, I3, NAN3), "B_Omega_C: contains NaN or infinity"),
    (lambda: rot.add_angular_velocities(Z3, I3, np.zeros(4)), "B_Omega_C: expected shape (3,), got (4,)"),
    (lambda: quat.check_unit_quaternion_wxyz(Z3), "q: expected shape (4,), got (3,)"),
    (lambda: quat.normalize_quaternion(NAN4), "q: contains NaN or infinity"),
    (lambda: quat.quaternion_wxyz_from_xyzw(NAN4), "q_xyzw: contains NaN or infinity"),
    (lambda: quat.quaternion_xyzw_from_wxyz(NAN4), "q_wxyz: contains NaN or infinity"),
    (lambda: quat.matrix_from_quaternion_wxyz(NAN4), "q: contains NaN or infinity"),
    (lambda: quat.quaternion_wxyz_from_matrix(NAN33), "R: contains NaN or infinity"),
    (lambda: quat.quaternion_wxyz_from_axis_angle(NAN3, 0.1), "axis: contains NaN or infinity"),
    (lambda: quat.axis_angle_from_quaternion_wxyz(NAN4), "q: contains NaN or infinity"),
    (lambda: quat.quaternions_equal_rotation(NAN4, W1), "q1: contains NaN or infinity"),
    (lambda: quat.quaternions_equal_rotation(W1, NAN4), "q2: contains NaN or infinity"),
    (lambda: quat.quaternion_conjugate_wxyz(NAN4), "q: contains NaN or infinity"),
    (lambda: quat.quaternion_product_wxyz(NAN4, W1), "p: contains NaN or infinity"),
    (lambda: quat.quaternion_product_wxyz(W1, NAN4), "q: contains NaN or infinity"),
    (lambda: quat.left_product_matrix_wxyz(NAN4), "p: contains NaN or infinity"),
    (lambda: quat.rotate_vector_by_quaternion_wxyz(NAN4, Z3), "q: contains NaN or infinity"),
    (lambda: quat.rotate_vector_by_quaternion_wxyz(W1, NAN3), "p: contains NaN or infinity"),
]


@pytest.mark.parametrize("call, message", SHAPE_AND_FINITE, ids=[m for _, m in SHAPE_AND_FINITE])
def test_a_bad_array_is_named_by_its_parameter(call, message):
    with pytest.raises(ValueError) as info:
        call()
    assert str(info.value) == message


DEFECTS = [
    (lambda: rot.vee(np.diag([0.25, 0.0, 0.0])), "S: not skew-symmetric (max |S + Sᵀ| = 0.5 > 1e-09)"),
    (lambda: rot.check_unit_vector([0.0, 0.0, 2.0], "K"), f"K: {NORM_2}"),
    (lambda: rot.check_rotation_matrix(2.0 * I3, "A"), "A: not orthonormal (max |RᵀR − I| = 3)"),
    (lambda: rot.check_rotation_matrix(-I3), f"R: {REFLECTION}"),
    (lambda: rot.matrix_from_euler(Z3, "zy", False),
     "axes: expected 3 letters from 'xyz' such as 'zyx' or 'zyz', got 'zy'"),
    (lambda: rot.matrix_from_euler(Z3, 123, False),
     "axes: expected 3 letters from 'xyz' such as 'zyx' or 'zyz', got 123"),
    (lambda: rot.matrix_from_euler(Z3, "zya", False),
     "axes: expected 3 letters from 'xyz' such as 'zyx' or 'zyz', got 'zya'"),
    (lambda: rot.matrix_from_euler(Z3, "zzy", False), "axes: consecutive axes must differ, got 'zzy'"),
    (lambda: rot.matrix_from_euler(Z3, "zyy", False), "axes: consecutive axes must differ, got 'zyy'"),
    (lambda: rot.matrix_from_euler(Z3, "zyx", 1),
     "extrinsic: must be True (fixed axes) or False (moving axes), got 1"),
    (lambda: rot.euler_from_matrix(I3, "zyx", False, branch="second"),
     "branch: expected 'principal' or 'other', got 'second'"),
    (lambda: rot.angular_velocity_from_rotation_derivative(-I3, I3),
     f"A_B_R: {REFLECTION}"),
    (lambda: rot.add_angular_velocities(Z3, -I3, Z3), f"A_B_R: {REFLECTION}"),
    (lambda: quat.normalize_quaternion(np.zeros(4)),
     "q: the zero quaternion has no direction to normalise to"),
    (lambda: quat.matrix_from_quaternion_wxyz([2.0, 0.0, 0.0, 0.0]),
     f"q: {NORM_2}"),
    (lambda: quat.quaternion_wxyz_from_axis_angle([0.0, 0.0, 2.0], 0.1),
     f"axis: {NORM_2}"),
    (lambda: quat.quaternions_equal_rotation([2.0, 0, 0, 0], W1), f"q1: {NORM_2}"),
    (lambda: quat.quaternions_equal_rotation(W1, [2.0, 0, 0, 0]), f"q2: {NORM_2}"),
]


@pytest.mark.parametrize("call, message", DEFECTS, ids=[m for _, m in DEFECTS])
def test_a_defect_is_named_with_its_size(call, message):
    with pytest.raises(ValueError) as info:
        call()
    assert str(info.value) == message


def test_the_tolerances_accept_their_own_edge():
    # max |S + Sᵀ| exactly atol is skew enough; vee averages the two off-diagonal halves
    S = rot.skew([1.0, 2.0, 3.0]) + np.diag([0.25, 0.0, 0.0])
    np.testing.assert_array_equal(rot.vee(S, atol=0.5), [1.0, 2.0, 3.0])
    with pytest.raises(ValueError):
        rot.vee(S, atol=0.4999)
    # |‖v‖ − 1| just inside and just outside UNIT_NORM_ATOL
    rot.check_unit_vector([1.0 + 0.9e-9, 0.0, 0.0])
    with pytest.raises(ValueError):
        rot.check_unit_vector([1.0 + 1.1e-9, 0.0, 0.0])
    # an orthonormal matrix off by less than ROTATION_MATRIX_ATOL is kept as given
    R = np.diag([1.0 + 0.4e-9, 1.0, 1.0])
    assert rot.check_rotation_matrix(R)[0, 0] == R[0, 0]
    with pytest.raises(ValueError):
        rot.check_rotation_matrix(np.diag([1.0 + 0.6e-9, 1.0, 1.0]))


def test_the_checks_return_float_arrays_of_integer_input():
    for checked in (rot.check_finite_array([1, 2, 3], (3,), "v"), rot.check_unit_vector([0, 0, 1]),
                    rot.check_rotation_matrix(np.eye(3, dtype=int)),
                    quat.check_unit_quaternion_wxyz([1, 0, 0, 0])):
        assert checked.dtype == np.float64
    assert quat.quaternion_wxyz_from_xyzw([0, 0, 0, 1]).dtype == np.float64
    assert quat.quaternion_xyzw_from_wxyz([1, 0, 0, 0]).dtype == np.float64


def test_the_named_euler_sets_pass_branch_and_degeneracy_on():
    R = rot.matrix_from_euler([0.4, 0.7, -1.1], "zyz", extrinsic=False)
    named_sets = (("zyz", False, rot.euler_zyz_from_matrix), ("zyx", False, rot.euler_zyx_from_matrix),
                  ("xyz", True, rot.fixed_xyz_from_matrix))
    for axes, extrinsic, named in named_sets:
        for branch in ("principal", "other"):
            angles, degenerate = named(R, branch=branch, return_degenerate=True)
            np.testing.assert_array_equal(angles, rot.euler_from_matrix(R, axes, extrinsic, branch=branch))
            assert degenerate is False
            np.testing.assert_array_equal(named(R, branch=branch), angles)
    # gimbal lock is reported through each of them
    for named in (rot.euler_zyx_from_matrix, rot.fixed_xyz_from_matrix):
        assert named(rot.rotation_y(np.pi / 2), return_degenerate=True)[1] is True
    assert rot.euler_zyz_from_matrix(rot.rotation_z(0.3), return_degenerate=True)[1] is True


def test_axis_angle_past_a_right_angle_about_each_axis():
    # cos θ < 0: K comes from the symmetric part; its best column is the axis's own
    for k, basic in enumerate((rot.rotation_x, rot.rotation_y, rot.rotation_z)):
        K, theta = rot.axis_angle_from_matrix(basic(2.5))
        np.testing.assert_allclose(K, np.eye(3)[k], rtol=0, atol=1e-15)
        assert theta == pytest.approx(2.5, abs=1e-15)


def test_rotations_close_includes_its_tolerance():
    R = rot.rotation_z(0.3)
    assert rot.rotation_matrices_close(R, R, atol=0.0)
    assert not rot.rotation_matrices_close(R, rot.rotation_z(0.3 + 1e-6), atol=0.9e-6)


def test_equal_rotation_quaternions_include_their_tolerance():
    q = quat.quaternion_wxyz_from_axis_angle([0.0, 0.6, 0.8], 0.4)
    assert quat.quaternions_equal_rotation(q, q, atol=0.0)
    assert quat.quaternions_equal_rotation(q, -q, atol=0.0)
