"""The servo as a sampled loop (arm_control.controllers.sampling), pure: the loop matrix against
the characteristic polynomial and against a step-by-step simulation of the controller itself;
the default computed-torque gains stable at every delay up to DESIGN_DELAY periods and every
state interval once scheduled, and unstable without the schedule at the driver's 100 Hz with one
period of delay (the issue's analysis); and the schedule on a simulated arm with late states."""
import math

import numpy as np
import pytest
from robot_samples import ROBOTS

from arm_control.controllers import (
    ComputedTorqueController,
    ComputedTorqueGains,
    JointReference,
    MeasuredState,
)
from arm_control.controllers.sampling import (
    DESIGN_DELAY,
    PERIOD_MARGIN,
    ServoSchedule,
    characteristic_polynomial,
    critical_period,
    loop_matrix,
    spectral_radius,
)
from arm_control.nodes.controller_parameters import GAIN_PARAMETERS

UNIT_MASS_URDF = """<robot name="unit_mass">
  <link name="base"/>
  <link name="slider"><inertial><mass value="1.0"/><origin xyz="0 0 0"/>
    <inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="x" type="prismatic"><parent link="base"/><child link="slider"/><axis xyz="1 0 0"/>
    <limit lower="-10" upper="10" effort="1e9" velocity="100"/></joint>
</robot>"""
DEFAULTS = {gain: default[0] for gain, _, default, _ in GAIN_PARAMETERS["computed_torque"]}
KP, KV, KI = DEFAULTS["kp"], DEFAULTS["kv"], DEFAULTS["ki"]
PERIODS = np.geomspace(1e-4, 0.5, 60)          # s: 10 kHz down to 2 Hz


def test_defaults_are_the_triple_pole_their_comment_states():
    w = KV / 3.0
    assert (KP, KV, KI) == pytest.approx((3.0 * w**2, 3.0 * w, w**3))


@pytest.mark.parametrize("gains", [(KP, KV, KI), (400.0, 40.0, 0.0), (900.0, 10.0, 5000.0)])
@pytest.mark.parametrize("delay", range(4))
def test_loop_matrix_eigenvalues_are_the_roots_of_the_characteristic_polynomial(gains, delay):
    for T in (1e-3, 0.01, 0.05):
        eig = np.sort_complex(np.linalg.eigvals(loop_matrix(*gains, T, delay)))
        roots = np.sort_complex(np.roots(characteristic_polynomial(*gains, T, delay)))
        np.testing.assert_allclose(eig, roots, atol=1e-7 * max(1.0, np.abs(roots).max()))


