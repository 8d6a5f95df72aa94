"""The /tf and /tf_static content of a URDF, as robot_state_publisher computes it. Pure, no ROS.

Every URDF joint is one transform parent link → child link:

    fixed joint     ^parent_child T = origin                       (/tf_static, once)
    revolute        ^parent_child T = origin · Rot(axis, q)        (/tf, every joint state)
    prismatic       ^parent_child T = origin · Trans(axis · q)

Movable joints that are not joints of the model (off the chain) are skipped: their values never
reach the model. Mimic joints off the chain are skipped for the same reason. Composing the
transforms from the base link to the tip link reproduces the model's FK (F12) for a URDF chain,
and for the URDF that ``RobotModel.to_urdf`` writes.
"""
import math
from dataclasses import dataclass

import numpy as np

from arm_kinematics.urdf import _MOVABLE, _Urdf, rotation_aligning_z


@dataclass(frozen=True)
class TreeTransform:
    parent: str
    child: str
    origin: np.ndarray        # (4, 4) ^parent_jointframe T
    joint_index: int = -1     # model joint (0-based) moving it; -1 = fixed
    revolute: bool = True
    A: np.ndarray = None      # (3, 3) rotation with A ẑ = axis (movable joints)


class TransformTree:
    """Static and moving transforms of a URDF tree, for a model's joints.

    frame_prefix: put before every link name (robot_state_publisher's frame_prefix), so that two
    robots with the same URDF keep their frames apart on one /tf."""

    def __init__(self, urdf_xml, joint_names, frame_prefix=""):
        u = _Urdf(urdf_xml)
        index = {name: i for i, name in enumerate(joint_names)}
        self.static, self.moving = [], []
        for name, el in u.joints.items():
            kind = el.get("type")
            parent, child = (frame_prefix + el.find(end).get("link") for end in ("parent", "child"))
            origin = u.origin(el, f"joint[{name}]")
            if kind == "fixed":
                self.static.append(TreeTransform(parent, child, origin))
            elif kind in _MOVABLE and name in index:
                axis = u.numbers(el.find("axis"), "xyz", f"joint[{name}].axis", 3, [1.0, 0.0, 0.0])
                axis = axis / np.linalg.norm(axis)
                self.moving.append(TreeTransform(parent, child, origin, index[name],
                                                 kind != "prismatic", rotation_aligning_z(axis)))
        missing = set(joint_names) - {joint_names[t.joint_index] for t in self.moving}
        if missing:
            u.fail("<file>", f"has no movable joint(s) {', '.join(sorted(missing))} of the model")

    def static_transforms(self):
        """[(parent, child, ^parent_child T)] of the fixed joints."""
        return [(t.parent, t.child, t.origin) for t in self.static]

    def moving_transforms(self, q):
        """[(parent, child, ^parent_child T(q))] of the model's joints at configuration q."""
        out = []
        for t in self.moving:
            motion = np.eye(4)
            q_i = float(q[t.joint_index])
            if t.revolute:
                c, s = math.cos(q_i), math.sin(q_i)
                motion[:3, :3] = t.A @ np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ t.A.T
            else:
                motion[:3, 3] = q_i * t.A[:, 2]
            out.append((t.parent, t.child, t.origin @ motion))
        return out

