"""Contracts of the URDF reader and the xacro arguments that the shipped robots do not reach
(issue 14's sampled mutation holes): URDF's default joint axis, the links each joint joins, and
the error of a malformed xacro argument."""

import numpy as np
import pytest

from arm_kinematics.model import RobotModel
from arm_kinematics.robot_description import RobotDescriptionError
from arm_kinematics.robot_files import parse_xacro_arguments
from arm_kinematics.rotations import rotation_x
from arm_kinematics.urdf import chain_from_urdf

TWO_LINKS = """<robot name="two">
  <link name="base"/><link name="upper"/><link name="lower"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="upper"/><origin xyz="0 0 0.3" rpy="0 0 0"/>{axis}
    <limit lower="-2" upper="2" effort="10" velocity="1"/>
  </joint>
  <joint name="j2" type="prismatic">
    <parent link="upper"/><child link="lower"/><origin xyz="0.2 0 0" rpy="0 0 0"/>{axis}
    <limit lower="0" upper="0.5" effort="10" velocity="1"/>
  </joint>
</robot>"""


def test_a_joint_without_an_axis_turns_and_slides_about_x_as_urdf_says():
    implicit, _ = chain_from_urdf(TWO_LINKS.format(axis=""))
    explicit, _ = chain_from_urdf(TWO_LINKS.format(axis='<axis xyz="1 0 0"/>'))
    for joint in implicit.joints:
        np.testing.assert_array_equal(joint.axis, [1.0, 0.0, 0.0])
    q = np.array([0.7, 0.25])
    T = RobotModel(implicit).fk(q)
    np.testing.assert_allclose(T, RobotModel(explicit).fk(q), rtol=0, atol=1e-15)
    # base → z 0.3 → Rx(0.7) → x 0.2 → slide 0.25 along x
    np.testing.assert_allclose(T[:3, :3], rotation_x(0.7), rtol=0, atol=1e-15)
    np.testing.assert_allclose(T[:3, 3], [0.45, 0.0, 0.3], rtol=0, atol=1e-15)


def test_each_joint_keeps_the_links_it_joins():
    description, _ = chain_from_urdf(TWO_LINKS.format(axis=""))
    assert [(j.parent_link, j.child_link) for j in description.joints] == [("base", "upper"),
                                                                           ("upper", "lower")]


@pytest.mark.parametrize("item", ["name", "name=value", ":=value"])
def test_a_xacro_argument_must_be_name_colon_equals_value(item):
    with pytest.raises(RobotDescriptionError) as info:
        parse_xacro_arguments(["ok:=1", item])
    assert str(info.value) == f"xacro_arguments: {item}: must be name:=value"
    assert (info.value.source, info.value.key) == ("xacro_arguments", item)
    assert parse_xacro_arguments("a:=1 b:=x:=y") == {"a": "1", "b": "x:=y"}


def _refused(xml):
    with pytest.raises(RobotDescriptionError) as info:
        chain_from_urdf(xml)
    return info.value


def test_malformed_urdfs_are_refused_naming_the_key():
    error = _refused("<robot><link></robot>")
    assert error.key == "<file>" and error.reason.startswith("is not valid XML: ")
    no_parent = TWO_LINKS.format(axis="").replace('<parent link="base"/>', "<parent/>")
    error = _refused(no_parent)
    assert (error.key, error.reason) == ("joint[j1].parent", "missing attribute 'link'")
    two_parents = TWO_LINKS.format(axis="").replace('<parent link="upper"/><child link="lower"/>',
                                                    '<parent link="base"/><child link="upper"/>')
    error = _refused(two_parents)
    assert (error.key, error.reason) == ("joint[j2].child", "link 'upper' already has parent joint 'j1'")
