"""The Lagrangian formulation (F36–F41): textbook forms, energies, identities, energy conservation.

References: Craig 3rd ed. Example 6.7's M, V, G and its configuration-space B, C; Pinocchio's
kinetic and potential energies, CRBA (finite-differenced for ∂M/∂θ and Ṁ) and RNEA; the own
Newton–Euler recursion as the second formulation; Euler–Lagrange equations evaluated by finite
differences of the scalar L = K − u alone.
"""
import pathlib

import numpy as np
import pinocchio as pin
import pytest
from test_dynamics_pinocchio import assert_relative, random_robot, random_states
from test_newton_euler import G0, L1, L2, M1, M2, craig_example_6_7_model

from arm_dynamics import coriolis_torques, forward_dynamics, gravity_torques, inverse_dynamics, mass_matrix
from arm_dynamics.lagrange import (
    christoffel_symbols,
    configuration_space_terms,
    coriolis_matrix,
    gravity_torques_lagrange,
    kinetic_energy,
    link_com_jacobians,
    mass_matrix_derivatives,
    pair_indices,
    potential_energy,
    state_space_terms,
)
from arm_dynamics.pinocchio_backend import pinocchio_model_data
from arm_kinematics import RobotModel

ROOT = pathlib.Path(__file__).resolve().parents[2]
ROBOT_FILES = sorted((ROOT / "config" / "robots").glob("*.yaml"))


@pytest.fixture(scope="module", params=ROBOT_FILES, ids=[p.stem for p in ROBOT_FILES])
def model(request):
    m = RobotModel.from_yaml(request.param)
    # every shipped robot file carries link inertias: one without would drop these checks
    assert any(j.inertial is not None for j in m.joints), f"{request.param.name} has no inertial data"
    return m


def pinocchio_mass_matrix(model, q):
    pin_model, data = pinocchio_model_data(model, fresh=True)
    upper = np.triu(pin.crba(pin_model, data, q))
    return upper + np.triu(upper, 1).T


# ---- Craig Example 6.7: state-space and configuration-space forms ------------------------------


def test_craig_example_6_7_state_and_configuration_space_forms(tmp_path):
    model = craig_example_6_7_model(tmp_path)
    rng = np.random.default_rng(6)
    for _ in range(100):
        q, qd = rng.uniform(-3, 3, (2, 2))
        c1, c2, s2, c12 = np.cos(q[0]), np.cos(q[1]), np.sin(q[1]), np.cos(q[0] + q[1])
        h = M2 * L1 * L2
        M_book = np.array([[L2 ** 2 * M2 + 2 * h * c2 + L1 ** 2 * (M1 + M2), L2 ** 2 * M2 + h * c2],
                           [L2 ** 2 * M2 + h * c2, L2 ** 2 * M2]])
        V_book = np.array([-h * s2 * qd[1] ** 2 - 2 * h * s2 * qd[0] * qd[1], h * s2 * qd[0] ** 2])
        G_book = np.array([M2 * L2 * G0 * c12 + (M1 + M2) * L1 * G0 * c1, M2 * L2 * G0 * c12])
        B_book = np.array([[-2 * h * s2], [0.0]])                 # coefficient of θ̇1θ̇2
        C_book = np.array([[0.0, -h * s2], [h * s2, 0.0]])        # coefficients of θ̇1², θ̇2²
        M, V, G = state_space_terms(model, q, qd)
        M_c, B, C, G_c = configuration_space_terms(model, q)
        for got, book in ((M, M_book), (V, V_book), (G, G_book), (M_c, M_book), (B, B_book), (C, C_book),
                          (G_c, G_book)):
            np.testing.assert_allclose(got, book, rtol=1e-12, atol=1e-12 * max(1.0, np.abs(book).max()))


