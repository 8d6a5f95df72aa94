"""Actuator model (F48–F50): gearing, reflected rotor terms, friction, and a voltage-driven joint.

References: the two balance equations of the seed solved directly (rotor τ_m − τ_a = I_m θ̈_m +
b_m θ̇_m, load τ_b − τ_g = I θ̈ + b θ̇, τ_b = η τ_a), power conservation of an ideal gearbox, the
DC motor's steady state in closed form, the exponential step response of the armature circuit
against a fine RK4 of F48, and Pinocchio's armature (η² I_m) for the reflected inertia.
"""
import pathlib

import numpy as np
import pytest

from arm_dynamics.actuator import (
    DCMotor,
    VoltageDrivenJoint,
    armature_current_rate,
    armature_current_step,
    armature_inertias,
    effective_damping,
    effective_inertia,
    friction_torque,
    joint_damping,
    joint_friction_torques,
    joint_speed_from_motor_speed,
    joint_torque_from_motor_torque,
    load_side_torque,
    motor_side_torque,
    motor_speed_from_joint_speed,
)
from arm_dynamics.lagrange import mass_matrix_lagrange
from arm_dynamics.pinocchio_backend import mass_matrix_pinocchio
from arm_kinematics import RobotModel

ROOT = pathlib.Path(__file__).resolve().parents[2]
# k_e and k_m are equal in SI for an ideal motor; they differ here so that a law using one
# where the other belongs (back-EMF k_e θ̇_m in F48, torque k_m i_a at the load) fails.
MOTOR = DCMotor(armature_inductance=1e-3, armature_resistance=1.2, back_emf_constant=0.04,
                torque_constant=0.07, rotor_inertia=1e-5, rotor_damping=1e-6)


def test_gear_ratio_multiplies_motor_speed_and_joint_torque():
    """F49 with numbers: a 50:1 reduction turns the motor 50× faster than the joint and gives the
    joint 50× the motor's torque (power conservation alone cannot tell η from 1/η)."""
    assert motor_speed_from_joint_speed(2.0, 50.0) == 100.0
    assert joint_speed_from_motor_speed(100.0, 50.0) == 2.0
    assert joint_torque_from_motor_torque(0.1, 50.0) == pytest.approx(5.0, rel=1e-15)
    # the reflected rotor terms grow with η² = 2500 (F50)
    assert effective_inertia(0.5, 1e-5, 50.0) == pytest.approx(0.5 + 2500 * 1e-5, rel=1e-15)
    assert effective_damping(0.1, 1e-6, 50.0) == pytest.approx(0.1 + 2500 * 1e-6, rel=1e-15)


def test_ideal_gearbox_conserves_power():
    rng = np.random.default_rng(48)
    for _ in range(20):
        eta, tau_a, qd = rng.uniform(1, 200), rng.normal(), rng.normal()
        theta_dot_m = motor_speed_from_joint_speed(qd, eta)
        assert joint_speed_from_motor_speed(theta_dot_m, eta) == pytest.approx(qd, rel=1e-15)
        # τ_b θ̇ = τ_a θ̇_m: the gearbox trades speed for torque
        power_out = joint_torque_from_motor_torque(tau_a, eta) * qd
        assert power_out == pytest.approx(tau_a * theta_dot_m, rel=1e-14)


def test_motor_side_and_load_side_laws_agree_with_the_two_balance_equations():
    rng = np.random.default_rng(50)
    for _ in range(50):
        I_m, b_m = rng.uniform(1e-6, 1e-3), rng.uniform(0, 1e-3)
        I, b = rng.uniform(0.01, 5), rng.uniform(0, 2)
        eta, qd, qdd, tau_g = rng.uniform(1, 150), rng.normal(), rng.normal(), rng.normal()
        theta_dot_m, theta_ddot_m = eta * qd, eta * qdd
        # solve the balances directly: the load needs τ_b, the gearbox asks τ_a = τ_b/η of the motor
        tau_b = I * qdd + b * qd + tau_g
        tau_m = tau_b / eta + I_m * theta_ddot_m + b_m * theta_dot_m
        motor = motor_side_torque(I_m, b_m, I, b, eta, theta_ddot_m, theta_dot_m, tau_g)
        load = load_side_torque(I_m, b_m, I, b, eta, qdd, qd, tau_g)
        assert motor == pytest.approx(tau_m, rel=1e-12, abs=1e-15)
        assert load == pytest.approx(eta * tau_m, rel=1e-12, abs=1e-15)      # τ = η τ_m
        assert effective_inertia(I, I_m, eta) == pytest.approx(I + eta ** 2 * I_m)
        assert effective_damping(b, b_m, eta) == pytest.approx(b + eta ** 2 * b_m)


