"""The whole URDF tree beside the chain (issue 20): off-chain joints, mimic rules, resting
positions, the /tf of off-chain joints, and the reader of whole-robot joint states."""
import numpy as np
import pytest
from robot_samples import ROBOTS

from arm_kinematics.robot_description import JointLimits, RobotDescriptionError
from arm_kinematics.robot_files import load_robot_source
from arm_kinematics.robot_tree import resting_position, tree_from_urdf
from arm_kinematics.tf_tree import TransformTree
from arm_kinematics.whole_joint_states import JointStatesError, WholeJointStates

PANDA = str(ROBOTS.parents[1] / "test" / "data" / "third_party" / "panda.urdf")
FINGERS = ["panda_finger_joint1", "panda_finger_joint2"]


@pytest.fixture(scope="module")
def panda():
    loaded = load_robot_source(PANDA, "", "", "panda_hand_tcp")
    assert loaded.tree is loaded.tree, "read once"
    assert [j.name for j in loaded.tree.joints] == [j.name for j in tree_from_urdf(PANDA).joints]
    return loaded.model, loaded.tree


def test_the_tree_keeps_every_joint_and_names_those_off_the_chain(panda):
    model, tree = panda
    assert len(tree.links) == 13 and len(tree.joints) == 12 and tree.root == "panda_link0"
    assert [j.name for j in tree.off_chain(model.joint_names)] == FINGERS
    finger = tree.joint(FINGERS[0])
    assert finger.type == "prismatic" and finger.parent == "panda_hand" and finger.child == "panda_leftfinger"
    assert (finger.limits.lower, finger.limits.upper, finger.limits.velocity) == (0.0, 0.04, 0.2)
    np.testing.assert_allclose(finger.axis, [0, 1, 0])
    mimic = tree.joint(FINGERS[1]).mimic
    assert (mimic.joint, mimic.multiplier, mimic.offset) == (FINGERS[0], 1.0, 0.0)
    # a chain through a finger (the stability tests' panda_leftfinger tip) leaves one finger off it
    tip_model = load_robot_source(PANDA, "", "", "panda_leftfinger").model
    assert [j.name for j in tree.off_chain(tip_model.joint_names)] == FINGERS[1:]


def test_a_mimic_of_no_movable_joint_is_refused():
    xml = ('<robot name="r"><link name="a"/><link name="b"/><joint name="j" type="prismatic">'
           '<parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="0" upper="1" '
           'effort="1" velocity="1"/><mimic joint="nope"/></joint></robot>')
    with pytest.raises(RobotDescriptionError, match=r"joint\[j\]\.mimic: master 'nope'"):
        tree_from_urdf(xml)


@pytest.mark.parametrize("lower, upper, expected", [(0.0, 0.04, 0.02), (-1.0, 1.0, 0.0),
                                                    (-0.0175, 3.7525, 1.8675), (-np.inf, np.inf, 0.0)])
def test_resting_position_keeps_clear_of_the_limits(lower, upper, expected):
    assert resting_position(JointLimits(lower, upper, 1.0, 1.0, 1.0, 1.0)) == pytest.approx(expected)


def test_off_chain_transforms_take_positions_by_name_and_mimics_from_their_master(panda):
    model, tree = panda
    tf = TransformTree(tree, model.joint_names, "left/")
    assert tf.off_chain_names == FINGERS
    assert tf.off_chain_transforms({}) == []          # never received: not published
    out = {child: T for _, child, T in tf.off_chain_transforms({FINGERS[0]: 0.03})}
    assert set(out) == {"left/panda_leftfinger", "left/panda_rightfinger"}
    assert out["left/panda_leftfinger"][1, 3] == pytest.approx(0.03)
    assert out["left/panda_rightfinger"][1, 3] == pytest.approx(-0.03)


def test_whole_joint_states_read_the_chain_and_keep_the_rest(panda):
    model, tree = panda
    reader = WholeJointStates(model.joint_names, FINGERS)
    q = np.linspace(-0.5, 0.5, 7)
    got, qd = reader.read(model.joint_names + FINGERS, list(q) + [0.01, 0.01], [0.0] * 9)
    np.testing.assert_array_equal(got, q)
    np.testing.assert_array_equal(qd, np.zeros(7))
    assert reader.positions == {FINGERS[0]: 0.01, FINGERS[1]: 0.01}
    # any order; the fingers alone (a gripper driver) give no q but update the positions
    got, _ = reader.read(list(reversed(model.joint_names)), list(reversed(q)))
    np.testing.assert_array_equal(got, q)
    assert reader.read([FINGERS[0]], [0.02]) == (None, None) and reader.positions[FINGERS[0]] == 0.02
    for names, values, match in [
            (model.joint_names + ["nope"], [0.0] * 8, "unknown joint 'nope'"),
            (model.joint_names[:6] + FINGERS, [0.0] * 8, "missing joint.*panda_joint7"),
            (model.joint_names + [FINGERS[0]] * 2, [0.0] * 9, "appears twice"),
            (model.joint_names + FINGERS, [0.0] * 8 + [np.nan], "position of 'panda_finger_joint2'"),
            (model.joint_names, [0.0] * 6, "6 entries for 7 names")]:
        with pytest.raises(JointStatesError, match=match):
            reader.read(names, values)
    assert reader.positions[FINGERS[0]] == 0.02, "a rejected message keeps nothing"
