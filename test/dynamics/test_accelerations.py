"""Accelerations (F26–F28) against finite differences of the velocity formulas (F17, F19).

Seeded random motions: {B} turns with Z-Y-X Euler angles that are cubic polynomials in time (its
angular velocity in closed form, Ω = α̇ Ẑ + β̇ Rz(α) Ŷ + γ̇ Rz(α) Ry(β) X̂, itself checked against
Ṙ Rᵀ, F18), its origin and the point Q move on cubics. The velocity of Q by F17, differenced in
time by central differences (step 1e-5: error ~1e-10, far inside the 1e-7 tolerance), must equal F26.
"""
import numpy as np
import pytest

from arm_dynamics.accelerations import (
    angular_acceleration,
    point_acceleration,
    point_acceleration_fixed_in_frame,
)
from arm_kinematics.rotations import rotation_x, rotation_y, rotation_z

H = 1e-5


class Cubic:
    """x(t) = c0 + c1 t + c2 t² + c3 t³ (component-wise), with exact derivatives."""

    def __init__(self, rng, size):
        self.c = rng.uniform(-1.0, 1.0, (4, size))

    def __call__(self, t):
        return self.c[0] + self.c[1] * t + self.c[2] * t ** 2 + self.c[3] * t ** 3

    def rate(self, t):
        return self.c[1] + 2 * self.c[2] * t + 3 * self.c[3] * t ** 2

    def second(self, t):
        return 2 * self.c[2] + 6 * self.c[3] * t


class Rotation:
    """R(t) = Rz(α) Ry(β) Rx(γ) with cubic angles, and its angular velocity in the fixed frame."""

    def __init__(self, rng):
        self.angles = Cubic(rng, 3)

    def __call__(self, t):
        a, b, g = self.angles(t)
        return rotation_z(a) @ rotation_y(b) @ rotation_x(g)

    def omega(self, t):
        (a, b, _), (da, db, dg) = self.angles(t), self.angles.rate(t)
        Rz = rotation_z(a)
        return da * np.array([0.0, 0.0, 1.0]) + db * Rz[:, 1] + dg * (Rz @ rotation_y(b))[:, 0]


def derivative(f, t):
    return (f(t + H) - f(t - H)) / (2 * H)


def assert_close(a, b):
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-7 * max(1.0, np.abs(b).max()))


@pytest.fixture(params=range(20))
def motion(request):
    rng = np.random.default_rng(request.param)
    return Rotation(rng), Cubic(rng, 3), Cubic(rng, 3), float(rng.uniform(-1, 1)), Rotation(rng)


def test_angular_velocity_of_the_motion_is_rdot_rt(motion):
    R, _, _, t, _ = motion
    S = derivative(R, t) @ R(t).T                            # F18: Ṙ Rᵀ = S(Ω)
    assert_close(np.array([S[2, 1], S[0, 2], S[1, 0]]), R.omega(t))
    assert_close(S, -S.T)


def test_point_acceleration_with_coriolis_term(motion):
    R, borg, Q, t, _ = motion

    def velocity(s):                                         # F17
        return borg.rate(s) + R(s) @ Q.rate(s) + np.cross(R.omega(s), R(s) @ Q(s))

    assert_close(derivative(lambda s: borg(s) + R(s) @ Q(s), t), velocity(t))   # F17 itself
    expected = derivative(velocity, t)
    got = point_acceleration(borg.second(t), R(t), Q(t), Q.rate(t), Q.second(t), R.omega(t),
                             derivative(R.omega, t))
    assert_close(got, expected)
    # the 2 Ω × R V Coriolis term is not negligible in this sample: dropping it breaks agreement
    coriolis = 2 * np.cross(R.omega(t), R(t) @ Q.rate(t))
    assert np.abs(coriolis).max() > 1e-3


def test_point_fixed_in_the_moving_frame(motion):
    R, borg, Q, t, _ = motion
    B_Q = Q(0.0)                                             # constant in {B}

    def velocity(s):
        return borg.rate(s) + np.cross(R.omega(s), R(s) @ B_Q)

    got = point_acceleration_fixed_in_frame(borg.second(t), R(t), B_Q, R.omega(t), derivative(R.omega, t))
    assert_close(got, derivative(velocity, t))
    np.testing.assert_allclose(got, point_acceleration(borg.second(t), R(t), B_Q, np.zeros(3), np.zeros(3),
                                                       R.omega(t), derivative(R.omega, t)),
                               rtol=0, atol=1e-14)


def test_angular_acceleration_addition(motion):
    R_AB, _, _, t, R_BC = motion

    def omega_AC(s):                                         # F19: ^AΩ_C = ^AΩ_B + ^A_BR ^BΩ_C
        return R_AB.omega(s) + R_AB(s) @ R_BC.omega(s)

    # F19 agrees with Ṙ Rᵀ of the composed rotation ^A_CR = ^A_BR ^B_CR
    S = derivative(lambda s: R_AB(s) @ R_BC(s), t) @ (R_AB(t) @ R_BC(t)).T
    assert_close(np.array([S[2, 1], S[0, 2], S[1, 0]]), omega_AC(t))
    got = angular_acceleration(derivative(R_AB.omega, t), R_AB(t), R_BC.omega(t), derivative(R_BC.omega, t),
                               R_AB.omega(t))
    assert_close(got, derivative(omega_AC, t))


@pytest.mark.parametrize("call, message", [
    (lambda: point_acceleration(np.zeros(2), np.eye(3), *[np.zeros(3)] * 5), "A_Vdot_BORG: expected shape"),
    (lambda: point_acceleration_fixed_in_frame(np.zeros(3), 2 * np.eye(3), *[np.zeros(3)] * 3),
     "A_B_R: not orthonormal"),
    (lambda: angular_acceleration(np.zeros(3), np.eye(3), [0, np.inf, 0], np.zeros(3), np.zeros(3)),
     "B_Omega_C: contains NaN or infinity"),
])
def test_bad_input(call, message):
    with pytest.raises(ValueError, match=message):
        call()
