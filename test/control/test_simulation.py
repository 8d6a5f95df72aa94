"""The simulated joints, without ROS: kinematic following, and the dynamic form against an
independent integration of Craig's equations of motion (our Newton–Euler M and V + G)."""
import numpy as np
import pytest
from robot_samples import ROBOTS

from arm_control.simulation import CommandError, DynamicJointSimulator, KinematicJointSimulator
from arm_dynamics import gravity_torques, inverse_dynamics, mass_matrix
from arm_dynamics.lagrange import kinetic_energy, potential_energy
from arm_kinematics import RobotModel

ALL = np.ones(3, dtype=bool)


@pytest.fixture
def planar():
    return RobotModel.from_yaml(ROBOTS / "planar_3r.yaml")    # no actuator block: no friction


@pytest.fixture
def puma():
    return RobotModel.from_yaml(ROBOTS / "puma560.yaml")      # gears, rotor inertia, friction


def test_position_commands_move_at_most_at_the_velocity_limit(planar):
    sim = KinematicJointSimulator(planar, np.zeros(3), "position")
    sim.command(np.array([1.0, -1.0, 0.1]), ALL)
    sim.run(0.1, 0.001)
    np.testing.assert_allclose(sim.state.position, [0.3, -0.3, 0.1], atol=1e-12)   # v_max 3, 3, 4 rad/s
    sim.run(1.0, 0.001)
    np.testing.assert_allclose(sim.state.position, [1.0, -1.0, 0.1], atol=1e-12)
    with pytest.raises(CommandError, match="joint_2"):
        sim.command(np.array([0.0, 3.0, 0.0]), ALL)


def test_velocity_commands_stop_at_the_position_limit(planar):
    sim = KinematicJointSimulator(planar, np.zeros(3), "velocity")
    sim.command(np.array([0.0, 2.0, 0.0]), ALL)
    sim.run(2.0, 0.001)
    assert sim.state.position[1] == planar.upper[1] and sim.state.velocity[1] == 0.0


def independent_step(model, q, qd, tau, dt):
    """Semi-implicit Euler on M(q) q̈ = τ − V − G, M and V + G from our Newton–Euler."""
    M = mass_matrix(model, q, method="newton_euler")
    bias = inverse_dynamics(model, q, qd, np.zeros(model.n), method="newton_euler")
    qd = qd + np.linalg.solve(M, tau - bias) * dt
    return q + qd * dt, qd


def test_free_fall_matches_an_independent_integration_of_the_equations_of_motion(planar):
    q0 = np.array([0.3, -0.4, 0.5])
    sim = DynamicJointSimulator(planar, q0)
    tau = np.array([1.0, -0.5, 0.2])
    sim.command(tau, ALL)
    q, qd = q0.copy(), np.zeros(3)
    for _ in range(300):
        sim.step(1e-3)
        q, qd = independent_step(planar, q, qd, tau, 1e-3)
    assert np.abs(q - q0).max() > 0.05, "the arm really moved"
    np.testing.assert_allclose(sim.state.position, q, atol=1e-11)
    np.testing.assert_allclose(sim.state.velocity, qd, atol=1e-10)
    np.testing.assert_allclose(sim.state.effort, tau)


def test_unforced_frictionless_motion_keeps_its_energy_to_first_order_in_dt(planar):
    # Zero effort: the arm swings under gravity alone, so K + u is conserved by the physics.
    # Semi-implicit Euler on a configuration-dependent M drifts by O(dt): the drift must be
    # small and halve when dt halves (a wrong force would give a drift that does not).
    q0 = np.array([0.2, 0.9, -0.7])

    def energy_drift(dt, duration=0.2):
        sim = DynamicJointSimulator(planar, q0)
        sim.release()          # the brakes are engaged at start-up
        e0 = potential_energy(planar, q0)
        sim.run(duration, dt)
        s = sim.state
        return kinetic_energy(planar, s.position, s.velocity) + potential_energy(planar, s.position) - e0

    coarse, fine = energy_drift(2e-4), energy_drift(1e-4)
    swing = potential_energy(planar, q0) - potential_energy(planar, np.array([-np.pi / 2, 0.0, 0.0]))
    assert abs(fine) < 1e-3 * abs(swing)
    assert 1.7 < coarse / fine < 2.3


