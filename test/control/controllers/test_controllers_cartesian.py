"""Cartesian controllers (F56, F57, F58) against second formulations: M_x as (J M⁻¹ Jᵀ)⁻¹ from our
Newton–Euler M and our own Jacobian, V_x and G_x through the joint-space equation of motion with
J̇θ̇ by finite differences, the compliance displacement K_px⁻¹ F at static equilibrium, and a
straight-line closed loop on the PUMA 560."""
import numpy as np
import pytest
from controller_samples import ideal_puma_model, puma_model
from robot_samples import ROBOTS

from arm_control.controllers import (
    CONTROLLERS,
    CartesianController,
    CartesianGains,
    ComplianceController,
    ComplianceGains,
    ComputedTorqueGains,
    ControlModel,
    HybridGains,
    JointPDGains,
    JointReference,
    MeasuredState,
    cartesian_dynamics,
    joint_stiffness,
    line_reference,
    pose_error,
)
from arm_control.controllers.closed_loop import run_loop
from arm_control.simulation import DynamicJointSimulator
from arm_dynamics import gravity_torques, inverse_dynamics, mass_matrix
from arm_kinematics import RobotModel
from arm_kinematics.rotations import matrix_from_axis_angle

Q0 = np.array([0.2, -0.7, -0.6, 0.3, -0.9, 0.4])


def _states(rng, count):
    for _ in range(count):
        q = Q0 + rng.uniform(-0.3, 0.3, 6)
        yield q, rng.uniform(-1.0, 1.0, 6)


def test_cartesian_mass_matrix_is_the_inverse_of_J_Minv_JT():
    """F56: M_x = J⁻ᵀ M J⁻¹ equals (J M⁻¹ Jᵀ)⁻¹, with M from our Newton–Euler and J from our model."""
    puma = puma_model()
    control = ControlModel(puma, actuators=False)
    for q, qd in _states(np.random.default_rng(56), 5):
        M_x, _, _ = cartesian_dynamics(control, q, qd)
        J = puma.jacobian(q)
        reference = np.linalg.inv(J @ np.linalg.solve(mass_matrix(puma, q), J.T))
        np.testing.assert_allclose(M_x, reference, rtol=1e-8, atol=1e-8 * np.abs(reference).max())
        np.testing.assert_allclose(M_x, M_x.T, atol=1e-9 * np.abs(M_x).max())


def _jdot_qd(model, q, qd, h=1e-6):
    """J̇ θ̇ by a central difference of our own Jacobian along θ̇ (independent of Pinocchio)."""
    return (model.jacobian(q + h * qd) - model.jacobian(q - h * qd)) @ qd / (2 * h)


