"""The lockstep handshake between arm_controller and sim_driver survives a lost command, and a
controller joining a running graph waits for its readers (real processes, the test playing the
other side).

A restarted controller's first command was once sent before the lockstep driver's reader had
matched it: lost, and the driver then waited for ever (it repeats its state every 0.5 s; the
controller took the repeat for a stale state)."""
import time

import numpy as np
from closed_loop_rig import STATUS_QOS
from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState

from arm_ros.common import LATCHED

RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
# A reader no volatile writer can match (it asks for transient local): it stays on the graph
# unmatched, as a reader not yet matched does.
NEVER_MATCHED = LATCHED
NAMES = ["joint_1", "joint_2", "joint_3"]


def stamp_ns(msg):
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def test_a_lockstep_driver_steps_once_per_stamp(ros, robot_path):
    """The same stamped command twice is one step of lockstep_period; a new stamp, another step;
    unstamped commands step each time (a commander that does not stamp)."""
    ros.start("sim_driver", {"robot": robot_path("planar_3r"), "time_mode": "lockstep",
                             "lockstep_period": 0.01})
    states = []
    ros.node.create_subscription(JointState, "/joint_states", states.append, RELIABLE)
    commands = ros.node.create_publisher(JointState, "/joint_commands", RELIABLE)
    ros.spin_until(lambda: states, 20.0, "the initial joint state")
    ros.wait_for_subscriber(commands)

    def command(stamp_msg=None):
        msg = JointState(name=["joint_1"], position=[0.1])
        if stamp_msg is not None:
            msg.header.stamp = stamp_msg.header.stamp
        commands.publish(msg)

    command()                           # the initial state's stamp is 0, i.e. unstamped
    ros.spin_until(lambda: stamp_ns(states[-1]) == 10_000_000, 10.0, "the first step")
    at_10ms = states[-1]
    command(at_10ms)
    ros.spin_until(lambda: stamp_ns(states[-1]) == 20_000_000, 10.0, "the step for the 10 ms state")
    command(at_10ms)                    # resent: the driver has stepped for this stamp already
    command(states[-1])                 # a new stamp: one step more
    ros.spin_until(lambda: stamp_ns(states[-1]) >= 30_000_000, 10.0, "the step for the 20 ms state")
    command()
    command()
    ros.spin_until(lambda: stamp_ns(states[-1]) >= 50_000_000, 10.0, "two unstamped steps")
    spin_for(ros, 0.3)
    assert stamp_ns(states[-1]) == 50_000_000, "one step per stamped command, one per unstamped"


def spin_for(ros, seconds):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        ros.executor.spin_once(timeout_sec=0.02)


def play_driver(ros, robot_path, params=()):
    """arm_controller (effort interface) against the test playing a lockstep driver."""
    proc = ros.start("arm_controller", {"robot": robot_path("planar_3r"), "command_interface": "effort",
                                        "mode": "computed_torque", **dict(params)})
    commands, statuses = [], []
    ros.node.create_subscription(JointState, "/joint_commands", commands.append, RELIABLE)
    ros.node.create_subscription(DiagnosticStatus, "/arm_controller/status", statuses.append, STATUS_QOS)
    states = ros.node.create_publisher(JointState, "/joint_states", RELIABLE)
    ros.wait_for_subscriber(states)
    return proc, commands, statuses, states


def joint_state(t_ns, effort=(0.0, 0.0, 0.0)):
    msg = JointState(name=NAMES, position=[0.1, -0.2, 0.3], velocity=[0.0] * 3, effort=list(effort))
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(t_ns, 1_000_000_000)
    return msg


def test_the_controller_answers_a_repeated_state_with_the_same_command(ros, robot_path):
    _, commands, _, states = play_driver(ros, robot_path)
    states.publish(joint_state(1_000_000_000))
    ros.spin_until(lambda: commands, 20.0, "the command for the first state")
    first = commands[-1]
    assert stamp_ns(first) == 1_000_000_000 and np.any(first.effort)
    # The next state reports the effort applied (not braked), then it is repeated.
    states.publish(joint_state(1_002_000_000, first.effort))
    ros.spin_until(lambda: len(commands) >= 2, 10.0, "the command for the second state")
    states.publish(joint_state(1_002_000_000, first.effort))
    ros.spin_until(lambda: len(commands) >= 3, 10.0, "a command for the repeated state")
    assert stamp_ns(commands[2]) == stamp_ns(commands[1]) == 1_002_000_000
    assert list(commands[2].effort) == list(commands[1].effort)
    states.publish(joint_state(1_001_000_000, first.effort))      # older: still not answered
    spin_for(ros, 0.5)
    assert len(commands) == 3, "an older state got a command"


def test_a_controller_waits_for_the_readers_on_the_graph_then_starts_at_the_timeout(ros, robot_path):
    """A reader of /joint_commands that never matches: no command for match_timeout, ~/status
    says what it waits for, then it starts, and the log names the unmatched topic."""
    ros.node.create_subscription(JointState, "/joint_commands", lambda _: None, NEVER_MATCHED)
    started = time.monotonic()          # the controller's timeout starts after this
    # 6 s: under load the controller's reader of /joint_states matched the test's writer up to 3 s
    # after start, and no state then reached it before a 3 s timeout.
    proc, commands, statuses, states = play_driver(ros, robot_path, {"match_timeout": 6.0})
    t = 1_000_000_000
    while not commands and time.monotonic() - started < 30.0:
        states.publish(joint_state(t))
        t += 2_000_000
        spin_for(ros, 0.05)
    assert commands, "no command 30 s after start"
    first_command = time.monotonic()
    assert first_command - started >= 6.0, f"a command {first_command - started:.2f} s after start"
    assert any("waiting for readers to match: /joint_commands: matched 1 of 2 reader(s)" in s.message
               for s in statuses), [s.message for s in statuses]
    ros.spin_until(lambda: "starting with unmatched readers" in proc.log(), 10.0, "the warning")
    assert "/joint_commands: matched 1 of 2 reader(s)" in proc.log().split("starting with unmatched")[1]


def test_a_controller_whose_readers_match_answers_the_first_state(ros, robot_path):
    _, commands, _, states = play_driver(ros, robot_path, {"match_timeout": 30.0})
    sent = time.monotonic()
    states.publish(joint_state(1_000_000_000))
    ros.spin_until(lambda: commands, 20.0, "the command for the first state")
    assert time.monotonic() - sent < 10.0
    assert stamp_ns(commands[0]) == 1_000_000_000
