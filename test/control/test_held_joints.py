"""The sim_driver's joints off the chain (issue 20): held at rest inside their limits, moved by a
gripper command at their velocity limit in simulated time, the mimic finger following."""
import numpy as np
import pytest
from robot_samples import ROBOTS

from arm_control.held_joints import GripperCommandError, HeldJoints
from arm_kinematics.robot_files import load_robot_source
from arm_kinematics.robot_tree import tree_from_urdf

PANDA = str(ROBOTS.parents[1] / "test" / "data" / "third_party" / "panda.urdf")


@pytest.fixture
def held():
    loaded = load_robot_source(PANDA, "", "", "panda_hand_tcp")
    return HeldJoints(tree_from_urdf(loaded.urdf), loaded.model.joint_names)


def test_held_at_rest_then_moved_at_the_velocity_limit(held):
    assert held.names == ["panda_finger_joint1", "panda_finger_joint2"]
    assert held.driven_names == ["panda_finger_joint1"]
    assert held.position_list == [0.02, 0.02] and held.velocity_list == [0.0, 0.0]
    held.advance(5.0)
    assert held.position_list == [0.02, 0.02] and not held.moving
    held.command(0.0, 5.0)
    trace = []
    for k in range(1, 13):
        held.advance(5.0 + 0.01 * k)
        trace.append(held.position_list[0])
        assert held.position_list[1] == held.position_list[0]
    steps = -np.diff([0.02] + trace)
    assert np.all(steps <= 0.2 * 0.01 + 1e-15) and trace[-1] == 0.0 and not held.moving
    assert held.velocity_list == [0.0, 0.0]


def test_a_target_outside_the_limits_is_refused_and_reset_goes_home(held):
    for bad in (0.05, -0.01, float("nan")):
        with pytest.raises(GripperCommandError, match=r"panda_finger_joint1 \[0, 0.04\]"):
            held.command(bad, 0.0)
    assert not held.moving
    held.command(0.04, 0.0)
    held.advance(1.0)
    assert held.position_list == [0.04, 0.04]
    held.reset(1.0)
    assert held.position_list == [0.02, 0.02]
