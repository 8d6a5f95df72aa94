"""The control laws' outputs as the laws define them (holes found by mutation testing,
docs/mutation/arm_control.controllers.md): e and ė of the joint, Cartesian and compliance laws,
e_f of the hybrid law, every reference field named when unusable, the integrator's clamps and
conditional integration, the bumpless preset with mixed integral gains, actuators=False passed
on, integer measurements converted. One cycle of a law per check, no closed loop."""
import types

import numpy as np
import pytest
from controller_samples import DT, Q0, hybrid_gains, ideal_puma_model, puma_model, raises_exactly
from robot_samples import ROBOTS

from arm_control.controllers import (
    CartesianController,
    CartesianGains,
    CartesianReference,
    ComplianceController,
    ComplianceGains,
    ComputedTorqueController,
    ComputedTorqueGains,
    HybridController,
    JointPDController,
    JointPDGains,
    JointReference,
    MeasuredState,
    pose_error,
)
from arm_kinematics import RobotModel


def _states(rng):
    return MeasuredState(Q0 + rng.uniform(-0.1, 0.1, 6), rng.uniform(-0.5, 0.5, 6))


@pytest.mark.parametrize("controller_class", [JointPDController, ComputedTorqueController])
def test_joint_laws_report_e_and_edot_and_take_references_as_lists(controller_class):
    """e = θ_d − θ and ė = θ̇_d − θ̇ (θ̇ ≠ 0); a reference given as lists is the same reference."""
    rng = np.random.default_rng(62)
    gains = (JointPDGains(100.0, 10.0) if controller_class is JointPDController
             else ComputedTorqueGains.from_bandwidth(20.0))
    controller = controller_class(puma_model(), gains)
    state = _states(rng)
    q_d, qd_d, qdd_d = Q0, rng.uniform(-0.5, 0.5, 6), rng.uniform(-1.0, 1.0, 6)
    out = controller.compute(state, JointReference(q_d, qd_d, qdd_d), DT)
    np.testing.assert_allclose(out.error, q_d - state.q, atol=1e-15)
    np.testing.assert_allclose(out.error_rate, qd_d - state.qd, atol=1e-15)
    listed = controller.compute(state, JointReference(list(q_d), list(qd_d), list(qdd_d)), DT)
    assert listed.valid and listed.reason == ""
    np.testing.assert_allclose(listed.tau, out.tau, atol=1e-12)
    for name in ("q", "qd", "qdd"):
        fields = {"q": list(q_d), "qd": list(qd_d), "qdd": list(qdd_d), name: [np.nan] * 6}
        out = controller.compute(state, JointReference(**fields), DT)
        assert not out.valid and out.reason == f"reference {name} is not 6 finite values"


def test_actuators_false_leaves_the_drives_out_of_the_laws():
    """With actuators=False computed torque is the bare rigid-body inverse dynamics (Newton–Euler,
    no armature, no friction) of θ̈* = θ̈_d + K_v ė + K_p e, while the default includes them."""
    from arm_dynamics import inverse_dynamics
    puma = puma_model()
    rng = np.random.default_rng(63)
    state = _states(rng)
    gains = ComputedTorqueGains.from_bandwidth(10.0)
    reference = JointReference(Q0, np.zeros(6), np.zeros(6))
    servo = gains.kv * (0.0 - state.qd) + gains.kp * (Q0 - state.q)
    bare = ComputedTorqueController(puma, gains, actuators=False).compute(state, reference, DT)
    limits = np.array(puma.effort_limits)
    rigid = inverse_dynamics(puma, state.q + state.qd * DT / 2, state.qd, servo)   # mid-hold (joint.py)
    np.testing.assert_allclose(bare.tau, np.clip(rigid, -limits, limits), atol=1e-9)
    full = ComputedTorqueController(puma, gains).compute(state, reference, DT)
    assert np.abs(full.tau - bare.tau).max() > 1e-3


