"""A robot's warnings once per suite (issue 20: a URDF's defaulted acceleration/jerk limits were
printed by every node, 8 times in a full suite): arm_bringup prints them, the nodes it starts do
not repeat them; a node started on its own still logs them."""
from robot_samples import ROBOTS
from sensor_msgs.msg import JointState

from arm_kinematics.robot_files import REPORTED_NOTES_ENV, load_robot_source, reported_notes_environment
from arm_ros.common import RELIABLE

UR5 = str(ROBOTS / "ur5.urdf")
NOTE = "no acceleration limit for shoulder_pan_joint"


def test_the_loader_drops_a_note_already_reported(monkeypatch):
    notes = load_robot_source(UR5, tip_link="tool0").notes
    assert any(NOTE in n for n in notes)
    monkeypatch.setenv(REPORTED_NOTES_ENV, reported_notes_environment(notes)[REPORTED_NOTES_ENV])
    assert load_robot_source(UR5, tip_link="tool0").notes == []
    monkeypatch.setenv(REPORTED_NOTES_ENV, "some other robot's note")
    assert load_robot_source(UR5, tip_link="tool0").notes == notes


def test_a_suite_prints_the_urdf_limit_warning_once(ros):
    proc = ros.start("arm_bringup", args=["--nodes", "sim_driver,fk_publisher,ik_server", "--robot", UR5,
                                          "--", "-p", "tip_link:=tool0"])
    states = []
    ros.node.create_subscription(JointState, "/joint_states", states.append, RELIABLE)
    ros.spin_until(lambda: states and "publishing /tf" in proc.log()
                   and "inverse_kinematics" in proc.log(), 90.0, "the nodes to be up")
    assert proc.log().count(NOTE) == 1, proc.log()
    assert "[arm_bringup] robot warning: " in proc.log()
    alone = ros.start("sim_driver", {"robot": UR5, "tip_link": "tool0"})
    ros.spin_until(lambda: "joints" in alone.log(), 60.0, "the driver alone to start")
    assert alone.log().count(NOTE) == 1
