"""Robot descriptions as robot stacks ship them: xacro with arguments, package:// meshes, MoveIt
joint_limits.yaml, published data with zero masses and triangle-breaking tensors, `strict`."""
import math
import os
import subprocess
import sys
import warnings

import numpy as np
import pinocchio as pin
import pytest
import yaml
from robot_samples import ROBOTS, sample

from arm_dynamics.dynamics import inverse_dynamics
from arm_dynamics.pinocchio_backend import inverse_dynamics_pinocchio
from arm_kinematics import RobotModel
from arm_kinematics.robot_description import RobotDataWarning, RobotDescriptionError
from arm_kinematics.robot_files import check_robot_file, expand_xacro, load_robot, load_robot_source

XACRO = str(ROBOTS / "rrp_arm.urdf.xacro")
JOINT_LIMITS = str(ROBOTS.parent / "joint_limits" / "rrp_arm.yaml")


def pinocchio_tool_pose(xml, frame, q):
    """^root_frame T from Pinocchio's own URDF parser (independent of ours)."""
    pm = pin.buildModelFromXML(xml)
    data = pm.createData()
    pin.framesForwardKinematics(pm, data, np.asarray(q, float))
    return data.oMf[pm.getFrameId(frame)].homogeneous


@pytest.mark.parametrize("arguments", ["", "tool_length:=0.25 upper_length:=0.5"])
def test_xacro_file_expands_with_its_arguments(arguments):
    loaded = load_robot_source(XACRO, xacro_arguments=arguments)
    q = [0.3, -0.7, 0.12]
    np.testing.assert_allclose(loaded.model.fk(q), pinocchio_tool_pose(loaded.urdf, "tool0", q),
                               atol=1e-12)
    tool_length = 0.25 if arguments else 0.1
    upper = 0.5 if arguments else 0.4
    # At q = 0 the tool sits above the column's top, along the upper arm then the slider + tool.
    p = loaded.model.fk([0.0, 0.0, 0.0])[:3, 3]
    np.testing.assert_allclose(p, [0.0, -(upper + 0.25 + tool_length), 0.35], atol=1e-12)


def test_xacro_prefix_renames_links_and_joints():
    loaded = load_robot_source(XACRO, xacro_arguments="prefix:=left_", tip_link="left_tool0")
    assert loaded.model.joint_names == ["left_joint_1", "left_joint_2", "left_joint_3"]
    assert loaded.model.base_frame == "left_base_link"


def test_xacro_string_as_robot_description_and_bad_arguments():
    text = open(XACRO, encoding="utf-8").read()
    loaded = load_robot_source(robot_description=text, xacro_arguments="tool_length:=0.3")
    assert loaded.model.n == 3 and "xacro:" not in loaded.urdf
    with pytest.raises(RobotDescriptionError, match="name:=value"):
        load_robot_source(XACRO, xacro_arguments="tool_length=0.3")
    with pytest.raises(RobotDescriptionError, match="xacro could not expand"):
        expand_xacro('<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="r">'
                     '<link name="${undefined_property}"/></robot>')


def test_package_mesh_paths_do_not_stop_loading():
    xml = expand_xacro(XACRO)
    assert "package://rrp_arm_description/meshes/column.dae" in xml   # a package that does not exist
    model = RobotModel.from_urdf(xml)
    assert model.n == 3


def test_urdf_limits_default_with_one_warning_naming_them():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        model = load_robot(str(ROBOTS / "ur5.urdf"), tip_link="tool0")
    assert len(caught) == 1
    text = str(caught[0].message)
    assert "ur5.urdf" in text and "acceleration" in text and "jerk" in text and "joint_limits" in text
    assert "5·v_max" in text and "25·v_max" in text and "shoulder_pan_joint" in text
    np.testing.assert_allclose(model.acceleration_limits, 5.0 * model.velocity_limits)
    np.testing.assert_allclose(model.jerk_limits, 25.0 * model.velocity_limits)