def test_integrator_clamps_both_ways_and_stops_at_a_small_saturating_error():
    """|∫e| ≤ integral_limit on both sides; a saturated joint whose (small) error still pushes
    the way of the clamp does not integrate, even when e · τ is below 1."""
    planar = RobotModel.from_yaml(ROBOTS / "planar_3r.yaml")
    state = MeasuredState(np.zeros(3), np.zeros(3))
    pd = JointPDController(planar, JointPDGains(kp=1.0, kv=0.0, ki=1.0, integral_limit=0.05))
    pd.reset(state)
    for _ in range(3):
        out = pd.compute(state, JointReference.hold([-10.0, 10.0, -10.0]), 0.01)
    np.testing.assert_allclose(out.integral, [-0.05, 0.05, -0.05])
    limits = np.array(planar.effort_limits)
    e = 1e-4
    stiff = JointPDController(planar, JointPDGains(kp=2.0 * limits / e, kv=0.0, ki=1.0))
    stiff.reset(state)
    first = stiff.compute(state, JointReference.hold(np.full(3, e)), 0.01)
    assert first.saturated.all()                   # τ ≈ 2 τ_max: e τ ≈ 2e-4 τ_max < 1
    second = stiff.compute(state, JointReference.hold(np.full(3, e)), 0.01)
    np.testing.assert_array_equal(second.integral, first.integral)


@pytest.mark.parametrize("controller_class", [JointPDController, ComputedTorqueController])
def test_bumpless_preset_with_mixed_integral_gains(controller_class):
    """reset(state, tau) with integral action on some joints only (one of them below 1): the
    joints with K_i > 0 are preset so that they output their τ; ∫e stays 0 where K_i = 0; the
    preset is clamped to ±integral_limit."""
    puma = puma_model()
    ki = np.array([0.5, 0.0, 20.0, 0.0, 3.0, 0.0])
    gains = (JointPDGains(100.0, 10.0, ki, integral_limit=10.0) if controller_class is JointPDController
             else ComputedTorqueGains(100.0, 20.0, ki, integral_limit=10.0))
    controller = controller_class(puma, gains)
    state = MeasuredState(Q0, np.zeros(6))
    hold = JointReference.hold(Q0)
    tau_zero = controller_class(puma, gains).compute(state, hold, 1e-12).tau   # ∫e = 0
    tau = tau_zero + np.array([0.2, 0.0, 1.0, 0.0, -0.05, 0.0])
    if controller_class is ComputedTorqueController:
        integral = np.array([0.04, 0.0, 0.01, 0.0, -0.02, 0.0])
        tau = tau_zero + controller.model.mass_matrix(Q0) @ (ki * integral)
    controller.reset(state, tau)
    assert not controller.integral[ki == 0.0].any()
    out = controller.compute(state, hold, 1e-12)
    if controller_class is JointPDController:
        np.testing.assert_allclose(out.tau, tau, atol=1e-9)
    else:
        np.testing.assert_allclose(controller.integral, [0.04, 0.0, 0.01, 0.0, -0.02, 0.0], atol=1e-9)
    far = controller_class(puma, gains)
    far.reset(state, tau_zero + np.array([-1e6, 0.0, 1e6, 0.0, 1e6, 0.0]) * (1 if controller_class is
                                                                            JointPDController else 1e-3))
    np.testing.assert_allclose(far.integral, [-10.0, 0.0, 10.0, 0.0, 10.0, 0.0])


def test_integer_measurements_are_the_same_measurements():
    """θ, θ̇ as integer arrays (a driver that reports counts of whole radians) are converted, not
    refused: the same τ as the float arrays."""
    for controller in (ComputedTorqueController(puma_model(), ComputedTorqueGains.from_bandwidth(20.0)),
                       CartesianController(ideal_puma_model(), CartesianGains(kp=900.0, kv=60.0))):
        q = np.array([0, -1, -1, 0, 1, 0])
        reference = controller.reset(MeasuredState(q.astype(float), np.zeros(6)))
        as_float = controller.compute(MeasuredState(q.astype(float), np.ones(6)), reference, DT)
        as_int = controller.compute(MeasuredState(q, np.ones(6, dtype=int)), reference, DT)
        assert as_int.valid, as_int.reason
        np.testing.assert_array_equal(as_int.tau, as_float.tau)


