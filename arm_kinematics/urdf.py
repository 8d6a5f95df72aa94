"""URDF in and out: a serial chain of a URDF as a RobotModel description, and a model as URDF.

Read (``chain_from_urdf``): the joints on the path base_link → tip_link (revolute, continuous,
prismatic, fixed; floating/planar and mimic joints on the path are rejected), their
``<origin xyz rpy>``, ``<axis>`` (any unit direction), ``<limit>`` and ``<dynamics>``, and the
links' ``<inertial>``, converted to the link frame and merged over links held by fixed joints
(as Pinocchio does). Link frame {i} is the child link of the i-th movable joint; every link
rigidly attached to the chain becomes a named frame. Moving subtrees off the path are ignored.
URDF states no acceleration or jerk limits: those are +inf (no limit stated); a continuous
joint has position limits ±inf. Errors are :class:`RobotDescriptionError` (file, key, reason).

Write (``urdf_from_model``): links link_0..link_n at the model's link frames, one joint per
model joint, the tool frame, inertials and limits, and stick-figure visuals, for
``/robot_description``.
"""
import math
import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from typing import Optional

import numpy as np

from arm_kinematics.robot_description import (
    Actuator,
    Inertial,
    JointLimits,
    RobotDescription,
    RobotDescriptionError,
    inertia_matrix_from_urdf_entries,
)
from arm_kinematics.transforms import transform_from_xyz_rpy
from arm_kinematics.urdf_frames import format_numbers as _fmt
from arm_kinematics.urdf_frames import (  # noqa: F401 (public names here too: tf_tree, the tests)
    rotation_aligning_z,
    rpy_from_matrix_urdf,
)
from arm_kinematics.urdf_visuals import add_stick_visuals

_MOVABLE = ("revolute", "continuous", "prismatic")


@dataclass(frozen=True)
class UrdfJointSpec:
    """A movable URDF joint as a chain joint: ^{i−1}_i T = pre · motion(q) · post."""
    name: str
    type: str                 # revolute | prismatic (continuous joints are revolute)
    limits: JointLimits
    pre: np.ndarray           # (4, 4) link {i−1} → motion frame (z along the joint axis)
    post: np.ndarray          # (4, 4) motion frame → link {i} (a rotation)
    axis: np.ndarray          # (3,) unit axis in the joint (= child link) frame, as in the file
    continuous: bool = False
    parent_link: str = ""
    child_link: str = ""
    inertial: Optional[Inertial] = None
    actuator: Optional[Actuator] = None