def test_moveit_joint_limits_yaml_sets_acceleration_and_jerk():
    loaded = load_robot_source(XACRO, joint_limits=JOINT_LIMITS)
    assert loaded.notes == []
    m = loaded.model
    # joint_2 says has_velocity_limits: false, so the URDF's 2.0 stays
    np.testing.assert_array_equal(m.velocity_limits, [1.5, 2.0, 0.5])
    np.testing.assert_array_equal(m.acceleration_limits, [4.0, 3.0, 1.0])
    np.testing.assert_array_equal(m.jerk_limits, [40.0, 30.0, 10.0])


@pytest.mark.parametrize("change, key", [
    (lambda t: t["joint_limits"]["joint_1"].update(max_acceleration=-1.0),
     "joint_limits.joint_1.max_acceleration"),
    (lambda t: t["joint_limits"]["joint_1"].update(max_jerk=float("nan")), "joint_limits.joint_1.max_jerk"),
    (lambda t: t["joint_limits"]["joint_1"].update(max_accel=1.0), "joint_limits.joint_1.max_accel"),
    (lambda t: t.pop("joint_limits"), "joint_limits"),
])
def test_bad_joint_limits_yaml_names_the_key(tmp_path, change, key):
    tree = yaml.safe_load(open(JOINT_LIMITS, encoding="utf-8"))
    change(tree)
    path = tmp_path / "joint_limits.yaml"
    path.write_text(yaml.safe_dump(tree))
    with pytest.raises(RobotDescriptionError) as error:
        load_robot_source(XACRO, joint_limits=str(path))
    assert (error.value.source, error.value.key) == (str(path), key)


def test_joint_limits_for_unknown_joints_are_a_warning(tmp_path):
    tree = yaml.safe_load(open(JOINT_LIMITS, encoding="utf-8"))
    tree["joint_limits"]["gripper_finger"] = {"has_velocity_limits": True, "max_velocity": 0.1}
    path = tmp_path / "joint_limits.yaml"
    path.write_text(yaml.safe_dump(tree))
    (note,) = load_robot_source(XACRO, joint_limits=str(path)).notes
    assert "gripper_finger" in note and "ignored" in note


# ---- published data: zero mass and the triangle inequality --------------------------------
def published_style_file(tmp_path):
    """planar_3r with a massless link 1 and a link-2 tensor breaking I1 + I2 >= I3."""
    tree = yaml.safe_load((ROBOTS / "planar_3r.yaml").read_text())
    tree["joints"][0]["inertial"]["mass"] = 0.0
    tree["joints"][1]["inertial"]["inertia"] = [0.0001, 0.0001, 0.02, 0.0, 0.0, 0.0]
    path = tmp_path / "published.yaml"
    path.write_text(yaml.safe_dump(tree, sort_keys=False))
    return str(path)


def test_zero_mass_and_triangle_breaking_tensor_load_with_one_warning(tmp_path):
    path = published_style_file(tmp_path)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        model = RobotModel.from_yaml(path)
    assert len(caught) == 1 and issubclass(caught[0].category, RobotDataWarning)
    text = str(caught[0].message)
    for part in (path, "joints[0].inertial.mass", "is 0", "joints[1].inertial.inertia", "triangle"):
        assert part in text, text
    assert model.joints[0].inertial.mass == 0.0
    # Loaded as given: both dynamics implementations still agree on the model.
    rng = np.random.default_rng(5)
    for q in sample(model, rng, 5):
        qd, qdd = rng.normal(size=3), rng.normal(size=3)
        np.testing.assert_allclose(inverse_dynamics(model, q, qd, qdd),
                                   inverse_dynamics_pinocchio(model, q, qd, qdd), atol=1e-10)


def test_strict_makes_them_errors_everywhere(tmp_path):
    path = published_style_file(tmp_path)
    with pytest.raises(RobotDescriptionError, match="joints\\[0\\].inertial.mass: is 0.*strict"):
        RobotModel.from_yaml(path, strict=True)
    with pytest.raises(RobotDescriptionError, match="strict"):
        load_robot(path, strict=True)
    (finding,) = check_robot_file(path, strict=True)
    assert finding.severity == "error" and "joints[0].inertial.mass" in finding.message
    (finding,) = check_robot_file(path)
    assert finding.severity == "warning" and "triangle" in finding.message
    assert check_robot_file(str(ROBOTS / "puma560.yaml"), strict=True) == []


