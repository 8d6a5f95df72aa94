"""The controller killed mid-motion (issue 22): the driver's command timeout (or its overspeed
trip, if the last effort, still applied, runs the arm too fast first) brakes and holds the arm;
a restarted controller takes over from the measured state without a jump, and its first goal
succeeds. Real time (a timeout is about wall-clock silence), PUMA 560; the figures go to
docs/robustness.md.

Load: every time is read from the driver's own stamps (its clock is the wall clock in real
time): the last command is applied from the first state carrying its effort, the brake from the
first state with none; the bound on the time between them is the timeout plus what the driver
itself was late by (the largest gap between its states then: a starved driver checks its
timeout late, which is the machine's doing, not the driver's). The kill comes while the newest
state delivered shows motion (the test's full view of the states lags under load: killed at the
end of the move, the arm was at rest before any brake, which failed the test at load 20).
The restarted controller's goal is judged with tolerances of 0.05 rad and 5 s (what is tested
is that it is accepted and run; on a loaded machine the servo's gains are scaled down for the
longer intervals between states, controllers/sampling.py, and it ends a few mrad off)."""
import time

import numpy as np
from closed_loop_rig import PUMA, Q0, duration, trajectory_message
from control_msgs.msg import JointTolerance
from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.action import ActionClient
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from service_probes import write_fault
from std_srvs.srv import Trigger

from arm_control.nodes.sim_driver import LATCHED
from arm_control.ros.trajectory_action import FollowJointTrajectory
from arm_control.trajectory.limits import JointLimits
from arm_control.trajectory.planner import plan
from arm_kinematics import RobotModel
from arm_ros.common import RELIABLE_PUBLISHER

# s, the driver's command timeout. 0.3 s braked the arm during the first goal's acceptance on
# this 2-core machine (the controller stalls while it validates and hands the goal over), so the
# arm never moved; 1 s leaves that margin.
TIMEOUT = 1.0
BRAKING = 0.3          # s: from the brake to rest (brake friction = the effort limit; measured ~0.02 s)
RATE = 500.0           # Hz, /joint_states
TICK = 2.0 / RATE      # s: the timeout is checked once per state period, the command applied at the next
FAR = [1.2, -1.2, 0.6, 0.8, 1.0, 1.0]
MIDDLE = ((np.array(Q0) + FAR) / 2).tolist()
NEWEST = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE)
GOAL_TOLERANCE = 0.05  # rad


def goal_between(model, start, end, tolerance=0.0, time_tolerance=0.0):
    samples = plan("ruckig", np.array(start), [np.array(end)], JointLimits.from_model(model),
                   velocity_scaling=0.5, acceleration_scaling=0.5, sample_period=0.01)
    tolerances = [JointTolerance(name=n, position=tolerance) for n in model.joint_names] if tolerance else []
    return FollowJointTrajectory.Goal(trajectory=trajectory_message(model.joint_names, samples),
                                      goal_tolerance=tolerances, goal_time_tolerance=duration(time_tolerance))


def send_resending(ros, action, goal, timeout=60.0, resend_after=5.0):
    """The goal's handle, the goal sent again after `resend_after` s without an answer: a new
    server's answer to the first request after discovery can be lost (ros2/rmw_fastrtps#467, as
    for services: ros_harness.call); a second goal accepted replaces the first in the controller."""
    deadline = time.monotonic() + timeout
    while True:
        future = action.send_goal_async(goal)
        try:
            ros.spin_until(future.done, min(resend_after, max(0.1, deadline - time.monotonic())),
                           "the goal to be accepted")
            return future.result()
        except AssertionError:
            if time.monotonic() >= deadline:
                raise


