"""arm_controller and sim_driver agree on the command interface by themselves, and lockstep runs
with every interface (issue 19). Real processes; the controller's command_interface left at its
default (auto) learns the driver's from the driver's latched ~/status."""
import time

import numpy as np
import pytest
from closed_loop_rig import DEEP, PUMA, Q0, STATUS_QOS, duration, set_mode
from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.action import ActionClient
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from arm_control.ros.trajectory_action import FollowJointTrajectory
from arm_control.trajectory_execution import INVALID_GOAL, SUCCESSFUL
from arm_kinematics import RobotModel

MODEL = RobotModel.from_yaml(PUMA)
TARGET = (np.array(Q0) + [0.1, -0.1, 0.1, 0.1, -0.1, 0.1]).tolist()
MOVE = 1.0      # s


class Loop:
    """sim_driver (lockstep unless told) and arm_controller, a state log and the action."""

    def __init__(self, ros, interface, controller=None, driver=None):
        self.ros, self.states, self.status = ros, [], []
        ros.start("sim_driver", {"robot": PUMA, "command_interface": interface, "time_mode": "lockstep",
                                 "lockstep_period": 0.002, "initial_positions": Q0, **(driver or {})})
        self.controller = ros.start("arm_controller", {"robot": PUMA, **(controller or {})})
        ros.node.create_subscription(JointState, "/joint_states", self.states.append, DEEP)
        ros.node.create_subscription(DiagnosticStatus, "/arm_controller/status", self.status.append,
                                     STATUS_QOS)
        self.action = ActionClient(ros.node, FollowJointTrajectory, "/arm_controller/follow_joint_trajectory")
        ros.spin_until(self.action.server_is_ready, 60.0, "the follow_joint_trajectory action server")
        ros.spin_until(lambda: self.states, 60.0, "the first joint state")

    def goal(self, target=TARGET, timeout=60.0, start=0.0):
        """Send a one-point goal of MOVE s (stamped `start`, 0 = now); (result, wall seconds to it)."""
        trajectory = JointTrajectory(joint_names=list(MODEL.joint_names), points=[
            JointTrajectoryPoint(positions=list(target), time_from_start=duration(MOVE))])
        stamp = duration(start)
        trajectory.header.stamp.sec, trajectory.header.stamp.nanosec = stamp.sec, stamp.nanosec
        sent = time.monotonic()
        future = self.action.send_goal_async(FollowJointTrajectory.Goal(trajectory=trajectory))
        self.ros.spin_until(future.done, 30.0, "the goal to be accepted")
        result = future.result().get_result_async()
        self.ros.spin_until(result.done, timeout, "the action result")
        return result.result().result, time.monotonic() - sent


def seconds(msg):
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


@pytest.mark.parametrize("interface", ["position", "velocity", "effort"])
def test_lockstep_follows_a_goal_with_every_command_interface(ros, interface):
    loop = Loop(ros, interface)
    # Stamped 0 = "start now": a lockstep loop runs as fast as the machine lets it, so any margin
    # ahead of the last state this test saw (its view lags) may already be past when the goal
    # arrives (0.5 s ahead was, on a fast run: OLD_HEADER_TIMESTAMP). The end is read in the states
    # that follow the result: this test's view lags the loop (by more simulated time the faster the
    # loop runs), so the states are followed until the arm is at the target, where it holds.
    result, wall = loop.goal(start=0.0)
    assert result.error_code == SUCCESSFUL, result.error_string
    assert wall < 60.0

    def error():
        return np.abs(np.array(loop.states[-1].position) - TARGET).max()
    ros.spin_until(lambda: error() < 0.01, 30.0, f"the states to show the arm at the target "
                   f"(last {seconds(loop.states[-1]):.3f} s, error {error():.3g} rad)")
    print(f"\n{interface}: SUCCESSFUL in {wall:.2f} s wall, final error {error():.2e} rad")
    assert f"sending {interface} commands" in loop.controller.log()


def test_an_explicit_interface_other_than_the_drivers_refuses_goals_naming_both(ros):
    loop = Loop(ros, "effort", controller={"command_interface": "position"})
    # "refusing goals: ..." when it learns the driver's interface, then "holding (no command sent):
    # ..." at each state; a reader joining late gets only the newest of the two (transient local).
    ros.spin_until(lambda: any("the controller sends position commands but the driver" in s.message
                               and s.level == DiagnosticStatus.ERROR for s in loop.status), 30.0,
                   "the controller's refusal on its status")
    result, _ = loop.goal()
    assert result.error_code == INVALID_GOAL
    assert "sends position commands" in result.error_string and "reads effort" in result.error_string, \
        result.error_string
    assert "rejected /joint_commands" not in ros.processes[0].log(), "the controller commanded anyway"


def test_an_effort_mode_on_a_kinematic_interface_is_refused_at_start_and_at_set_mode(ros):
    loop = Loop(ros, "position")
    ros.spin_until(lambda: "sending position commands" in loop.controller.log(), 30.0, "the interface")
    response = set_mode(loop, "joint_pd")
    assert not response.success
    assert "joint_pd needs the effort interface" in response.error_code.message
    assert "position" in response.error_code.message, response.error_code.message
    result, _ = loop.goal()
    assert result.error_code == SUCCESSFUL, "the refused switch changed the mode"
    refused = ros.start("arm_controller", {"robot": PUMA, "mode": "joint_pd",
                                           "command_interface": "velocity"})
    assert refused.popen.wait(timeout=60) == 2
    assert "parameter 'mode': mode joint_pd needs the effort interface" in refused.log(), refused.log()
