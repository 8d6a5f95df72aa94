"""Iterative Newton–Euler (F31–F35) against textbook closed forms, statics and itself.

References: Craig, *Introduction to Robotics* 3rd ed., Example 6.7 (planar 2R arm with point masses
at the link ends; τ printed in closed form), the polar RP arm's Lagrange equations (derived by hand
below, the prismatic joint's Coriolis term 2 m d ḋ θ̇ included), τ = Jᵀ F of the kinematics
package's Jacobian (F25), and the same physical arm described in both DH conventions.
"""
import pathlib

import numpy as np
import pytest
import yaml

from arm_dynamics import forward_dynamics, gravity_torques, inverse_dynamics, mass_matrix
from arm_dynamics.newton_euler import (
    inverse_dynamics_newton_euler,
    newton_euler_data,
    newton_euler_recursion,
)
from arm_kinematics import RobotModel

ROOT = pathlib.Path(__file__).resolve().parents[2]
PLANAR_3R = ROOT / "config" / "robots" / "planar_3r.yaml"
G0 = 9.81
LIMITS = {"lower": -3.0, "upper": 3.0, "velocity": 2.0, "acceleration": 5.0, "jerk": 50.0, "effort": 100.0}


def write_robot(tmp_path, name, convention, joints, gravity=(0.0, -G0, 0.0)):
    tree = {"name": name, "dh_convention": convention, "gravity": [float(g) for g in gravity],
            "joints": joints}
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(tree))
    return RobotModel.from_yaml(path)


def joint(name, kind="revolute", alpha=0.0, a=0.0, d=0.0, mass=1.0, com=(0.0, 0.0, 0.0), inertia=(0,) * 6):
    return {"name": name, "type": kind, "alpha": alpha, "a": a, "d": d, "theta": 0.0, "limits": dict(LIMITS),
            "inertial": {"mass": mass, "com": list(com), "inertia": [float(x) for x in inertia]}}


# ---- Craig Example 6.7 ------------------------------------------------------------------------

L1, L2, M1, M2 = 0.7, 0.45, 3.0, 1.8


def craig_example_6_7_model(tmp_path):
    """Point masses m1, m2 at the distal ends of links l1, l2 (zero inertia tensors); gravity −g Ŷ0."""
    return write_robot(tmp_path, "craig_6_7", "modified", [
        joint("joint_1", mass=M1, com=(L1, 0.0, 0.0)),
        joint("joint_2", a=L1, mass=M2, com=(L2, 0.0, 0.0)),
    ])


def craig_example_6_7_torques(q, qd, qdd):
    """Craig 3rd ed. Example 6.7, the closed form printed after the recursion."""
    (t1, t2), (d1, d2), (a1, a2) = q, qd, qdd
    c1, c2, s2, c12 = np.cos(t1), np.cos(t2), np.sin(t2), np.cos(t1 + t2)
    tau1 = (M2 * L2 ** 2 * (a1 + a2) + M2 * L1 * L2 * c2 * (2 * a1 + a2) + (M1 + M2) * L1 ** 2 * a1
            - M2 * L1 * L2 * s2 * d2 ** 2 - 2 * M2 * L1 * L2 * s2 * d1 * d2
            + M2 * L2 * G0 * c12 + (M1 + M2) * L1 * G0 * c1)
    tau2 = (M2 * L1 * L2 * c2 * a1 + M2 * L1 * L2 * s2 * d1 ** 2 + M2 * L2 * G0 * c12
            + M2 * L2 ** 2 * (a1 + a2))
    return np.array([tau1, tau2])


@pytest.mark.parametrize("method", ["newton_euler", "lagrange", "pinocchio"])
def test_craig_example_6_7_two_link_arm(tmp_path, method):
    model = craig_example_6_7_model(tmp_path)
    rng = np.random.default_rng(67)
    for _ in range(200):
        q, qd, qdd = rng.uniform(-3, 3, (3, 2))
        expected = craig_example_6_7_torques(q, qd, qdd)
        tau = inverse_dynamics(model, q, qd, qdd, method=method)
        np.testing.assert_allclose(tau, expected, rtol=1e-12, atol=1e-12 * np.abs(expected).max())


# ---- a prismatic joint: the polar RP arm ----------------------------------------------------

I1, M_SLIDER = 0.3, 2.5


