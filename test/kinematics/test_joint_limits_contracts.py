"""joint_limits: reading a MoveIt joint_limits.yaml (what is read, what has_* false skips, every
refusal with its exact text naming file and key), completing a URDF description's limits (the
file's values, then the documented defaults a = 5 v, j = 25 v, or 10 and 50 where v is
unbounded, and the notes naming joints), and writing the companion file of a model."""
import math

import pytest
import yaml

from arm_kinematics import RobotModel
from arm_kinematics.joint_limits import complete_limits, moveit_joint_limits_yaml, read_moveit_joint_limits
from arm_kinematics.robot_description import RobotDescriptionError
from arm_kinematics.urdf import chain_from_urdf

ENTRY_KEYS = ("max_velocity, max_acceleration, max_jerk, max_effort, min_position, max_position, "
              "has_acceleration_limits, has_effort_limits, has_jerk_limits, has_position_limits, "
              "has_velocity_limits")
TOP_MESSAGE = ("missing: a MoveIt joint_limits.yaml has a mapping joint_limits: "
               "{joint name: {max_velocity: ...}}")
# j1 revolute (v = 2), j2 prismatic (v = 0.5), j3 continuous without <limit> (v unbounded)
URDF = """<robot name="three"><link name="base_link"/><link name="a"/><link name="b"/><link name="c"/>
<joint name="j1" type="revolute"><parent link="base_link"/><child link="a"/><axis xyz="0 0 1"/>
<limit lower="-1" upper="1" velocity="2" effort="9"/></joint>
<joint name="j2" type="prismatic"><parent link="a"/><child link="b"/><origin xyz="0 0 0.3"/>
<axis xyz="1 0 0"/>
<limit lower="0" upper="0.5" velocity="0.5" effort="40"/></joint>
<joint name="j3" type="continuous"><parent link="b"/><child link="c"/><origin xyz="0.2 0 0"/>
<axis xyz="0 1 0"/></joint></robot>"""


def write(tmp_path, tree, name="limits.yaml"):
    path = tmp_path / name
    path.write_text(tree if isinstance(tree, str) else yaml.safe_dump(tree, sort_keys=False))
    return str(path)


def refusal(path, key, reason):
    return f"{path}: {key}: {reason}"


def description():
    return chain_from_urdf(URDF, "base_link", "c")[0]


def test_what_a_moveit_file_gives(tmp_path):
    tree = {"default_velocity_scaling_factor": 0.1, "default_acceleration_scaling_factor": 0.2,
            "joint_limits": {
                "j1": {"has_velocity_limits": False, "max_velocity": 7.0,          # skipped, and the
                       "has_acceleration_limits": True, "max_acceleration": 4,     # keys after it read
                       "has_jerk_limits": True, "max_jerk": 40.5, "has_effort_limits": True,
                       "max_effort": 3, "has_position_limits": True, "min_position": -1.5,
                       "max_position": 0},
                "j2": {"max_velocity": 1.0, "max_acceleration": 2.0},               # no switch: skipped
                "j3": {"has_velocity_limits": False}}}
    got = read_moveit_joint_limits(write(tmp_path, tree))
    assert got == {"j1": {"acceleration": 4.0, "jerk": 40.5, "effort": 3.0, "lower": -1.5, "upper": 0.0},
                   "j2": {}, "j3": {}}
    assert all(type(v) is float for v in got["j1"].values())


@pytest.mark.parametrize("tree", [[1, 2], {"limits": {}}, {"joint_limits": [1]}, "just text"])
def test_a_file_without_the_mapping_is_refused(tmp_path, tree):
    path = write(tmp_path, tree if not isinstance(tree, str) else yaml.safe_dump(tree))
    with pytest.raises(RobotDescriptionError) as error:
        read_moveit_joint_limits(path)
    assert str(error.value) == refusal(path, "joint_limits", TOP_MESSAGE)
    assert (error.value.source, error.value.key) == (path, "joint_limits")


