"""~/follow_joint_trajectory semantics with real processes (lockstep): every malformed goal is
rejected in the goal response with a log line naming the field (as ros2_controllers' JTC), a new
goal replaces a running one without a jump in the reference, cancel holds, an emergency stop
mid-motion ends the goal with PATH_TOLERANCE_VIOLATED."""
import numpy as np
from arm_interfaces.msg import ControllerState
from closed_loop_rig import LOCKSTEP, PUMA, Q0, Rig, duration, trajectory_message
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from arm_control.ros.trajectory_action import FollowJointTrajectory, JointTolerance
from arm_control.trajectory.limits import JointLimits
from arm_control.trajectory.planner import plan
from arm_control.trajectory.records import JointState
from arm_control.trajectory_execution import INVALID_GOAL, PATH_TOLERANCE_VIOLATED, SUCCESSFUL
from arm_kinematics import RobotModel

MODEL = RobotModel.from_yaml(PUMA)
NAMES = list(MODEL.joint_names)
FAR = [1.2, -1.2, 0.6, 0.8, 1.0, 1.0]


def move(start, q_to, scaling=0.5):
    start = start if isinstance(start, JointState) else np.array(start)
    return plan("ruckig", start, [np.array(q_to)], JointLimits.from_model(MODEL),
                velocity_scaling=scaling, acceleration_scaling=scaling, sample_period=0.01)


def one_point(names, positions, t=0.5):
    return JointTrajectory(joint_names=names, points=[
        JointTrajectoryPoint(positions=positions, time_from_start=duration(t))])


def references(controller_states):
    return np.array([m.reference.positions for m in controller_states])


def offer(rig, trajectory, path_tolerance=()):
    """Send a goal that may be rejected; its handle (handle.accepted says which)."""
    goal = FollowJointTrajectory.Goal(trajectory=trajectory, path_tolerance=list(path_tolerance))
    future = rig.action.send_goal_async(goal)
    rig.ros.spin_until(future.done, 30.0, "the goal response")
    return future.result()


def test_each_malformed_goal_is_rejected_naming_the_field(ros):
    rig = Rig(ros)
    old = one_point(NAMES, Q0)
    old.header.stamp.sec = 0
    old.header.stamp.nanosec = 100_000_000     # 0.1 s + 0.5 s: ended before now (> 0.6 s)
    rig.wait_until(0.7)
    bad = {
        "no points": (JointTrajectory(joint_names=NAMES), "points: the trajectory has no points"),
        "unknown joint": (one_point(NAMES[:5] + ["elbow"], Q0), "unknown joint 'elbow'"),
        "missing joint": (one_point(NAMES[:5], Q0[:5]), "allow_partial_joints_goal is false"),
        "duplicate joint": (one_point(NAMES[:5] + NAMES[:1], Q0), "'joint_1' appears twice"),
        "outside the limits": (one_point(NAMES, [9.0] + Q0[1:]), "outside its limits"),
        "wrong size": (one_point(NAMES, Q0[:4]), "points[0].positions: 4 values for 6"),
        "not finite": (one_point(NAMES, [float("nan")] + Q0[1:]), "positions of joint_1 is not finite"),
        "ended in the past": (old, "header.stamp"),
    }
    times = one_point(NAMES, Q0, 0.5)
    times.points.append(JointTrajectoryPoint(positions=Q0, time_from_start=duration(0.5)))
    bad["time not increasing"] = (times, "points[1].time_from_start")
    for label, (trajectory, field) in bad.items():
        handle = offer(rig, trajectory)
        assert not handle.accepted, label
        ros.spin_until(lambda field=field: field in rig.controller.log(), 10.0, f"the log line of {field}")
        line = next(x for x in rig.controller.log().splitlines() if field in x)
        print(f"\n{label}: {line}")
        assert "WARN" in line and "rejected a goal" in line
    # A tolerance for a joint that does not exist: JTC runs the goal with the default tolerances.
    tolerance = [JointTolerance(name="elbow", position=0.1)]
    handle = offer(rig, one_point(NAMES, Q0), path_tolerance=tolerance)
    assert handle.accepted
    assert rig.result(handle).error_code == SUCCESSFUL
    assert "joint 'elbow' does not exist: using the default tolerances" in rig.controller.log()
    # And a valid one still works afterwards (stamp 0: start now).
    result = rig.result(rig.send(one_point(NAMES, [0.1] + Q0[1:])))
    assert result.error_code == SUCCESSFUL, result.error_string


