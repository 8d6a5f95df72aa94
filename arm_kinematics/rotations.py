"""Rotations, as in chapter 2 of Craig, *Introduction to Robotics*.

One function per formula of ``docs/formulas.md`` (F2–F8, F18, F19; the Euler parameters F9–F11 are
in ``arm_kinematics.quaternions``), named target_from_source. A rotation matrix ``A_B_R`` is a 3×3
numpy array whose columns are the axes of {B} written in {A}; it maps coordinates of {B} into {A}:
``A_P = A_B_R @ B_P``. Angles are radians.

Euler angles and fixed angles (F5, F6). ``axes`` is one of the 12 sequences: 6 Tait–Bryan
(xyz xzy yxz yzx zxy zyx) and 6 proper Euler (xyx xzx yxy yzy zxz zyz), always given in the order
the rotations are performed. ``extrinsic`` has no default because it is a choice:
- ``extrinsic=False`` (Euler angles, moving axes): each rotation is about an axis of the frame as
  already rotated, so its matrix is post-multiplied: "zyx", (α, β, γ) -> Rz(α) Ry(β) Rx(γ).
- ``extrinsic=True`` (fixed angles): each rotation is about an axis of the fixed frame, so its
  matrix is pre-multiplied: "xyz", (γ, β, α) -> Rz(α) Ry(β) Rx(γ), the same matrix.
Inverse solutions: the principal branch has the middle angle in [−π/2, π/2] (Tait–Bryan) or
[0, π] (proper Euler); the other branch is F7. All returned angles are wrapped to (−π, π].
"""
import numpy as np

ROTATION_MATRIX_ATOL = 1e-9  # accepted max |RᵀR − I| and |det R − 1|; chained float products are ~1e-15 off
UNIT_NORM_ATOL = 1e-9        # accepted |‖v‖ − 1| of an axis or quaternion; normalise explicitly otherwise
# |cos β| (Tait–Bryan) or |sin β| (proper) below which an Euler set is treated as gimbal-locked. Forcing
# the first angle to 0 there moves the rebuilt matrix by up to ~2·GIMBAL_LOCK_ATOL, so the default stays
# near rounding level; above it the angles are still defined (if ill-conditioned) and rebuild R exactly.
GIMBAL_LOCK_ATOL = 1e-13

_AXIS_INDEX = {"x": 0, "y": 1, "z": 2}
_CYCLIC = {(0, 1, 2), (1, 2, 0), (2, 0, 1)}


def rotation_x(theta):
    """F2. Basic rotation about X (roll): R_X(θ).

    >>> np.round(rotation_x(np.pi / 2) @ [0.0, 1.0, 0.0], 12)
    array([0., 0., 1.])
    """
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rotation_y(theta):
    """F2. Basic rotation about Y (pitch): R_Y(θ).

    >>> np.round(rotation_y(np.pi / 2) @ [0.0, 0.0, 1.0], 12)
    array([1., 0., 0.])
    """
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rotation_z(theta):
    """F2. Basic rotation about Z (yaw): R_Z(θ).

    >>> np.round(rotation_z(np.pi / 2) @ [1.0, 0.0, 0.0], 12)
    array([0., 1., 0.])
    """
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


_BASIC = (rotation_x, rotation_y, rotation_z)


def skew(omega):
    """F18. Skew-symmetric matrix S(Ω) with S(Ω) p = Ω × p (and Ṙ = S R).

    >>> skew([1.0, 2.0, 3.0]) @ [4.0, 5.0, 6.0]
    array([-3.,  6., -3.])
    """
    x, y, z = omega
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def vee(S, atol=ROTATION_MATRIX_ATOL):
    """F18. Inverse of ``skew``: the vector Ω of a skew-symmetric S; ValueError if S + Sᵀ ≠ 0.

    >>> vee(skew([1.0, 2.0, 3.0]))
    array([1., 2., 3.])
    """
    S = check_finite_array(S, (3, 3), "S")
    asymmetry = np.max(np.abs(S + S.T))
    if asymmetry > atol:
        raise ValueError("S: not skew-symmetric (max |S + Sᵀ| = %.3g > %.3g)" % (asymmetry, atol))
    return np.array([S[2, 1] - S[1, 2], S[0, 2] - S[2, 0], S[1, 0] - S[0, 1]]) / 2.0


