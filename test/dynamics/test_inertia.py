"""Inertia tensors (F29), the parallel-axis theorem (F30) and rotation of a tensor, against the
integral definition evaluated by Gauss quadrature (exact for these polynomial/trigonometric
integrands, so agreement is to rounding) and Craig 3rd ed. Examples 6.1/6.2 (box about a corner)."""
import numpy as np
import pytest

from arm_dynamics.inertia import (
    inertia_tensor_box,
    inertia_tensor_cylinder,
    inertia_tensor_from_point_masses,
    inertia_tensor_rod,
    inertia_tensor_sphere,
    parallel_axis_moment,
    parallel_axis_product,
    parallel_axis_tensor,
    rotate_inertia_tensor,
)


def gauss(lower, upper, count):
    x, w = np.polynomial.legendre.leggauss(count)
    return lower + (x + 1) * (upper - lower) / 2, w * (upper - lower) / 2


def box_quadrature(x_range, y_range, z_range, mass, count=4):
    """Points and masses dm = ρ dV of a uniform box (a tensor-product Gauss rule)."""
    (x, wx), (y, wy), (z, wz) = (gauss(*r, count) for r in (x_range, y_range, z_range))
    X, Y, Z = np.meshgrid(x, y, z, indexing="ij")
    W = np.einsum("i,j,k->ijk", wx, wy, wz)
    return np.column_stack((X.ravel(), Y.ravel(), Z.ravel())), mass * W.ravel() / W.sum()


def cylinder_quadrature(radius, height, mass):
    """Polar coordinates: Gauss in r (with the Jacobian r) and z, uniform angles (exact for trig)."""
    r, wr = gauss(0.0, radius, 6)
    z, wz = gauss(-height / 2, height / 2, 4)
    phi = np.linspace(0.0, 2 * np.pi, 16, endpoint=False)
    Rr, P, Z = np.meshgrid(r, phi, z, indexing="ij")
    W = np.einsum("i,j,k->ijk", wr * r, np.full(phi.size, 2 * np.pi / phi.size), wz)
    points = np.column_stack(((Rr * np.cos(P)).ravel(), (Rr * np.sin(P)).ravel(), Z.ravel()))
    return points, mass * W.ravel() / W.sum()


def sphere_quadrature(radius, mass):
    """Spherical coordinates: Gauss in r (Jacobian r²) and u = cos θ, uniform azimuth."""
    r, wr = gauss(0.0, radius, 6)
    u, wu = gauss(-1.0, 1.0, 6)
    phi = np.linspace(0.0, 2 * np.pi, 16, endpoint=False)
    Rr, U, P = np.meshgrid(r, u, phi, indexing="ij")
    S = np.sqrt(1 - U ** 2)
    W = np.einsum("i,j,k->ijk", wr * r * r, wu, np.full(phi.size, 2 * np.pi / phi.size))
    points = np.column_stack(((Rr * S * np.cos(P)).ravel(), (Rr * S * np.sin(P)).ravel(), (Rr * U).ravel()))
    return points, mass * W.ravel() / W.sum()


def close(a, b):
    np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-14 * max(1.0, np.abs(b).max()))


# ---- F29 ----------------------------------------------------------------------------------------


def test_tensor_of_point_masses_by_hand():
    # two unit masses at (1, 2, 0) and (0, 1, 3): I_xx = 4 + 1 + 9, I_xy = 1·2, I_yz = 1·3
    I = inertia_tensor_from_point_masses([[1.0, 2.0, 0.0], [0.0, 1.0, 3.0]], [1.0, 1.0])
    expected = np.array([[14.0, -2.0, 0.0], [-2.0, 10.0, -3.0], [0.0, -3.0, 6.0]])
    np.testing.assert_array_equal(I, expected)


def test_box_closed_form_matches_the_integral():
    a, b, c, m = 0.3, 0.7, 1.1, 4.2
    points, dm = box_quadrature((-a / 2, a / 2), (-b / 2, b / 2), (-c / 2, c / 2), m)
    close(inertia_tensor_box(m, a, b, c), inertia_tensor_from_point_masses(points, dm))


def test_cylinder_closed_form_matches_the_integral():
    close(inertia_tensor_cylinder(2.5, 0.2, 0.9),
          inertia_tensor_from_point_masses(*cylinder_quadrature(0.2, 0.9, 2.5)))


def test_sphere_closed_form_matches_the_integral():
    close(inertia_tensor_sphere(3.0, 0.4), inertia_tensor_from_point_masses(*sphere_quadrature(0.4, 3.0)))


@pytest.mark.parametrize("axis", ["x", "y", "z"])
def test_rod_closed_form_matches_the_line_integral(axis):
    s, w = gauss(-0.6, 0.6, 3)
    points = np.zeros((s.size, 3))
    points[:, "xyz".index(axis)] = s
    close(inertia_tensor_rod(1.7, 1.2, axis), inertia_tensor_from_point_masses(points, 1.7 * w / w.sum()))


