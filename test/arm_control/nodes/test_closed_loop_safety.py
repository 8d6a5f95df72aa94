"""The controller killed mid-motion: the driver's command timeout (or its overspeed trip, if the
last effort, still applied, runs the arm too fast first) brakes and holds the arm; a
restarted controller takes over from the measured state without a jump. Real time (a timeout is
about wall-clock silence), PUMA 560, driver at 500 Hz."""
import time

import numpy as np
import pytest
from closed_loop_rig import PUMA, Q0, trajectory_message
from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.action import ActionClient
from sensor_msgs.msg import JointState

from arm_control.nodes.sim_driver import LATCHED
from arm_control.ros.trajectory_action import FollowJointTrajectory
from arm_control.trajectory.limits import JointLimits
from arm_control.trajectory.planner import plan
from arm_kinematics import RobotModel
from arm_ros.common import RELIABLE

# s, the driver's command timeout. 0.3 s braked the arm during the first goal's acceptance on
# this 2-core machine (the controller stalls while it validates and hands the goal over), so the
# arm never moved; 1 s leaves that margin and the stop is still asserted within TIMEOUT + 0.5 s.
TIMEOUT = 1.0
FAR = [1.2, -1.2, 0.6, 0.8, 1.0, 1.0]


# Real time by design (the timeout is wall-clock): at a load of 10 the controller cannot answer
# every state and the driver brakes; one rerun, reported as such, separates that from a bug.
@pytest.mark.flaky(reruns=2)
def test_killed_controller_brakes_and_a_restarted_one_resynchronises(ros):
    model = RobotModel.from_yaml(PUMA)
    ros.start("sim_driver", {"robot": PUMA, "command_interface": "effort", "publish_rate": 500.0,
                             "physics_rate": 1000.0, "command_timeout": TIMEOUT, "initial_positions": Q0})
    states, status = [], []
    ros.node.create_subscription(JointState, "/joint_states", lambda m: states.append(
        (m.header.stamp.sec + m.header.stamp.nanosec * 1e-9, np.array(m.position), np.array(m.velocity),
         np.array(m.effort))), RELIABLE)
    ros.node.create_subscription(DiagnosticStatus, "/sim_driver/status", status.append, LATCHED)
    controller = ros.start("arm_controller", {"robot": PUMA, "command_interface": "effort"})
    action = ActionClient(ros.node, FollowJointTrajectory, "/arm_controller/follow_joint_trajectory")
    ros.spin_until(action.server_is_ready, 60.0, "the action server")
    ros.spin_until(lambda: states and np.any(states[-1][3] != 0.0), 30.0, "the controller to drive")

    samples = plan("ruckig", np.array(Q0), [np.array(FAR)], JointLimits.from_model(model),
                   velocity_scaling=0.5, acceleration_scaling=0.5, sample_period=0.01)
    goal = FollowJointTrajectory.Goal(trajectory=trajectory_message(model.joint_names, samples))
    ros.spin_until(action.send_goal_async(goal).done, 30.0, "the goal to be accepted")
    ros.spin_until(lambda: np.abs(states[-1][2]).max() > 0.3, 30.0, "the arm to move")
    time.sleep(0.2)
    controller.popen.kill()                                  # SIGKILL: no goodbye
    t_kill = time.time()
    ros.processes.remove(controller)
    # The held last effort may run the arm over its speed limit first: the drive's overspeed trip.
    ros.spin_until(lambda: "command timeout" in status[-1].message or "overspeed" in status[-1].message,
                   10.0, "the driver to report the timeout (or an overspeed trip)")
    ros.spin_until(lambda: states[-1][0] > t_kill + 1.5, 10.0, "1.5 s after the kill")
    after = [s for s in states if s[0] >= t_kill]
    moving_at_kill = np.abs(after[0][2]).max()
    stopped = next(s for s in after if not np.any(s[2]))
    hold = [s for s in after if s[0] >= stopped[0]]
    drift = max(np.abs(s[1] - stopped[1]).max() for s in hold)
    print(f"\nkilled at {moving_at_kill:.3f} rad/s: stopped {stopped[0] - t_kill:.3f} s after the kill "
          f"(command timeout {TIMEOUT} s), travel per joint "
          f"{np.round(np.abs(stopped[1] - after[0][1]), 3).tolist()} rad, "
          f"drift over {hold[-1][0] - stopped[0]:.2f} s of holding {drift:.1e} rad; "
          f"status: {status[-1].message}")
    assert moving_at_kill > 0.1
    assert stopped[0] - t_kill < TIMEOUT + 0.5
    assert drift == 0.0, "the brakes hold exactly"

    # A new controller takes over from where the arm is: no jump.
    held = states[-1][1]
    ros.start("arm_controller", {"robot": PUMA, "command_interface": "effort"})
    ros.spin_until(lambda: np.any(states[-1][3] != 0.0), 60.0, "the restarted controller to drive")
    t_restart = states[-1][0]
    ros.spin_until(lambda: states[-1][0] > t_restart + 1.0, 10.0, "1 s after the restart")
    jump = max(np.abs(s[1] - held).max() for s in states if s[0] >= t_restart)
    print(f"restarted: max deviation from the held pose over 1 s {jump:.2e} rad; "
          f"status: {status[-1].message}")
    assert jump < 2e-3
    assert status[-1].message.startswith("running")
