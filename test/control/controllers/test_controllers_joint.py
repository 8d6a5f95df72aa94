"""Joint-space controllers (F46, F47) against independent references: the closed-form error of
the partitioned law, the static error a PD leaves under a constant disturbance, Newton–Euler's
M, V, G as a second formulation, and PUMA 560 closed loops in the pure simulator."""
import numpy as np
import pytest
from controller_samples import ideal_puma_model, puma_model

from arm_control.controllers import (
    ComputedTorqueController,
    ComputedTorqueGains,
    JointPDController,
    JointPDGains,
    JointReference,
    MeasuredState,
    scaled_model,
)
from arm_control.controllers.closed_loop import joint_reference_of, run_loop
from arm_control.simulation import DynamicJointSimulator
from arm_control.trajectory import JointLimits, RuckigInput, plan_ruckig
from arm_dynamics import inverse_dynamics, mass_matrix
from arm_dynamics.actuator import armature_inertias, joint_damping

Q0 = np.array([0.0, -0.5, -1.0, 0.0, 0.4, 0.0])
Q1 = np.array([0.8, -1.0, -0.3, 0.5, -0.3, 0.6])


def test_gains_are_validated_naming_the_field():
    with pytest.raises(ValueError, match="JointPDGains.kv"):
        JointPDGains(kp=100.0, kv=-1.0).sized(3)
    with pytest.raises(ValueError, match="ComputedTorqueGains.kp must be a number or 3"):
        ComputedTorqueGains(kp=[1.0, 2.0], kv=1.0).sized(3)
    assert "ki" in ComputedTorqueGains(kp=1.0, kv=1.0, ki=np.nan).check()
    assert ComputedTorqueGains(kp=1.0, kv=1.0).check() == ""
    g = ComputedTorqueGains.from_bandwidth(10.0)
    assert (g.kp, g.kv) == (100.0, 20.0)
    g = ComputedTorqueGains.from_bandwidth(10.0, integral=True)     # (s + ω)³
    assert np.allclose(np.poly([-10.0] * 3), [1.0, g.kv, g.kp, g.ki])


def test_bad_input_gives_an_invalid_output_not_an_exception():
    puma = puma_model()
    ct = ComputedTorqueController(puma, ComputedTorqueGains.from_bandwidth(20.0))
    good = MeasuredState(Q0, np.zeros(6))
    ref = JointReference.hold(Q0)
    cases = [(MeasuredState(Q0, np.full(6, np.inf)), ref, 0.001, "measured qd"),
             (MeasuredState(Q0[:5], np.zeros(6)), ref, 0.001, "measured q"),
             (good, JointReference(Q0, np.zeros(6), np.full(6, np.nan)), 0.001, "reference qdd"),
             (good, ref, 0.0, "dt"), (good, ref, float("nan"), "dt"), (good, None, 0.001, "reference q")]
    for state, reference, dt, words in cases:
        out = ct.compute(state, reference, dt)
        assert not out.valid and words in out.reason and not out.tau.any(), out.reason
    assert ct.compute(good, ref, 0.001).valid