def test_V_x_and_G_x_reproduce_the_joint_space_dynamics():
    """F56: Jᵀ (M_x ẍ + V_x + G_x) with ẍ = J θ̈ + J̇ θ̇ equals Newton–Euler's τ for any θ̈, and
    G_x = J⁻ᵀ G."""
    puma = puma_model()
    rng = np.random.default_rng(57)
    control = ControlModel(puma, actuators=False)
    for q, qd in _states(rng, 5):
        M_x, V_x, G_x = cartesian_dynamics(control, q, qd)
        J = puma.jacobian(q)
        qdd = rng.uniform(-2.0, 2.0, 6)
        xdd = J @ qdd + _jdot_qd(puma, q, qd)
        np.testing.assert_allclose(J.T @ (M_x @ xdd + V_x + G_x), inverse_dynamics(puma, q, qd, qdd),
                                   rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(J.T @ G_x, gravity_torques(puma, q), atol=1e-9)


def test_cartesian_law_is_JT_times_the_decoupled_force():
    puma = puma_model()
    control = ControlModel(puma, actuators=False)
    gains = CartesianGains(kp=[400, 500, 600, 100, 120, 140], kv=[40, 45, 50, 20, 22, 24])
    controller = CartesianController(puma, gains, actuators=False)
    rng = np.random.default_rng(58)
    for q, qd in _states(rng, 4):
        reference = line_reference(puma.fk(q), puma.fk(q + 0.05), 1.0)(0.4)
        out = controller.compute(MeasuredState(q, qd), reference, 0.001)
        e = pose_error(reference.T_B_T, puma.fk(q))
        ed = reference.twist - puma.jacobian(q) @ qd
        xdd = reference.accel + gains.kv * ed + gains.kp * e
        M_x, V_x, G_x = cartesian_dynamics(control, q, qd)
        expected = puma.jacobian(q).T @ (M_x @ xdd + V_x + G_x)
        expected = np.clip(expected, -puma.effort_limits, puma.effort_limits)
        np.testing.assert_allclose(out.tau, expected, rtol=1e-7, atol=1e-7)
        np.testing.assert_allclose(out.error, e, atol=1e-12)


def test_cartesian_target_is_reached_along_a_straight_line():
    """A 15 cm line with a 0.3 rad turn in 1.2 s: max deviation from the line and final error."""
    ideal_puma = ideal_puma_model()
    T_0 = ideal_puma.fk(Q0)
    T_1 = T_0.copy()
    T_1[:3, 3] += [0.08, -0.1, 0.06]
    T_1[:3, :3] = T_0[:3, :3] @ matrix_from_axis_angle(np.array([0.0, 0.6, 0.8]), 0.3)
    controller = CartesianController(ideal_puma, CartesianGains.from_bandwidth(30.0))
    sim = DynamicJointSimulator(ideal_puma, Q0)
    record = run_loop(sim, controller, line_reference(T_0, T_1, 1.2), 1.6, 0.001)
    assert record.valid.all()
    p = np.array([ideal_puma.fk(q)[:3, 3] for q in record.q])
    u = (T_1[:3, 3] - T_0[:3, 3]) / np.linalg.norm(T_1[:3, 3] - T_0[:3, 3])
    offsets = p - T_0[:3, 3]
    deviation = np.linalg.norm(offsets - np.outer(offsets @ u, u), axis=1).max()
    final = np.abs(pose_error(T_1, ideal_puma.fk(record.q[-1])))
    print(f"\nline 0.158 m + 0.3 rad, 1.2 s: max deviation from the line {deviation * 1e3:.3f} mm, "
          f"final position error {final[:3].max() * 1e6:.1f} µm, orientation {final[3:].max():.2e} rad")
    assert deviation < 1e-3 and final[:3].max() < 1e-4 and final[3:].max() < 1e-3


def test_joint_stiffness_maps_cartesian_stiffness():
    """F57: a small δθ gives τ = Jᵀ K_px J δθ, the torque that balances the wrench K_px J δθ."""
    puma = puma_model()
    J = puma.jacobian(Q0)
    K = np.array([2000.0, 3000.0, 4000.0, 50.0, 60.0, 70.0])
    dtheta = np.random.default_rng(3).uniform(-1e-3, 1e-3, 6)
    np.testing.assert_allclose(joint_stiffness(J, K) @ dtheta, J.T @ (K * (J @ dtheta)))


@pytest.mark.parametrize("frame", ["base", "tool"])
def test_compliance_displacement_is_the_inverse_stiffness_times_the_wrench(frame):
    """F58 at rest: under a wrench F_ext applied to the tool the arm settles where the law's torque
    balances G + Jᵀ F_tool (F_tool = −F_ext, what the tool exerts); the tool has moved by
    K_px⁻¹ F_ext (per axis, in the stiffness frame) within 2 %. Equilibrium by Newton's method."""
    ideal_puma = ideal_puma_model()
    K = np.array([2000.0, 4000.0, 3000.0, 80.0, 60.0, 100.0])
    controller = ComplianceController(ideal_puma, ComplianceGains(K, damping=5.0, frame=frame))
    F_ext = np.array([5.0, -6.0, 4.0, 0.15, -0.12, 0.1])        # N, N·m, in the stiffness frame
    T_d = ideal_puma.fk(Q0)
    reference = JointReference.hold(Q0)
    local = frame == "tool"

    def residual(q):
        J = controller.model.tool_jacobian(q, local=local)
        tau = controller.compute(MeasuredState(q, np.zeros(6)), reference, 0.001).tau
        return tau - controller.model.gravity(q) - J.T @ (-F_ext)

    q = Q0.copy()
    for _ in range(20):
        r = residual(q)
        if np.abs(r).max() < 1e-10:
            break
        jac = np.column_stack([(residual(q + 1e-7 * e) - r) / 1e-7 for e in np.eye(6)])
        q = q - np.linalg.solve(jac, r)
    T = ideal_puma.fk(q)
    displacement = pose_error(T, T_d)                          # in {B}
    if local:
        R = T_d[:3, :3].T
        displacement = np.concatenate((R @ displacement[:3], R @ displacement[3:]))
    predicted = F_ext / K
    ratio = displacement / predicted
    print(f"\ncompliance ({frame}): displacement / (K_px⁻¹ F) per axis {np.round(ratio, 4)}")
    np.testing.assert_allclose(displacement, predicted, rtol=0.02)


def test_compliance_against_a_plane_in_the_pure_simulator():
    """Dynamic check: the tool, soft along z of {B} (K_z = 2,000 N/m), held 5 mm inside a
    5,000 N/m plane, settles where the contact force F and the displacement δ satisfy δ = F / K_z."""
    ideal_puma = ideal_puma_model()
    from arm_control.contact import ContactPlane

    T_d = ideal_puma.fk(Q0)
    plane = ContactPlane(T_d[:3, 3] + [0.0, 0.0, 0.005], np.array([0.0, 0.0, 1.0]), 5000.0, damping=50.0)
    K = np.array([20000.0, 20000.0, 2000.0, 500.0, 500.0, 500.0])
    controller = ComplianceController(ideal_puma, ComplianceGains(K, damping=[30, 30, 20, 3, 3, 3]))
    sim = DynamicJointSimulator(ideal_puma, Q0, planes=[plane])
    record = run_loop(sim, controller, lambda t: JointReference.hold(Q0), 3.0, 0.001)
    T = ideal_puma.fk(record.q[-1])
    f_B = T[:3, :3] @ record.wrench_T[-1, :3]                  # what the tool exerts, in {B}
    delta_z = T[2, 3] - T_d[2, 3]
    predicted = -f_B[2] / K[2]                                 # the plane pushes the tool up by −f
    print(f"\ncompliance vs a plane: contact force {-f_B[2]:.3f} N, displacement {delta_z * 1e3:.4f} mm, "
          f"K⁻¹F {predicted * 1e3:.4f} mm")
    assert f_B[2] < -5.0
    assert delta_z == pytest.approx(predicted, rel=0.02)


@pytest.mark.parametrize("robot", ["planar_3r", "stanford", "ur5", "panda", "puma560"])
def test_every_mode_holds_every_arm_against_gravity_after_a_reset(robot):
    """Bumpless start from rest: after reset(state) each mode's first output is G(θ) (Newton–Euler),
    for 3- to 7-joint arms (the Cartesian laws use a least-squares J⁻¹ when J is not square)."""
    model = RobotModel.from_yaml(ROBOTS / f"{robot}.yaml")
    q = 0.15 * (model.lower + model.upper) + 0.1
    state = MeasuredState(q, np.zeros(model.n), np.zeros(6))
    hybrid = HybridGains(400.0, 40.0, 100.0, 50.0, 5000.0)
    gains = {"joint_pd": JointPDGains(100.0, 10.0, 5.0),
             "computed_torque": ComputedTorqueGains.from_bandwidth(20.0),
             "cartesian": CartesianGains.from_bandwidth(20.0), "compliance": ComplianceGains(1000.0, 5.0),
             "force": hybrid, "hybrid": hybrid}
    G = np.clip(gravity_torques(model, q), -model.effort_limits, model.effort_limits)
    for mode, controller_class in CONTROLLERS.items():
        controller = controller_class(model, gains[mode])
        out = controller.compute(state, controller.reset(state), 0.001)
        assert out.valid, f"{mode}: {out.reason}"
        np.testing.assert_allclose(out.tau, G, atol=1e-8, err_msg=mode)
