"""Velocities and Jacobians (F17–F23) and Jacobian analysis.

References: finite differences of motions given in closed form (F17–F19), Craig's Example 5.3
(two-link arm: ^3v_3, ^3ω_3, ^3J, ^0J), Pinocchio's frame velocities and LOCAL Jacobians,
numerical derivatives of FK, the two formulations against each other (explicit column formula
and velocity propagation), Yoshikawa's closed form for the two-link arm and numpy's SVD/det.
"""
import pathlib

import numpy as np
import pinocchio as pin
import pytest
from robot_samples import ROBOT_FILES, ROBOTS, load, sample

from arm_kinematics import RobotModel
from arm_kinematics.pinocchio_model import build_pinocchio_model
from arm_kinematics.robot_description import description_from_dict
from arm_kinematics.rotations import (
    add_angular_velocities,
    angular_velocity_from_rotation_derivative,
    rotation_x,
    rotation_z,
)
from arm_kinematics.velocities import (
    condition_number,
    jacobian_from_propagation,
    link_velocities,
    manipulability,
    point_velocity,
    propagate_prismatic,
    propagate_revolute,
    singularity_report,
)

FILES = ROBOT_FILES
H = 1e-5          # central differences: error ~ H² ≈ 1e-10


@pytest.fixture(scope="module", params=FILES, ids=lambda p: pathlib.Path(p).name)
def robot(request):
    return load(request.param)


def derivative(f, t):
    return (np.asarray(f(t + H)) - np.asarray(f(t - H))) / (2 * H)


def omega_of(R, t):
    """F18 by finite differences: Ω from Ṙ Rᵀ."""
    return angular_velocity_from_rotation_derivative(R(t), derivative(R, t))


def two_link(l1, l2):
    lim = {"lower": -3.0, "upper": 3.0, "velocity": 1.0, "acceleration": 1.0, "jerk": 1.0, "effort": 1.0}
    joints = [dict(name=f"joint_{i + 1}", type="revolute", alpha=0.0, a=a, d=0.0, theta=0.0, limits=lim)
              for i, a in enumerate((0.0, l1))]
    return RobotModel(description_from_dict(dict(name="two_link", dh_convention="modified", joints=joints,
                                                 tool={"xyz": [l2, 0.0, 0.0], "rpy": [0.0, 0.0, 0.0]})))


# ---- F17–F19 --------------------------------------------------------------------------------
def test_rotation_rate_f18_of_a_constant_spin():
    w, t = 0.7, 0.3
    R = rotation_z(w * t)
    c, s = np.cos(w * t), np.sin(w * t)
    R_dot = w * np.array([[-s, -c, 0], [c, -s, 0], [0, 0, 0]])
    assert np.allclose(angular_velocity_from_rotation_derivative(R, R_dot), [0.0, 0.0, w], rtol=0, atol=1e-15)


def test_point_velocity_f17_matches_differentiated_motion():
    P_BORG = lambda t: np.array([np.sin(t), t * t, 0.3 * t])            # noqa: E731
    R_AB = lambda t: rotation_z(0.7 * t) @ rotation_x(0.4 * t)           # noqa: E731
    Q_B = lambda t: np.array([np.cos(t), 0.5 * t, t ** 3])               # noqa: E731
    Q_A = lambda t: P_BORG(t) + R_AB(t) @ Q_B(t)                         # noqa: E731
    for t in (0.0, 0.4, 1.3):
        v = point_velocity(derivative(P_BORG, t), R_AB(t), derivative(Q_B, t), omega_of(R_AB, t), Q_B(t))
        assert np.allclose(v, derivative(Q_A, t), atol=1e-8)


def test_angular_velocity_addition_f19():
    R_AB = lambda t: rotation_z(0.7 * t) @ rotation_x(0.4 * t)           # noqa: E731
    R_BC = lambda t: rotation_x(-1.1 * t) @ rotation_z(0.2 + t * t)      # noqa: E731
    for t in (0.0, 0.5, 2.0):
        B_Omega_C = omega_of(R_BC, t)
        expected = omega_of(lambda s: R_AB(s) @ R_BC(s), t)
        A_Omega_C = add_angular_velocities(omega_of(R_AB, t), R_AB(t), B_Omega_C)
        assert np.allclose(A_Omega_C, expected, atol=1e-8)