def test_a_new_goal_replaces_the_running_one_without_a_jump_and_cancel_holds(ros):
    rig = Rig(ros)
    states = []
    ros.node.create_subscription(ControllerState, "/arm_controller/controller_state", states.append, 100)
    # Slow (20 % of the limits): the replacement must find it running even on a loaded machine.
    first = rig.send(trajectory_message(NAMES, move(Q0, FAR, scaling=0.2)))
    rig.wait_until(rig.now + 0.5, "half a second into the first move")
    switch = len(states)
    # The replacement names only where to go and by when (stamp 0: start now), so it starts from the
    # controller's own reference, wherever the loop is when it takes it over. A goal replanned from
    # the last state this test received (once the case here) started from where the arm had been:
    # under load that view lags the lockstep loop, and the reference had to catch up (a jump).
    second_target = [0.3, -0.6, 0.4, 0.2, 0.5, 0.3]
    zero = [0.0] * 6
    second = rig.send(JointTrajectory(joint_names=NAMES, points=[JointTrajectoryPoint(
        positions=second_target, velocities=zero, accelerations=zero, time_from_start=duration(2.0))]))
    result = rig.result(first)
    print(f"\nfirst goal: code {result.error_code}: {result.error_string}")
    assert result.error_code == INVALID_GOAL and "replaced" in result.error_string
    result = rig.result(second)
    assert result.error_code == SUCCESSFUL, result.error_string
    ref = references(states)
    stamps = np.array([m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in states])
    consecutive = np.isclose(np.diff(stamps), LOCKSTEP)      # the test may miss a message under load
    steps = np.where(consecutive, np.abs(np.diff(ref, axis=0)).max(axis=1), 0.0)
    around = steps[max(0, switch - 100):switch + 200]
    assert consecutive[max(0, switch - 100):switch + 200].mean() > 0.5
    v_step = MODEL.velocity_limits.max() * LOCKSTEP
    print(f"max reference step around the replacement {around.max():.2e} rad per cycle "
          f"(v_max·dt = {v_step:.2e} rad)")
    assert around.max() <= v_step, "no jump in the reference"

    # Cancel mid-motion: the goal ends canceled and the arm holds where it was.
    third_from = len(states)
    handle = rig.send(trajectory_message(NAMES, move(second_target, FAR)))
    rig.wait_until(rig.now + 0.4, "0.4 s into the third move")
    cancel = rig.cancel(handle)
    assert len(cancel.goals_canceling) == 1
    result = rig.result(handle)
    assert "canceled" in result.error_string
    # When the loop took the cancel is in its own reference (it stops: zero velocity), not at the
    # time this test's lagging view showed when the cancel was answered.
    def holding():
        away = next((k for k in range(third_from, len(states))      # the third move under way
                     if np.abs(np.subtract(states[k].reference.positions, second_target)).max() > 0.01), None)
        return away is not None and next((k for k in range(away, len(states))
                                          if not np.any(states[k].reference.velocities)), None)
    ros.spin_until(holding, 60.0, "the controller's reference to stop at the cancel")
    m = states[holding()]       # (the reader may have lost the very first message of the hold)
    t_cancel = m.header.stamp.sec + m.header.stamp.nanosec * 1e-9
    at_cancel = np.array(m.reference.positions)     # the hold: the measured pose the cancel found
    # The arm, moving at the cancel, overshoots (~0.02 rad) and comes back with the loop's time
    # constant (~0.07 s): after 0.5 s it is back where the cancel found it, and stays.
    settled = rig.wait_for_state(lambda t, *_: t >= t_cancel + 0.5, 0, "0.5 s after the cancel")
    rig.wait_until(rig.states[settled][0] + 0.5, "half a second of holding")
    held = rig.states[settled][1]
    drift = max(np.abs(s[1] - held).max() for s in rig.states[settled:])
    overshoot = max(np.abs(s[1] - at_cancel).max() for s in rig.states[max(0, settled - 250):settled])
    print(f"after cancel: overshoot {overshoot:.2e} rad, back at the cancel pose within "
          f"{np.abs(held - at_cancel).max():.2e} rad, drift over 0.5 s {drift:.2e} rad")
    assert np.abs(held - at_cancel).max() < 1e-3, "the hold is where the cancel found the arm"
    assert np.abs(held - np.array(FAR)).max() > 0.05, "stopped short of the cancelled target"
    assert drift < 1e-3


