"""Own Newton–Euler and Lagrange against Pinocchio (the independent referee), robot by robot.

Agreement is "relative": per state, max |own − Pinocchio| ≤ 1e-9 · max |Pinocchio| + 1e-12 (the
absolute floor only matters where a term vanishes, e.g. V at rest). Every robot file in
config/robots/ with inertial data is checked on 1,000 seeded random states; so are seeded random
robots of both DH conventions with prismatic joints, and the UR5 URDF.
"""
import pathlib

import numpy as np
import pinocchio as pin
import pytest
import yaml

from arm_dynamics import (
    coriolis_torques,
    forward_dynamics,
    gravity_torques,
    inverse_dynamics,
    mass_matrix,
)
from arm_dynamics.actuator import armature_inertias, joint_friction_torques
from arm_dynamics.lagrange import coriolis_matrix, inverse_dynamics_lagrange, state_space_terms
from arm_dynamics.pinocchio_backend import pinocchio_model_data
from arm_kinematics import RobotModel

ROOT = pathlib.Path(__file__).resolve().parents[2]
ROBOT_FILES = sorted((ROOT / "config" / "robots").glob("*.yaml"))
URDF = ROOT / "config" / "robots" / "ur5.urdf"
STATES = 1000


# ---- helpers shared with test_lagrange.py -------------------------------------------------------


def assert_relative(actual, expected, what, rtol=1e-9, atol=1e-12):
    """Per state (leading axis): max|actual − expected| ≤ rtol · max|expected| + atol."""
    actual, expected = np.asarray(actual, dtype=float), np.asarray(expected, dtype=float)
    assert actual.shape == expected.shape, f"{what}: shape {actual.shape} != {expected.shape}"
    a = actual.reshape(actual.shape[0], -1)
    e = expected.reshape(expected.shape[0], -1)
    error = np.abs(a - e).max(axis=1)
    scale = np.abs(e).max(axis=1)
    bad = error > rtol * scale + atol
    worst = int(np.argmax(error / (scale + atol)))
    assert not bad.any(), (f"{what}: {bad.sum()} of {len(bad)} states disagree; worst relative error "
                           f"{error[worst] / (scale[worst] + atol):.3g} at state {worst}")


def random_states(model, rng, count):
    """q, q̇, q̈ uniform within the limits (finite stand-ins where a URDF states none)."""
    lower = np.where(np.isfinite(model.lower), model.lower, -np.pi)
    upper = np.where(np.isfinite(model.upper), model.upper, np.pi)
    v = np.where(np.isfinite(model.velocity_limits), model.velocity_limits, 3.0)
    a = np.where(np.isfinite(model.acceleration_limits), model.acceleration_limits, 10.0)
    q = rng.uniform(lower, upper, (count, model.n))
    return q, rng.uniform(-v, v, (count, model.n)), rng.uniform(-a, a, (count, model.n))


def random_rotation(rng):
    Q, R = np.linalg.qr(rng.normal(size=(3, 3)))
    Q = Q * np.sign(np.diag(R))
    return Q if np.linalg.det(Q) > 0 else -Q


URDF_ORDER = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))     # ixx iyy izz ixy ixz iyz


