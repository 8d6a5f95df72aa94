"""arm-suite --namespace against real nodes started in /left, and the robot taken from the suite.

Two kinds of /left suite:
- `-r __ns:=/left` alone: today the nodes' own `~/` names move (sim_driver/emergency_stop,
  arm_controller/set_mode, arm_controller/follow_joint_trajectory) but their absolute names
  (/joint_states, /compute_fk, /robot_description, ...) do not.
- the same plus a remap of each absolute name into /left: the suite as it is once every name is
  relative (issue 20). After that rename the remaps match nothing and change nothing.
"""
import numpy as np
from closed_loop_rig import LOCKSTEP, PUMA, Q0
from rclpy.action import ActionClient
from robot_samples import ROBOTS
from sensor_msgs.msg import JointState
from test_cli import ok_json, pose_matrix, run_cli, words

from arm_control.ros.trajectory_action import FollowJointTrajectory
from arm_dynamics import inverse_dynamics
from arm_kinematics import RobotModel
from arm_kinematics.rotations import fixed_xyz_from_matrix

TODAY = ["-r", "__ns:=/left"]
ABSOLUTE = ("joint_states", "joint_commands", "clock", "ft_sensor/wrench", "robot_description", "compute_fk",
            "compute_ik", "plan_trajectory", "compute_dynamics", "tool_pose", "tool_twist", "link_poses")
RENAMED = TODAY + [a for name in ABSOLUTE for a in ("-r", f"/{name}:=/left/{name}")]
Q = [0.4, -0.9, 0.3, 0.6, -0.8, 1.2]
TARGET = [0.3, -0.3, 0.5, 0.2, 0.6, -0.2]
LOOP = {"robot": PUMA, "command_interface": "effort"}
DRIVER = dict(LOOP, time_mode="lockstep", lockstep_period=LOCKSTEP, physics_rate=1000.0, initial_positions=Q0)


def failed(result, code=3):
    assert result.returncode == code, result.stdout + result.stderr
    assert "Traceback" not in result.stderr
    return result.stderr


def test_driver_and_controller_in_left_with_todays_names(ros):
    """estop, mode and move reach /left's ~/ services and action; the root namespace has none."""
    ros.start("sim_driver", DRIVER, ros_args=TODAY)
    ros.start("arm_controller", LOOP, ros_args=TODAY)
    states = []      # /joint_states today, /left/joint_states after the rename
    for topic in ("/joint_states", "/left/joint_states"):
        ros.node.create_subscription(JointState, topic, lambda m: states.append(np.array(m.position)), 100)
    action = ActionClient(ros.node, FollowJointTrajectory, "/left/arm_controller/follow_joint_trajectory")
    ros.spin_until(lambda: len(states) > 20 and action.server_is_ready(), 60.0, "the /left loop")
    # move: --robot names the joints (today robot_description is not in /left without fk_publisher)
    data = ok_json(run_cli(ros.env, "--namespace", "left", "move", "--to", *words(TARGET), "--duration", "1",
                           "--robot", PUMA, "--json", "--timeout", "30"))
    assert data["result"] == "SUCCESSFUL", data
    ros.spin_until(lambda: np.allclose(states[-1], TARGET, atol=1e-2), 30.0, "the arm at the target")
    # mode: the namespace may come after the command too
    data = ok_json(run_cli(ros.env, "mode", "joint_pd", "--namespace", "/left", "--json", "--timeout", "30"))
    assert data["previous_mode"] == "computed_torque"
    data = ok_json(run_cli(ros.env, "--namespace", "left", "estop", "--json", "--timeout", "30"))
    assert data["service"] == "/left/sim_driver/emergency_stop"
    released = run_cli(ros.env, "--namespace", "left", "estop", "--release", "--timeout", "30")
    assert released.returncode == 0 and "/left/sim_driver/release" in released.stdout, released.stderr
    # the root namespace: nothing answers, and the message says where the service is
    err = failed(run_cli(ros.env, "estop", "--timeout", "5"))
    assert "no /sim_driver/emergency_stop service" in err
    assert "/left/sim_driver/emergency_stop (--namespace /left)" in err
    err = failed(run_cli(ros.env, "--namespace", "right", "mode", "hold", "--timeout", "3"))
    assert "/right/arm_controller/set_mode" in err and "in namespace /right" in err
    # no fk_publisher in /left: the message says a driver runs there (after the rename: its
    # /left/joint_states; today nothing in /left publishes joint_states, so it only says none came)
    err = failed(run_cli(ros.env, "--namespace", "left", "move", "--to", *words(TARGET), "--timeout", "3"))
    assert "no suite answered in namespace /left" in err and "/left/robot_description" in err


