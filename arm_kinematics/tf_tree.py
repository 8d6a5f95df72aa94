"""The /tf and /tf_static content of a URDF, as robot_state_publisher computes it. Pure, no ROS.

Every URDF joint is one transform parent link → child link:

    fixed joint     ^parent_child T = origin                       (/tf_static, once)
    revolute        ^parent_child T = origin · Rot(axis, q)        (/tf, every joint state)
    prismatic       ^parent_child T = origin · Trans(axis · q)

The model's joints (the chain) take q from the model's configuration; the movable joints off the
chain (a gripper's fingers, passive joints) take theirs by name from the joint states that
carried them, and a mimic joint from its master (q = multiplier · q_master + offset), as
robot_state_publisher does; an off-chain joint whose position never came is left out (its
subtree is then not on /tf, as with robot_state_publisher). Floating and planar joints are
skipped. Composing the transforms from the base link to the tip link reproduces the model's FK
(F12) for a URDF chain, and for the URDF that ``RobotModel.to_urdf`` writes.
"""
import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from arm_kinematics.robot_tree import Mimic, RobotTree, mimic_position, tree_from_urdf
from arm_kinematics.urdf import rotation_aligning_z


@dataclass(frozen=True)
class TreeTransform:
    parent: str
    child: str
    origin: np.ndarray        # (4, 4) ^parent_jointframe T
    joint_index: int = -1     # model joint (0-based) moving it; -1 = fixed or off the chain
    revolute: bool = True
    A: np.ndarray = None      # (3, 3) rotation with A ẑ = axis (movable joints)
    name: str = ""            # the URDF joint
    mimic: Optional[Mimic] = None


class TransformTree:
    """Static and moving transforms of a URDF tree, for a model's joints.

    urdf: URDF XML, a URDF file path, or a RobotTree already read. frame_prefix: put before
    every link name (robot_state_publisher's frame_prefix), so that two robots with the same
    URDF keep their frames apart on one /tf."""

    def __init__(self, urdf, joint_names, frame_prefix=""):
        tree = urdf if isinstance(urdf, RobotTree) else tree_from_urdf(urdf)
        index = {name: i for i, name in enumerate(joint_names)}
        self.static, self.moving, self.off_chain = [], [], []
        for j in tree.joints:
            parent, child = frame_prefix + j.parent, frame_prefix + j.child
            if j.type == "fixed":
                self.static.append(TreeTransform(parent, child, j.origin, name=j.name))
            elif j.movable:
                t = TreeTransform(parent, child, j.origin, index.get(j.name, -1), j.type != "prismatic",
                                  rotation_aligning_z(j.axis), j.name, j.mimic)
                (self.moving if j.name in index else self.off_chain).append(t)
        missing = set(joint_names) - {t.name for t in self.moving}
        if missing:
            raise ValueError(f"the URDF has no movable joint(s) {', '.join(sorted(missing))} of the model")
        self.joint_names = list(joint_names)
        self.off_chain_names = [t.name for t in self.off_chain]

    def static_transforms(self):
        """[(parent, child, ^parent_child T)] of the fixed joints."""
        return [(t.parent, t.child, t.origin) for t in self.static]

    def moving_transforms(self, q):
        """[(parent, child, ^parent_child T(q))] of the model's joints at configuration q."""
        return [(t.parent, t.child, _moved(t, float(q[t.joint_index]))) for t in self.moving]

    def off_chain_transforms(self, positions, q=None):
        """[(parent, child, ^parent_child T)] of the off-chain movable joints with a known position:
        positions {joint name: q}; a mimic joint from its master (in `positions`, or a model joint
        of configuration q)."""
        def value_of(name):
            if name in positions:
                return positions[name]
            if q is not None and name in self.joint_names:
                return float(q[self.joint_names.index(name)])
            return None

        out = []
        for t in self.off_chain:
            value = mimic_position(t, value_of) if t.mimic is not None else positions.get(t.name)
            if value is not None:
                out.append((t.parent, t.child, _moved(t, value)))
        return out


def _moved(t, q_i):
    """origin · motion(axis, q_i) of one movable joint."""
    motion = np.eye(4)
    if t.revolute:
        c, s = math.cos(q_i), math.sin(q_i)
        motion[:3, :3] = t.A @ np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ t.A.T
    else:
        motion[:3, 3] = q_i * t.A[:, 2]
    return t.origin @ motion
