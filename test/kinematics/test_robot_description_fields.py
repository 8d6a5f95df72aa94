"""Every numeric field of a joint in a robot file, checked the same way (issue 14's mutation holes):
a value that is not a number, one that is not finite, and one at or past its bound are each
refused with the exact message ``file: joints[k].<key path>: <reason>``; a value just inside the
bound loads and is kept as written. Each case edits one field of config/robots/planar_3r.yaml."""

import copy
import os
import warnings

import pytest
import yaml
from test_robot_description_errors import PLANAR_3R, rejected, write

from arm_kinematics.model import RobotModel
from arm_kinematics.robot_description import RobotDataWarning, RobotDescriptionError, load_description
from arm_kinematics.robot_files import load_robot

with open(PLANAR_3R, encoding="utf-8") as _f:
    TREE = yaml.safe_load(_f)

ACTUATOR = {"gear_ratio": 50.0, "rotor_inertia": 1e-5, "rotor_damping": 1e-4, "viscous_friction": 0.1,
            "coulomb_friction": 0.2}
# key path under joints[1] → (the smallest valid value, is that bound itself refused?)
BOUNDED = {
    ("limits", "velocity"): (0.0, True), ("limits", "acceleration"): (0.0, True),
    ("limits", "jerk"): (0.0, True), ("limits", "effort"): (0.0, True),
    ("inertial", "mass"): (0.0, False),
    ("actuator", "gear_ratio"): (0.0, True), ("actuator", "rotor_inertia"): (0.0, False),
    ("actuator", "rotor_damping"): (0.0, False), ("actuator", "viscous_friction"): (0.0, False),
    ("actuator", "coulomb_friction"): (0.0, False),
}
UNBOUNDED = [("alpha",), ("a",), ("d",), ("theta",), ("limits", "lower"), ("limits", "upper")]


def joint_with(path, value):
    tree = copy.deepcopy(TREE)
    joint = tree["joints"][1]
    joint["actuator"] = dict(ACTUATOR)
    node = joint
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value
    return tree


def load(tmp_path, tree):
    path = write(tmp_path, tree)
    return path, load_description(path)


def refusal(tmp_path, path, value):
    """The error of the file with that one field changed (the same by both loaders)."""
    error = rejected(write(tmp_path, joint_with(path, value)))
    return str(error), error


def key_of(path):
    return "joints[1]." + ".".join(path)


@pytest.mark.parametrize("path", UNBOUNDED + list(BOUNDED), ids=".".join)
def test_a_field_must_be_a_finite_number(tmp_path, path):
    file = str(tmp_path / "robot.yaml")
    message, error = refusal(tmp_path, path, "1.0")
    assert message == f"{file}: {key_of(path)}: must be a number, got str '1.0'"
    assert (error.source, error.key) == (file, key_of(path))
    message, _ = refusal(tmp_path, path, True)
    assert message == f"{file}: {key_of(path)}: must be a number, got bool True"
    message, _ = refusal(tmp_path, path, float("inf"))
    assert message == f"{file}: {key_of(path)}: must be finite, got inf"


@pytest.mark.parametrize("path", list(BOUNDED), ids=".".join)
def test_a_bounded_field_at_and_past_its_bound(tmp_path, path):
    file = str(tmp_path / "robot.yaml")
    bound, exclusive = BOUNDED[path]
    relation = ">" if exclusive else ">="
    message, _ = refusal(tmp_path, path, -0.5)
    assert message == f"{file}: {key_of(path)}: must be {relation} {bound}, got -0.5"
    if exclusive:
        message, _ = refusal(tmp_path, path, bound)
        assert message == f"{file}: {key_of(path)}: must be > {bound}, got {float(bound)}"
    else:
        zero_mass = path == ("inertial", "mass")       # loads, with a warning that says so
        with pytest.warns(RobotDataWarning) if zero_mass else warnings.catch_warnings(action="error"):
            _, description = load(tmp_path, joint_with(path, bound))
        assert _read(description, path) == bound
    _, description = load(tmp_path, joint_with(path, 1e-3))
    assert _read(description, path) == 1e-3


def test_upper_must_exceed_lower(tmp_path):
    file = str(tmp_path / "robot.yaml")
    message, error = refusal(tmp_path, ("limits", "upper"), -2.6)
    assert message == f"{file}: joints[1].limits.upper: must be greater than lower (-2.6), got -2.6"
    assert error.key == "joints[1].limits.upper"


def test_the_actuator_block_is_read_as_written(tmp_path):
    _, description = load(tmp_path, joint_with(("actuator", "gear_ratio"), 0.5))
    actuator = description.joints[1].actuator
    assert actuator.gear_ratio == 0.5
    for k, v in ACTUATOR.items():
        if k != "gear_ratio":
            assert getattr(actuator, k) == v
    model = RobotModel.from_yaml(PLANAR_3R)
    assert model.n == 3


def _read(description, path):
    node = description.joints[1]
    for k in path:
        node = getattr(node, k)
    return node


def test_a_tensor_with_one_negative_principal_moment_is_refused(tmp_path):
    file = str(tmp_path / "robot.yaml")
    message, error = refusal(tmp_path, ("inertial", "inertia"), [-0.1, 1.0, 1.5, 0.0, 0.0, 0.0])
    assert error.key == "joints[1].inertial.inertia"
    assert message.startswith(f"{file}: joints[1].inertial.inertia: must be positive semi-definite, "
                              "principal moments [-0.1")


def test_strict_turns_a_doubt_into_an_error_that_says_so(tmp_path):
    breaking = [0.1, 0.1, 1.0, 0.0, 0.0, 0.0]            # I1 + I2 < I3
    path = write(tmp_path, joint_with(("inertial", "inertia"), breaking))
    with pytest.raises(RobotDescriptionError) as info:
        load_description(path, strict=True)
    assert str(info.value).endswith("break the triangle inequality I1 + I2 >= I3 (strict)")
    assert info.value.key == "joints[1].inertial.inertia"
    with pytest.warns(RobotDataWarning) as caught:
        load_description(path)
    (key, reason), = caught[0].message.findings
    assert key == "joints[1].inertial.inertia" and reason.endswith("I1 + I2 >= I3")


def test_a_bad_station_is_named(tmp_path):
    tree = copy.deepcopy(TREE)
    tree["station"] = {"xyz": [0.0, 0.0]}
    path = write(tmp_path, tree)
    assert str(rejected(path)) == f"{path}: station.xyz: must be a list of 3 numbers, got [0.0, 0.0]"


def test_a_urdf_with_a_doubtful_tensor_warns_once_with_its_findings():
    urdf = os.path.join(os.path.dirname(PLANAR_3R), "ur5.urdf")
    with open(urdf, encoding="utf-8") as f:
        xml = f.read()
    doubtful = 'ixx="0.0151074" ixy="0.0" ixz="0.0" iyy="0.133885835417" iyz="0.0" izz="0.133885835417"'
    assert doubtful in xml
    xml = xml.replace(doubtful, 'ixx="0.01" ixy="0.0" ixz="0.0" iyy="0.01" iyz="0.0" izz="0.1"')
    with pytest.warns(Warning) as caught:     # also the URDF's defaulted acceleration/jerk limits
        load_robot(robot_description=xml)
    assert any("no acceleration limit" in str(w.message) for w in caught)
    warned = [w.message for w in caught if isinstance(w.message, RobotDataWarning)]
    assert len(warned) == 1 and warned[0].source == "robot_description"
    (key, reason), = warned[0].findings
    assert key.startswith("link[") and key.endswith("].inertial.inertia")
    assert reason.endswith("break the triangle inequality I1 + I2 >= I3")