# Two causes of a rare "drift after release" (1 run in ~10) were found and fixed: while braked,
# the hold preset the integrator to the last, ignored mid-motion command (ControlLoop,
# tau_applied=False; test_arm_controller_trajectory.py::test_after_a_braked_driver_lets_go...), and
# this test took "held" from its own lagging view of /joint_states, still mid-motion, instead of
# from the braked states (Rig.wait_for_state).
def test_an_emergency_stop_mid_motion_violates_the_path_tolerance(ros):
    rig = Rig(ros)
    tolerance = [JointTolerance(name=name, position=0.05) for name in NAMES]
    handle = rig.send(trajectory_message(NAMES, move(Q0, FAR)), path_tolerance=tolerance)
    rig.wait_until(rig.now + 0.4, "0.4 s into the move")
    t_stop, before_stop = rig.now, len(rig.states)
    assert rig.trigger("/sim_driver/emergency_stop").success
    result = rig.result(handle)
    print(f"\nemergency stop called (the test had seen {t_stop:.3f} s): code {result.error_code}: "
          f"{result.error_string}")
    assert result.error_code == PATH_TOLERANCE_VIOLATED
    assert "braked" in result.error_string
    # Latched: the driver ignores the controller until released (its states carry zero effort)
    # and the brakes stop the arm; after the release the loop holds where the brakes left it.
    def braked(t, q, qd, effort):
        return not np.any(effort)
    first_braked = rig.wait_for_state(braked, before_stop, "the braked driver's states (zero effort)")
    rig.wait_until(rig.states[first_braked][0] + 0.3, "0.3 s of braking")
    held_at = len(rig.states) - 1
    assert braked(*rig.states[held_at]) and not np.any(rig.states[held_at][2]), "braked and at rest"
    held = rig.states[held_at][1]
    assert rig.trigger("/sim_driver/release").success
    released = rig.wait_for_state(lambda *s: not braked(*s), held_at, "the driver to apply efforts again")
    t_release = rig.states[released][0]
    rig.wait_until(t_release + 0.5, "half a second after release")
    drift = max(np.abs(s[1] - held).max() for s in rig.states[held_at:])
    print(f"braked from {rig.states[first_braked][0]:.3f} s, released at {t_release:.3f} s: "
          f"drift over 0.5 s {drift:.2e} rad")
    assert drift < 2e-3


def test_two_goals_sent_at_once_each_get_a_result(ros):
    """The loop takes goals through a one-slot buffer at its next cycle: a goal still waiting
    there when the next one comes never reaches the loop. It is aborted "replaced by a new goal"
    at once (before, it got no result at all: its client waited for ever)."""
    rig = Rig(ros)
    away = (np.array(Q0) + 0.1).tolist()
    goals = [FollowJointTrajectory.Goal(trajectory=one_point(NAMES, q)) for q in (away, Q0)]
    sent = [rig.action.send_goal_async(g) for g in goals]      # no spin between: one burst
    ros.spin_until(lambda: all(f.done() for f in sent), 30.0, "both goal responses")
    first, second = (rig.result(f.result(), timeout=60.0) for f in sent)
    print(f"\nfirst: {first.error_code} {first.error_string}; second: {second.error_code}")
    assert first.error_code == INVALID_GOAL and "replaced" in first.error_string
    assert second.error_code == SUCCESSFUL, second.error_string
