"""Computed torque (F46/F47) tracks a PUMA 560 Ruckig move sent through the action, with the exact
model and with a 10 % mass error; PD + gravity on the same move for comparison.

Real processes in lockstep; the figures are from /joint_states against the planned trajectory
(evaluated at the state stamps, the goal starting at a known future stamp).
"""
import numpy as np
from closed_loop_rig import LOCKSTEP, PUMA, Q0, Rig, tracking_errors, trajectory_message

from arm_control.trajectory.limits import JointLimits
from arm_control.trajectory.planner import plan
from arm_control.trajectory_execution import SUCCESSFUL
from arm_kinematics import RobotModel

Q1 = [0.6, -0.9, 0.7, 0.4, 0.8, 0.5]
FIGURES = {}


def ruckig_move(model):
    return plan("ruckig", np.array(Q0), [np.array(Q1)], JointLimits.from_model(model), sample_period=LOCKSTEP)


def track(ros, controller, label):
    model = RobotModel.from_yaml(PUMA)
    rig = Rig(ros, controller=controller)
    samples = ruckig_move(model)
    # A future stamp, so the start is known. Lockstep time runs as fast as the loop can while this
    # process sends the goal: 3 s of simulated time is ahead of it even at a load of 10 (2.2 s seen).
    start = round((rig.now + 3.0) / LOCKSTEP) * LOCKSTEP
    handle = rig.send(trajectory_message(model.joint_names, samples, start, every=5))   # 0.01 s points
    result = rig.result(handle)
    errors = tracking_errors(rig, samples, start)
    # This process may miss some /joint_states under load (the driver's keep-last history
    # overflows while the test is descheduled): the figures use the states it received.
    assert len(errors) >= 0.8 * samples.duration / LOCKSTEP, (len(errors), result.error_string)
    rms, peak = float(np.sqrt(np.mean(errors**2))), float(np.abs(errors).max())
    final = np.abs(rig.states[-1][1] - np.array(Q1)).max()
    print(f"\n{label}: {samples.duration:.3f} s Ruckig move, RMS joint error {rms:.3e} rad, "
          f"max {peak:.3e} rad, final error {final:.2e} rad, "
          f"result {result.error_code} ({result.error_string})")
    FIGURES[label] = rms
    return result, rms, peak


def test_computed_torque_with_the_exact_model_tracks_within_1e_3_rad(ros):
    result, rms, peak = track(ros, {"mode": "computed_torque"}, "computed torque, exact model")
    assert result.error_code == SUCCESSFUL, result.error_string
    assert rms < 1e-3


def test_computed_torque_stays_bounded_with_a_10_percent_mass_error(ros):
    result, rms, peak = track(ros, {"mode": "computed_torque", "model_mass_scale": 1.1},
                              "computed torque, 10 % mass error")
    assert result.error_code == SUCCESSFUL, result.error_string
    assert rms < 5e-3 and peak < 2e-2


def test_pd_plus_gravity_on_the_same_move_for_comparison(ros):
    loose_goal = {f"constraints.{j}.goal": 0.1 for j in RobotModel.from_yaml(PUMA).joint_names}
    result, rms, peak = track(ros, {"mode": "joint_pd", **loose_goal},
                              "PD + gravity (kp 400 N·m/rad, kv 40 N·m·s/rad)")
    assert peak < 0.5, "PD + gravity stays stable"
    assert result.error_code == SUCCESSFUL, result.error_string
    exact = FIGURES.get("computed torque, exact model")
    if exact is not None:
        print(f"PD + gravity RMS / computed torque RMS = {rms / exact:.1f}")