def simulated_decay(gains, T, delay, cycles=250):
    """The controller itself (ComputedTorqueController on a unit point mass, no gravity, no
    schedule) closing the loop over an exact ZOH double integrator with `delay` periods:
    the growth per period of the error norm over the last cycles."""
    from arm_kinematics import RobotModel
    model = RobotModel.from_urdf(UNIT_MASS_URDF)         # a horizontal slider: M = 1, G = 0
    ct = ComputedTorqueController(model, ComputedTorqueGains(*gains))
    ct.schedule.safe_period[:] = math.inf            # the nominal gains, whatever the period
    q, v = 1e-9, 0.0          # small: the unstable cases must not reach the effort limit
    reference = JointReference(np.zeros(1), np.zeros(1), np.zeros(1))
    queue = [0.0] * delay
    norms = []
    for _ in range(cycles):
        u = float(ct.compute(MeasuredState(np.array([q]), np.array([v])), reference, T).tau[0])
        queue.append(u)
        applied = queue.pop(0)
        q, v = q + v * T + 0.5 * applied * T * T, v + applied * T
        norms.append(math.hypot(q, v * T))
        if norms[-1] > 0.1:           # far below the effort limit: the loop is still linear
            break
    tail = np.array(norms[len(norms) // 2:])
    return (tail[-1] / tail[0]) ** (1.0 / (len(tail) - 1))


@pytest.mark.parametrize("T, delay", [(0.001, 0), (0.01, 0), (0.01, 1), (0.005, 2), (0.02, 0), (0.03, 0)])
def test_spectral_radius_is_the_growth_of_the_simulated_controller(T, delay):
    rho = spectral_radius(KP, KV, KI, T, [delay])
    growth = simulated_decay((KP, KV, KI), T, delay)
    assert growth == pytest.approx(rho, abs=0.02), (rho, growth)


def test_the_issue_analysis_fixed_default_gains_unstable_at_100_hz_with_one_period_late():
    assert spectral_radius(KP, KV, KI, 0.01, [0]) < 1.0
    assert spectral_radius(KP, KV, KI, 0.01, [1]) > 1.05
    assert spectral_radius(KP, KV, KI, 0.03, [0]) > 1.0       # 33 Hz: unstable even on time


def test_scheduled_defaults_are_stable_at_every_period_and_delay_up_to_the_design_delay():
    schedule = ServoSchedule(np.array([KP]), np.array([KV]), np.array([KI]))
    for T in PERIODS:
        schedule.interval = None
        s = float(schedule.update(T)[0])
        rho = spectral_radius(s * s * KP, s * KV, s**3 * KI, T, range(DESIGN_DELAY + 1))
        assert rho < 1.0, (T, s, rho)
        # and with margin: the errors decay at ≥ 0.7 of the (scaled) triple pole's rate s ω
        assert -math.log(rho) / T > 0.7 * s * KV / 3.0, (T, s, rho)
        # the period margin: twice the period (or the same period, poles twice as fast) still stable
        assert spectral_radius(s * s * KP, s * KV, s**3 * KI, T * PERIOD_MARGIN * 0.999,
                               range(DESIGN_DELAY + 1)) < 1.0
    assert float(schedule.update(0.001)[0]) < 1.0       # peak-held: one fast state does not restore it


def test_critical_period_is_where_the_loop_loses_stability():
    for gains in ((KP, KV, KI), (400.0, 40.0, 0.0)):
        T_c = critical_period(*gains)
        delays = range(DESIGN_DELAY + 1)
        assert spectral_radius(*gains, T_c * 0.999, delays) < 1.0
        assert spectral_radius(*gains, T_c * 1.001, delays) >= 1.0
        assert all(spectral_radius(*gains, T, delays) < 1.0 for T in PERIODS if T < T_c * 0.999)
    assert critical_period(0.0, 0.0, 0.0) == math.inf


def test_schedule_releases_slowly_and_keeps_lockstep_nominal():
    schedule = ServoSchedule(np.array([KP]), np.array([KV]), np.array([KI]))
    assert schedule.update(0.002)[0] == 1.0                  # the demo's 2 ms lockstep: nominal gains
    low = float(schedule.update(0.05)[0])
    assert low < 0.1
    t, s = 0.0, low
    while s < 1.0 and t < 60.0:
        s = float(schedule.update(0.002)[0])
        t += 0.002
    assert 2.0 < t < 30.0, t                                 # seconds, not one cycle, to recover


def test_gain_change_is_bumpless_in_the_integral_action():
    model = __import__("arm_kinematics").RobotModel.from_yaml(ROBOTS / "puma560.yaml")
    ct = ComputedTorqueController(model, ComputedTorqueGains(KP, KV, KI, 0.05))
    q0 = np.array([0.0, -0.5, 0.3, 0.0, 0.4, 0.0])
    state = MeasuredState(q0, np.zeros(6))
    reference = ct.reset(state)
    offset = JointReference(q0 + 1e-4, np.zeros(6), np.zeros(6))
    for _ in range(50):
        ct.compute(state, offset, 0.002)
    action = ct.ki * ct.integral
    ct.compute(state, offset, 0.2)                            # a very late state: s drops
    assert ct.bandwidth_scale.max() < 0.05
    np.testing.assert_allclose(ct.ki * ct.integral, action + ct.ki * 1e-4 * 0.2, rtol=1e-9, atol=1e-12)
    assert reference is not None


def test_latency_is_covered_whatever_the_period():
    """An effort computed L after its state is applied floor(L / T) periods late; the schedule
    judges the loop at T̂ ≥ L / DESIGN_DELAY: stable at every (T, L) of the grid."""
    for latency in np.geomspace(1e-3, 0.5, 12):
        for T in np.geomspace(5e-4, 0.2, 12):
            delay = int(latency // T)
            if delay > 40:
                continue
            schedule = ServoSchedule(np.array([KP]), np.array([KV]), np.array([KI]))
            s = float(schedule.update(T, latency)[0])
            assert spectral_radius(s * s * KP, s * KV, s**3 * KI, T, range(delay + 1)) < 1.0, (T, latency)


def arm_at_rest(robot, scheduled, delay, seconds=4.0, seed=3):
    """A third-party arm in DynamicJointSimulator (the driver's physics) under computed torque
    with the default gains, the state interval drawn from 25–70 ms (what a loaded 2-core
    machine gave the full suite) and each effort applied `delay` intervals late (the state's
    latency says so: delay × 50 ms, the mean interval), started 1 mrad
    off its hold pose → (max |q̇|, max |q − q_hold| at the end)."""
    from loop_at_rest import held_at_rest
    from stability_rig import load_model
    model = load_model(robot)
    ct = ComputedTorqueController(model, ComputedTorqueGains(KP, KV, KI, 0.05))
    return held_at_rest(model, ct, scheduled, (0.025, 0.07), delay, delay * 0.05, 1e-3, seconds, seed)


@pytest.mark.parametrize("robot", ["PANDA", "UR5"])
@pytest.mark.parametrize("delay", [0, 1, 3])
def test_third_party_arm_holds_at_slow_late_states_only_when_scheduled(robot, delay):
    max_qd, off = arm_at_rest(robot, True, delay)
    assert max_qd < 0.3 and off < 0.01, (max_qd, off)        # the 1 mrad start decays
    fixed_qd, fixed_off = arm_at_rest(robot, False, delay)
    assert fixed_qd > 10.0 * max_qd, (fixed_qd, fixed_off)    # the nominal gains: unstable


def test_new_gains_keep_the_measured_interval():
    model = __import__("arm_kinematics").RobotModel.from_yaml(ROBOTS / "puma560.yaml")
    ct = ComputedTorqueController(model, ComputedTorqueGains(KP, KV, KI, 0.05))
    state = MeasuredState(np.zeros(6), np.zeros(6))
    reference = JointReference(np.full(6, 1e-4), np.zeros(6), np.zeros(6))
    ct.reset(state)
    ct.compute(state, reference, 0.04)                          # 25 Hz: scaled
    action = ct.ki * ct.integral
    ct.set_gains(ComputedTorqueGains(KP, KV, KI, 0.05))         # the same gains again
    np.testing.assert_allclose(ct.bandwidth_scale, ct.schedule.safe_period / 0.04)
    np.testing.assert_allclose(ct.kv, KV * ct.bandwidth_scale)
    np.testing.assert_allclose(ct.ki * ct.integral, action, rtol=1e-12)