def test_friction_opposes_motion():
    assert friction_torque(2.0, 0.5, 1.5) == pytest.approx(2.5)
    assert friction_torque(-2.0, 0.5, 1.5) == pytest.approx(-2.5)
    assert friction_torque(0.0, 0.5, 1.5) == 0.0
    smooth = friction_torque(np.array([-1.0, 1e-4, 1.0]), 0.0, 1.0, smoothing_velocity=1e-3)
    np.testing.assert_allclose(smooth, [-1.0, np.tanh(0.1), 1.0], atol=1e-12)


@pytest.mark.parametrize("robot", ["puma560", "stanford"])
def test_reflected_rotor_inertia_is_pinocchios_armature(robot):
    path = ROOT / "config" / "robots" / f"{robot}.yaml"
    model = RobotModel.from_yaml(path)
    assert any(j.actuator is not None for j in model.joints), f"{path.name} has actuator data"
    q = np.random.default_rng(3).uniform(-1, 1, model.n)
    with_rotors = mass_matrix_pinocchio(model, q, with_armature=True)
    np.testing.assert_allclose(with_rotors - mass_matrix_lagrange(model, q),
                               np.diag(armature_inertias(model)), atol=1e-12)
    eta = np.array([j.actuator.gear_ratio if j.actuator else 1.0 for j in model.joints])
    b = np.array([j.actuator.viscous_friction if j.actuator else 0.0 for j in model.joints])
    b_m = np.array([j.actuator.rotor_damping if j.actuator else 0.0 for j in model.joints])
    f_c = np.array([j.actuator.coulomb_friction if j.actuator else 0.0 for j in model.joints])
    np.testing.assert_allclose(joint_damping(model), b + eta ** 2 * b_m)
    qd = np.linspace(-1, 1, model.n) + 0.05
    np.testing.assert_allclose(joint_friction_torques(model, qd),
                               (b + eta ** 2 * b_m) * qd + f_c * np.sign(qd))


# ---- the armature circuit (F48) ---------------------------------------------------------------


def test_current_step_is_the_exact_solution_of_the_circuit():
    i, v, theta_dot_m, dt = 0.3, 12.0, 40.0, 2e-3
    x, steps = i, 20000
    h = dt / steps
    for _ in range(steps):                                       # fine RK4 of di/dt = F48
        k1 = armature_current_rate(MOTOR, x, v, theta_dot_m)
        k2 = armature_current_rate(MOTOR, x + h / 2 * k1, v, theta_dot_m)
        k3 = armature_current_rate(MOTOR, x + h / 2 * k2, v, theta_dot_m)
        k4 = armature_current_rate(MOTOR, x + h * k3, v, theta_dot_m)
        x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    assert armature_current_step(MOTOR, i, v, theta_dot_m, dt) == pytest.approx(x, rel=1e-12)
    # a long step lands on the steady state (v − k_e θ̇_m)/r_a, however stiff (k_e = 0.04)
    assert armature_current_step(MOTOR, i, v, theta_dot_m, 10.0) == pytest.approx((v - 0.04 * 40.0) / 1.2)
    # F48 itself with numbers: (v − r i − k_e θ̇_m)/l_a
    assert armature_current_rate(MOTOR, i, v, theta_dot_m) == pytest.approx(
        (12.0 - 1.2 * 0.3 - 0.04 * 40.0) / 1e-3, rel=1e-14)


@pytest.mark.parametrize("inductance", [5e-3, 0.0])
@pytest.mark.parametrize("tau_g, coulomb", [(0.0, 0.0), (2.0, 0.5)])
def test_dc_motor_reaches_its_closed_form_steady_state(inductance, tau_g, coulomb):
    motor = DCMotor(inductance, 1.2, 0.04, 0.07, rotor_inertia=1e-5, rotor_damping=1e-6)
    joint = VoltageDrivenJoint(motor, gear_ratio=50.0, load_inertia=0.5, load_damping=0.1,
                               coulomb_friction=coulomb)
    v, eta, r, k_e, k_m = 24.0, 50.0, 1.2, 0.04, 0.07
    b_eff = 0.1 + eta ** 2 * 1e-6
    # steady state: 0 = v − r i − k_e η θ̇ and 0 = η k_m i − b_eff θ̇ − f_c − τ_g (θ̇ > 0)
    speed = (eta * k_m * v - r * (tau_g + coulomb)) / (r * b_eff + eta ** 2 * k_m * k_e)
    current = (v - k_e * eta * speed) / r
    assert joint.time_constants()[1] < 0.1                     # 3 s is > 30 mechanical time constants
    state = np.zeros(3)
    for _ in range(300):
        state = joint.step(state, v, tau_g, 0.01)
    assert state[1] == pytest.approx(speed, rel=1e-6)
    assert state[2] == pytest.approx(current, rel=1e-6)
    assert motor_speed_from_joint_speed(state[1], eta) == pytest.approx(eta * speed, rel=1e-6)


