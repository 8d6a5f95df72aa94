"""Realtime effort rig for the stability tests and experiments: sim_driver + arm_controller (or
the whole suite, arm_bringup) as real processes, and in the test process the figures the issue
asks for, computed from /joint_states and /sim_driver/status only: overspeed trips, max |q̇|,
drift at rest, and a small FollowJointTrajectory goal.

Real time by design (the point is what a late state does), so every wait is on message stamps
(the driver's clock) or on events, never on a sleep.
"""
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
from closed_loop_rig import DEEP, duration
from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.action import ActionClient
from sensor_msgs.msg import JointState
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from arm_control.nodes.sim_driver import LATCHED
from arm_control.ros.trajectory_action import FollowJointTrajectory

THIRD_PARTY = Path(__file__).parent / "data" / "third_party"
ROBOTS_DIR = Path(__file__).parents[1] / "config" / "robots"
# (robot file, tip link) of the third-party arms (see test/data/third_party/README.md)
PANDA = (str(THIRD_PARTY / "panda.urdf"), "panda_hand_tcp")
PANDA_FINGER = (str(THIRD_PARTY / "panda.urdf"), "panda_leftfinger")     # 7 joints + a finger
UR5 = (str(ROBOTS_DIR / "ur5.urdf"), "tool0")
UR5_THIRD_PARTY = (str(THIRD_PARTY / "ur5_robot.urdf"), "tool0")
KINOVA = (str(THIRD_PARTY / "kinova_j2s6s200.urdf"), "j2s6s200_end_effector")
SUITE_WITHOUT_CONTROLLER = "sim_driver,fk_publisher,robot_markers,ik_server,dynamics_server,trajectory_server"


def load_model(name):
    """The RobotModel of one of the arms above, by its constant's name."""
    from arm_kinematics.robot_files import load_robot_source
    robot, tip_link = globals()[name]
    return load_robot_source(robot, "", "", tip_link).model


def stamp_of(msg):
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


class RealtimeRig:
    """driver: extra sim_driver parameters; controller: extra arm_controller parameters;
    suite=True starts every node through arm_bringup instead (the same parameters to all)."""

    def __init__(self, ros, robot, tip_link, driver=None, controller=None, suite=False,
                 controller_script=None):
        """controller_script: run this Python file as the controller instead of arm_controller
        (an experiment's variant of the node); with suite=True the others come from arm_bringup."""
        self.ros = ros
        from arm_kinematics.robot_files import load_robot_source
        # the chain's joints come first in /joint_states; a whole robot's others (fingers) follow
        self.n = load_robot_source(robot, "", "", tip_link).model.n
        common = {"robot": robot, "tip_link": tip_link, "command_interface": "effort"}
        if suite:
            params = dict(common, **(driver or {}), **(controller or {}))
            ros_args = [a for k, v in params.items() for a in ("-p", f"{k}:={_text(v)}")]
            nodes = ["--nodes", SUITE_WITHOUT_CONTROLLER] if controller_script else []
            self.procs = [ros.start("arm_bringup", args=[*nodes, "--", *ros_args])]
        else:
            self.procs = [ros.start("sim_driver", dict(common, **(driver or {})))]
        if controller_script:
            params = dict(common, **(controller or {}))
            self.procs.append(ros.start("python", params, args=[controller_script]))
        elif not suite:
            self.procs.append(ros.start("arm_controller", dict(common, **(controller or {}))))
        self.states = []            # (t, q, qd, effort)
        self.status = []            # (t of the last state when it arrived, DiagnosticStatus)
        ros.node.create_subscription(JointState, "/joint_states", self.on_state, DEEP)
        ros.node.create_subscription(DiagnosticStatus, "/sim_driver/status",
                                     lambda m: self.status.append((self.now, m)), LATCHED)
        self.action = ActionClient(ros.node, FollowJointTrajectory, "/arm_controller/follow_joint_trajectory")
        ros.spin_until(self.action.server_is_ready, 90.0, "the follow_joint_trajectory action server")
        ros.spin_until(lambda: self.states and np.any(self.states[-1][3] != 0.0), 90.0,
                       "the controller to drive (a non-zero applied effort)")

    def on_state(self, msg):
        self.states.append((stamp_of(msg), np.array(msg.position[:self.n]), np.array(msg.velocity[:self.n]),
                            np.array(msg.effort[:self.n])))

    @property
    def now(self):
        return self.states[-1][0] if self.states else 0.0

    def wait_for_stamp(self, t, timeout):
        self.ros.spin_until(lambda: self.now >= t, timeout, f"a state stamped {t:.2f}")

    def overspeed_trips(self, t0):
        """Overspeed trips reported on ~/status since t0 (each trip is a new status message)."""
        return sum(1 for t, m in self.status if t >= t0 and "overspeed" in m.message
                   and m.message.startswith("braked"))

    def hold_figures(self, seconds, timeout=None):
        """Wait `seconds` of the driver's time at rest → dict(trips, max_qd, drift, states)."""
        t0 = self.now
        q0 = self.states[-1][1]
        first = len(self.states) - 1
        self.wait_for_stamp(t0 + seconds, timeout or 3.0 * seconds + 30.0)
        window = self.states[first:]
        return {"trips": self.overspeed_trips(t0), "states": len(window),
                "max_qd": max(float(np.abs(s[2]).max()) for s in window),
                "drift": max(float(np.abs(s[1] - q0).max()) for s in window),
                "max_interval": float(np.diff([s[0] for s in window]).max())}

    def small_goal(self, joint_names, offset, move_time=1.0, timeout=60.0):
        """A rest-to-rest goal `offset` (rad per joint) away from the measured pose, two points
        (cubic: zero end velocities) → (error_code, error_string, trips, final error)."""
        q0 = self.states[-1][1]
        target = q0 + np.asarray(offset)
        msg = JointTrajectory(joint_names=list(joint_names))
        msg.points.append(JointTrajectoryPoint(positions=target.tolist(), velocities=[0.0] * len(q0),
                                               time_from_start=duration(move_time)))
        t0 = self.now
        future = self.action.send_goal_async(FollowJointTrajectory.Goal(trajectory=msg))
        self.ros.spin_until(future.done, 30.0, "the goal to be accepted")
        handle = future.result()
        assert handle.accepted
        result_future = handle.get_result_async()
        self.ros.spin_until(result_future.done, timeout, "the goal's result")
        result = result_future.result().result
        return (result.error_code, result.error_string, self.overspeed_trips(t0),
                float(np.abs(self.states[-1][1] - target).max()))


def _text(value):
    from ros_harness import _param_text
    return _param_text(value)


class BusyProcesses:
    """`count` busy-looping Python processes beside the rig (the issue's "three busy
    processes"), stopped by their own pids."""

    def __init__(self, count):
        self.count = count
        self.procs = []

    def __enter__(self):
        self.procs = [subprocess.Popen([sys.executable, "-c", "while 1: pass"]) for _ in range(self.count)]
        return self

    def __exit__(self, *exc):
        for p in self.procs:
            p.kill()
            p.wait()


def load_average():
    return os.getloadavg()[0]