def test_killed_controller_brakes_and_a_restarted_one_resynchronises(ros):
    model = RobotModel.from_yaml(PUMA)
    ros.start("sim_driver", {"robot": PUMA, "command_interface": "effort", "publish_rate": RATE,
                             "physics_rate": 1000.0, "command_timeout": TIMEOUT, "initial_positions": Q0})
    states, status, commands = [], [], []
    ros.node.create_subscription(JointState, "/joint_states", lambda m: states.append(
        (m.header.stamp.sec + m.header.stamp.nanosec * 1e-9, np.array(m.position), np.array(m.velocity),
         np.array(m.effort))), RELIABLE_PUBLISHER)
    ros.node.create_subscription(JointState, "/joint_commands", lambda m: commands.append(
        (m.header.stamp.sec + m.header.stamp.nanosec * 1e-9, np.array(m.effort))), RELIABLE_PUBLISHER)
    ros.node.create_subscription(DiagnosticStatus, "/sim_driver/status", status.append, LATCHED)
    newest = []
    ros.node.create_subscription(JointState, "/joint_states", newest.append, NEWEST)
    controller = ros.start("arm_controller", {"robot": PUMA, "command_interface": "effort"})
    action = ActionClient(ros.node, FollowJointTrajectory, "/arm_controller/follow_joint_trajectory")
    ros.spin_until(action.server_is_ready, 60.0, "the action server")
    ros.spin_until(lambda: states and np.any(states[-1][3] != 0.0), 30.0, "the controller to drive")

    ros.spin_until(action.send_goal_async(goal_between(model, Q0, FAR)).done, 30.0, "the goal to be accepted")
    # Moving now, by the newest state delivered (a reader of one sample): the test's full view of
    # the states lags under load, and a kill at the end of the move would brake an arm at rest.
    ros.spin_until(lambda: newest and np.abs(newest[-1].velocity).max() > 0.3, 60.0, "the arm to move")
    controller.popen.kill()                                  # SIGKILL: no goodbye
    controller.popen.wait()
    ros.processes.remove(controller)
    start = max(0, len(states) - int(2 * RATE))       # 2 s before this process's view of the kill
    # The last command the driver had: the newest this process saw of the dead controller, applied
    # from the first state that carries its effort (the driver's clock; the command's own stamp is
    # the state it answered, older by the controller's latency). The brake is the first state after
    # it with no effort applied (a braked drive applies none), at rest the first without motion.
    # Found in the states once they are all here (this process's view of states and commands lags,
    # and may still hold a brake from before the kill: a controller stalled over 1 s by the load).
    def brake_and_rest():
        if not commands:            # none delivered to this process yet (its view lags): wait for them
            return None
        stamp, effort = max(commands, key=lambda c: c[0])
        after = states[start:]
        applied = next((s[0] for s in after if s[0] > stamp and np.array_equal(s[3], effort)), stamp)
        engaged = next((s for s in after if s[0] > applied and not np.any(s[3])), None)
        stopped = engaged and next((s for s in after if s[0] >= engaged[0] and not np.any(s[2])), None)
        return (applied, engaged, stopped) if stopped and states[-1][0] > stopped[0] + 1.5 else None
    ros.spin_until(brake_and_rest, 30.0, "the brake, the arm at rest and 1.5 s of holding")
    # The held last effort may run the arm over its speed limit first: the drive's overspeed trip.
    ros.spin_until(lambda: "command timeout" in status[-1].message or "overspeed" in status[-1].message,
                   30.0, "the driver to report the timeout (or an overspeed trip)")
    braked = status[-1].message
    last_command, engaged, stopped = brake_and_rest()
    window = [s for s in states if last_command <= s[0] <= engaged[0]]
    late = max(np.diff([s[0] for s in window]), default=0.0)
    moving_at_kill = np.abs(window[0][2]).max()
    hold = [s for s in states if s[0] >= stopped[0]]
    drift = max(np.abs(s[1] - stopped[1]).max() for s in hold)
    time_to_brake, braking = engaged[0] - last_command, stopped[0] - engaged[0]
    print(f"\nkilled at {moving_at_kill:.3f} rad/s: braked {time_to_brake:.3f} s after the last command "
          f"applied (command timeout {TIMEOUT} s; the driver's largest gap between states meanwhile "
          f"{late:.3f} s), "
          f"at rest {braking:.3f} s later, drift over {hold[-1][0] - stopped[0]:.2f} s of holding "
          f"{drift:.1e} rad; status: {braked}")
    assert moving_at_kill > 0.1
    assert time_to_brake < TIMEOUT + late + TICK, time_to_brake
    assert "overspeed" in braked or time_to_brake > TIMEOUT - TICK, "braked before the timeout: " + braked
    assert braking < BRAKING, braking
    assert drift == 0.0, "the brakes hold exactly"

    # An overspeed trip is latched: an operator resets the driver (~/release would leave the arm
    # with neither brake nor torque until the next command). The brakes hold the reset pose.
    if "overspeed" in braked:
        assert ros.call(ros.node.create_client(Trigger, "/sim_driver/reset"), Trigger.Request()).success
        ros.spin_until(lambda: np.array_equal(states[-1][1], Q0), 30.0, "the reset pose")
    # A new controller takes over from where the arm is: no jump; its first goal succeeds.
    held = states[-1][1]
    ros.start("arm_controller", {"robot": PUMA, "command_interface": "effort"})
    ros.spin_until(action.server_is_ready, 60.0, "the restarted action server")
    ros.spin_until(lambda: np.any(states[-1][3] != 0.0), 60.0, "the restarted controller to drive")
    t_restart = states[-1][0]
    ros.spin_until(lambda: states[-1][0] > t_restart + 1.0, 30.0, "1 s after the restart")
    jump = max(np.abs(s[1] - held).max() for s in states if s[0] >= t_restart)
    handle = send_resending(ros, action, goal_between(model, held, MIDDLE, GOAL_TOLERANCE, 5.0))
    result = handle.get_result_async()
    ros.spin_until(result.done, 120.0, "the new goal's result")
    outcome = result.result().result
    t_result = time.time()           # real time: the driver's stamps are this clock's
    ros.spin_until(lambda: states[-1][0] > t_result, 30.0, "the states up to the result")
    back = np.abs(states[-1][1] - MIDDLE).max()
    print(f"restarted: max deviation from the held pose over 1 s {jump:.2e} rad; new goal: error code "
          f"{outcome.error_code} {outcome.error_string!r}, {back:.1e} rad from its goal")
    assert jump < 2e-3
    assert status[-1].message.startswith("running")
    assert outcome.error_code == 0, outcome.error_string
    write_fault("fault-controller-killed", "arm_controller SIGKILLed mid-move, test_closed_loop_safety.py", [
        ("speed when killed", "moving (> 0.1 rad/s)", f"{moving_at_kill:.3f} rad/s"),
        ("time to brake: the last command applied to the brake", f"command timeout {TIMEOUT:g} s + the "
         "driver's own lateness", f"{time_to_brake:.3f} s (driver late by at most {late:.3f} s)"),
        ("brake to rest", f"< {BRAKING:g} s", f"{braking:.3f} s"),
        ("drift while braked", "0 rad over 1.5 s", f"{drift:.1e} rad over {hold[-1][0] - stopped[0]:.2f} s"),
        ("restarted controller: jump from the held (or, after a trip, reset) pose", "< 2e-3 rad over 1 s",
         f"{jump:.2e} rad"),
        ("restarted controller: a new goal", f"SUCCESSFUL (tolerance {GOAL_TOLERANCE:g} rad, 5 s)",
         f"error code {outcome.error_code}, "
         f"{back:.1e} rad from its goal"),
    ], note=f"Real time, driver at {RATE:g} Hz, physics 1 kHz, effort interface; times are the driver's "
            f"stamps. The driver's status after the kill: \"{braked}\".")
