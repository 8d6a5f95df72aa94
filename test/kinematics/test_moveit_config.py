"""MoveIt's config files generated from the loaded robot (arm_kinematics/moveit_config.py and
`arm-suite moveit-config`): on the PUMA YAML, the UR5 URDF and the Panda YAML the controller's
joints are the model's, the limits read back (by the suite's own MoveIt reader) as the model's,
config/moveit_controllers.yaml is the PUMA's generated file, and the command writes, keeps and
reads the running suite's robot_description."""
import json

import numpy as np
import pytest
import yaml
from robot_samples import ROBOTS
from test_cli import ok_json, run_cli

from arm_kinematics.joint_limits import read_moveit_joint_limits
from arm_kinematics.moveit_config import moveit_config, moveit_controllers_yaml
from arm_kinematics.robot_files import load_robot, load_robot_source

ROBOT_FILES = ["puma560.yaml", "ur5.urdf", "panda.yaml"]
LIMITS = {"velocity": "velocity_limits", "acceleration": "acceleration_limits", "jerk": "jerk_limits",
          "effort": "effort_limits"}


def model_of(name):
    return load_robot_source(str(ROBOTS / name)).model


def test_the_checked_in_controllers_file_is_the_pumas_generated_one():
    generated = moveit_controllers_yaml(model_of("puma560.yaml"), "config/robots/puma560.yaml")
    assert (ROBOTS.parent / "moveit_controllers.yaml").read_text() == generated, (
        "regenerate: arm-suite moveit-config config/robots/puma560.yaml --output config "
        "--only moveit_controllers.yaml --force")


@pytest.mark.parametrize("robot", ROBOT_FILES)
def test_files_carry_the_models_joints_and_limits(robot, tmp_path):
    model = model_of(robot)
    files = moveit_config(model, robot)
    controllers = yaml.safe_load(files["moveit_controllers.yaml"])
    manager = controllers["moveit_simple_controller_manager"]
    assert manager["controller_names"] == ["arm_controller"]
    assert manager["arm_controller"] == {"type": "FollowJointTrajectory", "default": True,
                                         "action_ns": "follow_joint_trajectory",
                                         "joints": list(model.joint_names)}
    assert controllers["moveit_controller_manager"].startswith("moveit_simple_controller_manager/")
    limits_file = tmp_path / "joint_limits.yaml"
    limits_file.write_text(files["joint_limits.yaml"])
    read = read_moveit_joint_limits(str(limits_file))       # the suite's own reader of MoveIt's format
    assert list(read) == list(model.joint_names)
    for k, name in enumerate(model.joint_names):
        for key, attribute in LIMITS.items():
            value = getattr(model, attribute)[k]
            if np.isfinite(value):
                assert read[name][key] == value, (name, key)
            else:
                assert key not in read[name], (name, key)     # has_*: false
    kinematics = yaml.safe_load(files["kinematics.yaml"])
    assert kinematics == {"arm": {"kinematics_solver": "kdl_kinematics_plugin/KDLKinematicsPlugin",
                                  "kinematics_solver_search_resolution": 0.005,
                                  "kinematics_solver_timeout": 0.005}}
    assert f'base_link="{model.base_frame}" tip_link="{model.tool_frame}"' in files["kinematics.yaml"]


def test_the_limits_file_gives_a_urdf_its_acceleration_and_jerk(tmp_path):
    """The Panda YAML's limits, written as joint_limits.yaml, complete its URDF (to_urdf) exactly:
    the file is what the nodes' joint_limits parameter takes."""
    panda = model_of("panda.yaml")
    path = tmp_path / "joint_limits.yaml"
    path.write_text(moveit_config(panda, "panda.yaml")["joint_limits.yaml"])
    urdf = tmp_path / "panda.urdf"
    urdf.write_text(panda.to_urdf())
    completed = load_robot(str(urdf), joint_limits=str(path))
    for attribute in LIMITS.values():
        np.testing.assert_array_equal(getattr(completed, attribute), getattr(panda, attribute))


