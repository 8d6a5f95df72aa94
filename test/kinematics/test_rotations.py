"""Spatial descriptions (F1–F8, F18, F19): rotations, Euler/fixed angles, angle-axis, angular velocity.

References, independent of the code under test: Craig, *Introduction to Robotics: Mechanics and
Control*, 3rd ed. (Pearson 2005), Examples 2.1, 2.3, 2.8 and 2.9 (numbers as printed); Rodrigues'
formula R = I + sin θ S(K) + (1 − cos θ) S(K)² written here; the physical definition of moving- and
fixed-axis rotations (rotate the frame about its current axis, or about the fixed axis);
Haar-random matrices from numpy's QR; Pinocchio (rpy, exp3, log3); numpy.linalg.inv.
"""
import itertools

import numpy as np
import pinocchio as pin
import pytest

from arm_kinematics import rotations as rot
from arm_kinematics.transforms import inverse_transform, transform_from_rotation_translation

TAIT_BRYAN = ["xyz", "xzy", "yxz", "yzx", "zxy", "zyx"]
PROPER = ["xyx", "xzx", "yxy", "yzy", "zxz", "zyz"]
ALL_SETS = [(axes, ext) for axes in TAIT_BRYAN + PROPER for ext in (False, True)]
E = np.eye(3)
SQ2, SQ3 = np.sqrt(2.0), np.sqrt(3.0)


def rodrigues(k, theta):
    """Second formulation of F8: R = I + sin θ S(K) + (1 − cos θ) S(K)²."""
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + np.sin(theta) * K + (1.0 - np.cos(theta)) * K @ K


def physical_rotation(angles, axes, extrinsic):
    """Rotate a frame, one axis at a time: about the frame's own current axis (moving) or the fixed one."""
    F = np.eye(3)
    for letter, angle in zip(axes, angles, strict=True):
        idx = "xyz".index(letter)
        axis = E[idx] if extrinsic else F[:, idx]     # column idx of F is the moving axis seen in {A}
        F = rodrigues(axis, angle) @ F
    return F


def haar_rotations(rng, n):
    Q, Rr = np.linalg.qr(rng.standard_normal((n, 3, 3)))
    Q = Q * np.sign(np.diagonal(Rr, axis1=1, axis2=2))[:, None, :]
    Q[np.linalg.det(Q) < 0, :, 0] *= -1.0
    return Q


def angle_diff(a, b):
    return np.abs(np.angle(np.exp(1j * (np.asarray(a) - np.asarray(b)))))


def maxerr(A, B):
    return float(np.max(np.abs(np.asarray(A) - np.asarray(B))))


# --- Textbook examples ---------------------------------------------------------------------------

def test_craig_example_2_1_rotation_30deg_about_z():
    """Craig 3rd ed., Example 2.1: {B} rotated 30° about Ẑ of {A}; ^B P = [0, 2, 0]ᵀ."""
    A_B_R = rot.rotation_z(np.radians(30.0))
    book_R = np.array([[0.866, -0.500, 0.000], [0.500, 0.866, 0.000], [0.000, 0.000, 1.000]])
    book_A_P = np.array([-1.000, 1.732, 0.000])
    B_P = np.array([0.0, 2.0, 0.0])
    assert maxerr(A_B_R, book_R) <= 0.5e-3                    # book prints 3 decimals
    assert maxerr(A_B_R @ B_P, book_A_P) <= 0.5e-3
    exact_R = np.array([[SQ3 / 2, -0.5, 0.0], [0.5, SQ3 / 2, 0.0], [0.0, 0.0, 1.0]])
    assert maxerr(A_B_R, exact_R) <= 1e-12
    assert maxerr(A_B_R @ B_P, [-1.0, SQ3, 0.0]) <= 1e-12
    # the same rotation through the other representations
    assert maxerr(rot.matrix_from_axis_angle([0.0, 0.0, 1.0], np.pi / 6), exact_R) <= 1e-12
    assert maxerr(rot.matrix_from_euler_zyx(np.pi / 6, 0.0, 0.0), exact_R) <= 1e-12


