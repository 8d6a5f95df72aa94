"""Euler parameters (F9), Grassmann product (F10), quaternion sandwich (F11).

References, independent of the code under test: Pinocchio's Eigen quaternion (construction from a
matrix, toRotationMatrix, product; coefficients stored x, y, z, w); the angle-axis matrix F8 with
η = cos θ/2, ε = K sin θ/2 (Craig 3rd ed., Sec. 2.8); Hamilton's i j = k, i² = −1; Craig 3rd ed.
Examples 2.1 and 2.8 (numbers as printed); Haar-random matrices from numpy's QR.
"""
import numpy as np
import pinocchio as pin
import pytest

from arm_kinematics import quaternions as quat
from arm_kinematics import rotations as rot

SQ2, SQ3 = np.sqrt(2.0), np.sqrt(3.0)


def random_unit_quaternions(rng, n):
    q = rng.standard_normal((n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def haar_rotations(rng, n):
    Q, Rr = np.linalg.qr(rng.standard_normal((n, 3, 3)))
    Q = Q * np.sign(np.diagonal(Rr, axis1=1, axis2=2))[:, None, :]
    Q[np.linalg.det(Q) < 0, :, 0] *= -1.0
    return Q


def pin_matrix(q_wxyz):
    return pin.Quaternion(*q_wxyz).toRotationMatrix()   # Eigen's (w, x, y, z) constructor


def maxerr(A, B):
    return float(np.max(np.abs(np.asarray(A) - np.asarray(B))))


def special_matrices(rng):
    """θ = 0, tiny, π and within 1e-9 of π about random and coordinate axes: every Shepperd branch."""
    axes = list(np.eye(3)) + list(rng.standard_normal((30, 3)))
    out = []
    for k in axes:
        k = k / np.linalg.norm(k)
        for theta in (0.0, 1e-12, 1e-9, np.pi / 2, np.pi - 1e-9, np.pi - 1e-12, np.pi):
            out.append(rot.matrix_from_axis_angle(k, theta))
    return out


def test_matrix_from_quaternion_matches_pinocchio_and_angle_axis():
    rng = np.random.default_rng(21)
    for q in random_unit_quaternions(rng, 2000):
        R = quat.matrix_from_quaternion_wxyz(q)
        assert maxerr(R, pin_matrix(q)) <= 1e-14
        assert maxerr(R, quat.matrix_from_quaternion_wxyz(-q)) == 0.0        # q and −q: one rotation
        K, theta = quat.axis_angle_from_quaternion_wxyz(q)
        assert maxerr(R, rot.matrix_from_axis_angle(K, theta)) <= 1e-13     # F9 against F8


def test_quaternion_from_matrix_round_trips_and_matches_pinocchio():
    rng = np.random.default_rng(22)
    matrices = list(haar_rotations(rng, 3000)) + special_matrices(rng)
    for R in matrices:
        q = quat.quaternion_wxyz_from_matrix(R)
        assert q[0] >= 0.0 and abs(np.linalg.norm(q) - 1.0) <= 1e-15
        assert maxerr(quat.matrix_from_quaternion_wxyz(q), R) <= 1e-12
        q_pin = quat.quaternion_wxyz_from_xyzw(pin.Quaternion(R).coeffs())
        assert quat.quaternions_equal_rotation(q, q_pin, atol=1e-12)
    for q in random_unit_quaternions(rng, 2000):                            # q -> R -> ±q
        back = quat.quaternion_wxyz_from_matrix(quat.matrix_from_quaternion_wxyz(q))
        assert min(maxerr(back, q), maxerr(back, -q)) <= 1e-12


def test_each_shepperd_branch_near_pi():
    """180° about X, Y, Z and the identity select each of the four largest-diagonal branches."""
    expected = {(1.0, 0.0, 0.0): [0.0, 1.0, 0.0, 0.0], (0.0, 1.0, 0.0): [0.0, 0.0, 1.0, 0.0],
                (0.0, 0.0, 1.0): [0.0, 0.0, 0.0, 1.0]}
    for axis, q_expected in expected.items():
        for offset in (0.0, 1e-9):
            theta = np.pi - offset
            q = quat.quaternion_wxyz_from_matrix(rot.matrix_from_axis_angle(axis, theta))
            closed = np.concatenate([[np.cos(theta / 2)], np.array(axis) * np.sin(theta / 2)])
            assert maxerr(q, closed) <= 1e-15 and maxerr(q, q_expected) <= 1e-9
    assert maxerr(quat.quaternion_wxyz_from_matrix(np.eye(3)), [1.0, 0.0, 0.0, 0.0]) == 0.0


def test_axis_angle_quaternion_round_trip_including_0_and_pi():
    rng = np.random.default_rng(23)
    axes = rng.standard_normal((2000, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    thetas = rng.uniform(0.0, np.pi, 2000)
    thetas[:70] = np.repeat([0.0, 1e-12, 1e-9, np.pi / 2, np.pi - 1e-9, np.pi - 1e-12, np.pi], 10)
    for k, theta in zip(axes, thetas, strict=True):
        q = quat.quaternion_wxyz_from_axis_angle(k, theta)
        assert maxerr(quat.matrix_from_quaternion_wxyz(q), rot.matrix_from_axis_angle(k, theta)) <= 1e-13
        k_back, theta_back = quat.axis_angle_from_quaternion_wxyz(q)
        assert abs(theta_back - theta) <= 1e-12
        if theta > 0.0:
            assert maxerr(k_back, k) <= 1e-12
        k_neg, theta_neg = quat.axis_angle_from_quaternion_wxyz(-q)          # −q: same (K, θ)
        assert abs(theta_neg - theta) <= 1e-12
        assert theta in (0.0, np.pi) or maxerr(k_neg, k) <= 1e-12


def test_craig_examples_in_euler_parameters():
    """Craig 3rd ed.: Example 2.1 (30° about Ẑ, ^B P = [0, 2, 0]ᵀ); Example 2.8 (30° about [.707 .707 0]ᵀ)."""
    q = quat.quaternion_wxyz_from_axis_angle([0.0, 0.0, 1.0], np.radians(30.0))
    A_P = quat.rotate_vector_by_quaternion_wxyz(q, [0.0, 2.0, 0.0])
    assert maxerr(A_P, [-1.000, 1.732, 0.000]) <= 0.5e-3                     # as printed
    assert maxerr(A_P, [-1.0, SQ3, 0.0]) <= 1e-12
    q = quat.quaternion_wxyz_from_axis_angle(np.array([1.0, 1.0, 0.0]) / SQ2, np.radians(30.0))
    book_R = np.array([[0.933, 0.067, 0.354], [0.067, 0.933, -0.354], [-0.354, 0.354, 0.866]])
    exact_R = np.array([[0.5 + SQ3 / 4, 0.5 - SQ3 / 4, SQ2 / 4], [0.5 - SQ3 / 4, 0.5 + SQ3 / 4, -SQ2 / 4],
                        [-SQ2 / 4, SQ2 / 4, SQ3 / 2]])
    R = quat.matrix_from_quaternion_wxyz(q)
    assert maxerr(R, book_R) <= 0.5e-3 and maxerr(R, exact_R) <= 1e-12
    eta, s = np.cos(np.pi / 12), np.sin(np.pi / 12)                           # η = cos 15°, ε = K sin 15°
    assert maxerr(quat.quaternion_wxyz_from_matrix(exact_R), [eta, s / SQ2, s / SQ2, 0.0]) <= 1e-12


def test_order_converters():
    rng = np.random.default_rng(24)
    for q in random_unit_quaternions(rng, 200):
        xyzw = quat.quaternion_xyzw_from_wxyz(q)
        assert maxerr(xyzw, [q[1], q[2], q[3], q[0]]) == 0.0
        assert maxerr(quat.quaternion_wxyz_from_xyzw(xyzw), q) == 0.0
        assert maxerr(xyzw, pin.Quaternion(*q).coeffs()) == 0.0                 # Eigen stores x, y, z, w


def test_equality_treats_q_and_minus_q_as_one_rotation():
    rng = np.random.default_rng(25)
    for q in random_unit_quaternions(rng, 200):
        assert quat.quaternions_equal_rotation(q, -q)
        assert quat.quaternions_equal_rotation(q, q)
        nearby = quat.quaternion_product_wxyz(q, quat.quaternion_wxyz_from_axis_angle([1.0, 0.0, 0.0], 1e-6))
        assert not quat.quaternions_equal_rotation(q, nearby)
        assert not quat.quaternions_equal_rotation(-q, nearby)
        assert quat.quaternions_equal_rotation(q, -nearby, atol=1e-6)


def test_non_unit_quaternions_are_rejected_not_normalised():
    bad = [1.0, 1.0, 0.0, 0.0]
    for f in (quat.matrix_from_quaternion_wxyz, quat.axis_angle_from_quaternion_wxyz,
              lambda q: quat.rotate_vector_by_quaternion_wxyz(q, [1.0, 0.0, 0.0]),
              lambda q: quat.quaternions_equal_rotation(q, [1.0, 0.0, 0.0, 0.0])):
        with pytest.raises(ValueError, match="norm"):
            f(bad)
    R = quat.matrix_from_quaternion_wxyz(quat.normalize_quaternion(bad))   # the explicit repair
    assert maxerr(R, rot.rotation_x(np.pi / 2)) <= 1e-15
    with pytest.raises(ValueError, match="zero"):
        quat.normalize_quaternion([0.0, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="shape"):
        quat.matrix_from_quaternion_wxyz([1.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="NaN"):
        quat.matrix_from_quaternion_wxyz([np.nan, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="not orthonormal"):
        quat.quaternion_wxyz_from_matrix(2.0 * np.eye(3))


def test_grassmann_product_vector_and_matrix_forms():
    rng = np.random.default_rng(26)
    i, j, k, one = np.eye(4)[1], np.eye(4)[2], np.eye(4)[3], np.eye(4)[0]
    assert maxerr(quat.quaternion_product_wxyz(i, j), k) == 0.0                 # Hamilton: i j = k
    assert maxerr(quat.quaternion_product_wxyz(j, i), -k) == 0.0
    assert maxerr(quat.quaternion_product_wxyz(i, i), -one) == 0.0
    for p, q in rng.standard_normal((500, 2, 4)):                                # any quaternions
        pq = quat.quaternion_product_wxyz(p, q)
        assert maxerr(pq, quat.left_product_matrix_wxyz(p) @ q) <= 1e-14
        L = quat.left_product_matrix_wxyz(p)
        assert maxerr(L[1:, 1:], p[0] * np.eye(3) + rot.skew(p[1:])) == 0.0      # [η −εᵀ; ε ηI + S(ε)]
        assert maxerr(L[0, 1:], -p[1:]) == 0.0 and maxerr(L[1:, 0], p[1:]) == 0.0
    for p, q in zip(random_unit_quaternions(rng, 500), random_unit_quaternions(rng, 500), strict=True):
        pq = quat.quaternion_product_wxyz(p, q)
        Rp, Rq = quat.matrix_from_quaternion_wxyz(p), quat.matrix_from_quaternion_wxyz(q)
        assert maxerr(quat.matrix_from_quaternion_wxyz(pq), Rp @ Rq) <= 1e-13  # R(p ⊗ q) = R(p) R(q)
        pin_pq = (pin.Quaternion(*p) * pin.Quaternion(*q)).coeffs()
        assert maxerr(quat.quaternion_xyzw_from_wxyz(pq), pin_pq) <= 1e-14
        assert maxerr(quat.quaternion_product_wxyz(p, quat.quaternion_conjugate_wxyz(p)), one) <= 1e-15


def test_sandwich_rotates_like_the_matrix():
    rng = np.random.default_rng(27)
    for q, p in zip(random_unit_quaternions(rng, 2000), rng.uniform(-3.0, 3.0, (2000, 3)), strict=True):
        rotated = quat.rotate_vector_by_quaternion_wxyz(q, p)
        assert maxerr(rotated, quat.matrix_from_quaternion_wxyz(q) @ p) <= 1e-13
        assert maxerr(rotated, quat.rotate_vector_by_quaternion_wxyz(-q, p)) <= 1e-14
        assert abs(np.linalg.norm(rotated) - np.linalg.norm(p)) <= 1e-13