def test_reset_refuses_a_state_without_q():
    pd = JointPDController(puma_model(), JointPDGains(100.0, 10.0))
    raises_exactly("reset needs the measured q as 6 finite values, got None", pd.reset, object())


def test_cartesian_reference_fields_are_named_and_the_diagnostics_are_the_laws():
    """Each missing or mis-sized field of a CartesianReference is named; e = [p_d − p; log(R_d Rᵀ)],
    ė = twist_d − J θ̇ (θ̇ ≠ 0)."""
    ideal_puma = ideal_puma_model()
    controller = CartesianController(ideal_puma, CartesianGains(kp=900.0, kv=60.0))
    rng = np.random.default_rng(64)
    state = _states(rng)
    T_d = ideal_puma.fk(Q0)
    twist_d = rng.uniform(-0.1, 0.1, 6)
    out = controller.compute(state, CartesianReference(T_d, twist_d), DT)
    np.testing.assert_allclose(out.error, pose_error(T_d, ideal_puma.fk(state.q)), atol=1e-12)
    np.testing.assert_allclose(out.error_rate, twist_d - ideal_puma.jacobian(state.q) @ state.qd, atol=1e-12)
    assert out.force_error is None and out.reason == ""
    np.testing.assert_array_equal(out.saturated, np.abs(out.tau) >= np.array(ideal_puma.effort_limits))
    assert out.saturated.dtype == bool
    with np.errstate(all="ignore"):     # θ̇ so large that V(θ, θ̇) ∝ θ̇² overflows: τ not finite
        overflow = controller.compute(MeasuredState(state.q, np.full(6, 1e200)), CartesianReference(T_d), DT)
    assert not overflow.valid and overflow.tau.shape == (6,)
    assert overflow.reason == "the Jacobian is too close to singular here"
    cases = [(JointReference.hold(Q0), "T_B_T"), (CartesianReference(T_d[:3, :3]), "T_B_T"),
             (types.SimpleNamespace(T_B_T=T_d), "twist"), (CartesianReference(T_d, np.zeros(5)), "twist"),
             (types.SimpleNamespace(T_B_T=T_d, twist=np.zeros(6)), "accel")]
    for reference, name in cases:
        out = controller.compute(state, reference, DT)
        assert not out.valid and out.tau.shape == (6,)
        assert out.reason == f"reference {name} is not finite with the right size"


def test_cartesian_law_refuses_an_exactly_singular_jacobian():
    """PUMA at θ = 0 (θ₅ = 0: joints 4 and 6 turn about one axis): every sine and cosine is exact,
    so J's columns 4 and 6 are equal to the bit and the LU factorisation meets a zero pivot."""
    ideal_puma = ideal_puma_model()
    controller = CartesianController(ideal_puma, CartesianGains(kp=900.0, kv=60.0))
    q = np.zeros(6)
    out = controller.compute(MeasuredState(q, np.zeros(6)), CartesianReference(ideal_puma.fk(q)), DT)
    assert not out.valid and out.tau.shape == (6,)
    assert out.reason == "the Jacobian is singular at this configuration"


def test_compliance_reference_fields_and_diagnostics():
    ideal_puma = ideal_puma_model()
    controller = ComplianceController(ideal_puma, ComplianceGains(stiffness=2000.0, damping=5.0))
    rng = np.random.default_rng(65)
    state = _states(rng)
    qd_d = rng.uniform(-0.2, 0.2, 6)
    out = controller.compute(state, JointReference(Q0, qd_d, np.zeros(6)), DT)
    np.testing.assert_allclose(out.error, Q0 - state.q, atol=1e-15)
    np.testing.assert_allclose(out.error_rate, qd_d - state.qd, atol=1e-15)
    assert out.reason == "" and out.saturated.shape == (6,) and out.saturated.dtype == bool
    cases = [(types.SimpleNamespace(qd=qd_d), "q"), (types.SimpleNamespace(q=Q0), "qd"),
             (JointReference(Q0, np.full(6, np.nan), np.zeros(6)), "qd"),
             (JointReference(Q0[:5], qd_d, qd_d), "q")]
    for reference, name in cases:
        out = controller.compute(state, reference, DT)
        assert not out.valid and out.tau.shape == (6,)
        assert out.reason == f"reference {name} is not 6 finite values"