def check_finite_array(value, shape, name):
    """Input check (no formula): a float array of exactly `shape`, all finite, else ValueError.

    >>> check_finite_array([1, 2, 3], (3,), "v")
    array([1., 2., 3.])
    """
    a = np.asarray(value, dtype=float)
    if a.shape != shape:
        raise ValueError("%s: expected shape %s, got %s" % (name, shape, a.shape))
    if not np.all(np.isfinite(a)):
        raise ValueError("%s: contains NaN or infinity" % name)
    return a


def check_unit_vector(v, name="axis", size=3):
    """Input check (no formula): ``size`` floats with norm 1 within UNIT_NORM_ATOL, else ValueError.

    >>> check_unit_vector([0.0, 0.0, 1.0])
    array([0., 0., 1.])
    """
    v = check_finite_array(v, (size,), name)
    norm = np.linalg.norm(v)
    if abs(norm - 1.0) > UNIT_NORM_ATOL:
        raise ValueError("%s: norm is %.12g, not 1 (normalise it explicitly first)" % (name, norm))
    return v


def check_rotation_matrix(R, name="R"):
    """Input check (no formula): a 3×3 array, orthonormal with det +1 within ROTATION_MATRIX_ATOL.

    Anything else is a ValueError naming ``name`` and the defect.

    >>> check_rotation_matrix(np.eye(3)).shape
    (3, 3)
    """
    R = check_finite_array(R, (3, 3), name)
    err = np.max(np.abs(R.T @ R - np.eye(3)))
    if err > ROTATION_MATRIX_ATOL:
        raise ValueError("%s: not orthonormal (max |RᵀR − I| = %.3g)" % (name, err))
    if abs(np.linalg.det(R) - 1.0) > ROTATION_MATRIX_ATOL:
        raise ValueError("%s: determinant is %.12g, not +1 (a reflection?)" % (name, np.linalg.det(R)))
    return R


def wrap_angle(angle):
    """Helper for F3–F7: an angle (rad) wrapped into (−π, π].

    >>> float(wrap_angle(3 * np.pi / 2)), float(wrap_angle(-np.pi))
    (-1.5707963267948966, 3.141592653589793)
    """
    return np.pi - np.mod(np.pi - np.asarray(angle, dtype=float), 2.0 * np.pi)


# --- Euler and fixed angles (F3–F7) -------------------------------------------------------------

def _parse_axes(axes):
    if not isinstance(axes, str) or len(axes) != 3 or any(a not in _AXIS_INDEX for a in axes):
        raise ValueError("axes: expected 3 letters from 'xyz' such as 'zyx' or 'zyz', got %r" % (axes,))
    i, j, k = (_AXIS_INDEX[a] for a in axes)
    if i == j or j == k:
        raise ValueError("axes: consecutive axes must differ, got %r" % axes)
    return i, j, k


def _check_extrinsic(extrinsic):
    if not isinstance(extrinsic, (bool, np.bool_)):
        raise ValueError("extrinsic: must be True (fixed axes) or False (moving axes), got %r" % (extrinsic,))
    return bool(extrinsic)


def matrix_from_euler(angles, axes, extrinsic):
    """F5, F6. Rotation matrix of three successive rotations about ``axes`` by ``angles`` (rad).

    Moving axes (``extrinsic=False``) post-multiply, fixed axes (``extrinsic=True``) pre-multiply,
    so fixed angles (a, b, c) about X, Y, Z equal Euler angles (c, b, a) about Z, Y, X.

    >>> R1 = matrix_from_euler([0.1, 0.2, 0.3], "xyz", extrinsic=True)
    >>> R2 = matrix_from_euler([0.3, 0.2, 0.1], "zyx", extrinsic=False)
    >>> bool(np.allclose(R1, R2, atol=1e-15))
    True
    """
    axis_indices = _parse_axes(axes)
    extrinsic = _check_extrinsic(extrinsic)
    angles = check_finite_array(angles, (3,), "angles")
    R = np.eye(3)
    for index, angle in zip(axis_indices, angles, strict=True):
        basic = _BASIC[index](angle)
        R = basic @ R if extrinsic else R @ basic
    return R


def euler_other_branch(angles, axes):
    """F7. The second solution: (α ± π, π − β, γ ± π) for Tait–Bryan sets, (α ± π, −β, γ ± π) for proper.

    Both give the same matrix (Rz(±π+α) Ry(±π−β) Rx(±π+γ) = Rz(α) Ry(β) Rx(γ)); the result is
    wrapped into (−π, π]. The rule is the same for moving and fixed axes.

    >>> np.round(euler_other_branch([0.1, 0.2, 0.3], "zyx"), 12)
    array([-3.04159265,  2.94159265, -2.84159265])
    """
    i, _, k = _parse_axes(axes)
    a, b, c = check_finite_array(angles, (3,), "angles")
    middle = np.pi - b if i != k else -b
    return wrap_angle([a + np.pi, middle, c + np.pi])


