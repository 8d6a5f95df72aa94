"""Force control (F52–F55) and hybrid position/force control (F51) against closed forms: the 1-DOF
mass–spring loop integrated here by RK4 (steady errors f_dist/α and f_dist/(1+α), the critically
damped step), the selection-matrix semantics, and PUMA 560 closed loops against a 5,000 N/m plane."""
import dataclasses

import numpy as np
import pytest
from controller_samples import ideal_puma_model

from arm_control.contact import ContactPlane
from arm_control.controllers import (
    CartesianController,
    CartesianGains,
    CartesianReference,
    ForceController,
    HybridController,
    HybridGains,
    MeasuredState,
    line_reference,
    selection_matrices,
)
from arm_control.controllers.closed_loop import run_loop
from arm_control.controllers.force import (
    critical_force_damping,
    force_law_f53,
    force_law_f54,
    mass_spring_acceleration,
    practical_force_law,
    steady_state_force_error,
)
from arm_control.simulation import DynamicJointSimulator

M, K_E, K_PF = 2.0, 5000.0, 2000.0          # kg, N/m, 1/s²: α = m k_pf / k_e = 0.8


def _laws(k_vf, f_d):
    """f(x, ẋ, f_dist) of the three laws for a constant set-point f_d (ė_f = −k_e ẋ, f̈_d = 0)."""
    def f53(x, xd, f_dist):
        return force_law_f53(M, K_E, K_PF, k_vf, f_d - K_E * x, -K_E * xd, K_E * x)

    def f54(x, xd, f_dist):
        return force_law_f54(M, K_E, K_PF, k_vf, f_d - K_E * x, -K_E * xd, f_d)

    def f55(x, xd, f_dist):
        return practical_force_law(M, K_E, K_PF, k_vf, f_d - K_E * x, xd, f_d)
    return {"F53": f53, "F54": f54, "F55": f55}


def _simulate(law, x0, f_dist, duration, dt=1e-4):
    """RK4 of the plant m ẍ + k_e x + f_dist = f (Craig's F52, written out here) under `law`."""
    def rate(s):
        x, xd = s
        return np.array([xd, (law(x, xd, f_dist) - K_E * x - f_dist) / M])
    s = np.array([x0, 0.0])
    out = [s]
    for _ in range(int(round(duration / dt))):
        k1 = rate(s)
        k2 = rate(s + dt / 2 * k1)
        k3 = rate(s + dt / 2 * k2)
        k4 = rate(s + dt * k3)
        s = s + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        out.append(s)
    return np.array(out)


def test_mass_spring_environment_is_craigs_F52():
    # f = m k_e⁻¹ f̈_e + f_e + f_dist with f_e = k_e x  ⇔  ẍ = (f − k_e x − f_dist) / m
    f, x, f_dist = 12.0, 0.001, 1.5
    xdd = mass_spring_acceleration(M, K_E, f, x, f_dist)
    assert M / K_E * (K_E * xdd) + K_E * x + f_dist == pytest.approx(f)


@pytest.mark.parametrize("law", ["F53", "F54", "F55"])
def test_steady_force_error_is_the_textbook_prediction(law):
    f_d, f_dist = 10.0, 3.0
    k_vf = 2.0 * np.sqrt(K_PF) if law == "F53" else critical_force_damping(K_PF, K_E, M)
    states = _simulate(_laws(k_vf, f_d)[law], 0.0, f_dist, 0.5)
    e_f = f_d - K_E * states[-1, 0]
    predicted = steady_state_force_error(law, f_dist, M, K_E, K_PF)
    print(f"\n{law}: steady e_f {e_f:.6f} N, predicted {predicted:.6f} N")
    assert e_f == pytest.approx(predicted, rel=1e-6)
    assert predicted == pytest.approx(f_dist / 0.8 if law == "F53" else f_dist / 1.8)


def test_a_step_in_f_d_settles_as_the_critically_damped_closed_form():
    """F55: ẍ + k_vf ẋ + (k_pf + k_e/m) x = …, critically damped with k_vf = 2ω, ω² = k_pf + k_e/m;
    from rest at 5 N, a step to 10 N: f_e(t) = 10 − 5 (1 + ωt) e^{−ωt}."""
    omega = np.sqrt(K_PF + K_E / M)
    dt = 1e-4
    states = _simulate(_laws(2.0 * omega, 10.0)["F55"], 5.0 / K_E, 0.0, 0.1, dt)
    t = np.arange(states.shape[0]) * dt
    closed_form = 10.0 - 5.0 * (1.0 + omega * t) * np.exp(-omega * t)
    np.testing.assert_allclose(K_E * states[:, 0], closed_form, atol=1e-6)