def test_craig_example_2_3_transform_f1():
    """Craig 3rd ed., Example 2.3: {B} rotated 30° about Ẑ, translated 10 along X̂_A, 5 along Ŷ_A."""
    A_B_T = transform_from_rotation_translation(rot.rotation_z(np.radians(30.0)), [10.0, 5.0, 0.0])
    book_T = np.array([[0.866, -0.500, 0.000, 10.0], [0.500, 0.866, 0.000, 5.0],
                       [0.000, 0.000, 1.000, 0.0], [0.0, 0.0, 0.0, 1.0]])
    A_P = A_B_T @ [3.0, 7.0, 0.0, 1.0]
    assert maxerr(A_B_T, book_T) <= 0.5e-3
    assert maxerr(A_P[:3], [9.098, 12.562, 0.000]) <= 0.5e-3   # book's ^A P
    assert maxerr(A_P[:3], [1.5 * SQ3 - 3.5 + 10.0, 1.5 + 3.5 * SQ3 + 5.0, 0.0]) <= 1e-12


CRAIG_2_8_EXACT = np.array([
    [0.5 + SQ3 / 4, 0.5 - SQ3 / 4, SQ2 / 4],
    [0.5 - SQ3 / 4, 0.5 + SQ3 / 4, -SQ2 / 4],
    [-SQ2 / 4, SQ2 / 4, SQ3 / 2],
])


def test_craig_example_2_8_equivalent_angle_axis():
    """Craig 3rd ed., Example 2.8: rotate {B} about ^A K = [0.707, 0.707, 0]ᵀ by θ = 30° (eq. 2.80)."""
    book_R = np.array([[0.933, 0.067, 0.354], [0.067, 0.933, -0.354], [-0.354, 0.354, 0.866]])
    K = np.array([1.0, 1.0, 0.0]) / SQ2
    R = rot.matrix_from_axis_angle(K, np.radians(30.0))
    assert maxerr(R, book_R) <= 0.5e-3
    assert maxerr(R, CRAIG_2_8_EXACT) <= 1e-12
    assert maxerr(R, rodrigues(K, np.pi / 6)) <= 1e-12
    K_back, theta = rot.axis_angle_from_matrix(CRAIG_2_8_EXACT)
    assert abs(theta - np.pi / 6) <= 1e-12 and maxerr(K_back, K) <= 1e-12
    with pytest.raises(ValueError, match="axis: norm"):   # the printed axis is not unit: no silent fix
        rot.matrix_from_axis_angle([0.707, 0.707, 0.0], np.radians(30.0))


def test_craig_example_2_9_angle_axis_through_a_point():
    """Craig 3rd ed., Example 2.9: as 2.8 but the axis passes through ^A P = [1, 2, 3]ᵀ."""
    P = np.array([1.0, 2.0, 3.0])
    R = rot.matrix_from_axis_angle(np.array([1.0, 1.0, 0.0]) / SQ2, np.radians(30.0))
    A_B_T = transform_from_rotation_translation(R, P - R @ P)  # translate P to origin, rotate, back
    assert maxerr(A_B_T[:3, 3], [-1.13, 1.13, 0.05]) <= 0.5e-2  # printed to 2 decimals
    exact_p = [-0.5 + SQ3 / 4 - 3 * SQ2 / 4, 0.5 - SQ3 / 4 + 3 * SQ2 / 4, 3.0 - SQ2 / 4 - 1.5 * SQ3]
    assert maxerr(A_B_T[:3, 3], exact_p) <= 1e-12
    assert maxerr(A_B_T @ np.append(P, 1.0), np.append(P, 1.0)) <= 1e-12   # points on the axis stay


# --- F1, F2 --------------------------------------------------------------------------------------

def test_inverse_transform_matches_numpy_inverse():
    rng = np.random.default_rng(1)
    for R in haar_rotations(rng, 1000):
        T = transform_from_rotation_translation(R, rng.uniform(-5.0, 5.0, 3))
        assert maxerr(inverse_transform(T), np.linalg.inv(T)) <= 1e-12


def test_basic_rotations_are_angle_axis_about_the_unit_axes():
    for theta in np.random.default_rng(2).uniform(-np.pi, np.pi, 200):
        for basic, axis in zip((rot.rotation_x, rot.rotation_y, rot.rotation_z), E, strict=True):
            assert maxerr(basic(theta), rodrigues(axis, theta)) <= 1e-14


# --- F3, F4, F5, F6, F7: Euler and fixed angles --------------------------------------------------

def test_zyx_and_zyz_closed_forms_match_products_and_pinocchio():
    rng = np.random.default_rng(3)
    for a, b, c in rng.uniform(-np.pi, np.pi, (500, 3)):
        zyx = rot.rotation_z(a) @ rot.rotation_y(b) @ rot.rotation_x(c)
        assert maxerr(rot.matrix_from_euler_zyx(a, b, c), zyx) <= 1e-14
        assert maxerr(pin.rpy.rpyToMatrix(c, b, a), zyx) <= 1e-14
        assert maxerr(rot.matrix_from_fixed_xyz(c, b, a), zyx) <= 1e-14          # F5
        zyz = rot.rotation_z(a) @ rot.rotation_y(b) @ rot.rotation_z(c)
        assert maxerr(rot.matrix_from_euler_zyz(a, b, c), zyz) <= 1e-14