def test_a_doubtful_file_loads_with_its_warning_through_load_robot_and_the_cli(tmp_path):
    # load_robot re-raises the loader's RobotDataWarning as the object it was (with .findings):
    # it used to rebuild it from its text, a TypeError that made `arm-suite check` fail
    path = published_style_file(tmp_path)
    with pytest.warns(RobotDataWarning) as caught:
        model = load_robot(path)
    (warning,) = [w.message for w in caught if isinstance(w.message, RobotDataWarning)]
    assert [key for key, _ in warning.findings] == ["joints[0].inertial.mass", "joints[1].inertial.inertia"]
    assert model.joints[0].inertial.mass == 0.0
    exe = os.path.join(os.path.dirname(sys.executable), "arm-suite")
    result = subprocess.run([exe, "check", path], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert ": valid" in result.stdout and "loaded as given" in result.stderr
    assert "TypeError" not in result.stderr


@pytest.mark.parametrize("where, value, words", [
    ("mass", -1.0, ">= 0.0"),
    ("mass", math.inf, "finite"),
    ("inertia", [0.1, 0.1, 0.1, 0.5, 0.0, 0.0], "positive semi-definite"),
])
def test_non_finite_negative_and_indefinite_stay_errors(tmp_path, where, value, words):
    tree = yaml.safe_load((ROBOTS / "planar_3r.yaml").read_text())
    tree["joints"][2]["inertial"][where] = value
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(tree, sort_keys=False))
    with pytest.raises(RobotDescriptionError, match=words):
        RobotModel.from_yaml(path)
    (finding,) = check_robot_file(str(path))
    assert finding.severity == "error" and f"joints[2].inertial.{where}" in finding.message


# ---- arm_bringup checks the robot before starting anything -----------------------------------
def bringup(*args):
    exe = os.path.join(os.path.dirname(sys.executable), "arm_bringup")
    return subprocess.run([exe, *args], capture_output=True, text=True, timeout=60)


def test_bringup_with_a_wrong_path_starts_nothing_and_says_what_to_change(tmp_path):
    result = bringup("--robot", str(tmp_path / "nothere.yaml"), "--duration", "5")
    assert result.returncode == 2
    assert "nothere.yaml" in result.stderr and "not found" in result.stderr
    assert "--robot" in result.stderr and "] started " not in result.stdout + result.stderr


def test_bringup_honours_strict_from_its_ros_arguments(tmp_path):
    path = published_style_file(tmp_path)
    result = bringup("--robot", path, "--duration", "5", "--", "-p", "strict:=true")
    assert result.returncode == 2 and "joints[0].inertial.mass" in result.stderr
    assert "] started " not in result.stdout + result.stderr


def test_urdf_inertias_get_the_same_checks(tmp_path):
    text = (ROBOTS / "ur5.urdf").read_text()
    broken = text.replace('ixx="0.004095" ixy="0.0" ixz="0.0" iyy="0.031216803516"',
                          'ixx="0.004095" ixy="0.0" ixz="0.0" iyy="0.0001"')
    assert broken != text
    path = tmp_path / "ur5_broken.urdf"
    path.write_text(broken)
    (finding,) = [f for f in check_robot_file(str(path), tip_link="tool0") if "triangle" in f.message]
    assert finding.severity == "warning" and "link[forearm_link].inertial.inertia" in finding.message
    (finding,) = check_robot_file(str(path), strict=True, tip_link="tool0")
    assert finding.severity == "error" and "forearm_link" in finding.message
    indefinite = text.replace('ixx="0.004095" ixy="0.0"', 'ixx="0.004095" ixy="0.5"')
    path.write_text(indefinite)
    (finding,) = check_robot_file(str(path), tip_link="tool0")
    assert finding.severity == "error" and "positive semi-definite" in finding.message
