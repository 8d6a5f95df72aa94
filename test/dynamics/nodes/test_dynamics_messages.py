"""Every dynamics entry point names the bad argument in its error, and the dispatchers run the
method they are asked for (found by mutation testing, docs/mutation/arm_dynamics.md: the messages
were matched only in part, and the three methods agree to rounding, so a dispatcher running
another method passed every value test). Pure, on the PUMA 560 (6 revolute joints)."""
import inspect

import numpy as np
import pytest
from robot_samples import ROBOTS

from arm_dynamics import dynamics, lagrange, newton_euler, pinocchio_backend
from arm_dynamics._checks import joint_array, wrench_array
from arm_kinematics import RobotModel

STATE_NAMES = ("q", "qd", "qdd", "tau")
FUNCTIONS = [dynamics.inverse_dynamics, dynamics.mass_matrix, dynamics.gravity_torques,
             dynamics.coriolis_torques, dynamics.state_space_terms, dynamics.forward_dynamics,
             lagrange.mass_matrix_lagrange, lagrange.gravity_torques_lagrange, lagrange.kinetic_energy,
             lagrange.potential_energy, lagrange.mass_matrix_derivatives, lagrange.christoffel_symbols,
             lagrange.coriolis_matrix, lagrange.state_space_terms, lagrange.configuration_space_terms,
             lagrange.tool_wrench_torques, lagrange.inverse_dynamics_lagrange, lagrange.link_com_jacobians,
             newton_euler.inverse_dynamics_newton_euler, newton_euler.mass_matrix_newton_euler,
             newton_euler.gravity_torques_newton_euler, newton_euler.coriolis_torques_newton_euler,
             newton_euler.bias_torques_newton_euler, pinocchio_backend.inverse_dynamics_pinocchio,
             pinocchio_backend.mass_matrix_pinocchio, pinocchio_backend.gravity_torques_pinocchio,
             pinocchio_backend.bias_torques_pinocchio, pinocchio_backend.coriolis_torques_pinocchio,
             pinocchio_backend.coriolis_matrix_pinocchio, pinocchio_backend.forward_dynamics_pinocchio]
ARGUMENT_CASES = [(f, name) for f in FUNCTIONS for name in inspect.signature(f).parameters
                  if name in STATE_NAMES]
PAIRED = [f for f in FUNCTIONS if sum(p in STATE_NAMES for p in inspect.signature(f).parameters) > 1]
WRENCHED = [f for f in FUNCTIONS if "tool_wrench" in inspect.signature(f).parameters]
METHODS = ("newton_euler", "lagrange", "pinocchio")


@pytest.fixture(scope="module")
def model():
    return RobotModel.from_yaml(ROBOTS / "puma560.yaml")


def _arguments(function, model, states=None):
    """A valid call: one state (or the given (N, n) batch) for each state argument."""
    rng = np.random.default_rng(14)
    arguments = {}
    for name in inspect.signature(function).parameters:
        if name in STATE_NAMES:
            arguments[name] = rng.uniform(-1.0, 1.0, model.n) if states is None else states.copy()
    if function is lagrange.tool_wrench_torques:
        arguments["tool_wrench"] = np.arange(1.0, 7.0)
    return arguments


def _name(function):
    return f"{function.__module__.split('.')[-1]}.{function.__name__}"


@pytest.mark.parametrize("function, name", ARGUMENT_CASES, ids=[f"{_name(f)}-{n}" for f, n in ARGUMENT_CASES])
def test_a_bad_state_argument_is_named_with_its_expected_shape(model, function, name):
    arguments = _arguments(function, model)
    function(model, **arguments)                                   # the valid call works
    joints = ", ".join(model.joint_names)
    for bad, message in ((np.zeros(model.n + 1), rf"^{name} must have shape \(6,\)( or \(N, 6\))? "
                                                 rf"\(joints {joints}\), got shape \(7,\)$"),
                         (np.full(model.n, np.nan), rf"^{name} has entries that are not finite: \["),
                         ("six", rf"^{name} must be an array of 6 numbers: ")):
        with pytest.raises(ValueError, match=message):
            function(model, **{**arguments, name: bad})