def test_euler_zyx_inverse_matches_pinocchio_and_branches():
    rng = np.random.default_rng(4)
    for R in haar_rotations(rng, 1000):
        principal = rot.euler_zyx_from_matrix(R)
        other = rot.euler_zyx_from_matrix(R, branch="other")
        assert abs(principal[1]) <= np.pi / 2 and abs(other[1]) >= np.pi / 2
        assert maxerr(rot.matrix_from_euler_zyx(*principal), R) <= 1e-12
        assert maxerr(rot.matrix_from_euler_zyx(*other), R) <= 1e-12
        assert np.max(angle_diff(principal, pin.rpy.matrixToRpy(R)[::-1])) <= 1e-12
        assert np.max(angle_diff(rot.fixed_xyz_from_matrix(R), principal[::-1])) <= 1e-12


@pytest.mark.parametrize("beta_sign", [1.0, -1.0])
def test_euler_zyx_gimbal_lock_convention(beta_sign):
    """β = ±π/2: only γ ∓ α is defined; α = 0, γ = ±atan2(r12, r22) (Craig, Sec. 2.8)."""
    rng = np.random.default_rng(5)
    for alpha, gamma in rng.uniform(-np.pi, np.pi, (300, 2)):
        R = rot.matrix_from_euler_zyx(alpha, beta_sign * np.pi / 2, gamma)
        angles, degenerate = rot.euler_zyx_from_matrix(R, return_degenerate=True)
        assert degenerate and angles[0] == 0.0
        assert abs(angles[1] - beta_sign * np.pi / 2) <= 1e-15
        assert angle_diff(angles[2], gamma - beta_sign * alpha) <= 1e-12
        assert angle_diff(angles[2], beta_sign * np.arctan2(R[0, 1], R[1, 1])) <= 1e-12
        assert maxerr(rot.matrix_from_euler_zyx(*angles), R) <= 1e-12
        for offset in (1e-9, 1e-12, 1e-14, 1e-16):   # within 1e-9 of lock, both sides of the threshold
            R = rot.matrix_from_euler_zyx(alpha, beta_sign * (np.pi / 2 - offset), gamma)
            for branch in ("principal", "other"):
                angles, degenerate = rot.euler_zyx_from_matrix(R, branch=branch, return_degenerate=True)
                assert degenerate == (offset < rot.GIMBAL_LOCK_ATOL)
                assert maxerr(rot.matrix_from_euler_zyx(*angles), R) <= 1e-12
        # a caller may widen the lock band; the rebuilt matrix then moves by up to ~2 gimbal_atol
        R = rot.matrix_from_euler_zyx(alpha, beta_sign * (np.pi / 2 - 1e-9), gamma)
        angles, degenerate = rot.euler_from_matrix(R, "zyx", False, return_degenerate=True, gimbal_atol=1e-6)
        assert degenerate and angles[0] == 0.0
        assert maxerr(rot.matrix_from_euler_zyx(*angles), R) <= 2.1e-9    # ≈ 2 cos β


@pytest.mark.parametrize("beta", [0.0, np.pi])
def test_euler_zyz_degenerate_beta_0_and_pi(beta):
    """β = 0: R = Rz(α + γ); β = π: only γ − α is defined. α = 0 (Craig, Sec. 2.8)."""
    rng = np.random.default_rng(6)
    for alpha, gamma in rng.uniform(-np.pi, np.pi, (300, 2)):
        R = rot.matrix_from_euler_zyz(alpha, beta, gamma)
        angles, degenerate = rot.euler_zyz_from_matrix(R, return_degenerate=True)
        assert degenerate and angles[0] == 0.0 and abs(angles[1] - beta) <= 1e-15
        expected_gamma = np.arctan2(-R[0, 1], R[0, 0]) if beta == 0.0 else np.arctan2(R[0, 1], -R[0, 0])
        assert angle_diff(angles[2], expected_gamma) <= 1e-12
        assert angle_diff(angles[2], gamma + alpha if beta == 0.0 else gamma - alpha) <= 1e-12
        for offset in (0.0, 1e-9, 1e-12):
            R = rot.matrix_from_euler_zyz(alpha, abs(beta - offset), gamma)
            for branch in ("principal", "other"):
                angles = rot.euler_zyz_from_matrix(R, branch=branch)
                assert maxerr(rot.matrix_from_euler_zyz(*angles), R) <= 1e-12