def test_gravity_torques_hold_the_arm_still_and_coulomb_friction_sticks(puma):
    q0 = np.array([0.0, -0.5, 0.3, 0.0, 0.4, 0.0])
    sim = DynamicJointSimulator(puma, q0)
    six = np.ones(6, dtype=bool)
    sim.command(gravity_torques(puma, q0), six)
    sim.run(1.0, 1e-3)
    np.testing.assert_allclose(sim.state.position, q0, atol=1e-12)
    # Below the Coulomb level a joint does not move; above it, it does.
    f_c = np.array([j.actuator.coulomb_friction for j in puma.joints])
    nudge = gravity_torques(puma, q0) + np.where(np.arange(6) == 0, 0.5 * f_c, 0.0)
    sim.command(nudge, six)
    sim.run(0.5, 1e-3)
    assert sim.state.position[0] == q0[0]
    sim.command(gravity_torques(puma, q0) + np.where(np.arange(6) == 0, 3.0 * f_c, 0.0), six)
    sim.run(0.5, 1e-3)
    assert sim.state.position[0] > q0[0] + 1e-3


def test_efforts_saturate_at_the_effort_limit_and_the_brake_holds(puma):
    sim = DynamicJointSimulator(puma, np.zeros(6))
    sim.command(np.full(6, 1e6), np.ones(6, dtype=bool))
    sim.step(1e-3)
    np.testing.assert_allclose(sim.state.effort, puma.effort_limits)
    sim.stop()
    # The brakes stop the joints at the effort limits (within a few ms from this speed) ...
    sim.run(0.05, 1e-3)
    np.testing.assert_array_equal(sim.state.velocity, 0.0)
    np.testing.assert_array_equal(sim.state.effort, 0.0)
    held = sim.state.position.copy()
    # ... and hold them against gravity whatever was commanded before.
    sim.run(0.5, 1e-3)
    np.testing.assert_array_equal(sim.state.position, held)


def test_the_brakes_hold_from_start_up_until_the_first_command(puma):
    q0 = np.array([0.0, -0.5, 0.3, 0.0, 0.4, 0.0])
    sim = DynamicJointSimulator(puma, q0)
    sim.run(0.5, 1e-3)
    np.testing.assert_array_equal(sim.state.position, q0)
    sim.release()
    sim.run(0.2, 1e-3)
    assert np.abs(sim.state.position - q0).max() > 1e-3, "released, the arm falls under gravity"


def test_an_emergency_stop_ignores_commands_until_released(puma):
    q0 = np.array([0.0, -0.5, 0.3, 0.0, 0.4, 0.0])
    sim = DynamicJointSimulator(puma, q0)
    six = np.ones(6, dtype=bool)
    sim.command(gravity_torques(puma, q0), six)
    sim.emergency_stop()
    assert not sim.command(np.full(6, 50.0), six)
    sim.run(0.3, 1e-3)
    np.testing.assert_array_equal(sim.state.position, q0)
    sim.release()
    assert sim.command(gravity_torques(puma, q0) + 3.0 * np.eye(6)[0] * 30.0, six)
    sim.run(0.3, 1e-3)
    assert sim.state.position[0] > q0[0] + 1e-3


def test_effort_interface_needs_inertial_data(tmp_path):
    text = (ROBOTS / "planar_3r.yaml").read_text()
    cut = text.index("    inertial:   # rod of 0.4 m")
    end = text.index("  - name: joint_3")
    path = tmp_path / "no_inertia.yaml"
    path.write_text(text[:cut] + text[end:])
    with pytest.raises(ValueError, match="joint_2"):
        DynamicJointSimulator(RobotModel.from_yaml(path), np.zeros(3))