def test_voltage_driven_joint_matches_a_fine_integration_during_the_transient():
    joint = VoltageDrivenJoint(MOTOR, gear_ratio=30.0, load_inertia=0.2, load_damping=0.05)
    coarse = joint.step(np.zeros(3), 12.0, 0.5, 0.02)
    fine = np.zeros(3)
    for _ in range(200):
        fine = joint.step(fine, 12.0, 0.5, 1e-4)
    np.testing.assert_allclose(coarse, fine, rtol=1e-7, atol=1e-10)


@pytest.mark.parametrize("call, message", [
    (lambda: joint_speed_from_motor_speed(1.0, 0.0), "gear_ratio must be a positive"),
    (lambda: DCMotor(1e-3, -1.0, 0.05, 0.05), "armature_resistance"),
    (lambda: DCMotor(-1e-3, 1.0, 0.05, 0.05), "armature_inductance"),
    (lambda: VoltageDrivenJoint(MOTOR, 10.0, 0.1).step(np.zeros(3), 1.0, 0.0, 0.0), "dt must be > 0"),
    (lambda: VoltageDrivenJoint(MOTOR, 10.0, 0.1).step(np.zeros(2), 1.0, 0.0, 1e-3), "state must be 3"),
    (lambda: armature_current_rate(DCMotor(0.0, 1.0, 0.05, 0.05), 0.0, 1.0, 0.0), "inductance > 0"),
    (lambda: friction_torque(1.0, 0.1, 0.1, smoothing_velocity=-1.0), "smoothing_velocity"),
])
def test_bad_input(call, message):
    with pytest.raises(ValueError, match=message):
        call()


# ---- holes found by mutation testing (docs/mutation.md) -----------------------------------------


def test_time_constants_in_closed_form():
    """(l_a/r_a, I_eff r_a / (r_a b_eff + η² k_m k_e)) with the numbers of MOTOR on a 30:1 gear."""
    joint = VoltageDrivenJoint(MOTOR, gear_ratio=30.0, load_inertia=0.2, load_damping=0.05)
    inertia, damping = 0.2 + 900 * 1e-5, 0.05 + 900 * 1e-6
    electrical, mechanical = joint.time_constants()
    assert electrical == pytest.approx(1e-3 / 1.2, rel=1e-14)
    assert mechanical == pytest.approx(inertia * 1.2 / (1.2 * damping + 900 * 0.07 * 0.04), rel=1e-14)
    free = VoltageDrivenJoint(DCMotor(0.0, 1.0, 0.0, 0.1), gear_ratio=2.0, load_inertia=0.1)
    assert free.time_constants() == (0.0, np.inf)        # no braking at all: no mechanical constant
    weak = VoltageDrivenJoint(MOTOR, gear_ratio=1.0, load_inertia=0.2, load_damping=0.1)   # braking < 1
    braking = 1.2 * (0.1 + 1e-6) + 0.07 * 0.04
    assert weak.time_constants()[1] == pytest.approx((0.2 + 1e-5) * 1.2 / braking, rel=1e-14)
    # with neither time constant finite and > 0 a step still runs (one RK4 step) and is exact:
    # no torque without current (v = 0), so θ̇ stays put
    np.testing.assert_allclose(free.step([0.0, 1.0, 0.0], 0.0, 0.0, 0.1), [0.1, 1.0, 0.0],
                               rtol=0, atol=1e-15)