def _sample_angles(rng, axes, n):
    """Random sets with the middle angle in the principal range, plus exact and near-lock middles."""
    a = rng.uniform(-np.pi, np.pi, (n, 3))
    if axes[0] != axes[2]:
        a[:, 1] = rng.uniform(-np.pi / 2, np.pi / 2, n)
        special = [np.pi / 2, -np.pi / 2, np.pi / 2 - 1e-9, -np.pi / 2 + 1e-9, np.pi / 2 - 1e-12]
    else:
        a[:, 1] = rng.uniform(0.0, np.pi, n)
        special = [0.0, np.pi, 1e-9, np.pi - 1e-9, 1e-12]
    a[:len(special) * 20, 1] = np.repeat(special, 20)
    return a


@pytest.mark.parametrize("axes,extrinsic", ALL_SETS)
def test_all_24_euler_and_fixed_sets_round_trip(axes, extrinsic):
    rng = np.random.default_rng(100 + ALL_SETS.index((axes, extrinsic)))
    tait_bryan = axes[0] != axes[2]
    zeroed = 2 if extrinsic else 0       # first angle (moving) or last (fixed) is 0 at lock
    for angles in _sample_angles(rng, axes, 400):
        R = rot.matrix_from_euler(angles, axes, extrinsic=extrinsic)
        assert maxerr(R, physical_rotation(angles, axes, extrinsic)) <= 1e-13
        got, degenerate = rot.euler_from_matrix(R, axes, extrinsic, return_degenerate=True)
        other = rot.euler_from_matrix(R, axes, extrinsic, branch="other")
        for sol in (got, other):
            assert maxerr(rot.matrix_from_euler(sol, axes, extrinsic=extrinsic), R) <= 1e-12
        b = got[1]
        assert (-np.pi / 2 <= b <= np.pi / 2) if tait_bryan else (0.0 <= b <= np.pi)
        conditioning = abs(np.cos(angles[1])) if tait_bryan else abs(np.sin(angles[1]))
        if conditioning > 1e-2:          # away from lock the angles themselves come back
            assert not degenerate
            assert np.max(angle_diff(got, angles)) <= 1e-12
            assert np.max(angle_diff(other, rot.euler_other_branch(angles, axes))) <= 1e-12
        if conditioning < 1e-15:         # exact lock (cos(π/2) is 6e-17 in floating point)
            assert degenerate and got[zeroed] == 0.0
    for R in haar_rotations(rng, 300):   # matrix -> angles -> matrix over the whole group
        for branch in ("principal", "other"):
            sol = rot.euler_from_matrix(R, axes, extrinsic, branch=branch)
            assert maxerr(rot.matrix_from_euler(sol, axes, extrinsic=extrinsic), R) <= 1e-12


@pytest.mark.parametrize("axes", TAIT_BRYAN + PROPER)
def test_fixed_angles_equal_reversed_euler_angles(axes):
    """F5/F6: fixed (a, b, c) about axes[0], axes[1], axes[2] == Euler (c, b, a) about the reverse."""
    for angles in np.random.default_rng(8).uniform(-np.pi, np.pi, (200, 3)):
        fixed = rot.matrix_from_euler(angles, axes, extrinsic=True)
        euler = rot.matrix_from_euler(angles[::-1], axes[::-1], extrinsic=False)
        assert maxerr(fixed, euler) <= 1e-14


def test_post_multiply_moving_pre_multiply_fixed():
    """F6: rotating about the frame's own (moving) axis post-multiplies, about a fixed axis pre-multiplies."""
    rng = np.random.default_rng(9)
    for A_B_R, theta in zip(haar_rotations(rng, 300), rng.uniform(-np.pi, np.pi, 300), strict=True):
        for idx, basic in enumerate((rot.rotation_x, rot.rotation_y, rot.rotation_z)):
            about_moving = rodrigues(A_B_R[:, idx], theta) @ A_B_R
            assert maxerr(about_moving, A_B_R @ basic(theta)) <= 1e-13
            about_fixed = rodrigues(E[idx], theta) @ A_B_R
            assert maxerr(about_fixed, basic(theta) @ A_B_R) <= 1e-13


