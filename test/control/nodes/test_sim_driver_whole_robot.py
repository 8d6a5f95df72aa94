"""sim_driver on a whole robot (issue 20): with publish_off_chain_joints, /joint_states carry
every movable joint of the URDF (the Panda's chain, then its two fingers), the fingers held at
rest inside their limits while the arm moves, and moved by ~/gripper_command at their velocity
limit; the controller still drives the chain. Lockstep time: each state is one exact step."""
import sys
from pathlib import Path

import numpy as np
import pytest
from closed_loop_rig import duration
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from arm_control.ros.trajectory_action import FollowJointTrajectory
from arm_kinematics.robot_files import load_robot_source
from arm_kinematics.robot_tree import tree_from_urdf
from arm_ros.common import RELIABLE

sys.path.insert(0, str(Path(__file__).parents[2]))
from stability_rig import PANDA  # noqa: E402

FINGERS = ["panda_finger_joint1", "panda_finger_joint2"]
FINGER_SPEED = 0.2          # m/s, the URDF's velocity limit of the fingers
PERIOD = 0.01               # s of simulated time per command


@pytest.fixture
def panda():
    return load_robot_source(PANDA[0], "", "", PANDA[1]).model


def start_driver(ros, **params):
    proc = ros.start("sim_driver", {"robot": PANDA[0], "tip_link": PANDA[1], "time_mode": "lockstep",
                                    "lockstep_period": PERIOD, "publish_off_chain_joints": True, **params})
    states = []
    ros.node.create_subscription(JointState, "/joint_states", states.append, RELIABLE)
    commands = ros.node.create_publisher(JointState, "/joint_commands", RELIABLE)
    gripper = ros.node.create_publisher(Float64, "/sim_driver/gripper_command", RELIABLE)
    ros.spin_until(lambda: states, 30.0, "the initial joint state")
    ros.wait_for_subscriber(commands)
    ros.wait_for_subscriber(gripper)
    return proc, states, commands, gripper


def step(ros, states, commands, names, values, field="position"):
    """One command, one lockstep step: the state it produced."""
    t = round(stamp(states[-1]) / PERIOD) + 1
    commands.publish(JointState(name=names, **{field: [float(v) for v in values]}))
    ros.spin_until(lambda: round(stamp(states[-1]) / PERIOD) == t, 20.0, f"the state of step {t}")
    return states[-1]


def stamp(msg):
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def test_joint_states_carry_every_movable_joint_and_the_fingers_hold(ros, panda):
    _, states, commands, _ = start_driver(ros, command_interface="effort")
    tree = tree_from_urdf(PANDA[0])
    movable = [j.name for j in tree.joints if j.movable]
    first = states[-1]
    assert list(first.name) == panda.joint_names + FINGERS
    assert sorted(first.name) == sorted(movable), "every movable joint of the URDF"
    assert len(first.position) == len(first.velocity) == len(first.effort) == 9
    # at rest inside the limits: mid-range (0 is the fingers' lower limit)
    assert list(first.position[7:]) == [0.02, 0.02] and list(first.effort[7:]) == [0.0, 0.0]
    for j in tree.off_chain(panda.joint_names):
        assert j.limits.lower < 0.02 < j.limits.upper

    # the arm moves (a torque on joint 1), the fingers hold exactly
    effort = np.zeros(7)
    effort[0] = 5.0
    for _ in range(20):
        last = step(ros, states, commands, panda.joint_names, effort, "effort")
    assert abs(last.position[0] - first.position[0]) > 1e-3
    assert list(last.position[7:]) == [0.02, 0.02] and list(last.velocity[7:]) == [0.0, 0.0]


