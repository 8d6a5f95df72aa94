"""dynamics_server as a real process: /compute_dynamics by every method, and bad input."""
import numpy as np
import pinocchio as pin
import pytest
from arm_interfaces.msg import ErrorCode
from arm_interfaces.srv import ComputeDynamics
from geometry_msgs.msg import Wrench

from arm_kinematics import RobotModel
from arm_kinematics.pinocchio_model import build_pinocchio_model


@pytest.fixture
def dynamics(ros, robot_path):
    path = robot_path("puma560")
    ros.start("dynamics_server", {"robot": path})
    model = RobotModel.from_yaml(path)
    return model, ros.node.create_client(ComputeDynamics, "/compute_dynamics")


def test_every_method_matches_pinocchio(ros, dynamics):
    model, client = dynamics
    rng = np.random.default_rng(5)
    q, qd, qdd = rng.uniform(-1, 1, (3, model.n))
    pm = build_pinocchio_model(model)
    pd = pm.createData()
    tau_ref = pin.rnea(pm, pd, q, qd, qdd)
    M_ref = pin.crba(pm, pd, q)
    M_ref = np.triu(M_ref) + np.triu(M_ref, 1).T
    G_ref = pin.computeGeneralizedGravity(pm, pd, q)
    for method in ("newton_euler", "lagrange", "pinocchio"):
        r = ros.call(client, ComputeDynamics.Request(position=q.tolist(), velocity=qd.tolist(),
                                                     acceleration=qdd.tolist(), method=method,
                                                     compute_terms=True))
        assert r.error_code.val == ErrorCode.SUCCESS, r.message
        np.testing.assert_allclose(r.effort, tau_ref, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(np.reshape(r.mass_matrix, (6, 6)), M_ref, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(r.gravity_terms, G_ref, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(np.array(r.velocity_terms) + G_ref, pin.rnea(pm, pd, q, qd, 0 * q),
                                   rtol=1e-9, atol=1e-9)


def test_forward_mode_inverts_inverse_mode_and_order_is_by_name(ros, dynamics):
    model, client = dynamics
    q = np.array([0.1, -0.4, 0.3, 0.2, -0.5, 0.6])
    tau = np.array([5.0, -20.0, 3.0, 0.2, 0.1, -0.05])
    r = ros.call(client, ComputeDynamics.Request(position=q.tolist(), effort=tau.tolist(), mode="forward"))
    assert r.error_code.val == ErrorCode.SUCCESS, r.message
    qdd = np.array(r.acceleration)
    back = ros.call(client, ComputeDynamics.Request(position=q.tolist(), acceleration=qdd.tolist()))
    np.testing.assert_allclose(back.effort, tau, rtol=1e-9, atol=1e-9)
    reversed_names = model.joint_names[::-1]
    r2 = ros.call(client, ComputeDynamics.Request(joint_names=reversed_names, position=q[::-1].tolist(),
                                                  acceleration=qdd[::-1].tolist()))
    assert r2.joint_names == reversed_names
    np.testing.assert_allclose(r2.effort, tau[::-1], rtol=1e-9, atol=1e-9)


def test_tool_wrench_adds_jacobian_transpose_times_the_wrench(ros, dynamics):
    model, client = dynamics
    q = np.array([0.2, -0.3, 0.4, 0.1, 0.5, -0.2])
    base = ros.call(client, ComputeDynamics.Request(position=q.tolist()))
    wrench = Wrench()
    wrench.force.x, wrench.force.z, wrench.torque.y = 10.0, -5.0, 1.5
    loaded = ros.call(client, ComputeDynamics.Request(position=q.tolist(), tool_wrench=wrench))
    F_tool = np.array([10.0, 0.0, -5.0, 0.0, 1.5, 0.0])
    J_tool = model.jacobian(q, frame="tool", tip="tool")
    np.testing.assert_allclose(np.array(loaded.effort) - base.effort, J_tool.T @ F_tool, atol=1e-9)


def test_bad_requests_name_the_field(ros, dynamics):
    model, client = dynamics
    cases = [
        (ComputeDynamics.Request(position=[0.0] * 5), "position"),
        (ComputeDynamics.Request(position=[0.0] * 6, velocity=[float("nan")] * 6), "velocity"),
        (ComputeDynamics.Request(position=[0.0] * 6, method="hamilton"), "method"),
        (ComputeDynamics.Request(position=[0.0] * 6, mode="sideways"), "mode"),
        (ComputeDynamics.Request(position=[0.0] * 6, mode="forward"), "effort"),
        (ComputeDynamics.Request(joint_names=["a"] * 6, position=[0.0] * 6), "joint_names"),
    ]
    for request, field in cases:
        r = ros.call(client, request)
        assert r.error_code.val == ErrorCode.INVALID_REQUEST and field in r.message, (field, r.message)
    ok = ros.call(client, ComputeDynamics.Request(position=[0.0] * 6))
    assert ok.error_code.val == ErrorCode.SUCCESS, "the server keeps serving after bad requests"


def test_finite_absurd_inputs_that_overflow_are_refused(ros, dynamics):
    """Issue 22: a velocity of 1e300 (finite) was answered SUCCESS with NaN efforts. A result
    that overflows float64 is refused, naming the result and the input to look at."""
    model, client = dynamics
    q = [0.1] * model.n
    for method in ("newton_euler", "lagrange", "pinocchio"):
        r = ros.call(client, ComputeDynamics.Request(position=q, velocity=[1e300] * model.n, method=method))
        assert r.error_code.val == ErrorCode.INVALID_REQUEST, f"{method}: {r.message}"
        assert r.message.startswith("effort: not finite") and "velocity" in r.message, r.message
        assert not r.effort
    r = ros.call(client, ComputeDynamics.Request(position=q, acceleration=[1e308, -1e308] + [0.0] * 4,
                                                 compute_terms=True))
    assert r.error_code.val == ErrorCode.INVALID_REQUEST and "acceleration" in r.message, r.message
    r = ros.call(client, ComputeDynamics.Request(position=q, velocity=[0.5] * model.n))
    assert r.error_code.val == ErrorCode.SUCCESS and all(np.isfinite(r.effort))
    from arm_dynamics import inverse_dynamics
    np.testing.assert_allclose(r.effort, inverse_dynamics(model, np.array(q), np.full(6, 0.5), np.zeros(6)),
                               rtol=1e-12, atol=1e-12)