def test_second_solution_identity_f7():
    """Rz(±π+α) Ry(±π−β) Rx(±π+γ) = Rz(α) Ry(β) Rx(γ) for every choice of signs."""
    for a, b, c in np.random.default_rng(10).uniform(-np.pi, np.pi, (200, 3)):
        R = rot.rotation_z(a) @ rot.rotation_y(b) @ rot.rotation_x(c)
        for s1, s2, s3 in itertools.product((1.0, -1.0), repeat=3):
            R2 = rot.rotation_z(s1 * np.pi + a) @ rot.rotation_y(s2 * np.pi - b)
            R2 = R2 @ rot.rotation_x(s3 * np.pi + c)
            assert maxerr(R2, R) <= 1e-14
        other = rot.euler_other_branch([a, b, c], "zyx")
        assert np.max(angle_diff(other, [a + np.pi, np.pi - b, c + np.pi])) <= 1e-14
        assert np.all(np.abs(other) <= np.pi)


def test_euler_bad_input_is_rejected():
    with pytest.raises(TypeError):
        rot.matrix_from_euler([0.0, 0.0, 0.0], "zyx")          # extrinsic has no default
    for bad in (1, "yes", None):
        with pytest.raises(ValueError, match="extrinsic"):
            rot.matrix_from_euler([0.0, 0.0, 0.0], "zyx", extrinsic=bad)
    for bad_axes in ("zzx", "xy", "xyw", "XYZ", 3):
        with pytest.raises(ValueError, match="axes"):
            rot.matrix_from_euler([0.0, 0.0, 0.0], bad_axes, extrinsic=False)
    with pytest.raises(ValueError, match="angles"):
        rot.matrix_from_euler([0.0, 0.0], "zyx", extrinsic=False)
    with pytest.raises(ValueError, match="branch"):
        rot.euler_zyx_from_matrix(np.eye(3), branch="second")
    with pytest.raises(ValueError, match="not orthonormal"):
        rot.euler_zyx_from_matrix(np.eye(3) * 1.001)
    with pytest.raises(ValueError, match="determinant"):
        rot.euler_zyx_from_matrix(np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(ValueError, match="NaN"):
        rot.axis_angle_from_matrix(np.full((3, 3), np.nan))
    with pytest.raises(ValueError, match="shape"):
        rot.axis_angle_from_matrix(np.eye(4))


# --- F8: equivalent angle-axis -------------------------------------------------------------------

def _special_thetas():
    return [0.0, 1e-12, 1e-9, np.pi / 2, np.pi - 1e-9, np.pi - 1e-12, np.pi]


def test_axis_angle_forward_matches_rodrigues_and_pinocchio():
    rng = np.random.default_rng(11)
    axes = rng.standard_normal((2000, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    thetas = np.concatenate([_special_thetas() * 10, rng.uniform(0.0, np.pi, 2000 - 70)])
    for k, theta in zip(axes, thetas, strict=True):
        R = rot.matrix_from_axis_angle(k, theta)
        assert maxerr(R, rodrigues(k, theta)) <= 1e-14
        assert maxerr(R, pin.exp3(theta * k)) <= 1e-14


def test_axis_angle_round_trips_including_0_and_pi():
    rng = np.random.default_rng(12)
    axes = rng.standard_normal((3000, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    thetas = np.concatenate([_special_thetas() * 20, rng.uniform(0.0, np.pi, 3000 - 140)])
    for k, theta in zip(axes, thetas, strict=True):
        R = rodrigues(k, theta)
        k_back, theta_back = rot.axis_angle_from_matrix(R)
        assert 0.0 <= theta_back <= np.pi and abs(theta_back - theta) <= 1e-12
        assert maxerr(rot.matrix_from_axis_angle(k_back, theta_back), R) <= 1e-12
        if theta == np.pi:                                  # K and −K are the same rotation
            assert min(maxerr(k_back, k), maxerr(k_back, -k)) <= 1e-12
        elif theta >= 1e-6:                                 # axis undefined as θ → 0
            assert maxerr(k_back, k) <= 1e-12
        if 1e-6 <= theta <= 3.0:   # Pinocchio's log3 loses digits for 3 < θ < π (5.7e-12 at 3.13)
            assert maxerr(theta_back * k_back, pin.log3(R)) <= 1e-12
    for R in haar_rotations(rng, 2000):   # matrix -> angle-axis -> matrix over the whole group
        k_back, theta_back = rot.axis_angle_from_matrix(R)
        assert maxerr(rot.matrix_from_axis_angle(k_back, theta_back), R) <= 1e-12
    assert rot.axis_angle_from_matrix(np.eye(3))[1] == 0.0


def test_rotation_distance_and_closeness():
    rng = np.random.default_rng(13)
    for R1, R2 in zip(haar_rotations(rng, 500), haar_rotations(rng, 500), strict=True):
        distance = rot.rotation_distance(R1, R2)
        tol = 1e-12 if distance <= 3.0 else 1e-10   # see the log3 note above
        assert abs(distance - np.linalg.norm(pin.log3(R1.T @ R2))) <= tol
        assert abs(rot.rotation_distance(R1, R2) - rot.rotation_distance(R2, R1)) <= 1e-12
    # tiny angles keep full precision (arccos of the trace would return 0 or 1.5e-8 here)
    assert abs(rot.rotation_distance(np.eye(3), rot.rotation_x(1e-10)) - 1e-10) <= 1e-22
    assert rot.rotation_matrices_close(rot.rotation_z(0.3), rot.rotation_z(0.3 + 1e-12))
    assert not rot.rotation_matrices_close(rot.rotation_z(0.3), rot.rotation_z(0.3 + 1e-6))


# --- F18, F19: angular velocity ------------------------------------------------------------------

def test_skew_and_vee():
    rng = np.random.default_rng(14)
    for w, p in rng.standard_normal((200, 2, 3)):
        assert maxerr(rot.skew(w) @ p, np.cross(w, p)) <= 1e-14
        assert maxerr(rot.vee(rot.skew(w)), w) == 0.0
    with pytest.raises(ValueError, match="skew"):
        rot.vee(np.eye(3))


def _central_difference(f, t, h=1e-6):
    return (f(t + h) - f(t - h)) / (2.0 * h)


def test_angular_velocity_from_finite_difference_rdot_rt():
    """F18: S = Ṙ Rᵀ; for Z-Y-X Euler angles Ω = α̇ Ẑ + β̇ Rz(α) Ŷ + γ̇ Rz(α) Ry(β) X̂ (closed form)."""
    rng = np.random.default_rng(15)
    for a0, b0, c0, da, db, dc, t in rng.uniform(-2.0, 2.0, (100, 7)):
        def R_of(s, a0=a0, b0=b0, c0=c0, da=da, db=db, dc=dc):
            return rot.matrix_from_euler_zyx(a0 + da * s, b0 + db * s, c0 + dc * s)
        a, b = a0 + da * t, b0 + db * t
        Rz, Ry = rot.rotation_z(a), rot.rotation_y(b)
        expected = da * E[2] + db * Rz @ E[1] + dc * Rz @ Ry @ E[0]
        R, R_dot = R_of(t), _central_difference(R_of, t)
        S = R_dot @ R.T
        assert maxerr(S, -S.T) <= 1e-8                                      # skew-symmetric
        assert maxerr(rot.angular_velocity_from_rotation_derivative(R, R_dot), expected) <= 1e-8
        assert maxerr(rot.skew(expected) @ R, R_dot) <= 1e-8                 # Ṙ = S R


def test_addition_of_angular_velocities_f19():
    rng = np.random.default_rng(16)
    for _ in range(100):
        kb, kc = rng.standard_normal((2, 3))
        wb, wc, t = rng.uniform(-3.0, 3.0, 3)
        R0, R1 = haar_rotations(rng, 2)

        def A_B_R(s, kb=kb, wb=wb, R0=R0):
            return rodrigues(kb / np.linalg.norm(kb), wb * s) @ R0

        def B_C_R(s, kc=kc, wc=wc, R1=R1):
            return R1 @ rodrigues(kc / np.linalg.norm(kc), wc * s)

        def omega(f, t=t):
            return rot.angular_velocity_from_rotation_derivative(f(t), _central_difference(f, t))

        A_Omega_C = rot.add_angular_velocities(omega(A_B_R), A_B_R(t), omega(B_C_R))
        assert maxerr(A_Omega_C, omega(lambda s: A_B_R(s) @ B_C_R(s))) <= 1e-8
        assert maxerr(omega(A_B_R), wb * kb / np.linalg.norm(kb)) <= 1e-8   # closed form


def test_wrap_angle():
    x = np.random.default_rng(17).uniform(-50.0, 50.0, 1000)
    w = rot.wrap_angle(x)
    assert np.all((w > -np.pi) & (w <= np.pi))
    assert np.max(np.abs(np.sin(w) - np.sin(x))) <= 1e-13 and np.max(np.abs(np.cos(w) - np.cos(x))) <= 1e-13