def test_closed_forms_are_physical_tensors():
    for I in (inertia_tensor_box(1.0, 0.1, 2.0, 0.3), inertia_tensor_cylinder(1.0, 0.1, 3.0),
              inertia_tensor_sphere(1.0, 0.5), inertia_tensor_rod(1.0, 2.0, "y")):
        p = np.linalg.eigvalsh(I)
        assert p[0] >= 0.0 and p[0] + p[1] >= p[2] - 1e-15      # PSD, triangle inequality


# ---- F30 and rotation -----------------------------------------------------------------------------


def test_craig_example_6_1_box_about_a_corner():
    # Craig 3rd ed. Example 6.1: uniform box of width w (x), length l (y), height h (z), frame at a corner:
    # I_xx = m(l² + h²)/3, …, I_xy = m w l / 4, …, entered negated in the tensor.
    w, l, h, m = 0.4, 0.9, 0.25, 6.0
    book = np.array([[m * (l * l + h * h) / 3, -m * w * l / 4, -m * h * w / 4],
                     [-m * w * l / 4, m * (w * w + h * h) / 3, -m * h * l / 4],
                     [-m * h * w / 4, -m * h * l / 4, m * (l * l + w * w) / 3]])
    close(inertia_tensor_from_point_masses(*box_quadrature((0, w), (0, l), (0, h), m)), book)
    # Example 6.2: the same tensor from the centroidal one by the parallel-axis theorem
    close(parallel_axis_tensor(inertia_tensor_box(m, w, l, h), m, [w / 2, l / 2, h / 2]), book)


def test_rotated_and_shifted_body_matches_the_integral():
    rng = np.random.default_rng(30)
    for _ in range(10):
        dims, m = rng.uniform(0.1, 1.0, 3), rng.uniform(0.5, 5.0)
        points, dm = box_quadrature(*[(-d / 2, d / 2) for d in dims], m)
        Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        R = Q * np.sign(np.linalg.det(Q))                         # a rotation
        p = rng.uniform(-1, 1, 3)
        moved = points @ R.T + p                                  # ^A P = ^A_C R ^C P + ^A P_C
        expected = inertia_tensor_from_point_masses(moved, dm)
        centroidal = rotate_inertia_tensor(R, inertia_tensor_box(m, *dims))
        close(parallel_axis_tensor(centroidal, m, p), expected)


def test_scalar_forms_match_the_matrix_form_and_the_integrals():
    rng = np.random.default_rng(31)
    m, p = 2.0, rng.uniform(-1, 1, 3)
    points, dm = box_quadrature((-0.2, 0.2), (-0.3, 0.3), (-0.1, 0.1), m)
    R, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    R *= np.sign(np.linalg.det(R))
    C_I = inertia_tensor_from_point_masses(points @ R.T, dm)      # a centroidal tensor with products
    A = parallel_axis_tensor(C_I, m, p)
    x, y, z = (points @ R.T + p).T
    assert parallel_axis_moment(C_I[0, 0], m, p[1], p[2]) == pytest.approx(A[0, 0], rel=1e-13)
    assert parallel_axis_moment(C_I[2, 2], m, p[0], p[1]) == pytest.approx(dm @ (x * x + y * y), rel=1e-12)
    # product of inertia I_xy = ∫ x y dm is minus the tensor entry
    assert parallel_axis_product(-C_I[0, 1], m, p[0], p[1]) == pytest.approx(-A[0, 1], rel=1e-12)
    assert parallel_axis_product(-C_I[1, 2], m, p[1], p[2]) == pytest.approx(dm @ (y * z), rel=1e-12)


@pytest.mark.parametrize("call, message", [
    (lambda: inertia_tensor_box(-1.0, 1.0, 1.0, 1.0), "mass must be a positive"),
    (lambda: inertia_tensor_cylinder(1.0, 0.0, 1.0), "radius must be a positive"),
    (lambda: inertia_tensor_rod(1.0, 1.0, "w"), "axis must be"),
    (lambda: parallel_axis_tensor(np.eye(2), 1.0, [0, 0, 0]), "C_I: expected shape"),
    (lambda: parallel_axis_tensor([[1, 2, 0], [0, 1, 0], [0, 0, 1]], 1.0, [0, 0, 0]),
     "C_I must be symmetric"),
    (lambda: parallel_axis_tensor(np.eye(3), 1.0, [0, np.nan, 0]), "A_P_C: contains NaN"),
    (lambda: rotate_inertia_tensor(2 * np.eye(3), np.eye(3)), "A_B_R must be a 3×3 rotation"),
    (lambda: inertia_tensor_from_point_masses(np.zeros((4, 3)), np.ones(3)), "points must be"),
])
def test_bad_input(call, message):
    with pytest.raises(ValueError, match=message):
        call()
