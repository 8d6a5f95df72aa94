"""fk_publisher on whole robots: every link of the URDF on /tf or /tf_static, as
robot_state_publisher publishes them, the joints off the chain (the Panda's fingers) from their
/joint_states positions, while the chain stays what base/tip select (issue 20)."""
import sys
from pathlib import Path

import numpy as np
import pytest
from sensor_msgs.msg import JointState
from test_tf import LATCHED, RELIABLE, lookup, matrix
from tf2_msgs.msg import TFMessage

from arm_kinematics.robot_files import load_robot_source
from arm_kinematics.robot_tree import tree_from_urdf

sys.path.insert(0, str(Path(__file__).parents[2]))
from stability_rig import KINOVA, PANDA, UR5_THIRD_PARTY  # noqa: E402

FINGERS = ["panda_finger_joint1", "panda_finger_joint2"]


def start(ros, robot):
    path, tip = robot
    loaded = load_robot_source(path, "", "", tip)
    ros.start("fk_publisher", {"robot": path, "tip_link": tip})
    tf, static = [], []
    ros.node.create_subscription(TFMessage, "/tf", tf.append, RELIABLE)
    ros.node.create_subscription(TFMessage, "/tf_static", static.append, LATCHED)
    joints = ros.node.create_publisher(JointState, "/joint_states", RELIABLE)
    ros.wait_for_subscriber(joints, timeout=30.0)
    ros.spin_until(lambda: static, 20.0, "/tf_static")
    return loaded, tree_from_urdf(loaded.urdf), tf, static, joints


def answer(ros, tf, joints, msg, what):
    """Publish `msg` until /tf carries a message with its stamp; that message."""
    def answered():
        return [m for m in tf if m.transforms and m.transforms[0].header.stamp == msg.header.stamp]
    ros.spin_until(lambda: answered() or joints.publish(msg), 20.0, what)
    return answered()[0]


def stamped(names, positions, sec):
    msg = JointState(name=names, position=[float(v) for v in positions])
    msg.header.stamp.sec = sec
    return msg


@pytest.mark.parametrize("robot", [PANDA, UR5_THIRD_PARTY, KINOVA], ids=["panda", "ur5", "kinova"])
def test_every_link_of_the_urdf_is_on_tf(ros, robot):
    """The driver's message (chain first, then every off-chain movable joint): /tf carries every
    movable joint of the URDF, /tf_static every fixed one, so every link hangs from the root."""
    loaded, tree, tf, static, joints = start(ros, robot)
    model = loaded.model
    off = tree.off_chain(model.joint_names)
    rng = np.random.default_rng(20)
    q = rng.uniform(np.maximum(model.lower, -2.0), np.minimum(model.upper, 2.0))
    q_off = [rng.uniform(j.limits.lower, j.limits.upper) for j in off]
    message = answer(ros, tf, joints, stamped(model.joint_names + [j.name for j in off],
                                              list(q) + q_off, 100), "/tf of the whole robot")
    movable = [j for j in tree.joints if j.movable]
    assert len(message.transforms) == len(movable), "one transform per movable joint of the URDF"
    assert len(static[-1].transforms) == sum(j.type == "fixed" for j in tree.joints)
    edges = {t.child_frame_id: (t.header.frame_id, matrix(t.transform))
             for m in (static[-1], message) for t in m.transforms}
    assert set(edges) | {tree.root} == set(tree.links), "every link of the URDF is on /tf or /tf_static"
    np.testing.assert_allclose(lookup(edges, model.base_frame, model.tool_frame), model.fk(q), atol=1e-9)


def test_panda_fingers_follow_their_joint_states(ros):
    """The Panda's fingers: each at its position along its axis (y of panda_hand), the mimic
    finger from its master; a message of the fingers alone (a separate gripper driver) moves
    them on /tf; a message naming a joint the URDF lacks is ignored with a warning."""
    loaded, tree, tf, static, joints = start(ros, PANDA)
    model = loaded.model
    assert tree.joint(FINGERS[1]).mimic.joint == FINGERS[0]
    q = np.zeros(7)
    q[3], q[5] = -1.5, 1.5
    message = answer(ros, tf, joints, stamped(model.joint_names + FINGERS, list(q) + [0.03, 0.03], 200),
                     "/tf with the fingers at 0.03 m")
    edges = {t.child_frame_id: (t.header.frame_id, matrix(t.transform))
             for m in (static[-1], message) for t in m.transforms}
    left = lookup(edges, "panda_hand", "panda_leftfinger")
    right = lookup(edges, "panda_hand", "panda_rightfinger")
    np.testing.assert_allclose(left[:3, 3], [0.0, 0.03, 0.0584], atol=1e-12)
    np.testing.assert_allclose(right[:3, 3], [0.0, -0.03, 0.0584], atol=1e-12)
    # The chain as base/tip select: panda_hand_tcp at the model's FK.
    np.testing.assert_allclose(lookup(edges, "panda_link0", "panda_hand_tcp"), model.fk(q), atol=1e-9)

    # The gripper's own message, the master finger alone: the mimic follows it.
    alone = answer(ros, tf, joints, stamped([FINGERS[0]], [0.01], 201), "/tf of the fingers alone")
    by_child = {t.child_frame_id: matrix(t.transform) for t in alone.transforms}
    assert set(by_child) == {"panda_leftfinger", "panda_rightfinger"}
    assert by_child["panda_rightfinger"][1, 3] == pytest.approx(-0.01, abs=1e-12)

    # The next chain message keeps the newest finger positions.
    again = answer(ros, tf, joints, stamped(model.joint_names, q, 202), "/tf of the chain alone")
    by_child = {t.child_frame_id: matrix(t.transform) for t in again.transforms}
    assert by_child["panda_leftfinger"][1, 3] == pytest.approx(0.01, abs=1e-12)
    assert len(again.transforms) == 9

    bad = stamped(model.joint_names + ["not_a_joint"], list(q) + [0.0], 203)
    joints.publish(bad)
    answer(ros, tf, joints, stamped(model.joint_names, q, 204), "/tf of a good state after a bad one")
    assert not [m for m in tf if m.transforms and m.transforms[0].header.stamp.sec == 203]
    log = ros.processes[0].log()
    assert "ignored /joint_states: unknown joint 'not_a_joint'" in log and "off-chain joints: " in log


def test_robot_markers_read_a_whole_robots_joint_states(ros):
    """robot_markers draws the chain from the driver's whole-robot message (fingers after it)."""
    from visualization_msgs.msg import MarkerArray
    model = load_robot_source(PANDA[0], "", "", PANDA[1]).model
    ros.start("robot_markers", {"robot": PANDA[0], "tip_link": PANDA[1], "max_rate": 0.0})
    markers = []
    ros.node.create_subscription(MarkerArray, "/robot_markers", markers.append, RELIABLE)
    joints = ros.node.create_publisher(JointState, "/joint_states", RELIABLE)
    ros.wait_for_subscriber(joints, timeout=30.0)
    q = np.zeros(7)
    q[3], q[5] = -1.5, 1.5
    msg = stamped(model.joint_names + FINGERS, list(q) + [0.02, 0.02], 300)
    ros.spin_until(lambda: markers or joints.publish(msg), 20.0, "robot_markers of a whole robot's state")
    spheres = [m for m in markers[-1].markers if m.type == m.SPHERE]
    tool = model.fk(q)[:3, 3]
    last = spheres[-1].pose.position
    np.testing.assert_allclose([last.x, last.y, last.z], tool, atol=1e-9)