# ---- F20, F21 -------------------------------------------------------------------------------
def test_single_steps_f20_f21():
    # {i+1} one metre along x_i, turned by phi about z: ^{i+1}v = Rz(phi)ᵀ (ω × P)
    phi, w = 0.6, 2.0
    T = np.eye(4)
    T[:3, :3], T[0, 3] = rotation_z(phi), 1.0
    omega, v = propagate_revolute(T, [0.0, 0.0, w], np.zeros(3), 0.5)
    assert np.allclose(omega, [0.0, 0.0, w + 0.5]) and np.allclose(v, rotation_z(-phi) @ [0.0, w, 0.0])
    omega, v = propagate_prismatic(T, [0.0, 0.0, w], np.zeros(3), 0.5)
    assert np.allclose(omega, [0.0, 0.0, w])
    assert np.allclose(v, rotation_z(-phi) @ [0.0, w, 0.0] + [0.0, 0.0, 0.5])


def test_craig_example_5_3_two_link_arm():
    # Craig 3rd ed., Example 5.3: ^3v_3 = [l1 s2 θ̇1, l1 c2 θ̇1 + l2 (θ̇1 + θ̇2), 0], ^3ω_3 = [0, 0, θ̇1 + θ̇2],
    # ^3J = [[l1 s2, 0], [l1 c2 + l2, l2]], ^0J = [[-l1 s1 - l2 s12, -l2 s12], [l1 c1 + l2 c12, l2 c12]].
    l1, l2 = 0.7, 0.45
    m = two_link(l1, l2)
    rng = np.random.default_rng(30)
    for q, qd in zip(rng.uniform(-3, 3, (50, 2)), rng.normal(size=(50, 2)), strict=True):
        s1, c1, s2, c2 = np.sin(q[0]), np.cos(q[0]), np.sin(q[1]), np.cos(q[1])
        s12, c12 = np.sin(q.sum()), np.cos(q.sum())
        lv = link_velocities(m, q, qd)
        assert np.allclose(lv.tool_v, [l1 * s2 * qd[0], l1 * c2 * qd[0] + l2 * qd.sum(), 0.0],
                           rtol=0, atol=1e-14)
        assert np.allclose(lv.tool_omega, [0.0, 0.0, qd.sum()], rtol=0, atol=1e-15)
        J3 = np.array([[l1 * s2, 0.0], [l1 * c2 + l2, l2]])
        J0 = np.array([[-l1 * s1 - l2 * s12, -l2 * s12], [l1 * c1 + l2 * c12, l2 * c12]])
        for J in (m.jacobian(q, "tool"), jacobian_from_propagation(m, q, "tool")):
            assert np.allclose(J[:2], J3, rtol=0, atol=1e-14)
        for J in (m.jacobian(q), jacobian_from_propagation(m, q)):
            assert np.allclose(J[:2], J0, rtol=0, atol=1e-14) and np.allclose(J[5], [1.0, 1.0])


def test_link_velocities_match_pinocchio(robot):
    pm = build_pinocchio_model(robot)
    data = pm.createData()
    ids = [pm.getFrameId(f"link_{i}") for i in range(robot.n + 1)]
    tool = pm.getFrameId("tool")
    rng = np.random.default_rng(31)
    for q in sample(robot, rng, 300):
        qd = rng.normal(size=robot.n)
        lv = link_velocities(robot, q, qd)
        pin.forwardKinematics(pm, data, q, qd)
        for i, fid in enumerate(ids):
            ref = pin.getFrameVelocity(pm, data, fid, pin.LOCAL)        # of the origin, in own axes
            assert np.abs(lv.v[i] - ref.linear).max() < 1e-12
            assert np.abs(lv.omega[i] - ref.angular).max() < 1e-12
        ref = pin.getFrameVelocity(pm, data, tool, pin.LOCAL)
        assert np.abs(lv.tool_v - ref.linear).max() < 1e-12
        assert np.abs(lv.tool_omega - ref.angular).max() < 1e-12


# ---- F22, F23 -------------------------------------------------------------------------------
def test_explicit_and_propagated_jacobians_agree(robot):
    rng = np.random.default_rng(32)
    frames = ["base", "tool", "station", "link_1", f"link_{robot.n - 1}"]
    tips = ["tool", "wrist", f"link_{robot.n - 1}", "link_1"]
    for q in sample(robot, rng, 25):
        for frame in frames:
            for tip in tips:
                explicit = robot.jacobian(q, frame=frame, tip=tip)
                assert np.abs(jacobian_from_propagation(robot, q, frame, tip) - explicit).max() < 1e-12
    Q = sample(robot, rng, 200)
    for frame in frames:
        batch = robot.jacobian_batch(Q, frame=frame)
        assert np.abs(batch[:20] - np.array([robot.jacobian(q, frame) for q in Q[:20]])).max() < 1e-13