def test_selection_matrices():
    S, S_prime = selection_matrices([False, False, True, False, False, True])
    np.testing.assert_array_equal(np.diag(S_prime), [0, 0, 1, 0, 0, 1])
    np.testing.assert_array_equal(S + S_prime, np.eye(6))
    np.testing.assert_array_equal(S @ S_prime, np.zeros((6, 6)))


Q0 = np.array([0.0, -0.8, -0.2, 0.0, -0.9, 0.0])
R_B_C = np.diag([1.0, -1.0, -1.0])        # {C}: z into the plane (−z of {B}), x along x of {B}


def _gains(force_axes=(False, False, True, False, False, False), k_pf=400.0, m=10.0):
    return HybridGains(kp=900.0, kv=60.0, k_pf=k_pf, k_vf=critical_force_damping(k_pf, 5000.0, m),
                       environment_stiffness=5000.0, force_axes=np.array(force_axes))


def test_hybrid_selection_semantics():
    """F51: on a force axis of {C} the pose reference has no effect; on a position axis the
    measured force has none; with no force axis the law is the Cartesian one."""
    ideal_puma = ideal_puma_model()
    theta = 0.4                                     # a constraint frame turned about z of {B}
    c, s = np.cos(theta), np.sin(theta)
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ R_B_C
    controller = HybridController(ideal_puma, _gains())
    T = ideal_puma.fk(Q0)
    state = MeasuredState(Q0, np.full(6, 0.05), np.array([1.0, -2.0, 3.0, 0.1, 0.2, -0.1]))
    base = CartesianReference(T, wrench_C=np.array([0.0, 0.0, 10.0, 0.0, 0.0, 0.0]), R_B_C=R)
    tau = controller.compute(state, base, 0.001).tau

    def moved(offset_C):
        T_moved = T.copy()
        T_moved[:3, 3] += R @ offset_C
        return CartesianReference(T_moved, wrench_C=base.wrench_C, R_B_C=R)
    np.testing.assert_allclose(controller.compute(state, moved([0.0, 0.0, 0.01]), 0.001).tau, tau, atol=1e-9)
    assert np.abs(controller.compute(state, moved([0.01, 0.0, 0.0]), 0.001).tau - tau).max() > 0.1
    T_T = T[:3, :3].T @ R                           # ^T_C R: a force along x_C, seen in {T}
    pushed = MeasuredState(Q0, state.qd, state.wrench_T + np.concatenate((T_T @ [5.0, 0, 0], [0, 0, 0])))
    np.testing.assert_allclose(controller.compute(pushed, base, 0.001).tau, tau, atol=1e-9)
    pushed = MeasuredState(Q0, state.qd, state.wrench_T + np.concatenate((T_T @ [0, 0, 5.0], [0, 0, 0])))
    assert np.abs(controller.compute(pushed, base, 0.001).tau - tau).max() > 0.1
    position_only = HybridController(ideal_puma, _gains(force_axes=[False] * 6))
    cartesian = CartesianController(ideal_puma, CartesianGains(kp=900.0, kv=60.0))
    np.testing.assert_allclose(position_only.compute(state, base, 0.001).tau,
                               cartesian.compute(state, base, 0.001).tau, atol=1e-9)
    missing = controller.compute(MeasuredState(Q0, state.qd), base, 0.001)
    assert not missing.valid and "wrench_T" in missing.reason


def _plane_below(model, q, depth=0.0):
    T = model.fk(q)
    return ContactPlane(T[:3, 3] + [0.0, 0.0, depth], np.array([0.0, 0.0, 1.0]), 5000.0)


def _forces_C(model, record):
    """The measured force (tool on plane) of every cycle, from {T} into {C}."""
    return np.array([R_B_C.T @ model.fk(q)[:3, :3] @ w[:3]
                     for q, w in zip(record.q, record.wrench_T, strict=True)])


def _effective_mass(controller, q, axis_B):
    """1 / (u J M⁻¹ Jᵀ u): the arm's mass along u with the other axes free (the m of F54)."""
    J = controller.model.tool_jacobian(q)
    Lambda_inv = J @ np.linalg.solve(controller.model.mass_matrix(q), J.T)
    return 1.0 / (axis_B @ Lambda_inv[:3, :3] @ axis_B)


