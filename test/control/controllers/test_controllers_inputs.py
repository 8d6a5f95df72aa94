"""What the controllers take in (holes found by mutation testing,
docs/mutation/arm_control.controllers.md): every unusable measured state or dt named exactly, a
bug inside a law returned as an invalid output, lists and exact limits handled, viscous friction
compensated on its own, and the pure closed loop with invalid outputs, no force sensor and a
time-varying disturbance."""
import re

import numpy as np
from controller_samples import DT, Q0, puma_model
from robot_samples import ROBOTS

from arm_control.controllers import (
    ControlModel,
    JointPDController,
    JointPDGains,
    JointReference,
    MeasuredState,
)
from arm_control.controllers.closed_loop import run_loop
from arm_control.simulation import DynamicJointSimulator
from arm_dynamics.actuator import joint_damping
from arm_kinematics import RobotModel


class _Exploding:
    """A reference whose fields raise: a bug in a law must come back as an invalid output."""

    @property
    def q(self):
        raise RuntimeError("boom")

    qd = qdd = q


def test_measured_state_and_dt_checks_name_what_is_wrong():
    puma = puma_model()
    pd = JointPDController(puma, JointPDGains(100.0, 10.0))
    assert pd.robot is puma and pd.model.robot is puma
    hold = JointReference.hold(Q0)
    cases = [(MeasuredState(np.full(6, np.nan), np.zeros(6)), hold, DT, "measured q is not 6 finite values"),
             (MeasuredState(Q0[:5], np.zeros(5)), hold, DT, "measured q is not 6 finite values"),
             (MeasuredState(Q0, np.zeros(5)), hold, DT, "measured qd is not 6 finite values"),
             (MeasuredState(Q0, np.zeros(6)), hold, np.inf, "dt must be finite and > 0 s, got inf"),
             (MeasuredState(Q0, np.zeros(6)), _Exploding(), DT, "RuntimeError: boom")]
    for state, reference, dt, reason in cases:
        out = pd.compute(state, reference, dt)
        assert out.valid is False and out.reason == reason and out.tau.shape == (6,)
    listed = pd.compute(MeasuredState(list(Q0), [0.0] * 6), hold, DT)
    np.testing.assert_array_equal(listed.tau, pd.compute(MeasuredState(Q0, np.zeros(6)), hold, DT).tau)


def test_a_torque_exactly_at_the_limit_is_not_clamped():
    control = ControlModel(puma_model())
    limits = np.array(puma_model().effort_limits)
    tau, saturated = control.clamp(np.where([True, False] * 3, limits, -limits))
    assert not saturated.any()
    tau, saturated = control.clamp(1.5 * limits)
    np.testing.assert_array_equal(tau, limits)
    assert saturated.all()


def test_viscous_friction_alone_is_compensated(tmp_path):
    """A drive with damping but no Coulomb friction: the belief adds (b + η² b_m) θ̇ to RNEA."""
    text = (ROBOTS / "puma560.yaml").read_text()
    text = re.sub(r"coulomb_friction: [0-9.e-]+", "coulomb_friction: 0.0", text)
    (tmp_path / "puma_viscous.yaml").write_text(text)
    viscous = RobotModel.from_yaml(tmp_path / "puma_viscous.yaml")
    qd = np.random.default_rng(68).uniform(-1.0, 1.0, 6)
    with_drives, bare = ControlModel(viscous), ControlModel(viscous, actuators=False)
    assert not with_drives.coulomb.any() and with_drives.damping.all()
    np.testing.assert_allclose(with_drives.inverse_dynamics(Q0, qd, np.zeros(6), qd)
                               - bare.inverse_dynamics(Q0, qd, np.zeros(6), qd), joint_damping(viscous) * qd,
                               rtol=1e-9, atol=1e-12)


class _NoSensor:
    """A plant without a force sensor (no measure_contact): run_loop records a zero wrench."""

    def __init__(self, simulator):
        self._simulator, self.model = simulator, simulator.model

    @property
    def state(self):
        return self._simulator.state

    def command(self, tau, mask):
        self._simulator.command(tau, mask)

    def step(self, dt):
        self._simulator.step(dt)


def test_run_loop_sends_zero_on_invalid_outputs_plus_a_callable_disturbance():
    """Every output invalid (no reference): the loop sends 0 + d(t), records a zero error and,
    without a sensor, a zero wrench."""
    planar = RobotModel.from_yaml(ROBOTS / "planar_3r.yaml")
    simulator = _NoSensor(DynamicJointSimulator(planar, np.zeros(3)))
    pd = JointPDController(planar, JointPDGains(100.0, 10.0))
    record = run_loop(simulator, pd, lambda t: None, 0.005, DT,
                      disturbance=lambda t: np.array([t, -t, 2 * t]))
    assert not record.valid.any() and record.error.shape == (5, 3) and not record.error.any()
    np.testing.assert_allclose(record.times, DT * np.arange(5))
    np.testing.assert_allclose(record.tau, np.outer(record.times, [1.0, -1.0, 2.0]), atol=1e-15)
    np.testing.assert_array_equal(record.wrench_T, np.zeros((5, 6)))
    constant = run_loop(_NoSensor(DynamicJointSimulator(planar, np.zeros(3))), pd, lambda t: None, 0.003, DT,
                        disturbance=np.array([0.1, 0.2, 0.3]))
    np.testing.assert_array_equal(constant.tau, np.tile([0.1, 0.2, 0.3], (3, 1)))