def _intrinsic_euler_from_matrix(R, i, j, k, gimbal_atol):
    """Principal moving-axes angles of R = R_i(a) R_j(b) R_k(c), and whether the set is degenerate."""
    e = np.eye(3)
    if i != k:   # Tait–Bryan: e_iᵀ R e_k = ±sin b, the rest of column k has norm |cos b|
        sign = 1.0 if (i, j, k) in _CYCLIC else -1.0
        cos_b = np.hypot(R[j, k], R[k, k])
        b = np.arctan2(sign * R[i, k], cos_b)
        direction, degenerate = e[k], cos_b < gimbal_atol
    else:        # proper Euler: e_iᵀ R e_i = cos b, the rest of column i has norm sin b ≥ 0
        m = 3 - i - j
        sin_b = np.hypot(R[j, i], R[m, i])
        b = np.arctan2(sin_b, R[i, i])
        direction, degenerate = np.cross(e[j], e[i]), sin_b < gimbal_atol
    # Column k of R is R_i(a) applied to R_j(b) e_k, whose part normal to e_i points along
    # `direction`: a is the angle about e_i from `direction` to that column. At gimbal lock only a
    # combination of a and c is defined; the convention is a = 0 and c carries the whole rotation.
    v = R[:, k]
    a = 0.0 if degenerate else np.arctan2(e[i] @ np.cross(direction, v), direction @ v)
    # c from what is left, M = R_j(b)ᵀ R_i(a)ᵀ R = R_k(c): this absorbs any error of a near lock,
    # so the angles always rebuild R to rounding error.
    M = _BASIC[j](b).T @ _BASIC[i](a).T @ R
    p, q = (k + 1) % 3, (k + 2) % 3
    c = np.arctan2(M[q, p], M[p, p])
    return np.array([a, b, c]), bool(degenerate)


def euler_from_matrix(R, axes, extrinsic, branch="principal", return_degenerate=False,
                      gimbal_atol=GIMBAL_LOCK_ATOL):
    """F3–F7. Angles (rad, in the order of ``axes``) with matrix_from_euler(angles, axes, extrinsic) == R.

    ``branch="principal"`` gives the middle angle in [−π/2, π/2] (Tait–Bryan) or [0, π] (proper
    Euler); ``branch="other"`` gives the F7 second solution. Degenerate (gimbal lock) when
    |cos β| (Tait–Bryan) or |sin β| (proper) < ``gimbal_atol``: then only the sum or difference of
    the first and last angle is defined; the convention is first angle = 0 (moving axes) or last
    angle = 0 (fixed axes), and the other one carries the whole rotation. With
    ``return_degenerate=True`` the result is ``(angles, degenerate)``. A larger ``gimbal_atol``
    (say 1e-6) reports lock sooner, at the price of a rebuilt matrix up to ~2·gimbal_atol off.

    >>> R = matrix_from_euler([0.1, 0.2, 0.3], "zyz", extrinsic=False)
    >>> np.round(euler_from_matrix(R, "zyz", extrinsic=False), 12)
    array([0.1, 0.2, 0.3])
    >>> euler_from_matrix(rotation_y(np.pi / 2), "zyx", extrinsic=False, return_degenerate=True)[1]
    True
    """
    i, j, k = _parse_axes(axes)
    extrinsic = _check_extrinsic(extrinsic)
    if branch not in ("principal", "other"):
        raise ValueError("branch: expected 'principal' or 'other', got %r" % (branch,))
    R = check_rotation_matrix(R)
    if extrinsic:  # fixed (a, b, c) about i, j, k is moving (c, b, a) about k, j, i (F6)
        angles, degenerate = _intrinsic_euler_from_matrix(R, k, j, i, gimbal_atol)
        angles = angles[::-1]
    else:
        angles, degenerate = _intrinsic_euler_from_matrix(R, i, j, k, gimbal_atol)
    angles = euler_other_branch(angles, axes) if branch == "other" else wrap_angle(angles)
    return (angles, degenerate) if return_degenerate else angles