def random_robot(tmp_path, seed, convention):
    """A seeded random serial arm as a robot YAML: random DH rows (α often 0 or ±π/2), ~30 %
    prismatic joints, box-shaped links at random COMs and orientations, actuators, a station
    pose that tilts gravity in {B}, and a tool offset."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 7))
    joints = []
    for i in range(n):
        prismatic = i > 0 and rng.random() < 0.3
        alpha = [0.0, np.pi / 2, -np.pi / 2, float(rng.uniform(-np.pi, np.pi))][int(rng.integers(4))]
        a, b, c = rng.uniform(0.05, 0.5, 3).tolist()
        mass = float(rng.uniform(0.5, 5.0))
        R = random_rotation(rng)
        I = R @ np.diag(mass / 12 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])) @ R.T
        lower, upper = (-0.5, 0.5) if prismatic else (-np.pi, np.pi)
        joints.append({
            "name": f"joint_{i + 1}", "type": "prismatic" if prismatic else "revolute",
            "alpha": alpha, "a": float(rng.uniform(-0.5, 0.5)), "d": float(rng.uniform(-0.5, 0.5)),
            "theta": float(rng.uniform(-np.pi, np.pi)),
            "limits": {"lower": lower, "upper": upper, "velocity": 2.0, "acceleration": 5.0,
                       "jerk": 50.0, "effort": 100.0},
            "inertial": {"mass": mass, "com": rng.uniform(-0.2, 0.2, 3).tolist(),
                         "inertia": [float(I[r, c]) for r, c in URDF_ORDER]},
            "actuator": {"gear_ratio": float(rng.uniform(10, 100)),
                         "rotor_inertia": float(rng.uniform(1e-6, 1e-4)),
                         "rotor_damping": float(rng.uniform(0, 1e-4)),
                         "viscous_friction": float(rng.uniform(0, 0.5)),
                         "coulomb_friction": float(rng.uniform(0, 0.5))},
        })
    tree = {"name": f"random_{convention}_{seed}", "dh_convention": convention,
            "station": {"xyz": rng.uniform(-1, 1, 3).tolist(),
                        "rpy": rng.uniform(-np.pi, np.pi, 3).tolist()},
            "tool": {"xyz": rng.uniform(-0.2, 0.2, 3).tolist(),
                     "rpy": rng.uniform(-np.pi, np.pi, 3).tolist()},
            "joints": joints}
    path = tmp_path / f"{tree['name']}.yaml"
    path.write_text(yaml.safe_dump(tree))
    return RobotModel.from_yaml(path)


def pinocchio_reference(model, Q, QD, QDD, W=None):
    """(τ, M, G, V) by Pinocchio: rnea (fext for the tool wrench), crba, gravity, nle − G."""
    pin_model, data = pinocchio_model_data(model, fresh=True)
    tool = pin.SE3(model.post[-1] @ model.N_T_T)            # {T} in the last joint's frame
    tau, M, G, V = [], [], [], []
    for k in range(len(Q)):
        if W is None:
            tau.append(pin.rnea(pin_model, data, Q[k], QD[k], QDD[k]).copy())
        else:
            fext = pin.StdVec_Force()
            for _ in range(pin_model.njoints):
                fext.append(pin.Force.Zero())
            # the environment pushes on the tool with minus the wrench the tool exerts
            fext[pin_model.njoints - 1] = -tool.act(pin.Force(W[k, :3], W[k, 3:]))
            tau.append(pin.rnea(pin_model, data, Q[k], QD[k], QDD[k], fext).copy())
        upper = np.triu(pin.crba(pin_model, data, Q[k]))
        M.append(upper + np.triu(upper, 1).T)
        G.append(pin.computeGeneralizedGravity(pin_model, data, Q[k]).copy())
        V.append(pin.nonLinearEffects(pin_model, data, Q[k], QD[k]) - G[-1])
    return np.array(tau), np.array(M), np.array(G), np.array(V)


# ---- every robot file ---------------------------------------------------------------------------


@pytest.fixture(scope="module", params=ROBOT_FILES, ids=[p.stem for p in ROBOT_FILES])
def robot_case(request):
    model = RobotModel.from_yaml(request.param)
    # every shipped robot file carries link inertias: one without would drop these checks
    assert any(j.inertial is not None for j in model.joints), f"{request.param.name} has no inertial data"
    rng = np.random.default_rng(20240605)
    Q, QD, QDD = random_states(model, rng, STATES)
    return model, Q, QD, QDD, pinocchio_reference(model, Q, QD, QDD)


def test_newton_euler_matches_pinocchio(robot_case):
    model, Q, QD, QDD, (tau, M, G, V) = robot_case
    assert_relative(inverse_dynamics(model, Q, QD, QDD), tau, "NE τ (batch)")
    single = np.array([inverse_dynamics(model, Q[k], QD[k], QDD[k]) for k in range(STATES)])
    assert_relative(single, tau, "NE τ (one call per state)")
    assert_relative(mass_matrix(model, Q), M, "NE M")
    assert_relative(gravity_torques(model, Q), G, "NE G")
    assert_relative(coriolis_torques(model, Q, QD), V, "NE V")


def test_lagrange_matches_pinocchio(robot_case):
    model, Q, QD, QDD, (tau, M, G, V) = robot_case
    M_l, V_l, G_l = state_space_terms(model, Q, QD)
    assert_relative(M_l, M, "Lagrange M")
    assert_relative(V_l, V, "Lagrange V")
    assert_relative(G_l, G, "Lagrange G")
    assert_relative(inverse_dynamics_lagrange(model, Q, QD, QDD), tau, "Lagrange τ")


def test_public_pinocchio_method_matches_the_referee(robot_case):
    model, Q, QD, QDD, (tau, M, G, V) = robot_case
    k = slice(0, 50)
    assert_relative(inverse_dynamics(model, Q[k], QD[k], QDD[k], method="pinocchio"), tau[k], "pin τ")
    assert_relative(mass_matrix(model, Q[k], method="pinocchio"), M[k], "pin M")
    assert_relative(coriolis_torques(model, Q[k], QD[k], method="pinocchio"), V[k], "pin V")


def test_tool_wrench_matches_pinocchio_external_force(robot_case):
    model, Q, QD, QDD, _ = robot_case
    W = np.random.default_rng(7).uniform(-20, 20, (200, 6))
    tau, _, _, _ = pinocchio_reference(model, Q[:200], QD[:200], QDD[:200], W)
    assert_relative(inverse_dynamics(model, Q[:200], QD[:200], QDD[:200], tool_wrench=W), tau,
                    "NE τ + wrench")
    assert_relative(inverse_dynamics(model, Q[:200], QD[:200], QDD[:200], method="lagrange", tool_wrench=W),
                    tau, "Lagrange τ + wrench")


def test_coriolis_matrix_of_christoffel_symbols_matches_pinocchio(robot_case):
    model, Q, QD, _, _ = robot_case
    pin_model, data = pinocchio_model_data(model, fresh=True)
    reference = np.array([pin.computeCoriolisMatrix(pin_model, data, Q[k], QD[k]) for k in range(100)])
    assert_relative(coriolis_matrix(model, Q[:100], QD[:100]), reference, "C(q, q̇)")


def test_forward_dynamics_matches_aba(robot_case):
    model, Q, QD, QDD, (tau, _, _, _) = robot_case
    pin_model, data = pinocchio_model_data(model, fresh=True)
    reference = np.array([pin.aba(pin_model, data, Q[k], QD[k], tau[k]) for k in range(200)])
    for method in ("newton_euler", "lagrange", "pinocchio"):
        qdd = forward_dynamics(model, Q[:200], QD[:200], tau[:200], method=method)
        assert_relative(qdd, reference, f"forward dynamics ({method})", rtol=1e-8)
    # and ABA answers the q̈ the states were drawn with (inverse ∘ forward = identity)
    assert_relative(reference, QDD[:200], "ABA(RNEA(q̈))", rtol=1e-8)


def test_forward_dynamics_with_actuators_matches_aba_with_armature(robot_case):
    model, Q, QD, _, (tau, _, _, _) = robot_case
    pin_model, data = pinocchio_model_data(model, with_armature=True, fresh=True)
    assert np.allclose(pin_model.armature, armature_inertias(model))
    friction = joint_friction_torques(model, QD[:100])
    reference = np.array([pin.aba(pin_model, data, Q[k], QD[k], tau[k] - friction[k]) for k in range(100)])
    for method in ("newton_euler", "lagrange", "pinocchio"):
        qdd = forward_dynamics(model, Q[:100], QD[:100], tau[:100], method=method, actuators=True)
        assert_relative(qdd, reference, f"forward dynamics with actuators ({method})", rtol=1e-8)


# ---- seeded random robots: both conventions, prismatic joints, tilted gravity ------------------


@pytest.mark.parametrize("convention", ["modified", "standard"])
@pytest.mark.parametrize("seed", range(6))
def test_random_robots_agree(tmp_path, convention, seed):
    model = random_robot(tmp_path, seed, convention)
    rng = np.random.default_rng(seed + 100)
    Q, QD, QDD = random_states(model, rng, 200)
    W = rng.uniform(-10, 10, (200, 6))
    tau, M, G, V = pinocchio_reference(model, Q, QD, QDD, W)
    assert_relative(inverse_dynamics(model, Q, QD, QDD, tool_wrench=W), tau, "NE τ")
    assert_relative(inverse_dynamics(model, Q, QD, QDD, method="lagrange", tool_wrench=W), tau, "Lagrange τ")
    assert_relative(mass_matrix(model, Q), M, "NE M")
    M_l, V_l, G_l = state_space_terms(model, Q, QD)
    assert_relative(M_l, M, "Lagrange M")
    assert_relative(V_l, V, "Lagrange V")
    assert_relative(G_l, G, "Lagrange G")
    assert_relative(gravity_torques(model, Q), G, "NE G")
    assert_relative(coriolis_torques(model, Q, QD), V, "NE V")


def test_random_robots_include_prismatic_joints_and_tilted_gravity(tmp_path):
    # The sample above must exercise what it claims to.
    models = [random_robot(tmp_path, s, c) for s in range(6) for c in ("modified", "standard")]
    assert sum((~m.is_revolute).sum() for m in models) >= 4
    assert all(abs(m.gravity_B[2]) < 9.80 for m in models)


# ---- a URDF robot -----------------------------------------------------------------------------


def test_urdf_robot_agrees():
    model = RobotModel.from_urdf(str(URDF))
    rng = np.random.default_rng(5)
    Q, QD, QDD = random_states(model, rng, STATES)
    tau, M, G, V = pinocchio_reference(model, Q, QD, QDD)
    assert_relative(inverse_dynamics(model, Q, QD, QDD), tau, "URDF NE τ")
    assert_relative(mass_matrix(model, Q), M, "URDF NE M")
    assert_relative(gravity_torques(model, Q), G, "URDF NE G")
    assert_relative(coriolis_torques(model, Q, QD), V, "URDF NE V")
    M_l, V_l, G_l = state_space_terms(model, Q, QD)
    assert_relative(M_l, M, "URDF Lagrange M")
    assert_relative(V_l, V, "URDF Lagrange V")
    assert_relative(G_l, G, "URDF Lagrange G")


def test_urdf_and_yaml_ur5_have_the_same_dynamics():
    # ur5.urdf states it is ur5.yaml up to constant frames with the same q: τ must match.
    yaml_file = ROOT / "config" / "robots" / "ur5.yaml"
    urdf, dh = RobotModel.from_urdf(str(URDF)), RobotModel.from_yaml(yaml_file)
    np.testing.assert_allclose(urdf.gravity_B, dh.gravity_B)   # the same gravity in both bases
    Q, QD, QDD = random_states(dh, np.random.default_rng(9), 200)
    assert_relative(inverse_dynamics(urdf, Q, QD, QDD), inverse_dynamics(dh, Q, QD, QDD), "UR5 URDF vs YAML",
                    rtol=1e-6)