@pytest.mark.parametrize("entry, key, reason", [
    (5, "joint_limits.j1", "must be a mapping, got 5"),
    ({"has_velocity_limits": "yes"}, "joint_limits.j1.has_velocity_limits",
     "must be true or false, got 'yes'"),
    ({"has_jerk_limits": 1}, "joint_limits.j1.has_jerk_limits", "must be true or false, got 1"),
    ({"max_speed": 1.0}, "joint_limits.j1.max_speed", f"unknown key (allowed: {ENTRY_KEYS})"),
    ({"has_velocity_limits": True, "max_velocity": True}, "joint_limits.j1.max_velocity",
     "must be a finite number, got True"),
    ({"has_velocity_limits": True, "max_velocity": "fast"}, "joint_limits.j1.max_velocity",
     "must be a finite number, got 'fast'"),
    ({"has_jerk_limits": True, "max_jerk": math.inf}, "joint_limits.j1.max_jerk",
     "must be a finite number, got inf"),
    ({"has_effort_limits": True, "max_effort": math.nan}, "joint_limits.j1.max_effort",
     "must be a finite number, got nan"),
    ({"has_velocity_limits": True, "max_velocity": 0}, "joint_limits.j1.max_velocity", "must be > 0, got 0"),
    ({"has_acceleration_limits": True, "max_acceleration": -2.5}, "joint_limits.j1.max_acceleration",
     "must be > 0, got -2.5"),
])
def test_a_bad_entry_is_refused_naming_its_key(tmp_path, entry, key, reason):
    path = write(tmp_path, {"joint_limits": {"j1": entry}})
    with pytest.raises(RobotDescriptionError) as error:
        read_moveit_joint_limits(path)
    assert str(error.value) == refusal(path, key, reason)


def test_position_limits_may_be_zero_or_negative(tmp_path):
    path = write(tmp_path, {"joint_limits": {"j1": {"has_position_limits": True, "min_position": -2,
                                                    "max_position": 0.0}}})
    assert read_moveit_joint_limits(path) == {"j1": {"lower": -2.0, "upper": 0.0}}


def test_an_unknown_top_level_key_is_refused(tmp_path):
    path = write(tmp_path, {"joint_limits": {}, "cartesian_limits": {}})
    with pytest.raises(RobotDescriptionError) as error:
        read_moveit_joint_limits(path)
    assert str(error.value) == refusal(path, "cartesian_limits", "unknown key (allowed: joint_limits, "
                                       "default_velocity_scaling_factor, "
                                       "default_acceleration_scaling_factor)")


def test_without_a_file_the_defaults_fill_and_a_note_names_them():
    desc = description()
    completed, notes = complete_limits(desc)
    got = {j.name: j.limits for j in completed.joints}
    assert (got["j1"].acceleration, got["j1"].jerk) == (10.0, 50.0)           # 5·2, 25·2
    assert (got["j2"].acceleration, got["j2"].jerk) == (2.5, 12.5)            # 5·0.5, 25·0.5
    assert (got["j3"].acceleration, got["j3"].jerk) == (10.0, 50.0)           # v unbounded: 10, 50
    assert (got["j1"].velocity, got["j1"].effort, got["j1"].lower, got["j1"].upper) == (2.0, 9.0, -1.0, 1.0)
    assert math.isinf(got["j3"].velocity) and math.isinf(got["j3"].lower)
    assert notes == [f"{desc.source}: no acceleration limit for j1, j2, j3; no jerk limit for j1, j2, j3 "
                     "(a URDF cannot state them); using the defaults a_max = 5·v_max, j_max = 25·v_max "
                     "(10 and 50 where v_max is unbounded). Give a MoveIt joint_limits.yaml (parameter "
                     "joint_limits) to set them"]
    assert completed.source == desc.source and completed.name == desc.name
    assert [j.name for j in completed.joints] == ["j1", "j2", "j3"] and isinstance(completed.joints, tuple)