def test_namespace_names_the_controller_for_a_move_group_outside_it():
    model = model_of("ur5.urdf")
    for namespace, name in (("", "arm_controller"), ("/", "arm_controller"), ("/left", "left/arm_controller"),
                            ("left/", "left/arm_controller")):
        manager = yaml.safe_load(moveit_controllers_yaml(model, "ur5.urdf", namespace))[
            "moveit_simple_controller_manager"]
        assert manager["controller_names"] == [name] and manager[name]["joints"] == model.joint_names
    text = moveit_controllers_yaml(model, "ur5.urdf", "left")
    assert "/left/arm_controller/follow_joint_trajectory" in text


def test_unbounded_limits_are_has_false(tmp_path):
    """A continuous URDF joint without <limit> velocity/effort: MoveIt is told there is none."""
    text = (ROBOTS / "ur5.urdf").read_text()
    start = text.index('<joint name="shoulder_pan_joint"')
    end = text.index("</joint>", start)
    joint = text[start:end].replace('type="revolute"', 'type="continuous"')
    joint = joint[:joint.index("<limit")] + joint[joint.index("/>", joint.index("<limit")) + 2:]
    urdf = tmp_path / "free.urdf"
    urdf.write_text(text[:start] + joint + text[end:])
    model = load_robot_source(str(urdf)).model
    assert not np.isfinite(model.velocity_limits[0])
    entry = yaml.safe_load(moveit_config(model, "free.urdf")["joint_limits.yaml"])["joint_limits"][
        "shoulder_pan_joint"]
    assert entry["has_velocity_limits"] is False and entry["has_effort_limits"] is False
    assert entry["has_acceleration_limits"] is True     # the loader's named default, finite


def test_the_command_writes_keeps_and_selects(tmp_path):
    out = tmp_path / "config"
    data = ok_json(run_cli(None, "moveit-config", str(ROBOTS / "panda.yaml"), "--output", str(out), "--json"))
    assert sorted(p.rsplit("/", 1)[1] for p in data["files"]) == sorted(
        ["moveit_controllers.yaml", "joint_limits.yaml", "kinematics.yaml"])
    panda = model_of("panda.yaml")
    assert (out / "kinematics.yaml").read_text() == moveit_config(panda, str(ROBOTS / "panda.yaml"))[
        "kinematics.yaml"]
    (out / "kinematics.yaml").write_text("mine")
    kept = run_cli(None, "moveit-config", str(ROBOTS / "panda.yaml"), "--output", str(out))
    assert kept.returncode == 1 and "--force" in kept.stderr and "Traceback" not in kept.stderr
    assert (out / "kinematics.yaml").read_text() == "mine"
    only = run_cli(None, "--namespace", "left", "moveit-config", str(ROBOTS / "ur5.urdf"), "--output",
                   str(tmp_path / "ur5"), "--only", "moveit_controllers.yaml", "--json")
    assert json.loads(only.stdout)["files"] == [str(tmp_path / "ur5" / "moveit_controllers.yaml")]
    manager = yaml.safe_load((tmp_path / "ur5" / "moveit_controllers.yaml").read_text())[
        "moveit_simple_controller_manager"]
    assert manager["controller_names"] == ["left/arm_controller"]
    bad = run_cli(None, "moveit-config", str(ROBOTS / "ur5.urdf"), "--tip-link", "nowhere", "--output",
                  str(tmp_path / "bad"))
    assert bad.returncode == 2 and "tip_link" in bad.stderr and not (tmp_path / "bad").exists()


def test_the_command_reads_the_running_suites_robot(ros, tmp_path):
    ros.start("fk_publisher", {"robot": str(ROBOTS / "ur5.urdf")})
    out = tmp_path / "from_suite"
    ok_json(run_cli(ros.env, "moveit-config", "--output", str(out), "--json", "--timeout", "30"))
    controllers = yaml.safe_load((out / "moveit_controllers.yaml").read_text())
    manager = controllers["moveit_simple_controller_manager"]
    assert manager["arm_controller"]["joints"] == model_of("ur5.urdf").joint_names
    assert "from /robot_description" in " ".join((out / "joint_limits.yaml").read_text().split())
