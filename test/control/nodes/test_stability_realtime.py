"""Realtime effort on third-party URDFs, real processes (sim_driver + arm_controller): at rest
with no overspeed trip, no motion and no drift, then a small FollowJointTrajectory goal
SUCCESSFUL with no trip — at the driver's default 100 Hz, and at 25 Hz, the state interval of a
loaded machine (25–70 ms measured with the full suite at load 5–15), where the nominal
computed-torque gains are unstable at any delay (ρ = 4.3 at 40 ms on time): only the
schedule on the measured interval (controllers/sampling.py) holds the arm there.

8 s of driver time at rest: an unstable loop grows by ≥ 7 % a period (ρ ≥ 1.07 at 100 Hz with
one period of delay), so from rounding noise (1e-16 rad) it passes 0.05 rad/s within 6 s at
100 Hz; at 25 Hz within 2 s. Waits are on the driver's stamps, never on sleeps.
"""
import numpy as np
import pytest
import stability_rig
from stability_rig import RealtimeRig, load_average, load_model

REST = 8.0                 # s of driver time at rest
MAX_QD = 0.05              # rad/s
MAX_DRIFT = 0.005          # rad
GOAL_OFFSET = 0.1          # rad on the 2nd and 4th joints (shoulder and elbow), rest to rest in 1 s


@pytest.mark.parametrize("robot, publish_rate", [("PANDA", 100.0), ("PANDA", 25.0), ("UR5", 25.0),
                                                 ("PANDA_FINGER", 25.0)])
def test_realtime_effort_rests_and_reaches_a_small_goal_without_a_trip(ros, robot, publish_rate):
    path, tip_link = getattr(stability_rig, robot)
    rig = RealtimeRig(ros, path, tip_link, driver={"publish_rate": publish_rate})
    rest = rig.hold_figures(REST)
    model = load_model(robot)
    offset = np.zeros(model.n)
    offset[[1, 3]] = GOAL_OFFSET, -GOAL_OFFSET
    code, message, goal_trips, final_error = rig.small_goal(model.joint_names, offset)
    print(f"\n{robot} at {publish_rate:g} Hz (load {load_average():.1f}): {REST:g} s at rest: "
          f"{rest['trips']} trips, max |qd| {rest['max_qd']:.2e} rad/s, drift {rest['drift']:.2e} rad, "
          f"longest state interval {rest['max_interval'] * 1e3:.0f} ms; goal: {code} ({message}), "
          f"{goal_trips} trips, final error {final_error:.2e} rad")
    assert rest["trips"] == 0
    assert rest["max_qd"] < MAX_QD
    assert rest["drift"] < MAX_DRIFT
    assert code == 0, message
    assert goal_trips == 0