R_B_C = np.diag([1.0, -1.0, -1.0])


def test_hybrid_force_error_integral_clamp_and_reference_fields():
    """e_f = f_d − f in {C} on the force axes, 0 on the others; ∫e_f is clamped to
    ±force_integral_limit both ways and starts from 0 after a reset; each unusable field named."""
    ideal_puma = ideal_puma_model()
    axes = np.array([False, False, True, False, False, True])
    gains = hybrid_gains(force_axes=axes, k_if=50.0, force_integral_limit=0.02)
    controller = HybridController(ideal_puma, gains)
    rng = np.random.default_rng(66)
    state = _states(rng)
    T = ideal_puma.fk(state.q)
    state.wrench_T = rng.uniform(-5.0, 5.0, 6)
    R_C_T = R_B_C.T @ T[:3, :3]
    f_C = np.concatenate((R_C_T @ state.wrench_T[:3], R_C_T @ state.wrench_T[3:]))
    for sign in (1.0, -1.0):
        f_d = sign * np.full(6, 1000.0)
        reference = CartesianReference(T, wrench_C=f_d, R_B_C=R_B_C)
        controller.reset(state)
        for _ in range(3):
            out = controller.compute(state, reference, 0.01)
        assert out.valid, out.reason
        np.testing.assert_allclose(out.force_error, np.where(axes, f_d - f_C, 0.0), atol=1e-9)
        np.testing.assert_allclose(controller.force_integral[axes], sign * 0.02)
    fresh = HybridController(ideal_puma, hybrid_gains(force_axes=axes, k_if=50.0, force_integral_limit=1e9))
    fresh.reset(state)
    assert fresh.compute(state, reference, 0.01).valid
    np.testing.assert_allclose(fresh.force_integral[axes], -0.01 * (1000.0 + f_C[axes]))
    words = "reference R_B_C (3×3) or wrench_C (6) is not finite with the right size"
    rest = dict(T_B_T=T, twist=np.zeros(6), accel=np.zeros(6))
    for reference in (types.SimpleNamespace(**rest, wrench_C=np.zeros(6)),
                      types.SimpleNamespace(**rest, R_B_C=R_B_C), CartesianReference(T, R_B_C=np.eye(4))):
        out = controller.compute(state, reference, DT)
        assert not out.valid and out.reason == words
    out = controller.compute(types.SimpleNamespace(q=state.q, qd=state.qd), CartesianReference(T), DT)
    assert out.reason == "the measured wrench_T is missing or not 6 finite values (force modes need it)"


def test_hybrid_passes_actuators_false_on():
    """Position-only hybrid with actuators=False is the bare Cartesian law (no drive friction)."""
    puma = puma_model()
    state = _states(np.random.default_rng(67))
    state.wrench_T = np.zeros(6)
    reference = CartesianReference(puma.fk(Q0), R_B_C=R_B_C)
    hybrid = HybridController(puma, hybrid_gains(force_axes=[False] * 6), actuators=False)
    cartesian = CartesianController(puma, CartesianGains(kp=900.0, kv=60.0), actuators=False)
    bare = cartesian.compute(state, reference, DT).tau
    np.testing.assert_allclose(hybrid.compute(state, reference, DT).tau, bare, atol=1e-9)
    with_drives = CartesianController(puma, CartesianGains(kp=900.0, kv=60.0))
    with_drives = with_drives.compute(state, reference, DT).tau
    assert np.abs(with_drives - bare).max() > 1e-3