def test_kinematics_and_dynamics_of_a_renamed_suite_in_left(ros):
    """fk, ik, plan, dynamics and robot in /left, joint names from /left/robot_description."""
    model = RobotModel.from_yaml(PUMA)
    for executable in ("fk_publisher", "ik_server", "trajectory_server", "dynamics_server"):
        ros.start(executable, {"robot": PUMA}, ros_args=RENAMED)
    left = ["--namespace", "left"]
    data = ok_json(run_cli(ros.env, *left, "robot", "--json", "--timeout", "30"))
    assert data["topic"] == "/left/robot_description" and data["name"] == "puma560"
    assert [j["name"] for j in data["joints"]] == model.joint_names
    np.testing.assert_allclose([j["upper"] for j in data["joints"]], model.upper)
    np.testing.assert_allclose([j["velocity"] for j in data["joints"]], model.velocity_limits)
    data = ok_json(run_cli(ros.env, *left, "fk", "--q", *words(Q), "--json", "--timeout", "30"))
    np.testing.assert_allclose(pose_matrix(data["frames"][0]), model.fk(np.array(Q)), atol=1e-9)
    T = model.fk(np.array(Q))
    data = ok_json(run_cli(ros.env, *left, "ik", "--xyz", *words(T[:3, 3]),
                           "--rpy", *words(fixed_xyz_from_matrix(T[:3, :3])),
                           "--seed", *words(np.array(Q) + 0.05), "--json", "--timeout", "30"))
    np.testing.assert_allclose(data["solution"], Q, atol=1e-8)
    data = ok_json(run_cli(ros.env, *left, "plan", "--from", *words(np.zeros(6)), "--to", *words(Q),
                           "--method", "quintic", "--duration", "2", "--json", "--timeout", "30"))
    np.testing.assert_allclose(data["end"], Q, atol=1e-9)
    data = ok_json(run_cli(ros.env, *left, "dynamics", "--q", *words(Q), "--json", "--timeout", "30"))
    np.testing.assert_allclose(data["effort"], inverse_dynamics(model, np.array(Q), np.zeros(6), np.zeros(6)),
                               rtol=1e-9, atol=1e-9)
    # the root namespace has no suite; the messages point at /left
    err = failed(run_cli(ros.env, "fk", "--q", *words(Q), "--timeout", "5"))
    assert "no suite answered in the root namespace" in err
    assert "/left/robot_description (--namespace /left)" in err
    err = failed(run_cli(ros.env, "fk", "--timeout", "5"))
    assert "no /compute_fk service" in err and "/left/compute_fk (--namespace /left)" in err


FINGERS = """
  <link name="finger_left"/>
  <link name="finger_right"/>
  <joint name="finger_left_joint" type="prismatic">
    <parent link="wrist_3_link"/><child link="finger_left"/>
    <origin xyz="0 0.05 0.1"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" velocity="0.2" effort="20"/>
  </joint>
  <joint name="finger_right_joint" type="prismatic">
    <parent link="wrist_3_link"/><child link="finger_right"/>
    <origin xyz="0 -0.05 0.1"/><axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" velocity="0.2" effort="20"/>
  </joint>
</robot>"""


def test_a_urdf_with_fingers_needs_the_tip_link(ros, tmp_path):
    """A driver alone: the message says fk_publisher is missing. Then a URDF of several leaves: the
    chain is ambiguous without --tip-link (exit 2 naming it), and with it the arm's six joints."""
    urdf = tmp_path / "ur5_fingers.urdf"
    urdf.write_text((ROBOTS / "ur5.urdf").read_text().replace("</robot>", FINGERS))
    ur5 = RobotModel.from_urdf(str(ROBOTS / "ur5.urdf"), None, "tool0")
    robot = {"robot": str(urdf), "tip_link": "tool0"}
    ros.start("sim_driver", robot)
    ros.wait_for_topic("/joint_states", 60.0)
    err = failed(run_cli(ros.env, "move", "--to", *words(np.zeros(6)), "--timeout", "5"))
    assert "/joint_states is published" in err and "fk_publisher" in err
    ros.start("fk_publisher", robot)
    err = failed(run_cli(ros.env, "robot", "--timeout", "30"), code=2)
    assert "/robot_description" in err and "tip_link" in err and "--tip-link" in err
    assert "finger_left" in err
    data = ok_json(run_cli(ros.env, "robot", "--tip-link", "tool0", "--json", "--timeout", "30"))
    assert [j["name"] for j in data["joints"]] == ur5.joint_names and data["tool_frame"] == "tool0"
    q = np.linspace(-0.5, 0.5, 6)
    data = ok_json(run_cli(ros.env, "fk", "--q", *words(q), "--tip-link", "tool0", "--json",
                           "--timeout", "30"))
    np.testing.assert_allclose(pose_matrix(data["frames"][0]), ur5.fk(q), atol=1e-9)
