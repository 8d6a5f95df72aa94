"""Euler parameters (unit quaternions), Craig chapter 2: formulas F9–F11 of ``docs/formulas.md``.

The seed writes Euler parameters as (η, ε1, ε2, ε3) = (w, x, y, z): that is the ``wxyz`` order of
every function here. ROS messages use (x, y, z, w): convert only at the boundary with
``quaternion_wxyz_from_xyzw`` / ``quaternion_xyzw_from_wxyz``. q and −q are the same rotation.
A quaternion that stands for a rotation must have norm 1 within ``UNIT_NORM_ATOL``; anything else is
a ValueError, and ``normalize_quaternion`` is the explicit way to repair one.
"""
import numpy as np

from arm_kinematics.rotations import check_finite_array, check_rotation_matrix, check_unit_vector

__all__ = [
    "check_unit_quaternion_wxyz", "normalize_quaternion", "quaternion_wxyz_from_xyzw",
    "quaternion_xyzw_from_wxyz", "matrix_from_quaternion_wxyz", "quaternion_wxyz_from_matrix",
    "quaternion_wxyz_from_axis_angle", "axis_angle_from_quaternion_wxyz", "quaternions_equal_rotation",
    "quaternion_conjugate_wxyz", "quaternion_product_wxyz", "left_product_matrix_wxyz",
    "rotate_vector_by_quaternion_wxyz",
]


def check_unit_quaternion_wxyz(q, name="q"):
    """F9. q = (η, ε1, ε2, ε3) as a float array, if η² + ε·ε = 1 within UNIT_NORM_ATOL; else ValueError.

    >>> check_unit_quaternion_wxyz([1.0, 0.0, 0.0, 0.0])
    array([1., 0., 0., 0.])
    """
    return check_unit_vector(q, name, size=4)


def normalize_quaternion(q):
    """F9. The explicit repair: q / ‖q‖, in whatever order q is given; ValueError for a zero or non-finite q.

    >>> normalize_quaternion([2.0, 0.0, 0.0, 0.0])
    array([1., 0., 0., 0.])
    """
    q = check_finite_array(q, (4,), "q")
    norm = np.linalg.norm(q)
    if norm == 0.0:
        raise ValueError("q: the zero quaternion has no direction to normalise to")
    return q / norm


def quaternion_wxyz_from_xyzw(q_xyzw):
    """F9. Reorder a ROS (x, y, z, w) quaternion into the seed's (η, ε) = (w, x, y, z).

    >>> quaternion_wxyz_from_xyzw([0.0, 0.0, 0.0, 1.0])
    array([1., 0., 0., 0.])
    """
    q = check_finite_array(q_xyzw, (4,), "q_xyzw")
    return np.array([q[3], q[0], q[1], q[2]])


def quaternion_xyzw_from_wxyz(q_wxyz):
    """F9. Reorder the seed's (η, ε) = (w, x, y, z) into ROS (x, y, z, w).

    >>> quaternion_xyzw_from_wxyz([1.0, 0.0, 0.0, 0.0])
    array([0., 0., 0., 1.])
    """
    q = check_finite_array(q_wxyz, (4,), "q_wxyz")
    return np.array([q[1], q[2], q[3], q[0]])


def matrix_from_quaternion_wxyz(q):
    """F9. R_ε(η) of the seed, for a unit (η, ε1, ε2, ε3).

    >>> q = [np.cos(np.pi / 4), 0.0, 0.0, np.sin(np.pi / 4)]   # 90° about Z
    >>> np.round(matrix_from_quaternion_wxyz(q) @ [1.0, 0.0, 0.0], 12)
    array([0., 1., 0.])
    """
    eta, e1, e2, e3 = check_unit_quaternion_wxyz(q)
    return np.array([
        [2.0 * (eta * eta + e1 * e1) - 1.0, 2.0 * (e1 * e2 - eta * e3), 2.0 * (e1 * e3 + eta * e2)],
        [2.0 * (e1 * e2 + eta * e3), 2.0 * (eta * eta + e2 * e2) - 1.0, 2.0 * (e2 * e3 - eta * e1)],
        [2.0 * (e1 * e3 - eta * e2), 2.0 * (e2 * e3 + eta * e1), 2.0 * (eta * eta + e3 * e3) - 1.0],
    ])


def quaternion_wxyz_from_matrix(R):
    """F9. Unit (η, ε) of a rotation matrix, with η ≥ 0 (at η = 0 either sign is the same rotation).

    Shepperd's method: of 4η², 4ε1², 4ε2², 4ε3² (1 + tr R, 1 + r11 − r22 − r33, …) take the
    largest, so its square root is at least 1/2 and the divisions by it never lose precision.

    >>> np.round(quaternion_wxyz_from_matrix(np.diag([1.0, -1.0, -1.0])), 12)   # 180° about X
    array([0., 1., 0., 0.])
    """
    R = check_rotation_matrix(R)
    r11, r22, r33 = R[0, 0], R[1, 1], R[2, 2]
    four_squares = [1.0 + r11 + r22 + r33, 1.0 + r11 - r22 - r33,
                    1.0 - r11 + r22 - r33, 1.0 - r11 - r22 + r33]
    largest = int(np.argmax(four_squares))
    root = np.sqrt(four_squares[largest])          # = 2 |component|
    if largest == 0:
        q = [root / 2.0, (R[2, 1] - R[1, 2]) / (2 * root), (R[0, 2] - R[2, 0]) / (2 * root),
             (R[1, 0] - R[0, 1]) / (2 * root)]
    elif largest == 1:
        q = [(R[2, 1] - R[1, 2]) / (2 * root), root / 2.0, (R[0, 1] + R[1, 0]) / (2 * root),
             (R[0, 2] + R[2, 0]) / (2 * root)]
    elif largest == 2:
        q = [(R[0, 2] - R[2, 0]) / (2 * root), (R[0, 1] + R[1, 0]) / (2 * root), root / 2.0,
             (R[1, 2] + R[2, 1]) / (2 * root)]
    else:
        q = [(R[1, 0] - R[0, 1]) / (2 * root), (R[0, 2] + R[2, 0]) / (2 * root),
             (R[1, 2] + R[2, 1]) / (2 * root), root / 2.0]
    q = np.array(q)
    q /= np.linalg.norm(q)   # removes the rounding of an already-checked rotation matrix
    return -q if q[0] < 0.0 else q