def test_an_instant_circuit_reports_no_current_rate_and_keeps_float_state():
    motor = DCMotor(0.0, 1.2, 0.04, 0.07, rotor_inertia=1e-5)
    joint = VoltageDrivenJoint(motor, gear_ratio=10.0, load_inertia=0.1)
    d = joint.derivative(np.array([0.0, 2.0, 5.0]), 12.0, 0.0)
    assert d[0] == 2.0 and d[2] == 0.0                    # di/dt "is reported as 0" when l_a = 0
    i_ss = (12.0 - 0.04 * 20.0) / 1.2
    tau = 10.0 * 0.07 * i_ss
    assert d[1] == pytest.approx(tau / (0.1 + 100 * 1e-5), rel=1e-14)
    state = joint.step([0, 0, 0], 12.0, 0.0, 1e-3)         # integers in: a float state out
    assert state.dtype == float and state[2] == pytest.approx(12.0 / 1.2 - 0.04 * 10.0 * state[1] / 1.2,
                                                             rel=1e-12)


def test_joints_without_an_actuator_block_have_no_friction_or_rotor_terms():
    model = planar_3r()
    assert all(j.actuator is None for j in model.joints)
    np.testing.assert_array_equal(armature_inertias(model), np.zeros(3))
    np.testing.assert_array_equal(joint_damping(model), np.zeros(3))
    np.testing.assert_array_equal(joint_friction_torques(model, [1.0, -2.0, 0.5]), np.zeros(3))


def test_joint_friction_passes_the_smoothing_velocity_on():
    model = RobotModel.from_yaml(ROOT / "config" / "robots" / "puma560.yaml")
    f_c = np.array([j.actuator.coulomb_friction if j.actuator else 0.0 for j in model.joints])
    qd = np.full(model.n, 1e-3)
    smooth = joint_friction_torques(model, qd, smoothing_velocity=1e-2)
    np.testing.assert_allclose(smooth, joint_damping(model) * qd + f_c * np.tanh(0.1), rtol=1e-14)


def test_small_gear_ratios_and_zero_load_inertia_are_valid():
    assert joint_torque_from_motor_torque(2.0, 0.5) == 1.0            # a step-up gear (η < 1)
    joint = VoltageDrivenJoint(MOTOR, gear_ratio=10.0, load_inertia=0.0)   # the rotor alone
    assert np.isfinite(joint.step(np.zeros(3), 1.0, 0.0, 1e-3)).all()
    electrical = 1e-3 / 1.2
    dt = 10 * 0.25 * electrical * (1 - 1e-9)               # exactly 10 sub-steps
    joint.step(np.zeros(3), 1.0, 0.0, dt, max_substeps=10)
    with pytest.raises(ValueError, match=r"needs 10 substeps"):
        joint.step(np.zeros(3), 1.0, 0.0, dt, max_substeps=9)
    with pytest.raises(ValueError, match=r"needs 100001 substeps"):    # the default cap is 100000
        joint.step(np.zeros(3), 1.0, 0.0, 100001 * 0.25 * electrical * (1 - 1e-9))
    assert type(friction_torque(2.0, 0.5, 1.5)) is float             # a scalar in, a float out


def planar_3r():
    return RobotModel.from_yaml(ROOT / "config" / "robots" / "planar_3r.yaml")


@pytest.mark.parametrize("call, message", [
    (lambda: joint_speed_from_motor_speed(1.0, True),
     "gear_ratio must be a positive finite number, got True"),
    (lambda: DCMotor(1e-3, 0.0, 0.05, 0.05),
     "DCMotor.armature_resistance must be finite and > 0, got 0.0"),
    (lambda: armature_current_rate(DCMotor(0.0, 1.0, 0.05, 0.05), 0.0, 1.0, 0.0),
     "armature_current_rate needs armature_inductance > 0 (l_a = 0 is algebraic)"),
    (lambda: armature_current_step(MOTOR, 0.0, 1.0, 0.0, -1e-3), "dt must be >= 0, got -0.001"),
    (lambda: VoltageDrivenJoint(DCMotor(1e-3, 1.0, 0.05, 0.05), 10.0, 0.0).step(np.zeros(3), 1.0, 0.0,
                                                                                  1e-3),
     "load_inertia + rotor_inertia must be > 0"),
    (lambda: joint_friction_torques(planar_3r(), [0.0, 0.0]),
     "qd must be finite with last axis 3, got shape (2,)"),
    (lambda: joint_friction_torques(planar_3r(), [0.0, np.nan, 0.0]),
     "qd must be finite with last axis 3, got shape (3,)"),
])
def test_bad_input_messages_in_full(call, message):
    with pytest.raises(ValueError) as error:
        call()
    assert str(error.value) == message