def polar_rp_model(tmp_path, convention):
    """Joint 1 turns about Z0; joint 2 slides radially (d = q2) at the angle φ = θ1 + π/2 in the
    vertical x-y plane. Link 1: isotropic inertia I1 on the axis; link 2: a point mass at the slider."""
    hub = joint("joint_1", mass=1.0, inertia=(I1, I1, I1, 0, 0, 0))
    if convention == "modified":      # Ẑ2 = Rx(−π/2) Ẑ1 = Ŷ1
        joints = [hub, joint("joint_2", "prismatic", alpha=-np.pi / 2, mass=M_SLIDER)]
    else:                             # joint 2 slides along Ẑ1 = Rz(θ1) Rx(−π/2) Ẑ = Ŷ1 as well
        hub["alpha"] = -np.pi / 2
        joints = [hub, joint("joint_2", "prismatic", mass=M_SLIDER)]
    for j in joints:
        j["limits"]["lower"], j["limits"]["upper"] = -3.0, 3.0
    return write_robot(tmp_path, f"polar_rp_{convention}", convention, joints)


def polar_rp_torques(q, qd, qdd):
    """L = ½ (I1 + m d²) θ̇² + ½ m ḋ² − m g d sin φ, φ = θ + π/2 (so sin φ = cos θ):
    τ1 = (I1 + m d²) θ̈ + 2 m d ḋ θ̇ − m g d sin θ,  f2 = m d̈ − m d θ̇² + m g cos θ."""
    (t, d), (td, dd), (tdd, ddd) = q, qd, qdd
    tau1 = (I1 + M_SLIDER * d * d) * tdd + 2 * M_SLIDER * d * dd * td - M_SLIDER * G0 * d * np.sin(t)
    f2 = M_SLIDER * ddd - M_SLIDER * d * td ** 2 + M_SLIDER * G0 * np.cos(t)
    return np.array([tau1, f2])


@pytest.mark.parametrize("convention", ["modified", "standard"])
def test_prismatic_joint_polar_arm_closed_form(tmp_path, convention):
    model = polar_rp_model(tmp_path, convention)
    rng = np.random.default_rng(33)
    for _ in range(200):
        q, qd, qdd = rng.uniform(-2, 2, (3, 2))
        expected = polar_rp_torques(q, qd, qdd)
        tau = inverse_dynamics(model, q, qd, qdd)
        np.testing.assert_allclose(tau, expected, rtol=1e-12, atol=1e-12 * np.abs(expected).max())


# ---- both DH conventions describe one arm ------------------------------------------------------


def test_standard_dh_description_of_the_planar_3r_gives_the_same_torques(tmp_path):
    # Standard DH puts link frame {i} at the distal joint, so a_i = the link's length and the COM
    # sits a_i behind it; the joint values are the same angles.
    modified = RobotModel.from_yaml(PLANAR_3R)
    rows = yaml.safe_load(PLANAR_3R.read_text())["joints"]
    lengths = [rows[1]["a"], rows[2]["a"], 0.0]
    joints = []
    for row, a in zip(rows, lengths, strict=True):
        com = row["inertial"]["com"]
        joints.append(joint(row["name"], a=a, mass=row["inertial"]["mass"], com=(com[0] - a, com[1], com[2]),
                            inertia=row["inertial"]["inertia"]))
    standard = write_robot(tmp_path, "planar_3r_standard", "standard", joints,
                           gravity=modified.gravity_B.tolist())
    rng = np.random.default_rng(3)
    Q, QD, QDD = rng.uniform(-2.5, 2.5, (3, 500, 3))
    np.testing.assert_allclose(inverse_dynamics(standard, Q, QD, QDD), inverse_dynamics(modified, Q, QD, QDD),
                               rtol=1e-12, atol=1e-12)


# ---- tool wrench: τ = Jᵀ F (F25, the kinematics package's Jacobian) -----------------------------


@pytest.mark.parametrize("robot", ["planar_3r", "puma560", "stanford"])
def test_tool_wrench_adds_jacobian_transpose_torques(robot):
    path = ROOT / "config" / "robots" / f"{robot}.yaml"
    model = RobotModel.from_yaml(path)
    rng = np.random.default_rng(25)
    for _ in range(50):
        q = rng.uniform(np.maximum(model.lower, -3), np.minimum(model.upper, 3))
        qd, qdd, wrench = rng.normal(size=model.n), rng.normal(size=model.n), rng.normal(size=6) * 10
        J_T = model.jacobian(q, frame="tool", tip="tool")       # rows [v; ω] in {T}
        expected = inverse_dynamics(model, q, qd, qdd) + J_T.T @ wrench
        tau = inverse_dynamics(model, q, qd, qdd, tool_wrench=wrench)
        np.testing.assert_allclose(tau, expected, rtol=1e-12, atol=1e-12 * np.abs(expected).max())