def test_jacobian_in_link_frames_f23_matches_pinocchio_local(robot):
    pm = build_pinocchio_model(robot)
    data = pm.createData()
    rng = np.random.default_rng(33)
    for q in sample(robot, rng, 100):
        pin.computeJointJacobians(pm, data, q)
        pin.updateFramePlacements(pm, data)
        for k in range(1, robot.n + 1):
            J = pin.getFrameJacobian(pm, data, pm.getFrameId(f"link_{k}"), pin.LOCAL)
            assert np.abs(robot.jacobian(q, f"link_{k}", f"link_{k}") - J).max() < 1e-12
            R = robot.fk(q, f"link_{k}")[:3, :3].T      # ^k_0 R
            J0 = robot.jacobian(q, "base", f"link_{k}")
            assert np.allclose(np.vstack((R @ J0[:3], R @ J0[3:])), J, rtol=0, atol=1e-12)


def test_jacobian_times_rates_is_the_derivative_of_fk(robot):
    rng = np.random.default_rng(34)
    for q in sample(robot, rng, 20):
        qd = rng.normal(size=robot.n)
        v = derivative(lambda t, q=q, qd=qd: robot.fk(q + t * qd)[:3, 3], 0.0)
        omega = omega_of(lambda t, q=q, qd=qd: robot.fk(q + t * qd)[:3, :3], 0.0)
        assert np.allclose(robot.jacobian(q) @ qd, np.concatenate((v, omega)), atol=1e-8)


def test_link_velocities_reject_bad_rates(robot):
    with pytest.raises(ValueError, match="entries"):
        link_velocities(robot, np.zeros(robot.n), np.zeros(robot.n + 1))


# ---- manipulability, condition number, singularities ------------------------------------------
def test_manipulability_two_link_closed_form():
    # Yoshikawa, "Manipulability of robotic mechanisms", IJRR 4(2), 1985: w = l1 l2 |sin θ2|.
    l1, l2 = 0.7, 0.45
    m = two_link(l1, l2)
    for q in np.random.default_rng(35).uniform(-3, 3, (50, 2)):
        assert np.isclose(manipulability(m.jacobian(q)[:2]), l1 * l2 * abs(np.sin(q[1])), rtol=0,
                          atol=1e-14)


def test_manipulability_is_sqrt_det_in_the_right_form(robot):
    for q in sample(robot, np.random.default_rng(36), 20):
        J = robot.jacobian(q)
        form = J @ J.T if robot.n >= 6 else J.T @ J      # 6×6 for n ≥ 6, n×n for n < 6
        assert np.isclose(manipulability(J), np.sqrt(np.linalg.det(form)), rtol=1e-9, atol=1e-14)
        assert np.isclose(condition_number(J), np.linalg.cond(J), rtol=1e-9)


def test_wrist_singularity_of_the_puma_is_reported():
    m = RobotModel.from_yaml(ROBOTS / "puma560.yaml")
    q = np.array([0.3, -0.8, 0.5, 1.1, 0.0, -0.4])        # θ5 = 0: axes 4 and 6 line up
    report = singularity_report(m, q)
    assert report.near_singular and report.sigma_min < 1e-12 and report.condition_number > 1e12
    assert report.joints_involved == ("joint_4", "joint_6")
    assert np.allclose(np.abs(report.joint_direction), [0, 0, 0, np.sqrt(0.5), 0, np.sqrt(0.5)],
                       rtol=0, atol=1e-12)
    J = m.jacobian(q)
    assert np.abs(J @ report.joint_direction).max() < 1e-12          # that joint motion does nothing
    assert np.abs(J.T @ report.cartesian_direction).max() < 1e-12    # nothing moves the tool that way
    assert "NEAR-SINGULAR" in report.message and "joint_4" in report.message
    regular = singularity_report(m, np.array([0.3, -0.8, 0.5, 1.1, 0.9, -0.4]))
    assert not regular.near_singular and regular.message.startswith("regular")


def test_stretched_planar_arm_is_singular_and_length_scale_applies():
    m = RobotModel.from_yaml(ROBOTS / "planar_3r.yaml")
    report = singularity_report(m, np.zeros(3))
    assert report.near_singular and report.sigma_min < 1e-12
    assert np.abs(m.jacobian(np.zeros(3)) @ report.joint_direction).max() < 1e-12
    q = np.array([0.2, 0.9, -0.6])
    J = m.jacobian(q)
    J[:3] /= 0.25
    scaled = singularity_report(m, q, length_scale=0.25)
    assert np.allclose(scaled.singular_values, np.linalg.svd(J, compute_uv=False))
    with pytest.raises(ValueError, match="length_scale"):
        singularity_report(m, q, length_scale=0.0)
