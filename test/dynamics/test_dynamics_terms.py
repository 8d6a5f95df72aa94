"""The dynamics entry points no pure test called (found by mutation testing, docs/mutation.md):
``state_space_terms`` of each method, Lagrange's tool-wrench torques, Pinocchio's inverse
dynamics with a tool wrench and its Coriolis matrix, forward dynamics with a tool wrench or the
drives, single states against batches, the state names in errors — each against a second
formulation (Newton–Euler, Christoffel symbols, or inverse dynamics), on the PUMA 560 and the
Stanford arm (prismatic joint)."""
import numpy as np
import pytest
from robot_samples import ROBOTS

from arm_dynamics import (
    coriolis_torques,
    forward_dynamics,
    gravity_torques,
    inverse_dynamics,
    lagrange,
    pinocchio_backend,
    state_space_terms,
)
from arm_dynamics.actuator import armature_inertias, joint_friction_torques
from arm_dynamics.lagrange import coriolis_matrix, tool_wrench_torques
from arm_dynamics.pinocchio_backend import coriolis_matrix_pinocchio
from arm_kinematics import RobotModel

METHODS = ("newton_euler", "lagrange", "pinocchio")


@pytest.fixture(scope="module", params=["puma560", "stanford"])
def model(request):
    return RobotModel.from_yaml(ROBOTS / f"{request.param}.yaml")


def _states(model, seed, count=3):
    rng = np.random.default_rng(seed)
    return rng.uniform(-1.2, 1.2, (count, model.n))


def test_state_space_terms_of_every_method_rebuild_inverse_dynamics(model):
    """M q̈ + V + G of each method is Pinocchio's RNEA τ; G is the other methods' G."""
    q, qd, qdd = _states(model, 71)
    reference = inverse_dynamics(model, q, qd, qdd, method="pinocchio")
    G_newton_euler = gravity_torques(model, q)
    for method in METHODS:
        M, V, G = state_space_terms(model, q, qd, method=method)
        scale = np.abs(reference).max()
        np.testing.assert_allclose(M @ qdd + V + G, reference, rtol=1e-9, atol=1e-9 * scale)
        np.testing.assert_allclose(G, G_newton_euler, rtol=1e-9, atol=1e-9 * scale)
        np.testing.assert_allclose(V, coriolis_torques(model, q, qd, method="lagrange"), rtol=1e-8,
                                   atol=1e-9 * scale)
    with pytest.raises(ValueError, match="method"):
        state_space_terms(model, q, qd, method="euler")


def test_tool_wrench_torques_are_newton_euler_s_and_pinocchio_s(model):
    """τ(F) of Lagrange's Jᵀ F equals Newton–Euler's τ(q, 0, 0, F) − G and Pinocchio's RNEA with
    the wrench as an external force; batched with one wrench for every configuration."""
    rng = np.random.default_rng(72)
    Q = _states(model, 73, count=4)
    wrench_T = rng.uniform(-20.0, 20.0, 6)
    zeros = np.zeros(model.n)
    for q in Q:
        by_newton_euler = inverse_dynamics(model, q, zeros, zeros, tool_wrench=wrench_T)
        by_newton_euler -= gravity_torques(model, q)
        np.testing.assert_allclose(tool_wrench_torques(model, q, wrench_T), by_newton_euler,
                                   rtol=1e-9, atol=1e-9)
        qd, qdd = rng.uniform(-1.0, 1.0, (2, model.n))
        by_pinocchio = inverse_dynamics(model, q, qd, qdd, method="pinocchio", tool_wrench=wrench_T)
        np.testing.assert_allclose(by_pinocchio, inverse_dynamics(model, q, qd, qdd, tool_wrench=wrench_T),
                                   rtol=1e-9, atol=1e-9)
    batch = tool_wrench_torques(model, Q, wrench_T)
    assert batch.shape == (4, model.n)
    np.testing.assert_allclose(batch[2], tool_wrench_torques(model, Q[2], wrench_T), rtol=1e-12, atol=1e-12)