def test_configuration_space_terms_rebuild_v(model):
    rng = np.random.default_rng(37)
    Q, QD, _ = random_states(model, rng, 100)
    _, B, C, G = configuration_space_terms(model, Q)
    pairs = pair_indices(model.n)
    products = np.stack([QD[:, j] * QD[:, k] for j, k in pairs], axis=1)   # Craig's [θ̇θ̇]
    V = np.einsum("nip,np->ni", B, products) + np.einsum("nij,nj->ni", C, QD ** 2)
    assert_relative(V, coriolis_torques(model, Q, QD), "B[θ̇θ̇] + C[θ̇²] vs NE V")
    assert B.shape == (100, model.n, model.n * (model.n - 1) // 2)


# ---- identities ---------------------------------------------------------------------------------


def test_mass_matrix_is_symmetric_positive_definite(model):
    Q, _, _ = random_states(model, np.random.default_rng(11), 1000)
    for M in (state_space_terms(model, Q, np.zeros_like(Q))[0], mass_matrix(model, Q)):
        np.testing.assert_array_equal(M, M.transpose(0, 2, 1))
        assert np.linalg.eigvalsh(M)[:, 0].min() > 0.0


def test_mass_matrix_derivatives_match_finite_differences_of_pinocchio_crba(model):
    rng = np.random.default_rng(12)
    Q, _, _ = random_states(model, rng, 10)
    h = 1e-6     # central differences: truncation ~h² and rounding ~1e-16/h, both < 1e-9 of M
    for q in Q:
        fd = np.array([(pinocchio_mass_matrix(model, q + h * e) - pinocchio_mass_matrix(model, q - h * e))
                       / (2 * h) for e in np.eye(model.n)])
        dM = mass_matrix_derivatives(model, q)
        assert np.abs(dM - fd).max() <= 1e-7 * np.abs(pinocchio_mass_matrix(model, q)).max()


def test_mdot_minus_2c_is_skew_symmetric(model):
    rng = np.random.default_rng(13)
    Q, QD, _ = random_states(model, rng, 20)
    h = 1e-6
    for q, qd in zip(Q, QD, strict=True):
        # Ṁ = d/dt M(q(t)) along q̇, from Pinocchio's CRBA: independent of the Christoffel code
        M_dot = (pinocchio_mass_matrix(model, q + h * qd)
                 - pinocchio_mass_matrix(model, q - h * qd)) / (2 * h)
        N = M_dot - 2.0 * coriolis_matrix(model, q, qd)
        scale = np.abs(M_dot).max()
        assert np.abs(N + N.T).max() <= 1e-7 * scale
        assert np.abs(N).max() > 1e-3 * scale          # not vacuous: Ṁ − 2C itself is not zero


def test_coriolis_matrix_times_qd_is_v_and_christoffel_symmetry(model):
    Q, QD, _ = random_states(model, np.random.default_rng(14), 100)
    C_qd = np.einsum("nij,nj->ni", coriolis_matrix(model, Q, QD), QD)
    assert_relative(C_qd, coriolis_torques(model, Q, QD), "C q̇ vs NE V")
    Gamma = christoffel_symbols(model, Q)
    np.testing.assert_allclose(Gamma, Gamma.transpose(0, 1, 3, 2), rtol=0, atol=1e-12)   # Γ_ijk = Γ_ikj


def test_v_is_inverse_dynamics_at_zero_acceleration_minus_g(model):
    # the identity of Pinocchio's tests, across formulations: Lagrange V vs Newton–Euler τ(q, q̇, 0) − G
    Q, QD, _ = random_states(model, np.random.default_rng(15), 500)
    _, V, G = state_space_terms(model, Q, QD)
    expected = inverse_dynamics(model, Q, QD, np.zeros_like(Q)) - gravity_torques(model, Q)
    assert_relative(V, expected, "V = τ(q, q̇, 0) − G")
    pin_model, data = pinocchio_model_data(model, fresh=True)
    for q, qd in zip(Q[:20], QD[:20], strict=True):
        np.testing.assert_allclose(pin.nonLinearEffects(pin_model, data, q, qd),
                                   pin.rnea(pin_model, data, q, qd, np.zeros(model.n)),
                                   rtol=1e-12, atol=1e-12)


# ---- energies (F39, F40) -------------------------------------------------------------------------


def test_energies_match_pinocchio_and_the_mass_matrix(model):
    Q, QD, _ = random_states(model, np.random.default_rng(16), 200)
    pin_model, data = pinocchio_model_data(model, fresh=True)
    K_pin = np.array([pin.computeKineticEnergy(pin_model, data, q, v) for q, v in zip(Q, QD, strict=True)])
    u_pin = np.array([pin.computePotentialEnergy(pin_model, data, q) for q in Q])
    K = kinetic_energy(model, Q, QD)
    np.testing.assert_allclose(K, K_pin, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(potential_energy(model, Q), u_pin, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(K, 0.5 * np.einsum("ni,nij,nj->n", QD, mass_matrix(model, Q), QD), rtol=1e-10)
    np.testing.assert_allclose(potential_energy(model, Q, u_ref=4.0), u_pin + 4.0, rtol=1e-10, atol=1e-10)


def test_gravity_is_the_gradient_of_the_potential_energy(model):
    Q, _, _ = random_states(model, np.random.default_rng(17), 20)
    h = 1e-6
    for q in Q:
        fd = np.array([(potential_energy(model, q + h * e) - potential_energy(model, q - h * e)) / (2 * h)
                       for e in np.eye(model.n)])
        G = gravity_torques_lagrange(model, q)
        assert np.abs(G - fd).max() <= 1e-7 * max(1.0, np.abs(G).max())


def test_euler_lagrange_equations_from_the_lagrangian_alone(model):
    """F41: τ = d/dt ∂L/∂θ̇ − ∂L/∂θ with L = K − u, by differences of the scalar L only."""
    rng = np.random.default_rng(18)
    n = model.n

    def lagrangian(q, qd):
        return kinetic_energy(model, q, qd) - potential_energy(model, q)

    def momentum(q, qd):
        # L is quadratic in θ̇, so a central difference of step 1 is exact (rounding only)
        return np.array([(lagrangian(q, qd + e) - lagrangian(q, qd - e)) / 2.0 for e in np.eye(n)])

    for _ in range(5):
        q0, v0, a0, j0 = random_states(model, rng, 1)[0][0], *rng.uniform(-1, 1, (3, n))

        def path(t, q0=q0, v0=v0, a0=a0, j0=j0):
            return q0 + v0 * t + a0 * t ** 2 / 2 + j0 * t ** 3 / 6, v0 + a0 * t + j0 * t ** 2 / 2

        t, ht, hq = 0.2, 1e-4, 1e-6
        q, qd = path(t)
        qdd = a0 + j0 * t
        dp_dt = (momentum(*path(t + ht)) - momentum(*path(t - ht))) / (2 * ht)
        dL_dq = np.array([(lagrangian(q + hq * e, qd) - lagrangian(q - hq * e, qd)) / (2 * hq)
                          for e in np.eye(n)])
        tau = inverse_dynamics(model, q, qd, qdd, method="lagrange")
        np.testing.assert_allclose(dp_dt - dL_dq, tau, rtol=0, atol=1e-6 * max(1.0, np.abs(tau).max()))


# ---- energy conservation of an unforced simulation -----------------------------------------------


def simulate(model, q, qd, steps, dt, actuators=False):
    """RK4 with τ = 0 under gravity; returns the total energy K + u at every step."""
    def f(x):
        q, qd = x[:model.n], x[model.n:]
        return np.concatenate((qd, forward_dynamics(model, q, qd, np.zeros(model.n), actuators=actuators)))
    x = np.concatenate((q, qd))
    energy = []
    for _ in range(steps):
        energy.append(kinetic_energy(model, x[:model.n], x[model.n:]) + potential_energy(model, x[:model.n]))
        k1 = f(x)
        k2 = f(x + 0.5 * dt * k1)
        k3 = f(x + 0.5 * dt * k2)
        k4 = f(x + dt * k3)
        x = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return np.array(energy)


@pytest.mark.parametrize("robot", ["planar_3r", "puma560", "stanford"])
def test_unforced_motion_conserves_energy(robot):
    path = ROOT / "config" / "robots" / f"{robot}.yaml"
    model = RobotModel.from_yaml(path)
    rng = np.random.default_rng(19)
    q = rng.uniform(np.maximum(model.lower, -1.0), np.minimum(model.upper, 1.0)) * 0.5
    qd = rng.uniform(-1.0, 1.0, model.n)
    energy = simulate(model, q, qd, steps=300, dt=1e-3)
    # RK4's energy error is O(dt⁴): ~1e-9 of the initial kinetic energy here (×256 at dt = 4 ms, as
    # O(dt⁴) says); a wrong Coriolis or gravity term breaks conservation at order 1
    assert np.abs(energy - energy[0]).max() <= 1e-7 * kinetic_energy(model, q, qd)


def test_friction_dissipates_energy(tmp_path):
    # The energy monitor is not blind: with the actuators' friction the same run loses energy.
    model = random_robot(tmp_path, 2, "modified")
    q, qd = np.zeros(model.n), np.full(model.n, 0.8)
    energy = simulate(model, q, qd, steps=100, dt=1e-3, actuators=True)
    assert np.all(np.diff(energy) < 0.0)


# ---- bad input ----------------------------------------------------------------------------------


def test_link_com_jacobians_shapes_and_bad_input():
    model = RobotModel.from_yaml(ROOT / "config" / "robots" / "planar_3r.yaml")
    P_C, J_v, J_w = link_com_jacobians(model, [0.0, 0.0, 0.0])
    assert P_C.shape == (3, 3) and J_v.shape == (3, 3, 3) and J_w.shape == (3, 3, 3)
    np.testing.assert_allclose(P_C[2], [0.5 + 0.4 + 0.1, 0.0, 0.0])      # rod COMs on the x axis
    with pytest.raises(ValueError, match="q must have shape"):
        link_com_jacobians(model, np.zeros((2, 3)))
    with pytest.raises(ValueError, match="qd must have shape"):
        kinetic_energy(model, np.zeros(3), np.zeros(4))
    with pytest.raises(ValueError, match="same shape"):
        state_space_terms(model, np.zeros((2, 3)), np.zeros((3, 3)))