def test_force_regulation_against_a_plane():
    """10 N against 5,000 N/m: no error without a disturbance; under a constant disturbance force
    d pushing along the normal, the steady error is −d / (1 + α), α = m k_pf / k_e (F54/F55)."""
    ideal_puma = ideal_puma_model()
    plain = ForceController(ideal_puma, _gains())
    reference = CartesianReference(ideal_puma.fk(Q0), wrench_C=np.array([0, 0, 10.0, 0, 0, 0]), R_B_C=R_B_C)
    m = _effective_mass(plain, Q0, np.array([0.0, 0.0, 1.0]))
    alpha = m * 400.0 / 5000.0
    d_B = np.array([0.0, 0.0, -4.0, 0.0, 0.0, 0.0])             # 4 N more push, in {B}
    J = plain.model.tool_jacobian(Q0)
    results = {}
    with_integral = ForceController(ideal_puma, dataclasses.replace(_gains(), k_if=20000.0))
    for name, disturbance, controller in (("none", None, plain), ("4 N", J.T @ d_B, plain),
                                          ("4 N, k_if", J.T @ d_B, with_integral)):
        sim = DynamicJointSimulator(ideal_puma, Q0, planes=[_plane_below(ideal_puma, Q0, 0.001)])
        record = run_loop(sim, controller, lambda t: reference, 1.5, 0.001, disturbance=disturbance)
        results[name] = _forces_C(ideal_puma, record)[:, 2]
        assert record.valid.all()
    e_none = 10.0 - results["none"][-1]
    e_dist = 10.0 - results["4 N"][-1]
    predicted = -4.0 / (1.0 + alpha)
    settle = np.flatnonzero(np.abs(10.0 - results["none"]) > 0.1)
    print(f"\nforce regulation 10 N vs 5,000 N/m: steady error {e_none:.2e} N, settles (±0.1 N) in "
          f"{(settle[-1] + 1) * 1e-3:.3f} s; with a 4 N disturbance e_f {e_dist:.4f} N, F54/F55 predict "
          f"{predicted:.4f} N (m = {m:.3f} kg, α = {alpha:.3f})")
    e_integral = 10.0 - results["4 N, k_if"][-1]
    print(f"with the force integral k_if = 20,000 1/s³ (beyond Craig's law): e_f {e_integral:.2e} N")
    assert abs(e_none) < 1e-3
    assert e_dist == pytest.approx(predicted, rel=0.03)
    assert abs(e_integral) < 0.01


def test_hybrid_control_slides_along_the_plane_holding_the_normal_force():
    """Position on x, y of {C} (a 6 cm line in 1.5 s), 10 N on z, Coulomb friction μ = 0.2."""
    ideal_puma = ideal_puma_model()
    plane = ContactPlane(ideal_puma.fk(Q0)[:3, 3] + [0.0, 0.0, 0.002], np.array([0.0, 0.0, 1.0]), 5000.0,
                         damping=20.0, friction=0.2)
    controller = HybridController(ideal_puma, _gains())
    T_0 = ideal_puma.fk(Q0)
    T_1 = T_0.copy()
    T_1[:3, 3] += [0.06, 0.0, 0.0]
    line = line_reference(T_0, T_1, 1.5)

    def reference_at(t):
        reference = line(t)
        reference.wrench_C, reference.R_B_C = np.array([0, 0, 10.0, 0, 0, 0]), R_B_C
        return reference
    sim = DynamicJointSimulator(ideal_puma, Q0, planes=[plane])
    record = run_loop(sim, controller, reference_at, 2.0, 0.001)
    assert record.valid.all()
    f_C = _forces_C(ideal_puma, record)
    sliding = slice(300, 1500)                                     # after the first contact transient
    normal_error = np.abs(10.0 - f_C[sliding, 2]).max()
    xy_error = np.abs(record.error[:, :2]).max()
    x_end = ideal_puma.fk(record.q[-1])[0, 3] - T_0[0, 3]
    print(f"\nhybrid slide 6 cm at μ = 0.2: normal force error while sliding max {normal_error:.3f} N, "
          f"final {abs(10.0 - f_C[-1, 2]):.2e} N; x-y tracking error max {xy_error * 1e3:.3f} mm; "
          f"travelled {x_end * 1e3:.2f} mm; friction force {np.abs(f_C[sliding, 0]).max():.2f} N")
    assert normal_error < 1.0 and abs(10.0 - f_C[-1, 2]) < 0.01
    assert xy_error < 1e-3 and x_end == pytest.approx(0.06, abs=1e-4)