@pytest.mark.parametrize("function", PAIRED, ids=[_name(f) for f in PAIRED])
def test_states_of_different_shapes_are_listed_by_name(model, function):
    arguments = _arguments(function, model)
    names = list(arguments)
    arguments[names[-1]] = np.zeros((2, model.n))       # a batch with single states
    listed = ", ".join(f"{n} {(2, 6) if n == names[-1] else (6,)}" for n in names)
    with pytest.raises(ValueError, match=rf"^state arrays must have the same shape, got {listed}$".replace(
            "(", r"\(").replace(")", r"\)")):
        function(model, **arguments)


@pytest.mark.parametrize("function", WRENCHED, ids=[_name(f) for f in WRENCHED])
def test_a_bad_tool_wrench_is_named_with_its_expected_shape(model, function):
    single = _arguments(function, model)
    batch = _arguments(function, model, np.zeros((2, model.n)))
    expected = r"\[fx, fy, fz, nx, ny, nz\] in the tool frame \{T\}, got shape "
    cases = ((single, np.zeros(5), rf"^tool_wrench must have shape \(6,\) {expected}\(5,\)$"),
             (batch, np.zeros((3, 6)),
              rf"^tool_wrench must have shape \(6,\) or \(2, 6\) {expected}\(3, 6\)$"),
             (single, np.zeros((2, 6)), rf"^tool_wrench must have shape \(6,\) {expected}\(2, 6\)$"),
             (single, [0.0, np.inf, 0.0, 0.0, 0.0, 0.0], r"^tool_wrench has entries that are not finite: \["),
             (single, "wrench", r"^tool_wrench must be 6 numbers \[fx, fy, fz, nx, ny, nz\]: "))
    for arguments, wrench, message in cases:
        with pytest.raises(ValueError, match=message):
            function(model, **{**arguments, "tool_wrench": wrench})


def test_wrench_array_names_its_own_argument_and_accepts_both_shapes():
    with pytest.raises(ValueError, match=r"^F_ext must have shape \(6,\) or \(4, 6\) "):
        wrench_array(np.zeros(4), "F_ext", batch_size=4)
    np.testing.assert_array_equal(wrench_array(np.ones((4, 6)), batch_size=4), np.ones((4, 6)))
    assert wrench_array([1, 2, 3, 4, 5, 6]).dtype == float


def test_one_state_only_where_one_state_is_meant(model):
    joints = ", ".join(model.joint_names)
    assert joints.count(", ") == 5
    single_only = rf"^q must have shape \(6,\) \(joints {joints}\), got shape \(2, 6\)$"
    with pytest.raises(ValueError, match=single_only):
        joint_array(model, np.zeros((2, 6)), "q", allow_batch=False)
    either = rf"^qd must have shape \(6,\) or \(N, 6\) \(joints {joints}\), got "
    with pytest.raises(ValueError, match=either):
        joint_array(model, np.zeros((2, 5)), "qd")
    assert joint_array(model, np.zeros((2, 6)), "q").shape == (2, 6)
    with pytest.raises(ValueError, match=r"^q must have shape \(6,\) here, got \(2, 6\)$"):
        lagrange.link_com_jacobians(model, np.zeros((2, model.n)))


def test_a_singular_mass_matrix_is_explained():
    message = (r"^the mass matrix is not positive definite at this q \(a chain of links without mass or "
               r"inertia\?\)$")
    with pytest.raises(ValueError, match=message):
        dynamics._cholesky_solve(np.zeros((2, 2)), np.ones(2))
    methods = r"^method must be one of newton_euler, lagrange, pinocchio, got 'rnea'$"
    with pytest.raises(ValueError, match=methods):
        dynamics.mass_matrix(None, None, method="rnea")


