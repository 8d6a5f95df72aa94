"""arm_controller against faults of its driver (issue 22), real processes: a far-future stamp,
a time base that goes back, the driver killed and restarted. Nothing hangs: the running goal is
aborted with a clear code, the status says what happened, the loop recovers by itself."""
import time

import numpy as np
from closed_loop_rig import PUMA, Q0, STATUS_QOS, Rig, duration
from diagnostic_msgs.msg import DiagnosticStatus
from sensor_msgs.msg import JointState
from service_probes import write_fault
from test_lockstep_handshake import joint_state, play_driver, stamp_ns
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from arm_control.trajectory_execution import INVALID_GOAL, PATH_TOLERANCE_VIOLATED, SUCCESSFUL
from arm_kinematics import RobotModel

MODEL = RobotModel.from_yaml(PUMA)
FUTURE_NS = 2_000_000_000 * 1_000_000_000     # 2033 (sec is an int32)
NEAR = (np.array(Q0) + 0.05).tolist()


def one_point(q, t):
    return JointTrajectory(joint_names=list(MODEL.joint_names), points=[
        JointTrajectoryPoint(positions=list(q), time_from_start=duration(t))])


def statuses(ros, topic):
    received = []
    ros.node.create_subscription(DiagnosticStatus, topic, received.append, STATUS_QOS)
    return received


def test_one_far_future_state_is_refused_and_the_loop_goes_on(ros):
    rig = Rig(ros)
    status = statuses(ros, "/arm_controller/status")
    bogus = ros.node.create_publisher(JointState, "/joint_states", 10)
    ros.wait_for_subscriber(bogus)
    msg = JointState(name=list(MODEL.joint_names), position=Q0, velocity=[0.0] * 6, effort=[1.0] * 6)
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(FUTURE_NS, 1_000_000_000)
    bogus.publish(msg)
    ros.spin_until(lambda: any("jumps" in s.message for s in status), 30.0, "the refusal on ~/status")
    rig.states = [s for s in rig.states if s[0] < 1e6]      # the test's own copy of the bogus one
    t = rig.now
    rig.wait_until(t + 0.5, "the lockstep loop to go on")
    result = rig.result(rig.send(one_point(NEAR, 0.5)))
    assert result.error_code == SUCCESSFUL, result.error_string
    ros.spin_until(lambda: status[-1].message == "running", 30.0, "the status back to running")


def test_a_time_base_that_goes_back_is_taken_after_the_state_timeout(ros, robot_path):
    """The first state far in the future (answered: nothing to compare it with), then states of
    an ordinary clock: refused as stale, reported, and after state_timeout taken as the new time
    base (a lockstep driver restarted with its clock at 0 looks the same)."""
    proc, commands, _, states = play_driver(ros, robot_path)
    states.publish(joint_state(FUTURE_NS))
    ros.spin_until(lambda: commands, 20.0, "the command for the first state")
    t = 1_000_000_000
    # Bounded by the wall clock, not by a count of states: the refusals must last state_timeout
    # (1 s) of wall time, which a quiet machine's loop covers in far fewer states than a busy one's.
    deadline = time.monotonic() + 30.0
    while not any(stamp_ns(c) < FUTURE_NS for c in commands):
        states.publish(joint_state(t, commands[-1].effort))
        t += 2_000_000
        ros.executor.spin_once(timeout_sec=0.02)
        assert time.monotonic() < deadline, "no command for the new time base within 30 s"
    assert "stale /joint_states" in proc.log()
    first = next(c for c in commands if stamp_ns(c) < FUTURE_NS)
    assert 1_000_000_000 <= stamp_ns(first) < t


def test_the_driver_killed_and_restarted(ros):
    """Times are wall times of this process (the driver is gone: there is no other clock); the
    bound on the abort is the state timeout plus the watchdog's period (0.25 s) plus what this
    process and the controller are late by, which on a loaded machine is not bounded: printed."""
    rig = Rig(ros, controller={"state_timeout": 1.0})
    status = statuses(ros, "/arm_controller/status")
    handle = rig.send(one_point(NEAR, 60.0))          # still running when the driver dies
    rig.wait_until(rig.now + 0.2, "the goal to run")
    rig.driver.popen.kill()
    t_kill = time.monotonic()
    rig.driver.popen.wait()
    ros.processes.remove(rig.driver)
    aborted = rig.result(handle, timeout=30.0)
    to_abort = time.monotonic() - t_kill
    assert aborted.error_code == PATH_TOLERANCE_VIOLATED, aborted.error_string
    assert "no usable /joint_states" in aborted.error_string, aborted.error_string
    ros.spin_until(lambda: status and status[-1].message.startswith("driver lost"), 10.0, "the status")
    lost = status[-1]
    assert lost.level == DiagnosticStatus.ERROR, lost
    refused = rig.result(rig.send(one_point(NEAR, 0.5)), timeout=30.0)
    assert refused.error_code == INVALID_GOAL and "driver lost" in refused.error_string, refused.error_string
    # Restarted: its clock starts again at 0; the controller takes it up and follows a new goal.
    rig.states.clear()
    rig.driver = ros.start("sim_driver", rig.driver_params)
    t_restart = time.monotonic()
    ros.spin_until(lambda: status[-1].message == "running" and rig.states, 60.0,
                   "the controller to run again (and the restarted driver's states here)")
    to_running = time.monotonic() - t_restart
    assert rig.now < 5.0, "the restarted driver's clock"
    result = rig.result(rig.send(one_point(NEAR, 0.5)))
    assert result.error_code == SUCCESSFUL, result.error_string
    ros.spin_until(lambda: np.abs(rig.states[-1][1] - NEAR).max() < 0.01, 30.0, "the arm at the goal")
    print(f"\ndriver killed: goal aborted {to_abort:.2f} s later ({aborted.error_string!r}); status "
          f"{lost.message!r}; restarted: controller running {to_running:.2f} s after the restart")
    write_fault("fault-driver-killed", "sim_driver SIGKILLed under a running goal, then restarted, "
                "test_closed_loop_faults.py", [
                    ("the running goal", "aborted with a code and a reason",
                     f"PATH_TOLERANCE_VIOLATED: {aborted.error_string}"),
                    ("kill to abort (wall)", "state_timeout 1 s + watchdog 0.25 s + lateness",
                     f"{to_abort:.2f} s"),
                    ("arm_controller ~/status", "ERROR, says the driver is lost", f"{lost.message}"),
                    ("a goal while the driver is down", "ended at once with a code and a reason",
                     f"INVALID_GOAL: {refused.error_string}"),
                    ("driver restarted (clock back at 0)", "the controller runs again by itself",
                     f"status running {to_running:.2f} s after the restart (wall, with the driver's "
                     "start-up)"),
                    ("a goal after the restart", "SUCCESSFUL", f"error code {result.error_code}"),
                ], note="Lockstep driver (its clock restarts at 0), effort interface, PUMA 560.")
