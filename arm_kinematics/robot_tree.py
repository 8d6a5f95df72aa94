"""The whole URDF tree, beside the controlled chain: every joint with its type, links, origin,
axis, limits and mimic rule. Pure, no ROS.

A :class:`~arm_kinematics.model.RobotModel` is the base → tip chain (what the controller, IK and
dynamics work on); a robot has more: a gripper's fingers, passive joints, sensor frames. The
driver holds or moves those joints (they appear in /joint_states) and fk_publisher puts every
link on /tf, as robot_state_publisher does. :func:`tree_from_urdf` reads them once;
:meth:`RobotTree.off_chain` names the movable joints a model does not control.

Mimic joints (``<mimic joint multiplier offset>``) follow their master: q = multiplier ·
q_master + offset, as robot_state_publisher and MoveIt compute them.
"""
import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from arm_kinematics.robot_description import JointLimits
from arm_kinematics.urdf import _MOVABLE, _Urdf


@dataclass(frozen=True)
class Mimic:
    joint: str             # the master joint
    multiplier: float = 1.0
    offset: float = 0.0    # rad | m


@dataclass(frozen=True)
class TreeJoint:
    """One URDF joint: ^parent_child T = origin · motion(axis, q)."""
    name: str
    type: str                          # revolute | continuous | prismatic | fixed | floating | planar
    parent: str
    child: str
    origin: np.ndarray                 # (4, 4) ^parent_jointframe T
    axis: np.ndarray                   # (3,) unit, in the joint frame
    limits: Optional[JointLimits] = None    # movable joints (continuous: ±inf positions)
    mimic: Optional[Mimic] = None

    @property
    def movable(self):
        return self.type in _MOVABLE


@dataclass(frozen=True)
class RobotTree:
    name: str
    root: str
    links: tuple           # link names in file order
    joints: tuple          # TreeJoint, file order

    def joint(self, name):
        for j in self.joints:
            if j.name == name:
                return j
        raise KeyError(f"no joint {name!r} in {self.name}; joints: {', '.join(j.name for j in self.joints)}")

    def off_chain(self, joint_names):
        """The movable joints that are not among `joint_names` (a model's chain), file order."""
        chain = set(joint_names)
        return [j for j in self.joints if j.movable and j.name not in chain]


def tree_from_urdf(urdf_xml):
    """RobotTree of a URDF (file path or XML string); RobotDescriptionError on a bad file."""
    u = _Urdf(urdf_xml)
    joints = []
    for name, el in u.joints.items():
        key = f"joint[{name}]"
        kind = u.attr(el, "type", key)
        axis = u.numbers(el.find("axis"), "xyz", f"{key}.axis", 3, [1.0, 0.0, 0.0])
        if kind in _MOVABLE:
            if np.linalg.norm(axis) < 1e-9:
                u.fail(f"{key}.axis", f"must be a non-zero direction, got {axis}")
            axis = axis / np.linalg.norm(axis)
        limits = u.limits(el, key, kind) if kind in _MOVABLE else None
        mimic = None
        m = el.find("mimic")
        if m is not None and kind in _MOVABLE:
            mimic = Mimic(u.attr(m, "joint", f"{key}.mimic"),
                          u.numbers(m, "multiplier", f"{key}.mimic", 1, [1.0])[0],
                          u.numbers(m, "offset", f"{key}.mimic", 1, [0.0])[0])
        joints.append(TreeJoint(name, kind, el.find("parent").get("link"), el.find("child").get("link"),
                                u.origin(el, key), axis, limits, mimic))
    movable = {j.name for j in joints if j.movable}
    for j in joints:
        if j.mimic is not None and (j.mimic.joint not in movable or j.mimic.joint == j.name):
            u.fail(f"joint[{j.name}].mimic", f"master {j.mimic.joint!r} is not another movable joint")
    roots = [link for link in u.links if link not in u.parent_joint]
    return RobotTree(u.name, roots[0] if roots else "", tuple(u.links), tuple(joints))


def resting_position(limits, margin=0.1):
    """Where a held joint starts: 0 when 0 lies `margin` of the range inside its limits, else the
    middle of the range (a gripper's finger at 0 is closed, at a limit: the middle is safe)."""
    lower, upper = limits.lower, limits.upper
    if not (math.isfinite(lower) and math.isfinite(upper)):
        return 0.0
    span = upper - lower
    return 0.0 if lower + margin * span <= 0.0 <= upper - margin * span else 0.5 * (lower + upper)


def mimic_position(joint, value_of):
    """A mimic joint's q from its master's (value_of(name) → float or None); None if unknown."""
    master = value_of(joint.mimic.joint)
    return None if master is None else joint.mimic.multiplier * master + joint.mimic.offset