def quaternion_wxyz_from_axis_angle(axis, theta):
    """F9. η = cos(θ/2), ε = K sin(θ/2) for a unit axis K and angle θ (rad).

    >>> np.round(quaternion_wxyz_from_axis_angle([0.0, 0.0, 1.0], np.pi), 12)
    array([0., 0., 0., 1.])
    """
    K = check_unit_vector(axis, "axis")
    return np.concatenate([[np.cos(theta / 2.0)], K * np.sin(theta / 2.0)])


def axis_angle_from_quaternion_wxyz(q):
    """F9. (K, θ) of a unit quaternion, θ = 2 atan2(‖ε‖, |η|) ∈ [0, π]; K = [0, 0, 1] when θ = 0.

    >>> K, theta = axis_angle_from_quaternion_wxyz([0.0, 1.0, 0.0, 0.0])
    >>> K, float(theta)
    (array([1., 0., 0.]), 3.141592653589793)
    """
    q = check_unit_quaternion_wxyz(q)
    if q[0] < 0.0:   # −q is the same rotation, and gives θ ≤ π
        q = -q
    sin_half = np.linalg.norm(q[1:])
    if sin_half == 0.0:
        return np.array([0.0, 0.0, 1.0]), 0.0
    return q[1:] / sin_half, float(2.0 * np.arctan2(sin_half, q[0]))


def quaternions_equal_rotation(q1, q2, atol=1e-9):
    """F9. True when unit quaternions q1, q2 are one rotation: q1 ≈ q2 or q1 ≈ −q2 (within atol).

    Both in the same order (wxyz, or both xyzw).

    >>> q = quaternion_wxyz_from_axis_angle([0.0, 1.0, 0.0], 0.5)
    >>> quaternions_equal_rotation(q, -q)
    True
    """
    q1 = check_unit_quaternion_wxyz(q1, "q1")
    q2 = check_unit_quaternion_wxyz(q2, "q2")
    return bool(min(np.linalg.norm(q1 - q2), np.linalg.norm(q1 + q2)) <= atol)


def quaternion_conjugate_wxyz(q):
    """F11. Conjugate q* = (η, −ε); for a unit quaternion, the inverse rotation.

    >>> quaternion_conjugate_wxyz([1.0, 2.0, 3.0, 4.0])
    array([ 1., -2., -3., -4.])
    """
    q = check_finite_array(q, (4,), "q")
    return np.array([q[0], -q[1], -q[2], -q[3]])


def quaternion_product_wxyz(p, q):
    """F10. Grassmann product p ⊗ q = (η ξ − ε·δ, η δ + ξ ε + ε × δ) for p = (η, ε), q = (ξ, δ).

    Any quaternions (the product is algebra); for unit ones R(p ⊗ q) = R(p) R(q).

    >>> quaternion_product_wxyz([0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0])   # i j = k
    array([0., 0., 0., 1.])
    """
    p = check_finite_array(p, (4,), "p")
    q = check_finite_array(q, (4,), "q")
    eta, eps, xi, delta = p[0], p[1:], q[0], q[1:]
    return np.concatenate([[eta * xi - eps @ delta], eta * delta + xi * eps + np.cross(eps, delta)])


def left_product_matrix_wxyz(p):
    """F10. The 4×4 matrix L(p) of the seed with p ⊗ q = L(p) q: [η −εᵀ; ε η I + S(ε)].

    >>> left_product_matrix_wxyz([0.0, 1.0, 0.0, 0.0]) @ [0.0, 0.0, 1.0, 0.0]
    array([0., 0., 0., 1.])
    """
    eta, e1, e2, e3 = check_finite_array(p, (4,), "p")
    return np.array([
        [eta, -e1, -e2, -e3],
        [e1, eta, -e3, e2],
        [e2, e3, eta, -e1],
        [e3, -e2, e1, eta],
    ])


def rotate_vector_by_quaternion_wxyz(q, p):
    """F11. ^A P from ^B P by the sandwich (0, ^A P) = q ⊗ (0, ^B P) ⊗ q*, for a unit q = R(q).

    >>> q = quaternion_wxyz_from_axis_angle([0.0, 0.0, 1.0], np.pi / 2)
    >>> np.round(rotate_vector_by_quaternion_wxyz(q, [1.0, 0.0, 0.0]), 12)
    array([0., 1., 0.])
    """
    q = check_unit_quaternion_wxyz(q)
    p = check_finite_array(p, (3,), "p")
    pure = np.concatenate([[0.0], p])
    return quaternion_product_wxyz(quaternion_product_wxyz(q, pure), quaternion_conjugate_wxyz(q))[1:]