def matrix_from_euler_zyx(alpha, beta, gamma):
    """F3. Z-Y-X Euler angles: R = Rz(α) Ry(β) Rx(γ), written out as in the seed.

    >>> np.round(matrix_from_euler_zyx(np.pi / 2, 0.0, 0.0) @ [1.0, 0.0, 0.0], 12)
    array([0., 1., 0.])
    """
    ca, sa, cb, sb = np.cos(alpha), np.sin(alpha), np.cos(beta), np.sin(beta)
    cg, sg = np.cos(gamma), np.sin(gamma)
    return np.array([
        [ca * cb, ca * sb * sg - sa * cg, ca * sb * cg + sa * sg],
        [sa * cb, sa * sb * sg + ca * cg, sa * sb * cg - ca * sg],
        [-sb, cb * sg, cb * cg],
    ])


def euler_zyx_from_matrix(R, branch="principal", return_degenerate=False):
    """F3, F7. (α, β, γ) with Rz(α) Ry(β) Rx(γ) = R.

    The caller gets the principal branch β ∈ [−π/2, π/2] unless ``branch="other"`` (F7:
    (α ± π, π − β, γ ± π)). At gimbal lock (|cos β| < GIMBAL_LOCK_ATOL) α = 0 and γ carries the
    rotation (γ = atan2(r12, r22) at β = π/2, as in Craig); ``return_degenerate=True`` returns
    ``(angles, degenerate)``.

    >>> np.round(euler_zyx_from_matrix(matrix_from_euler_zyx(0.1, 0.2, 0.3)), 12)
    array([0.1, 0.2, 0.3])
    """
    return euler_from_matrix(R, "zyx", extrinsic=False, branch=branch, return_degenerate=return_degenerate)


def matrix_from_euler_zyz(alpha, beta, gamma):
    """F4. Z-Y-Z Euler angles: R = Rz(α) Ry(β) Rz(γ), written out as in the seed.

    >>> np.round(matrix_from_euler_zyz(0.0, np.pi / 2, 0.0) @ [0.0, 0.0, 1.0], 12)
    array([1., 0., 0.])
    """
    ca, sa, cb, sb = np.cos(alpha), np.sin(alpha), np.cos(beta), np.sin(beta)
    cg, sg = np.cos(gamma), np.sin(gamma)
    return np.array([
        [ca * cb * cg - sa * sg, -ca * cb * sg - sa * cg, ca * sb],
        [sa * cb * cg + ca * sg, -sa * cb * sg + ca * cg, sa * sb],
        [-sb * cg, sb * sg, cb],
    ])


def euler_zyz_from_matrix(R, branch="principal", return_degenerate=False):
    """F4. (α, β, γ) with Rz(α) Ry(β) Rz(γ) = R; principal branch β ∈ [0, π], other (α ± π, −β, γ ± π).

    Degenerate at β = 0 or π (|sin β| < GIMBAL_LOCK_ATOL): α = 0 and γ carries the rotation
    (β = 0: γ = atan2(−r12, r11); β = π: γ = atan2(r12, −r11), as in Craig).

    >>> np.round(euler_zyz_from_matrix(matrix_from_euler_zyz(0.1, 0.2, 0.3)), 12)
    array([0.1, 0.2, 0.3])
    """
    return euler_from_matrix(R, "zyz", extrinsic=False, branch=branch, return_degenerate=return_degenerate)


def matrix_from_fixed_xyz(gamma, beta, alpha):
    """F5. X-Y-Z fixed angles: γ about X, then β about fixed Y, then α about fixed Z = Rz(α) Ry(β) Rx(γ).

    >>> bool(np.allclose(matrix_from_fixed_xyz(0.3, 0.2, 0.1), matrix_from_euler_zyx(0.1, 0.2, 0.3)))
    True
    """
    return matrix_from_euler([gamma, beta, alpha], "xyz", extrinsic=True)


def fixed_xyz_from_matrix(R, branch="principal", return_degenerate=False):
    """F5. (γ, β, α) of X-Y-Z fixed angles; the same angles as euler_zyx_from_matrix, reversed.

    >>> np.round(fixed_xyz_from_matrix(matrix_from_fixed_xyz(0.3, 0.2, 0.1)), 12)
    array([0.3, 0.2, 0.1])
    """
    return euler_from_matrix(R, "xyz", extrinsic=True, branch=branch, return_degenerate=return_degenerate)


# --- Equivalent angle-axis (F8) ------------------------------------------------------------------