def _direct(model, q, qd, qdd):
    """What each method's own module returns for each dispatched quantity."""
    return {
        "newton_euler": {
            "inverse_dynamics": newton_euler.inverse_dynamics_newton_euler(model, q, qd, qdd),
            "mass_matrix": newton_euler.mass_matrix_newton_euler(model, q),
            "gravity_torques": newton_euler.gravity_torques_newton_euler(model, q),
            "coriolis_torques": newton_euler.coriolis_torques_newton_euler(model, q, qd)},
        "lagrange": {
            "inverse_dynamics": lagrange.inverse_dynamics_lagrange(model, q, qd, qdd),
            "mass_matrix": lagrange.mass_matrix_lagrange(model, q),
            "gravity_torques": lagrange.gravity_torques_lagrange(model, q),
            "coriolis_torques": lagrange.state_space_terms(model, q, qd)[1]},
        "pinocchio": {
            "inverse_dynamics": pinocchio_backend.inverse_dynamics_pinocchio(model, q, qd, qdd),
            "mass_matrix": pinocchio_backend.mass_matrix_pinocchio(model, q),
            "gravity_torques": pinocchio_backend.gravity_torques_pinocchio(model, q),
            "coriolis_torques": pinocchio_backend.coriolis_torques_pinocchio(model, q, qd)}}


def test_each_dispatcher_runs_the_method_it_is_asked_for(model):
    """Bit for bit the named method's own result: the methods differ by rounding (checked here,
    so the comparison can tell them apart), which is all that shows which one ran."""
    rng = np.random.default_rng(141)
    q, qd, qdd, tau = rng.uniform(-1.0, 1.0, (4, model.n))
    direct = _direct(model, q, qd, qdd)
    for quantity in direct["newton_euler"]:
        values = [direct[m][quantity] for m in METHODS]
        for a in range(3):
            for b in range(a):
                assert not np.array_equal(values[a], values[b]), (quantity, METHODS[a], METHODS[b])
    arguments = {"inverse_dynamics": (q, qd, qdd), "mass_matrix": (q,), "gravity_torques": (q,),
                 "coriolis_torques": (q, qd)}
    for method in METHODS:
        for quantity, states in arguments.items():
            value = getattr(dynamics, quantity)(model, *states, method=method)
            np.testing.assert_array_equal(value, direct[method][quantity], err_msg=f"{quantity} {method}")
        M, V, G = dynamics.state_space_terms(model, q, qd, method=method)
        if method == "lagrange":
            expected = lagrange.state_space_terms(model, q, qd)
        else:
            expected = tuple(direct[method][k]
                             for k in ("mass_matrix", "coriolis_torques", "gravity_torques"))
        for got, want in zip((M, V, G), expected, strict=True):
            np.testing.assert_array_equal(got, want, err_msg=f"state_space_terms {method}")
    for got, want in zip(dynamics.state_space_terms(model, q, qd), dynamics.state_space_terms(
            model, q, qd, method="newton_euler"), strict=True):
        np.testing.assert_array_equal(got, want)             # the default is Newton–Euler

    # forward dynamics: Pinocchio's ABA, or M⁻¹ (τ − bias) with the method's own M and bias
    np.testing.assert_array_equal(dynamics.forward_dynamics(model, q, qd, tau, method="pinocchio"),
                                  pinocchio_backend.forward_dynamics_pinocchio(model, q, qd, tau))
    bias = newton_euler.bias_torques_newton_euler(model, q, qd)
    np.testing.assert_array_equal(dynamics.forward_dynamics(model, q, qd, tau), dynamics._cholesky_solve(
        newton_euler.mass_matrix_newton_euler(model, q), tau - bias))
    M, V, G = lagrange.state_space_terms(model, q, qd)
    np.testing.assert_array_equal(dynamics.forward_dynamics(model, q, qd, tau, method="lagrange"),
                                  dynamics._cholesky_solve(M, tau - (V + G)))