def test_gripper_command_moves_the_fingers_at_their_velocity_limit(ros, panda):
    proc, states, commands, gripper = start_driver(ros)
    hold = list(states[-1].position[:7])
    gripper.publish(Float64(data=0.04))
    fingers = [list(states[-1].position[7:])]
    for _ in range(15):
        fingers.append(list(step(ros, states, commands, panda.joint_names, hold).position[7:]))
    fingers = np.array(fingers)
    np.testing.assert_array_equal(fingers[:, 0], fingers[:, 1])     # the mimic finger follows
    speed = np.diff(fingers[:, 0]) / PERIOD
    assert np.all(speed <= FINGER_SPEED * (1 + 1e-9)) and speed.max() > FINGER_SPEED * (1 - 1e-9)
    assert fingers[-1, 0] == pytest.approx(0.04, abs=1e-12)

    gripper.publish(Float64(data=0.05))        # outside [0, 0.04]: rejected, the fingers stay
    ros.spin_until(lambda: "rejected ~/gripper_command" in proc.log(), 20.0, "the rejection")
    assert "outside the limits of panda_finger_joint1 [0, 0.04]" in proc.log()
    assert list(step(ros, states, commands, panda.joint_names, hold).position[7:]) == [0.04, 0.04]

    reset = ros.node.create_client(Trigger, "/sim_driver/reset")
    assert ros.call(reset, Trigger.Request()).success
    assert list(step(ros, states, commands, panda.joint_names, hold).position[7:]) == [0.02, 0.02]


def test_on_by_default_and_off_when_asked(ros, panda):
    # on by default: RViz and MoveIt see the whole model; off: the chain alone, as before
    on = ros.start("sim_driver", {"robot": PANDA[0], "tip_link": PANDA[1]})
    states = []
    ros.node.create_subscription(JointState, "/joint_states", states.append, RELIABLE)
    ros.spin_until(lambda: states, 30.0, "a joint state")
    assert list(states[-1].name) == panda.joint_names + FINGERS
    assert on.stop() == 0
    ros.start("sim_driver", {"robot": PANDA[0], "tip_link": PANDA[1], "publish_off_chain_joints": False})
    ros.spin_until(lambda: list(states[-1].name) == panda.joint_names, 30.0, "a state of the chain alone")


@pytest.mark.parametrize("interface", ["position", "effort"])
def test_the_controller_moves_the_chain_while_the_fingers_hold(ros, panda, interface):
    common = {"robot": PANDA[0], "tip_link": PANDA[1], "command_interface": interface}
    ros.start("sim_driver", dict(common, publish_off_chain_joints=True))
    ros.start("arm_controller", common)
    states = []
    ros.node.create_subscription(JointState, "/joint_states", states.append, RELIABLE)
    from rclpy.action import ActionClient
    action = ActionClient(ros.node, FollowJointTrajectory, "/arm_controller/follow_joint_trajectory")
    ros.spin_until(action.server_is_ready, 60.0, "the follow_joint_trajectory action server")
    ros.spin_until(lambda: states, 30.0, "a joint state")
    if interface == "effort":     # the brakes hold until the controller's first effort (as stability_rig)
        ros.spin_until(lambda: any(states[-1].effort[:7]), 60.0, "the controller to drive")
    q0 = np.array(states[-1].position[:7])
    target = q0 + 0.1
    goal = JointTrajectory(joint_names=panda.joint_names, points=[JointTrajectoryPoint(
        positions=target.tolist(), velocities=[0.0] * 7, time_from_start=duration(1.0))])
    future = action.send_goal_async(FollowJointTrajectory.Goal(trajectory=goal))
    ros.spin_until(future.done, 30.0, "the goal to be accepted")
    assert future.result().accepted
    result = future.result().get_result_async()
    ros.spin_until(result.done, 60.0, "the goal's result")
    assert result.result().result.error_code == 0, result.result().result.error_string
    np.testing.assert_allclose(states[-1].position[:7], target, atol=1e-2)     # 0.1 rad moved
    assert list(states[-1].name[7:]) == FINGERS and list(states[-1].position[7:]) == [0.02, 0.02]