def test_pd_law_is_the_servo_plus_newton_euler_gravity():
    puma = puma_model()
    gains = JointPDGains(kp=[400, 500, 300, 50, 40, 30], kv=[20, 25, 15, 2, 2, 1], ki=[10, 0, 0, 0, 0, 1])
    pd = JointPDController(puma, gains)
    q, qd = Q0 + 0.1, np.linspace(-0.3, 0.3, 6)
    ref = JointReference(Q0, np.zeros(6), np.zeros(6))
    out = pd.compute(MeasuredState(q, qd), ref, 0.002)
    e = Q0 - q
    q_mid = q + qd * 0.001          # G at the middle of the 2 ms the effort is held for
    expected = gains.kp * e - np.array(gains.kv) * qd + np.array(gains.ki) * e * 0.002 + \
        inverse_dynamics(puma, q_mid, np.zeros(6), np.zeros(6))
    np.testing.assert_allclose(out.tau, expected, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(out.integral, e * 0.002)         # ∫e of every joint (diagnostic)


def test_bad_gains_are_refused_and_the_old_ones_kept():
    puma = puma_model()
    pd = JointPDController(puma, JointPDGains(100.0, 10.0))
    with pytest.raises(ValueError, match="JointPDGains.kp must be >= 0"):
        pd.set_gains(JointPDGains(kp=[100, 100, -5, 100, 100, 100], kv=10.0))
    np.testing.assert_array_equal(pd.gains.kp, np.full(6, 100.0))


def test_computed_torque_is_M_times_servo_plus_V_plus_G():
    puma = puma_model()
    # second formulation: our Newton–Euler M, V + G plus the drive model of F50 written out
    rng = np.random.default_rng(46)
    gains = ComputedTorqueGains(kp=[100, 200, 300, 400, 500, 600], kv=[20, 25, 30, 35, 40, 45])
    ct = ComputedTorqueController(puma, gains)
    coulomb = np.array([j.actuator.coulomb_friction for j in puma.joints])
    for _ in range(5):
        q, qd = rng.uniform(-1, 1, 6), rng.uniform(-1, 1, 6)
        ref = JointReference(q + rng.uniform(-0.01, 0.01, 6), rng.uniform(-1, 1, 6), rng.uniform(-1, 1, 6))
        out = ct.compute(MeasuredState(q, qd), ref, 0.001)
        servo = ref.qdd + gains.kv * (ref.qd - qd) + gains.kp * (ref.q - q)
        q_mid = q + qd * 0.0005          # α, β at the middle of the 1 ms the effort is held for
        M = mass_matrix(puma, q_mid) + np.diag(armature_inertias(puma))
        expected = (M @ servo + inverse_dynamics(puma, q_mid, qd, np.zeros(6)) + joint_damping(puma) * qd
                    + coulomb * np.tanh(ref.qd / 0.01))
        expected = np.clip(expected, -puma.effort_limits, puma.effort_limits)
        np.testing.assert_allclose(out.tau, expected, rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("integral", [False, True])
def test_exact_model_error_follows_the_closed_form(integral):
    """F46/F47: with the exact model each joint's error obeys ë + K_v ė + K_p e (+ K_i ∫e) = 0.
    From rest with e(0) = e0: e0 (1 + ωt) e^{−ωt} (double pole), e0 (1 + ωt − ω²t²) e^{−ωt}
    (triple pole)."""
    ideal_puma = ideal_puma_model()
    w, dt = 20.0, 0.0005
    e0 = np.array([0.01, -0.015, 0.015, 0.05, -0.04, 0.03])     # small enough not to saturate
    sim = DynamicJointSimulator(ideal_puma, Q0)
    ct = ComputedTorqueController(ideal_puma, ComputedTorqueGains.from_bandwidth(w, integral=integral))
    ref = JointReference.hold(Q0 + e0)
    record = run_loop(sim, ct, lambda t: ref, 0.4, dt, substeps=4)
    t = record.times[:, None]
    shape = (1 + w * t - w**2 * t**2) if integral else (1 + w * t)
    closed_form = e0 * shape * np.exp(-w * t)
    deviation = np.abs(record.error - closed_form).max(axis=0) / np.abs(e0)
    print(f"\nintegral={integral}: max |e_sim − e_closed| / |e0| per joint {np.round(deviation, 4)}")
    assert deviation.max() < 0.02
    # the check can fail: a model with half the masses breaks the decoupled closed form
    sim = DynamicJointSimulator(ideal_puma, Q0)
    gains = ComputedTorqueGains.from_bandwidth(w, integral)
    ct = ComputedTorqueController(scaled_model(ideal_puma, 0.5), gains)
    wrong = run_loop(sim, ct, lambda t: ref, 0.4, dt, substeps=4)
    assert (np.abs(wrong.error - closed_form).max(axis=0) / np.abs(e0)).max() > 0.05


def test_integral_term_removes_a_constant_disturbance():
    """F47: a PD servo settles at M kp e = −d (e = θ_d − θ); the integral term drives e to 0."""
    ideal_puma = ideal_puma_model()
    d = np.array([6.0, -8.0, 4.0, 0.5, -0.4, 0.3])        # N·m, unknown to the controller
    ref = JointReference.hold(Q0)
    w = 15.0
    results = {}
    for integral in (False, True):
        sim = DynamicJointSimulator(ideal_puma, Q0)
        ct = ComputedTorqueController(ideal_puma, ComputedTorqueGains.from_bandwidth(w, integral=integral))
        results[integral] = run_loop(sim, ct, lambda t: ref, 2.0, 0.001, disturbance=d)
    q_end = results[False].q[-1]
    M = mass_matrix(ideal_puma, q_end) + np.diag(armature_inertias(ideal_puma))
    predicted = -np.linalg.solve(M * w**2, d)
    steady_pd, steady_pid = results[False].error[-1], results[True].error[-1]
    print(f"\nPD steady error {np.round(steady_pd, 6)} (predicted {np.round(predicted, 6)}); "
          f"with the integral {np.abs(steady_pid).max():.2e} rad")
    np.testing.assert_allclose(steady_pd, predicted, rtol=0.02, atol=1e-6)
    assert np.abs(steady_pid).max() < 1e-3 * np.abs(predicted).max()


def test_anti_windup_stops_the_integral_while_saturated():
    puma = puma_model()
    gains = JointPDGains(kp=10.0, kv=1.0, ki=[1e5, 1e5, 1e5, 0.0, 0.0, 1.0],
                         integral_limit=[0.5, 0.5, 0.5, 0.5, 0.5, 0.01])
    pd = JointPDController(puma, gains)
    state = MeasuredState(Q0, np.zeros(6))
    pd.reset(state)
    far = JointReference.hold(Q0 + 0.2)
    outs = [pd.compute(state, far, 0.01) for _ in range(20)]
    assert outs[-1].saturated[:3].all()
    # joints 1-3 saturate within a few cycles; from then on their integral stops growing
    first = [int(np.argmax([o.saturated[j] for o in outs])) for j in range(3)]
    for j, k in enumerate(first):
        assert outs[-1].integral[j] == pytest.approx(outs[k + 1].integral[j])
        assert outs[-1].integral[j] < 20 * 0.01 * 0.2
    assert outs[-1].integral[5] == 0.01 and not outs[-1].saturated[5]     # the clamp
    back = pd.compute(state, JointReference.hold(Q0 - 0.2), 0.01)   # the error reverses: it unwinds
    assert (back.integral[:3] < outs[-1].integral[:3]).all()


def test_reset_is_bumpless():
    puma = puma_model()
    state = MeasuredState(Q0, np.array([0.1, -0.2, 0.05, 0.0, 0.1, 0.0]))
    last_tau = np.array([5.0, -20.0, -3.0, 0.2, -0.1, 0.05])
    ct_gains = ComputedTorqueGains.from_bandwidth(20.0, integral=True)
    for controller in (JointPDController(puma, JointPDGains(100.0, 10.0, 50.0)),
                       ComputedTorqueController(puma, ct_gains)):
        reference = controller.reset(state, tau=last_tau)
        np.testing.assert_array_equal(reference.q, Q0)
        out = controller.compute(state, reference, 1e-9)
        np.testing.assert_allclose(out.tau, last_tau, atol=1e-6)
        controller.reset(state)
        assert not controller.integral.any()
        with pytest.raises(ValueError, match="reset needs the measured q"):
            controller.reset(MeasuredState(np.full(6, np.nan), np.zeros(6)))


def _ruckig_move(model):
    limits = JointLimits.from_model(model)
    return plan_ruckig(RuckigInput(Q0, Q1, limits.velocity, limits.acceleration, limits.jerk))


def test_puma_tracks_a_ruckig_trajectory():
    """Computed torque on the full PUMA (drives with friction) at 1 kHz: RMS < 1e-3 rad with the
    exact model, bounded with a 10 % mass error; PD + gravity on the same move for comparison."""
    puma = puma_model()
    trajectory = _ruckig_move(puma)
    reference_at = joint_reference_of(trajectory)
    duration = trajectory.duration + 0.3
    figures = {}
    for name, controller in (
            ("computed torque, exact model", ComputedTorqueController(
                puma, ComputedTorqueGains.from_bandwidth(30.0, integral=True))),
            ("computed torque, 10 % mass error", ComputedTorqueController(
                scaled_model(puma, 1.1), ComputedTorqueGains.from_bandwidth(30.0, integral=True))),
            ("PD + gravity", JointPDController(puma, JointPDGains(kp=[4000, 6000, 3000, 300, 300, 300],
                                                                  kv=[150, 200, 100, 10, 10, 10])))):
        record = run_loop(DynamicJointSimulator(puma, Q0), controller, reference_at, duration, 0.001)
        assert record.valid.all()
        figures[name] = (float(np.sqrt(np.mean(record.error ** 2))), float(np.abs(record.error).max()))
    print(f"\nPUMA 560, Ruckig move of {trajectory.duration:.3f} s at 1 kHz:")
    for name, (rms, peak) in figures.items():
        print(f"  {name}: RMS {rms:.2e} rad, max {peak:.2e} rad")
    assert figures["computed torque, exact model"][0] < 1e-3
    assert figures["computed torque, 10 % mass error"][1] < 1e-2
    assert figures["PD + gravity"][0] > figures["computed torque, exact model"][0]