def matrix_from_axis_angle(axis, theta):
    """F8. R_K(θ) for a unit axis K (ValueError otherwise) and angle θ (rad), with vθ = 1 − cos θ.

    >>> np.round(matrix_from_axis_angle([0.0, 0.0, 1.0], np.pi / 2) @ [1.0, 0.0, 0.0], 12)
    array([0., 1., 0.])
    """
    kx, ky, kz = check_unit_vector(axis, "axis")
    c, s = np.cos(theta), np.sin(theta)
    v = 1.0 - c
    return np.array([
        [kx * kx * v + c, kx * ky * v - kz * s, kx * kz * v + ky * s],
        [kx * ky * v + kz * s, ky * ky * v + c, ky * kz * v - kx * s],
        [kx * kz * v - ky * s, ky * kz * v + kx * s, kz * kz * v + c],
    ])


def axis_angle_from_matrix(R):
    """F8. (K, θ) with R_K(θ) = R, θ ∈ [0, π]; K = [0, 0, 1] at θ = 0, and at θ = π K and −K both fit.

    θ = atan2(sin θ, cos θ) keeps full precision near 0 and π. K comes from the antisymmetric part
    (R − Rᵀ)/2 = sin θ S(K) when cos θ ≥ 0, and from the symmetric part (R + Rᵀ)/2 − cos θ I
    = vθ K Kᵀ when cos θ < 0, where sin θ is small but vθ is not.

    >>> K, theta = axis_angle_from_matrix(rotation_y(0.5))
    >>> np.round(K, 12), round(float(theta), 12)
    (array([0., 1., 0.]), 0.5)
    """
    R = check_rotation_matrix(R)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]) / 2.0  # sin θ K
    cos_theta = (np.trace(R) - 1.0) / 2.0
    if cos_theta >= 0.0:
        sin_theta = np.linalg.norm(w)
        if sin_theta == 0.0:
            return np.array([0.0, 0.0, 1.0]), 0.0
        return w / sin_theta, float(np.arctan2(sin_theta, cos_theta))
    B = (R + R.T) / 2.0 - cos_theta * np.eye(3)        # vθ K Kᵀ
    column = B[:, np.argmax(np.diag(B))]               # largest K_m², so best conditioned
    K = column / np.linalg.norm(column)
    if K @ w < 0.0:                                     # sign of K from sin θ K, θ ∈ [0, π]
        K = -K
    return K, float(np.arctan2(K @ w, cos_theta))


def rotation_distance(R1, R2):
    """F8. Distance of two orientations: the angle θ ∈ [0, π] (rad) of the rotation R1ᵀ R2.

    >>> round(float(rotation_distance(rotation_z(0.1), rotation_z(0.4))), 12)
    0.3
    """
    R1 = check_rotation_matrix(R1, "R1")
    R2 = check_rotation_matrix(R2, "R2")
    return axis_angle_from_matrix(R1.T @ R2)[1]


def rotation_matrices_close(R1, R2, atol=1e-9):
    """F8. True when the two orientations differ by a rotation of at most ``atol`` rad.

    >>> rotation_matrices_close(rotation_x(1e-12), np.eye(3))
    True
    """
    return bool(rotation_distance(R1, R2) <= atol)


# --- Angular velocity (F18, F19) -----------------------------------------------------------------

def angular_velocity_from_rotation_derivative(A_B_R, A_B_R_dot):
    """F18. ^A Ω_B from Ṙ = S R: Ω = vee(Ṙ Rᵀ) (rad/s), taking the skew part of Ṙ Rᵀ.

    The symmetric part of Ṙ Rᵀ is zero for an exact derivative; for a numerical one it is the
    differencing error, and is dropped.

    >>> R_dot = skew([0.0, 0.0, 2.0]) @ rotation_z(0.3)
    >>> np.round(angular_velocity_from_rotation_derivative(rotation_z(0.3), R_dot), 12)
    array([0., 0., 2.])
    """
    R = check_rotation_matrix(A_B_R, "A_B_R")
    S = check_finite_array(A_B_R_dot, (3, 3), "A_B_R_dot") @ R.T
    return vee((S - S.T) / 2.0)


def add_angular_velocities(A_Omega_B, A_B_R, B_Omega_C):
    """F19. Addition of angular velocities: ^A Ω_C = ^A Ω_B + ^A_B R ^B Ω_C (rad/s).

    >>> add_angular_velocities([0.0, 0.0, 1.0], rotation_z(np.pi / 2), [1.0, 0.0, 0.0]).round(12)
    array([0., 1., 1.])
    """
    A_B_R = check_rotation_matrix(A_B_R, "A_B_R")
    A_Omega_B = check_finite_array(A_Omega_B, (3,), "A_Omega_B")
    return A_Omega_B + A_B_R @ check_finite_array(B_Omega_C, (3,), "B_Omega_C")
