"""The controllers' records and helpers where the closed loops do not pin them down (holes found
by mutation testing, docs/mutation/arm_control.controllers.md): the model scaling of a robustness
test against M's linearity in the masses, the bandwidth gains as pole placements, every gain field
named in its error, and the references built from a trajectory or a straight line."""

import copy
import dataclasses

import numpy as np
import pytest
from controller_samples import DT, Q0, hybrid_gains, ideal_puma_model, puma_model, raises_exactly
from robot_samples import ROBOTS

from arm_control.controllers import (
    CartesianGains,
    CartesianReference,
    ComplianceGains,
    ComputedTorqueController,
    ComputedTorqueGains,
    ControlModel,
    MeasuredState,
    line_reference,
    scaled_model,
)
from arm_control.controllers.closed_loop import joint_reference_of
from arm_control.controllers.force import mass_spring_acceleration, steady_state_force_error
from arm_control.trajectory.polynomial import cubic_trajectory
from arm_dynamics import mass_matrix
from arm_dynamics.actuator import armature_inertias, joint_damping
from arm_kinematics import RobotModel


def _coulomb(model):
    return np.array([j.actuator.coulomb_friction if j.actuator else 0.0 for j in model.joints])


def test_scaled_model_multiplies_link_inertias_and_drive_friction_only():
    """M(θ) is linear in the link masses and inertia tensors at fixed COMs: a model scaled by 1.3
    has 1.3 M (Newton–Euler, no armature), the same rotor inertias, friction × 0.4, the same
    kinematics; the original is untouched and the defaults change nothing."""
    puma = puma_model()
    rng = np.random.default_rng(61)
    q = rng.uniform(-1.5, 1.5, 6)
    M_before = mass_matrix(puma, q)
    heavy = scaled_model(puma, 1.3, 0.4)
    np.testing.assert_allclose(mass_matrix(heavy, q), 1.3 * M_before, rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(mass_matrix(puma, q), M_before)
    assert [j.inertial.mass for j in heavy.description.joints] == [j.inertial.mass for j in heavy.joints]
    np.testing.assert_allclose(joint_damping(heavy), 0.4 * joint_damping(puma), rtol=1e-12)
    np.testing.assert_allclose(_coulomb(heavy), 0.4 * _coulomb(puma), rtol=1e-12)
    np.testing.assert_array_equal(armature_inertias(heavy), armature_inertias(puma))
    rotor_damping = [j.actuator.rotor_damping for j in puma.joints if j.actuator]
    assert any(rotor_damping)
    np.testing.assert_allclose([j.actuator.rotor_damping for j in heavy.joints if j.actuator],
                               0.4 * np.array(rotor_damping), rtol=1e-12)
    # the controller's own belief: CRBA with armature, minus the armature, is 1.3 M
    control = ControlModel(heavy)
    np.testing.assert_allclose(control.mass_matrix(q) - np.diag(armature_inertias(puma)), 1.3 * M_before,
                               rtol=1e-9, atol=1e-12)
    Q = rng.uniform(-1.0, 1.0, (3, 6))
    np.testing.assert_allclose(heavy.fk_batch(Q), puma.fk_batch(Q), atol=1e-15)
    same = scaled_model(puma)
    np.testing.assert_array_equal(mass_matrix(same, q), M_before)
    np.testing.assert_array_equal(joint_damping(same), joint_damping(puma))
    np.testing.assert_array_equal(joint_damping(scaled_model(puma, 1.3)), joint_damping(puma))
    assert not scaled_model(puma, 1.0, 0.0).joints[0].actuator.coulomb_friction   # ideal drives: valid


def test_scaled_model_scales_the_viscous_friction_too(tmp_path):
    """The filed PUMA has no load-side viscous friction b: a variant with b = 0.5 N·m·s/rad."""
    text = (ROBOTS / "puma560.yaml").read_text().replace("viscous_friction: 0.0", "viscous_friction: 0.5")
    (tmp_path / "puma_viscous.yaml").write_text(text)
    viscous = RobotModel.from_yaml(tmp_path / "puma_viscous.yaml")
    assert [j.actuator.viscous_friction for j in viscous.joints] == [0.5] * 6
    scaled = scaled_model(viscous, 1.0, 0.4)
    np.testing.assert_allclose([j.actuator.viscous_friction for j in scaled.joints], [0.2] * 6, rtol=1e-12)
    np.testing.assert_allclose(joint_damping(scaled), 0.4 * joint_damping(viscous), rtol=1e-12)


def test_model_based_control_names_the_links_without_inertial_data():
    puma = puma_model()
    bare = copy.copy(puma)
    without = (puma.joint_names[1], puma.joint_names[4])
    bare.joints = tuple(dataclasses.replace(j, inertial=None) if j.name in without else j
                        for j in puma.joints)
    raises_exactly("model-based control needs inertial data for every link; missing for joint(s) "
                    f"{puma.joint_names[1]}, {puma.joint_names[4]}", ControlModel, bare)


@pytest.mark.parametrize("factors, message", [
    ((0.0, 1.0), "mass_factor must be finite and > 0, got 0.0"),
    ((-2.0, 1.0), "mass_factor must be finite and > 0, got -2.0"),
    ((np.inf, 1.0), "mass_factor must be finite and > 0, got inf"),
    ((1.0, -0.5), "friction_factor must be finite and >= 0, got -0.5"),
    ((1.0, np.nan), "friction_factor must be finite and >= 0, got nan"),
])
def test_scaled_model_refuses_bad_factors_naming_them(factors, message):
    raises_exactly(message, scaled_model, puma_model(), *factors)


def test_bandwidth_gains_place_the_poles():
    """K_p = ω², K_v = 2ω: s² + K_v s + K_p = (s + ω)²; with the integral, (s + ω)³ (a zero
    bandwidth is a joint without servo: all gains 0). The bound on ∫e is passed on."""
    w = np.array([0.0, 4.0, 25.0])
    for gains in (ComputedTorqueGains.from_bandwidth(w, integral_limit=0.3),
                  CartesianGains.from_bandwidth(w)):
        for j, wj in enumerate(w):
            np.testing.assert_allclose(np.poly([-wj, -wj]), [1.0, gains.kv[j], gains.kp[j]], atol=1e-12)
    ct = ComputedTorqueGains.from_bandwidth(w, integral_limit=0.3)
    np.testing.assert_array_equal(ct.ki, 0.0)
    assert ct.integral_limit == 0.3
    ct = ComputedTorqueGains.from_bandwidth(w, integral=True, integral_limit=0.3)
    assert ct.integral_limit == 0.3
    for j, wj in enumerate(w):
        np.testing.assert_allclose(np.poly([-wj] * 3), [1.0, ct.kv[j], ct.kp[j], ct.ki[j]], atol=1e-9)


@pytest.mark.parametrize("gains, message", [
    (CartesianGains(kp=-1.0, kv=1.0), "CartesianGains.kp must be >= 0 (no NaN)"),
    (CartesianGains(kp=1.0, kv=[1, 1, 1, 1, 1, -1.0]), "CartesianGains.kv must be >= 0 (no NaN)"),
    (ComplianceGains(stiffness=-1.0, damping=1.0), "ComplianceGains.stiffness must be >= 0 (no NaN)"),
    (ComplianceGains(stiffness=1.0, damping=np.nan), "ComplianceGains.damping must be >= 0 (no NaN)"),
    (ComplianceGains(stiffness=1.0, damping=1.0, frame="world"), "ComplianceGains.frame must be 'base' or"),
    (hybrid_gains(kp=-1.0), "HybridGains.kp must be >= 0"),
    (hybrid_gains(kv=-1.0), "HybridGains.kv must be >= 0"),
    (hybrid_gains(k_pf=-1.0), "HybridGains.k_pf must be >= 0"),
    (hybrid_gains(k_vf=-1.0), "HybridGains.k_vf must be >= 0"),
    (hybrid_gains(k_if=-1.0), "HybridGains.k_if must be >= 0"),
    (hybrid_gains(environment_stiffness=0.0), "HybridGains.environment_stiffness must be finite and > 0"),
    (hybrid_gains(force_integral_limit=-1.0), "HybridGains.force_integral_limit must be >= 0"),
    (CartesianGains(kp=[1.0, 2.0], kv=1.0),
     "CartesianGains.kp must be a number or 6 numbers, got shape (2,)"),
    (CartesianGains(kp=1.0, kv=np.inf),
     "CartesianGains.kv must be finite, got [inf, inf, inf, inf, inf, inf]"),
    (hybrid_gains(force_axes=[True] * 5),
     "HybridGains.force_axes must be 6 booleans, got [True, True, True, True, True]"),
    (hybrid_gains(force_axes=[0, 0, 1, 0, 0, 0]),
     "HybridGains.force_axes must be 6 booleans, got [0, 0, 1, 0, 0, 0]"),
])
def test_every_gain_field_is_checked_by_name(gains, message):
    with pytest.raises(ValueError) as caught:
        gains.sized(6)
    assert str(caught.value).startswith(message)


def test_hybrid_gains_sized_hold_the_force_axes_as_six_booleans():
    assert hybrid_gains(environment_stiffness=0.5).check() == ""      # a soft environment, k_e < 1 N/m
    axes = [False, False, True, False, False, True]
    gains = hybrid_gains(force_axes=axes, force_integral_limit=np.inf).sized(6)
    assert isinstance(gains.force_axes, np.ndarray) and gains.force_axes.dtype == bool
    np.testing.assert_array_equal(gains.force_axes, [False, False, True, False, False, True])
    np.testing.assert_array_equal(gains.kp, np.full(6, 900.0))


def test_invalid_outputs_are_plain_booleans_and_valid_ones_have_no_reason():
    ct = ComputedTorqueController(puma_model(), ComputedTorqueGains.from_bandwidth(20.0))
    state = MeasuredState(Q0, np.zeros(6))
    bad = ct.compute(state, None, DT)
    assert bad.valid is False and bad.tau.shape == (6,)
    good = ct.compute(state, ct.reset(state), DT)
    assert good.valid is True and good.reason == ""



def test_cartesian_hold_keeps_the_constraint_frame():
    R = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    np.testing.assert_array_equal(CartesianReference.hold(np.eye(4), R).R_B_C, R)
    np.testing.assert_array_equal(CartesianReference.hold(np.eye(4)).R_B_C, np.eye(3))


def test_line_reference_acceleration_is_the_derivative_of_its_twist():
    T_0 = ideal_puma_model().fk(Q0)
    T_1 = ideal_puma_model().fk(Q0 + 0.3)
    reference_at = line_reference(T_0, T_1, 2.0)
    h = 1e-5
    for t in (0.3, 0.9, 1.6):
        numeric = (reference_at(t + h).twist - reference_at(t - h).twist) / (2 * h)
        np.testing.assert_allclose(reference_at(t).accel, numeric, atol=1e-6)
        assert np.abs(numeric).max() > 1e-3


def test_joint_reference_of_a_moving_end_is_the_trajectory_at_its_end():
    """At t = duration the reference is the trajectory's own end state (here moving, θ̇_f ≠ 0);
    after it, the end point held at rest."""
    trajectory = cubic_trajectory([0.0, 1.0], [1.0, 0.5], 2.0, thetadot_f=[0.4, -0.2])
    reference_at = joint_reference_of(trajectory)
    np.testing.assert_allclose(reference_at(2.0).qd, [0.4, -0.2], atol=1e-12)
    np.testing.assert_array_equal(reference_at(2.5).qd, [0.0, 0.0])
    np.testing.assert_allclose(reference_at(2.5).q, [1.0, 0.5], atol=1e-12)


def test_force_helpers_defaults_and_message():
    assert mass_spring_acceleration(2.0, 100.0, 10.0, 0.05) == pytest.approx((10.0 - 5.0) / 2.0)
    raises_exactly("law must be one of ('F53', 'F54', 'F55'), got 'F56'", steady_state_force_error,
                    "F56", 1.0, 2.0, 3.0, 4.0)
