"""sim_driver in real time (issue 19): a stall before the first command (start-up in a busy
graph) is not counted as time the simulation fell behind; a stall once commands flow is, and is
logged. The stall is made with SIGSTOP / SIGCONT on the real process."""
import os
import signal
import time

from diagnostic_msgs.msg import DiagnosticStatus
from robot_samples import ROBOTS
from sensor_msgs.msg import JointState

from arm_control.nodes.sim_driver import LATCHED
from arm_ros.common import RELIABLE

STALL = 0.6     # s: beyond the 0.25 s the driver catches up in one tick


def skipped(status):
    return int({kv.key: kv.value for kv in status[-1].values}["skipped_steps"])


def stall(proc):
    os.kill(proc.popen.pid, signal.SIGSTOP)
    time.sleep(STALL)
    os.kill(proc.popen.pid, signal.SIGCONT)


def test_a_stall_before_the_first_command_is_not_counted_one_after_it_is(ros):
    proc = ros.start("sim_driver", {"robot": str(ROBOTS / "planar_3r.yaml"), "publish_rate": 100.0})
    states, status = [], []
    ros.node.create_subscription(JointState, "/joint_states", states.append, RELIABLE)
    ros.node.create_subscription(DiagnosticStatus, "/sim_driver/status", status.append, LATCHED)
    commands = ros.node.create_publisher(JointState, "/joint_commands", RELIABLE)
    ros.spin_until(lambda: len(states) > 5 and status, 30.0, "the driver to run")
    stall(proc)
    count = len(status)
    ros.spin_until(lambda: len(status) > count + 1, 10.0, "two more status messages")
    assert skipped(status) == 0, "a stall before any command was counted"
    assert "fell" not in proc.log()
    ros.wait_for_subscriber(commands)
    commands.publish(JointState(name=["joint_1"], position=[0.1]))
    ros.spin_until(lambda: abs(states[-1].position[0] - 0.1) < 1e-9, 10.0, "the command to act")
    stall(proc)
    ros.spin_until(lambda: skipped(status) > 0, 10.0, "the stall after the command to be counted")
    assert "simulation fell" in proc.log()
    print(f"\nskipped after a {STALL} s stall with commands flowing: {skipped(status)} steps")