# ---- the compiled path is the recursion ------------------------------------------------------


@pytest.mark.parametrize("robot", ["planar_3r", "puma560", "stanford", "panda"])
def test_compiled_code_equals_the_recursion_run_on_floats(robot):
    path = ROOT / "config" / "robots" / f"{robot}.yaml"
    model = RobotModel.from_yaml(path)
    data = newton_euler_data(model)
    assert newton_euler_data(model) is data                     # constants gathered once per model
    rng = np.random.default_rng(1)
    for _ in range(20):
        q, qd, qdd = rng.uniform(-1, 1, (3, model.n))
        w = rng.normal(size=6)
        direct = newton_euler_recursion(data, np.cos(q).tolist(), np.sin(q).tolist(), q.tolist(),
                                        qd.tolist(), qdd.tolist(), model.gravity_B.tolist(),
                                        w[:3].tolist(), w[3:].tolist())
        compiled = inverse_dynamics_newton_euler(model, q, qd, qdd, tool_wrench=w)
        # the trace only drops ×1, +0 and ×0 of finite numbers: the floats must agree to the last bit
        # (up to the sign of a zero, which changes nothing)
        np.testing.assert_array_equal(compiled, np.array(direct))


def test_batch_and_single_calls_agree():
    model = RobotModel.from_yaml(PLANAR_3R)
    rng = np.random.default_rng(2)
    Q, QD, QDD = rng.uniform(-2, 2, (3, 100, 3))
    batch = inverse_dynamics(model, Q, QD, QDD)
    single = np.array([inverse_dynamics(model, Q[k], QD[k], QDD[k]) for k in range(100)])
    np.testing.assert_array_equal(batch, single)
    M = mass_matrix(model, Q)
    np.testing.assert_array_equal(M, M.transpose(0, 2, 1))
    np.testing.assert_array_equal(M[17], mass_matrix(model, Q[17]))


def test_gravity_only_and_inverse_of_forward():
    model = RobotModel.from_yaml(PLANAR_3R)
    q = np.array([0.3, -0.4, 1.1])
    np.testing.assert_array_equal(gravity_torques(model, q),
                                  inverse_dynamics(model, q, np.zeros(3), np.zeros(3)))
    qd, tau = np.array([0.5, -1.0, 2.0]), np.array([3.0, -1.0, 0.2])
    qdd = forward_dynamics(model, q, qd, tau)
    np.testing.assert_allclose(inverse_dynamics(model, q, qd, qdd), tau, rtol=1e-12, atol=1e-12)


# ---- bad input ----------------------------------------------------------------------------------


@pytest.mark.parametrize("call, message", [
    (lambda m: inverse_dynamics(m, [0.0, 0.0], [0.0] * 3, [0.0] * 3), "q must have shape"),
    (lambda m: inverse_dynamics(m, [0.0] * 3, [0.0, np.nan, 0.0], [0.0] * 3), "qd has entries that are not"),
    (lambda m: inverse_dynamics(m, [0.0] * 3, [0.0] * 3, [np.inf] * 3), "qdd has entries that are not"),
    (lambda m: inverse_dynamics(m, np.zeros((4, 3)), np.zeros((5, 3)), np.zeros((4, 3))), "same shape"),
    (lambda m: inverse_dynamics(m, [0.0] * 3, [0.0] * 3, [0.0] * 3, tool_wrench=[1.0, 2.0]), "tool_wrench"),
    (lambda m: inverse_dynamics(m, [0.0] * 3, [0.0] * 3, [0.0] * 3, method="euler"), "method must be one of"),
    (lambda m: mass_matrix(m, "abc"), "q must be an array"),
    (lambda m: forward_dynamics(m, [0.0] * 3, [0.0] * 3, [0.0] * 4), "tau must have shape"),
])
def test_bad_input_raises_value_error_naming_the_argument(call, message):
    model = RobotModel.from_yaml(PLANAR_3R)
    with pytest.raises(ValueError, match=message):
        call(model)