def test_a_file_s_values_replace_and_what_is_still_missing_is_filled(tmp_path):
    path = write(tmp_path, {"joint_limits": {
        "j1": {"has_acceleration_limits": True, "max_acceleration": 3.0, "has_jerk_limits": True,
               "max_jerk": 30.0,
               "has_velocity_limits": True, "max_velocity": 1.5},
        "j3": {"has_jerk_limits": True, "max_jerk": 7.0, "has_position_limits": True, "min_position": -3.0,
               "max_position": 3.0},
        "j9": {}, "gripper": {}}})
    completed, notes = complete_limits(description(), path)
    got = {j.name: j.limits for j in completed.joints}
    assert (got["j1"].velocity, got["j1"].acceleration, got["j1"].jerk) == (1.5, 3.0, 30.0)
    assert (got["j2"].acceleration, got["j2"].jerk) == (2.5, 12.5)            # not in the file: defaults
    j3 = got["j3"]
    assert (j3.acceleration, j3.jerk, j3.lower, j3.upper) == (10.0, 7.0, -3.0, 3.0)
    assert notes[0] == (f"{path}: joint_limits: ignored joint(s) gripper, j9 that the model does not have "
                        "(model joints: j1, j2, j3)")
    assert notes[1].startswith(f"{description().source}: no acceleration limit for j2, j3; "
                               "no jerk limit for j2 (")
    assert len(notes) == 2


def test_a_file_that_gives_every_limit_adds_no_note(tmp_path):
    entry = {"has_acceleration_limits": True, "max_acceleration": 1.0,
             "has_jerk_limits": True, "max_jerk": 2.0}
    path = write(tmp_path, {"joint_limits": {name: entry for name in ("j1", "j2", "j3")}})
    completed, notes = complete_limits(description(), path)
    assert notes == [] and all((j.limits.acceleration, j.limits.jerk) == (1.0, 2.0) for j in completed.joints)


@pytest.mark.parametrize("lower, upper", [(0.5, 0.5), (0.4, -0.1)])
def test_position_limits_out_of_order_are_refused(tmp_path, lower, upper):
    path = write(tmp_path, {"joint_limits": {"j2": {"has_position_limits": True, "min_position": lower,
                                                    "max_position": upper}}})
    with pytest.raises(RobotDescriptionError) as error:
        complete_limits(description(), path)
    assert str(error.value) == refusal(path, "joint_limits.j2", f"min_position ({float(lower)}) must be "
                                       f"below max_position ({float(upper)})")


def test_the_companion_file_of_a_model_is_the_moveit_format():
    completed, _ = complete_limits(description())
    model = RobotModel(completed)
    text = moveit_joint_limits_yaml(model)
    expected = {"joint_limits": {
        "j1": {"has_velocity_limits": True, "max_velocity": 2.0, "has_acceleration_limits": True,
               "max_acceleration": 10.0, "has_jerk_limits": True, "max_jerk": 50.0,
               "has_effort_limits": True, "max_effort": 9.0},
        "j2": {"has_velocity_limits": True, "max_velocity": 0.5, "has_acceleration_limits": True,
               "max_acceleration": 2.5, "has_jerk_limits": True, "max_jerk": 12.5,
               "has_effort_limits": True, "max_effort": 40.0},
        "j3": {"has_velocity_limits": False, "max_velocity": 0.0, "has_acceleration_limits": True,
               "max_acceleration": 10.0, "has_jerk_limits": True, "max_jerk": 50.0,
               "has_effort_limits": False, "max_effort": 0.0}}}
    assert text == yaml.safe_dump(expected, sort_keys=False)       # joints and keys in model order
    assert text.startswith("joint_limits:\n  j1:\n    has_velocity_limits: true\n    max_velocity: 2.0\n")


def test_the_companion_file_reads_back_to_the_model_s_limits(tmp_path):
    completed, _ = complete_limits(description())
    path = write(tmp_path, moveit_joint_limits_yaml(RobotModel(completed)))
    again, notes = complete_limits(description(), path)
    assert notes == [] and [j.limits for j in again.joints] == [j.limits for j in completed.joints]