def test_pinocchio_coriolis_matrix_is_the_christoffel_one(model):
    """C(q, q̇) of ``computeCoriolisMatrix`` equals the Christoffel-symbol C of the Lagrangian
    formulation, and C q̇ is Newton–Euler's V; batched too."""
    Q, QD = _states(model, 74, count=3), _states(model, 75, count=3)
    C = coriolis_matrix_pinocchio(model, Q, QD)
    assert C.shape == (3, model.n, model.n)
    np.testing.assert_allclose(C, coriolis_matrix(model, Q, QD), rtol=1e-8, atol=1e-9)
    single = coriolis_matrix_pinocchio(model, Q[1], QD[1])
    np.testing.assert_allclose(single, C[1], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(single @ QD[1], coriolis_torques(model, Q[1], QD[1]), rtol=1e-8, atol=1e-9)


BACKEND_FUNCTIONS = [(pinocchio_backend.inverse_dynamics_pinocchio, ("q", "qd", "qdd")),
                     (pinocchio_backend.mass_matrix_pinocchio, ("q",)),
                     (pinocchio_backend.gravity_torques_pinocchio, ("q",)),
                     (pinocchio_backend.bias_torques_pinocchio, ("q", "qd")),
                     (pinocchio_backend.coriolis_torques_pinocchio, ("q", "qd")),
                     (pinocchio_backend.coriolis_matrix_pinocchio, ("q", "qd")),
                     (pinocchio_backend.forward_dynamics_pinocchio, ("q", "qd", "tau")),
                     (lagrange.mass_matrix_lagrange, ("q",)), (lagrange.gravity_torques_lagrange, ("q",)),
                     (lagrange.link_com_jacobians, ("q",)), (lagrange.mass_matrix_derivatives, ("q",)),
                     (lagrange.christoffel_symbols, ("q",)), (lagrange.coriolis_matrix, ("q", "qd")),
                     (lagrange.kinetic_energy, ("q", "qd")), (lagrange.state_space_terms, ("q", "qd"))]
BACKEND_CASES = [(f, names, i) for f, names in BACKEND_FUNCTIONS for i in range(len(names))]


@pytest.mark.parametrize("function, names, index", BACKEND_CASES,
                         ids=[f"{f.__name__}-{names[i]}" for f, names, i in BACKEND_CASES])
def test_a_state_of_the_wrong_size_is_named(function, names, index):
    puma = RobotModel.from_yaml(ROBOTS / "puma560.yaml")
    states = [np.zeros(6)] * len(names)
    states[index] = np.zeros(5)
    with pytest.raises(ValueError, match=rf"^{names[index]} must have shape \(6,\) or \(N, 6\)"):
        function(puma, *states)


def test_one_state_is_the_row_of_a_batch(model):
    """Every Pinocchio and Lagrange term of one state equals that state's row of a batch."""
    Q, QD = _states(model, 76, count=3), _states(model, 77, count=3)
    for function, names in BACKEND_FUNCTIONS:
        if function is lagrange.link_com_jacobians:
            continue                                  # one configuration only, by design
        arguments = [Q, QD, QD][:len(names)]
        batch = function(model, *arguments)
        single = function(model, *[a[1] for a in arguments])
        for b, s in zip(batch if isinstance(batch, tuple) else (batch,),
                        single if isinstance(single, tuple) else (single,), strict=True):
            np.testing.assert_allclose(s, b[1], rtol=1e-10, atol=1e-10, err_msg=function.__name__)


def test_forward_dynamics_with_a_tool_wrench_and_drives_inverts_inverse_dynamics(model):
    """q̈ of every method, with one tool wrench for all states or one each, batched or not, and
    with the drives (F50), gives back τ through Newton–Euler's inverse dynamics."""
    rng = np.random.default_rng(78)
    Q, QD, TAU = _states(model, 79, 4), _states(model, 80, 4), 5.0 * _states(model, 81, 4)
    W = rng.uniform(-10.0, 10.0, (4, 6))
    armature = np.diag(armature_inertias(model))
    for method in METHODS:
        for wrench in (W[0], W):
            QDD = forward_dynamics(model, Q, QD, TAU, method=method, tool_wrench=wrench)
            back = inverse_dynamics(model, Q, QD, QDD, tool_wrench=np.broadcast_to(wrench, (4, 6)))
            np.testing.assert_allclose(back, TAU, rtol=1e-8, atol=1e-8, err_msg=method)
        single = forward_dynamics(model, Q[1], QD[1], TAU[1], method=method, tool_wrench=W[1])
        np.testing.assert_allclose(single, QDD[1], rtol=1e-9, atol=1e-9, err_msg=method)
        qdd = forward_dynamics(model, Q[2], QD[2], TAU[2], method=method, actuators=True)
        back = inverse_dynamics(model, Q[2], QD[2], qdd) + armature @ qdd
        back += joint_friction_torques(model, QD[2])
        np.testing.assert_allclose(back, TAU[2], rtol=1e-8, atol=1e-8, err_msg=method)