# ---- reading ------------------------------------------------------------------------------
class _Urdf:
    def __init__(self, path_or_xml):
        if isinstance(path_or_xml, str) and path_or_xml.lstrip().startswith("<"):
            self.source, text = "<urdf string>", path_or_xml
        else:
            self.source = os.fspath(path_or_xml)
            try:
                with open(self.source, encoding="utf-8") as f:
                    text = f.read()
            except OSError as e:
                self.fail("<file>", f"cannot be read: {e.strerror}")
        try:
            root = ET.fromstring(text)
        except ET.ParseError as e:
            self.fail("<file>", f"is not valid XML: {e}")
        if root.tag != "robot":
            self.fail("<file>", f"root element must be <robot>, got <{root.tag}>")
        self.name = root.get("name") or "robot"
        self.links, self.joints, self.parent_joint, self.child_joints = {}, {}, {}, {}
        for el in root.findall("link"):
            name = self.attr(el, "name", "link")
            if name in self.links:
                self.fail(f"link[{name}]", "duplicate link name")
            self.links[name] = el
            self.child_joints[name] = []
        for el in root.findall("joint"):
            name = self.attr(el, "name", "joint")
            key = f"joint[{name}]"
            if name in self.joints:
                self.fail(key, "duplicate joint name")
            parent = self.attr(el.find("parent"), "link", f"{key}.parent")
            child = self.attr(el.find("child"), "link", f"{key}.child")
            for role, link in (("parent", parent), ("child", child)):
                if link not in self.links:
                    self.fail(f"{key}.{role}", f"unknown link {link!r}")
            if child in self.parent_joint:
                self.fail(f"{key}.child",
                          f"link {child!r} already has parent joint {self.parent_joint[child]!r}")
            self.joints[name] = el
            self.parent_joint[child] = name
            self.child_joints[parent].append(name)

    def fail(self, key, reason):
        raise RobotDescriptionError(self.source, key, reason)

    def attr(self, el, name, key):
        if el is None or not el.get(name):
            self.fail(key, f"missing attribute {name!r}")
        return el.get(name)

    def numbers(self, el, name, key, count, default):
        text = el.get(name) if el is not None else None
        if text is None:
            return np.array(default, dtype=float)
        try:
            values = np.array([float(v) for v in text.split()])
        except ValueError:
            self.fail(f"{key}.{name}", f"must be {count} numbers, got {text!r}")
        if values.shape != (count,) or not np.all(np.isfinite(values)):
            self.fail(f"{key}.{name}", f"must be {count} finite numbers, got {text!r}")
        return values

    def origin(self, el, key):
        o = el.find("origin")
        return transform_from_xyz_rpy(self.numbers(o, "xyz", f"{key}.origin", 3, [0, 0, 0]),
                                      self.numbers(o, "rpy", f"{key}.origin", 3, [0, 0, 0]))

    def inertial(self, link):
        """(mass, ^L P_C, ^C I with axes of {L}) of a link, or None."""
        el = self.links[link].find("inertial")
        if el is None:
            return None
        key = f"link[{link}].inertial"
        T = self.origin(el, key)
        mass = self.numbers(el.find("mass"), "value", f"{key}.mass", 1, [0.0])[0]
        if mass < 0:
            self.fail(f"{key}.mass", f"must be >= 0, got {mass}")
        inertia_el = el.find("inertia")
        entries = [self.numbers(inertia_el, k, f"{key}.inertia", 1, [0.0])[0]
                   for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")]
        R = T[:3, :3]      # inertia axes of the <inertial><origin rpy> → link axes
        return mass, T[:3, 3], R @ inertia_matrix_from_urdf_entries(*entries) @ R.T

    def limits(self, el, key, kind):
        lim = el.find("limit")
        if kind == "continuous":
            lower, upper = -math.inf, math.inf
        elif lim is None:
            self.fail(f"{key}.limit", f"a {kind} joint needs <limit lower upper effort velocity>")
        else:
            lower = self.numbers(lim, "lower", f"{key}.limit", 1, [0.0])[0]
            upper = self.numbers(lim, "upper", f"{key}.limit", 1, [0.0])[0]
            if not lower < upper:
                self.fail(f"{key}.limit", f"upper ({upper}) must be greater than lower ({lower})")
        rates = {}
        for name in ("velocity", "effort"):
            if lim is None or lim.get(name) is None:
                if kind != "continuous":
                    self.fail(f"{key}.limit.{name}", "missing required attribute")
                rates[name] = math.inf
            else:
                rates[name] = self.numbers(lim, name, f"{key}.limit", 1, [0.0])[0]
                if rates[name] <= 0:
                    self.fail(f"{key}.limit.{name}", f"must be > 0, got {rates[name]}")
        return JointLimits(lower=lower, upper=upper, velocity=rates["velocity"],
                           acceleration=math.inf, jerk=math.inf, effort=rates["effort"])

    def below(self, link, base):
        """True when `link` is `base` or one of its descendants."""
        while link != base and link in self.parent_joint:
            link = self.joints[self.parent_joint[link]].find("parent").get("link")
        return link == base

    def path(self, base, tip):
        """Joint names from base to tip."""
        for role, link in (("base_link", base), ("tip_link", tip)):
            if link not in self.links:
                self.fail(role, f"unknown link {link!r}; links: {', '.join(self.links)}")
        names, link = [], tip
        while link != base:
            if link not in self.parent_joint:
                self.fail("tip_link", f"{tip!r} is not below base_link {base!r}")
            names.append(self.parent_joint[link])
            link = self.joints[names[-1]].find("parent").get("link")
        return names[::-1]


def _merge_inertials(parts):
    """One Inertial from (mass, com, inertia about com) parts in one frame (parallel axis F30)."""
    mass = sum(m for m, _, _ in parts)
    if mass <= 0.0:
        return None
    com = sum(m * c for m, c, _ in parts) / mass
    inertia = np.zeros((3, 3))
    for m, c, I in parts:
        d = c - com
        inertia += I + m * ((d @ d) * np.eye(3) - np.outer(d, d))
    return Inertial(mass=mass, com=com, inertia=inertia)


def chain_from_urdf(path_or_xml, base_link=None, tip_link=None):
    """Parse a URDF chain → (RobotDescription with dh_convention "urdf", {frame: (k, ^k_frame T)})."""
    u = _Urdf(path_or_xml)
    roots = [link for link in u.links if link not in u.parent_joint]
    if len(roots) != 1:
        u.fail("<file>", f"must have exactly one root link, found {roots}")
    base = base_link or roots[0]
    if base not in u.links:
        u.fail("base_link", f"unknown link {base!r}; links: {', '.join(u.links)}")
    if not tip_link:
        # the leaf below base with a movable joint on its path (fixed sensor/base frames do not count)
        leaves = [link for link in u.links if not u.child_joints[link] and u.below(link, base)
                  and any(u.joints[j].get("type") != "fixed" for j in u.path(base, link))]
        if len(leaves) != 1:
            u.fail("tip_link",
                   f"not given, and {len(leaves)} leaves are moved by joints: {', '.join(leaves)}")
        tip_link = leaves[0]
    chain = u.path(base, tip_link)
    on_path = set(chain)
    frames = {base: (0, np.eye(4))}       # every rigidly attached link: (k, ^k_link T)
    specs = []
    k, acc = 0, np.eye(4)
    for name in chain:
        el = u.joints[name]
        key = f"joint[{name}]"
        kind = u.attr(el, "type", key)
        child = el.find("child").get("link")
        if kind == "fixed":
            acc = acc @ u.origin(el, key)
            frames[child] = (k, acc)
            continue
        if kind not in _MOVABLE:
            u.fail(f"{key}.type",
                   f"{kind!r} joints cannot be on a serial chain (revolute, continuous, prismatic, fixed)")
        if el.find("mimic") is not None:
            u.fail(f"{key}.mimic", "mimic joints are not independent; a serial chain cannot contain one")
        axis = u.numbers(el.find("axis"), "xyz", f"{key}.axis", 3, [1.0, 0.0, 0.0])
        if np.linalg.norm(axis) < 1e-9:
            u.fail(f"{key}.axis", f"must be a non-zero direction, got {axis}")
        axis = axis / np.linalg.norm(axis)
        A = np.eye(4)
        A[:3, :3] = rotation_aligning_z(axis)
        dynamics = el.find("dynamics")
        actuator = None
        if dynamics is not None:
            actuator = Actuator(
                viscous_friction=u.numbers(dynamics, "damping", f"{key}.dynamics", 1, [0.0])[0],
                coulomb_friction=u.numbers(dynamics, "friction", f"{key}.dynamics", 1, [0.0])[0])
        specs.append(dict(name=name, type="prismatic" if kind == "prismatic" else "revolute",
                          limits=u.limits(el, key, kind), pre=acc @ u.origin(el, key) @ A, post=A.T,
                          axis=axis, continuous=kind == "continuous",
                          parent_link=el.find("parent").get("link"), child_link=child, actuator=actuator))
        k, acc = k + 1, np.eye(4)
        frames[child] = (k, acc)
    if k == 0:
        u.fail("tip_link", f"no movable joint between {base!r} and {tip_link!r}")
    # Links held by fixed joints off the path ride along with their chain link.
    stack = list(frames)
    while stack:
        link = stack.pop()
        for name in u.child_joints[link]:
            el = u.joints[name]
            if name not in on_path and el.get("type") == "fixed":
                child = el.find("child").get("link")
                kk, T = frames[link]
                frames[child] = (kk, T @ u.origin(el, f"joint[{name}]"))
                stack.append(child)
    groups = [[] for _ in range(k + 1)]
    for link, (kk, T) in frames.items():
        part = u.inertial(link)
        if part is not None:
            m, c, I = part
            groups[kk].append((m, T[:3, :3] @ c + T[:3, 3], T[:3, :3] @ I @ T[:3, :3].T))
    joints = tuple(UrdfJointSpec(inertial=_merge_inertials(groups[i + 1]), **s) for i, s in enumerate(specs))
    description = RobotDescription(
        name=u.name, dh_convention="urdf", base_frame=base, tool_frame=tip_link, S_B_T=np.eye(4),
        N_T_T=frames[tip_link][1].copy(), gravity=np.array([0.0, 0.0, -9.81]), joints=joints,
        source=u.source)
    return description, frames


# ---- writing ------------------------------------------------------------------------------
def _origin(parent, T):
    ET.SubElement(parent, "origin", xyz=_fmt(T[:3, 3]), rpy=_fmt(rpy_from_matrix_urdf(T[:3, :3])))


def _fixed(robot, name, parent, child, T):
    joint = ET.SubElement(robot, "joint", name=name, type="fixed")
    _origin(joint, T)
    ET.SubElement(joint, "parent", link=parent)
    ET.SubElement(joint, "child", link=child)


def urdf_from_model(model):
    """URDF XML string of `model`: links link_0..link_n placed at the link frames {i}.

    Joint i's origin is pre_i (· post_i when post_i is a pure rotation, with the axis
    post_iᵀ ẑ); otherwise (standard DH with a_i or d_i ≠ 0) the joint moves a massless link
    ``axis_i`` and a fixed joint carries post_i to link_i. Root: ``station`` (when {S} ≠ {B}),
    then the base frame, link_0, …, link_n, the tool frame.
    """
    robot = ET.Element("robot", name=model.name)
    names = [model.base_frame] if model.base_frame != "link_0" else []
    if not np.array_equal(model.S_B_T, np.eye(4)):
        ET.SubElement(robot, "link", name="station")
        _fixed(robot, "station_to_base", "station", names[0] if names else "link_0", model.S_B_T)
    for name in names:
        ET.SubElement(robot, "link", name=name)
        _fixed(robot, f"{name}_to_link_0", name, "link_0", np.eye(4))
    ET.SubElement(robot, "link", name="link_0")
    for i, joint in enumerate(model.joints):
        link = ET.SubElement(robot, "link", name=f"link_{i + 1}")
        if joint.inertial is not None:
            el = ET.SubElement(link, "inertial")
            ET.SubElement(el, "origin", xyz=_fmt(joint.inertial.com), rpy="0.0 0.0 0.0")
            ET.SubElement(el, "mass", value=repr(float(joint.inertial.mass)))
            I = joint.inertial.inertia
            ET.SubElement(el, "inertia", ixx=repr(float(I[0, 0])), ixy=repr(float(I[0, 1])),
                          ixz=repr(float(I[0, 2])), iyy=repr(float(I[1, 1])),
                          iyz=repr(float(I[1, 2])), izz=repr(float(I[2, 2])))
        pre, post = model.pre[i], model.post[i]
        rotation_only = not np.any(post[:3, 3])
        kind = "prismatic" if not model.is_revolute[i] else (
            "continuous" if model.is_continuous[i] else "revolute")
        el = ET.SubElement(robot, "joint", name=joint.name, type=kind)
        _origin(el, pre @ post if rotation_only else pre)
        ET.SubElement(el, "parent", link=f"link_{i}")
        child = f"link_{i + 1}" if rotation_only else f"axis_{i + 1}"
        ET.SubElement(el, "child", link=child)
        ET.SubElement(el, "axis", xyz=_fmt(post[:3, :3].T[:, 2] if rotation_only else [0.0, 0.0, 1.0]))
        lim = joint.limits
        attrs = {k: repr(float(getattr(lim, k))) for k in ("effort", "velocity")
                 if math.isfinite(getattr(lim, k))}
        if kind != "continuous":
            attrs.update(lower=repr(float(lim.lower)), upper=repr(float(lim.upper)))
        if attrs:
            ET.SubElement(el, "limit", **attrs)
        if joint.actuator is not None:
            ET.SubElement(el, "dynamics", damping=repr(float(joint.actuator.viscous_friction)),
                          friction=repr(float(joint.actuator.coulomb_friction)))
        if not rotation_only:
            ET.SubElement(robot, "link", name=child)
            _fixed(robot, f"{child}_to_link_{i + 1}", child, f"link_{i + 1}", post)
    if model.tool_frame != f"link_{model.n}":
        ET.SubElement(robot, "link", name=model.tool_frame)
        last = f"link_{model.n}"
        _fixed(robot, f"{last}_to_{model.tool_frame}", last, model.tool_frame, model.N_T_T)
    add_stick_visuals(robot)        # so RViz / Foxglove draw it; readers of dynamics ignore them
    ET.indent(robot)
    return '<?xml version="1.0"?>\n' + ET.tostring(robot, encoding="unicode") + "\n"
