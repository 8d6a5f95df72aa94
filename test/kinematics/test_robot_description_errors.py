"""Bad robot files are rejected whole, with a message naming the file and the key path.

Each case writes a modified copy of config/robots/planar_3r.yaml into a tmp_path and loads it.
"""
import copy
import os

import pytest
import yaml

from arm_kinematics.model import RobotModel
from arm_kinematics.robot_description import RobotDataWarning, RobotDescriptionError, load_description

PLANAR_3R = os.path.join(os.path.dirname(__file__), os.pardir, os.pardir, "config", "robots",
                         "planar_3r.yaml")


@pytest.fixture
def planar_tree():
    with open(PLANAR_3R, encoding="utf-8") as f:
        return yaml.safe_load(f)


def write(tmp_path, tree, name="robot.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(tree, sort_keys=False), encoding="utf-8")
    return str(path)


def rejected(path, strict=False):
    """Load `path` both ways and return the error (both must raise the same message)."""
    with pytest.raises(RobotDescriptionError) as direct:
        load_description(path, strict=strict)
    with pytest.raises(RobotDescriptionError) as via_model:
        RobotModel.from_yaml(path, strict=strict)
    assert str(direct.value) == str(via_model.value)
    return direct.value


def assert_names(error, path, key, *words):
    message = str(error)
    assert path in message, message
    assert key in message, message
    assert (error.source, error.key) == (path, key)
    for word in words:
        assert word in message, message
    assert isinstance(error, ValueError)


def test_unmodified_copy_loads(tmp_path, planar_tree):
    # The baseline: the copy itself is valid, so each failure below is due to its one change.
    robot = RobotModel.from_yaml(write(tmp_path, planar_tree))
    assert robot.n == 3


def test_missing_key(tmp_path, planar_tree):
    del planar_tree["joints"][1]["alpha"]
    path = write(tmp_path, planar_tree)
    assert_names(rejected(path), path, "joints[1].alpha", "missing")


def test_missing_top_level_key(tmp_path, planar_tree):
    del planar_tree["dh_convention"]
    path = write(tmp_path, planar_tree)
    assert_names(rejected(path), path, "dh_convention", "missing")


def test_wrong_type(tmp_path, planar_tree):
    planar_tree["joints"][0]["a"] = "half a metre"
    path = write(tmp_path, planar_tree)
    assert_names(rejected(path), path, "joints[0].a", "number")


def test_wrong_type_in_a_vector(tmp_path, planar_tree):
    planar_tree["joints"][2]["inertial"]["com"] = [0.1, "x", 0.0]
    path = write(tmp_path, planar_tree)
    assert_names(rejected(path), path, "joints[2].inertial.com[1]", "number")


def test_negative_mass(tmp_path, planar_tree):
    planar_tree["joints"][1]["inertial"]["mass"] = -1.5
    path = write(tmp_path, planar_tree)
    assert_names(rejected(path), path, "joints[1].inertial.mass", "-1.5")


def test_unphysical_inertia_is_a_warning_and_an_error_under_strict(tmp_path, planar_tree):
    # Principal moments (0.0001, 0.0001, 0.02) break I1 + I2 >= I3 (published tables do).
    planar_tree["joints"][1]["inertial"]["inertia"] = [0.0001, 0.0001, 0.02, 0.0, 0.0, 0.0]
    path = write(tmp_path, planar_tree)
    with pytest.warns(RobotDataWarning, match="joints\\[1\\].inertial.inertia: .*triangle"):
        RobotModel.from_yaml(path)
    assert_names(rejected(path, strict=True), path, "joints[1].inertial.inertia", "triangle", "strict")


@pytest.mark.parametrize("where, key", [
    (lambda t: t["joints"][2], "joints[2].colour"),
    (lambda t: t["joints"][0]["limits"], "joints[0].limits.colour"),
    (lambda t: t, "colour"),
])
def test_unknown_key(tmp_path, planar_tree, where, key):
    where(planar_tree)["colour"] = "red"
    path = write(tmp_path, planar_tree)
    assert_names(rejected(path), path, key, "unknown key")


@pytest.mark.parametrize("lower, upper", [(1.0, 1.0), (2.0, -2.0)])
def test_lower_not_below_upper(tmp_path, planar_tree, lower, upper):
    planar_tree["joints"][0]["limits"].update(lower=lower, upper=upper)
    path = write(tmp_path, planar_tree)
    assert_names(rejected(path), path, "joints[0].limits.upper", "greater than lower")


def test_non_positive_velocity_limit(tmp_path, planar_tree):
    planar_tree["joints"][2]["limits"]["velocity"] = 0.0
    path = write(tmp_path, planar_tree)
    assert_names(rejected(path), path, "joints[2].limits.velocity", "> 0")


def test_bad_dh_convention(tmp_path, planar_tree):
    planar_tree["dh_convention"] = "craig"
    path = write(tmp_path, planar_tree)
    assert_names(rejected(path), path, "dh_convention", "'craig'", "modified", "standard")


def test_bad_joint_type(tmp_path, planar_tree):
    planar_tree["joints"][1]["type"] = "spherical"
    path = write(tmp_path, planar_tree)
    assert_names(rejected(path), path, "joints[1].type", "revolute", "prismatic")


def test_duplicate_joint_name(tmp_path, planar_tree):
    planar_tree["joints"][2]["name"] = planar_tree["joints"][0]["name"]
    path = write(tmp_path, planar_tree)
    assert_names(rejected(path), path, "joints[2].name", "duplicate")


def test_non_existent_file(tmp_path):
    path = str(tmp_path / "no_such_robot.yaml")
    assert_names(rejected(path), path, "<file>", "cannot be read")


def test_invalid_yaml(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("name: planar_3r\njoints: [ {name: joint_1, type: revolute\n", encoding="utf-8")
    assert_names(rejected(str(path)), str(path), "<file>", "not valid YAML")


def test_yaml_that_is_not_a_mapping(tmp_path):
    path = tmp_path / "list.yaml"
    path.write_text("- 1\n- 2\n", encoding="utf-8")
    error = rejected(str(path))
    assert str(path) in str(error) and "mapping" in str(error)


def test_the_first_error_wins_and_nothing_is_half_read(tmp_path, planar_tree):
    # Two faults: the loader stops at the first in reading order and returns no model at all.
    broken = copy.deepcopy(planar_tree)
    broken["joints"][0]["limits"]["effort"] = -1.0
    broken["joints"][2]["inertial"]["mass"] = 0.0
    path = write(tmp_path, broken)
    assert_names(rejected(path), path, "joints[0].limits.effort")
