"""Read and validate a robot description file (the YAML schema of docs/design.md).

A bad file is rejected whole with a :class:`RobotDescriptionError` that names the file, the key
and the problem; nothing downstream ever sees a half-read model. Pure Python, no ROS.

Two faults of published robot data are loaded as given (URDF parsers, Pinocchio and the Robotics
Toolbox accept them; published PUMA 560 and Stanford arm tables contain both): a link of zero
mass, and an inertia tensor whose principal moments break the triangle inequality. They raise
one :class:`RobotDataWarning` per file naming file, key and reason; ``strict=True`` makes them
errors. Non-finite numbers, negative masses and indefinite tensors are always errors.
"""
import math
import os
import warnings
from dataclasses import dataclass
from typing import Optional

import numpy as np
import yaml

from arm_kinematics.transforms import transform_from_xyz_rpy

CONVENTIONS = ("modified", "standard")
JOINT_TYPES = ("revolute", "prismatic")


class RobotDescriptionError(ValueError):
    """A robot file that does not follow the schema: ``file: key: reason``."""

    def __init__(self, source, key, reason):
        self.source, self.key, self.reason = source, key, reason
        super().__init__(f"{source}: {key}: {reason}")


class RobotDataWarning(UserWarning):
    """Robot data loaded as given although physically doubtful; .findings = [(key, reason)]."""

    def __init__(self, source, findings):
        self.source, self.findings = source, list(findings)
        super().__init__(f"{source}: loaded as given, but " + "; ".join(
            f"{key}: {reason}" for key, reason in self.findings) + " (strict makes this an error)")


@dataclass(frozen=True)
class JointLimits:
    lower: float         # rad | m
    upper: float         # rad | m
    velocity: float      # rad/s | m/s
    acceleration: float  # rad/s^2 | m/s^2
    jerk: float          # rad/s^3 | m/s^3
    effort: float        # N·m | N


@dataclass(frozen=True)
class Inertial:
    """Mass distribution of link i, expressed in link frame {i}."""
    mass: float            # kg
    com: np.ndarray        # (3,) m, ^i P_Ci
    inertia: np.ndarray    # (3, 3) kg m^2, ^C I about the COM, axes parallel to {i}


@dataclass(frozen=True)
class Actuator:
    gear_ratio: float = 1.0        # η: θ̇_m = η θ̇
    rotor_inertia: float = 0.0     # I_m, kg m^2, motor side
    rotor_damping: float = 0.0     # b_m, N·m·s/rad, motor side
    viscous_friction: float = 0.0  # b, N·m·s/rad, load side
    coulomb_friction: float = 0.0  # N·m, load side


@dataclass(frozen=True)
class JointSpec:
    """One row of the DH table (F13) plus the joint's limits, link inertia and actuator.

    Modified DH (Craig): alpha, a are α_{i−1}, a_{i−1}; standard DH: α_i, a_i.
    """
    name: str
    type: str       # revolute | prismatic
    alpha: float    # rad
    a: float        # m
    d: float        # m (offset added to q when prismatic)
    theta: float    # rad (offset added to q when revolute)
    limits: JointLimits
    inertial: Optional[Inertial] = None
    actuator: Optional[Actuator] = None


@dataclass(frozen=True)
class RobotDescription:
    name: str
    dh_convention: str
    base_frame: str
    tool_frame: str
    S_B_T: np.ndarray      # (4, 4) base {B} in station {S}
    N_T_T: np.ndarray      # (4, 4) tool {T} in the last link frame {N}
    gravity: np.ndarray    # (3,) m/s^2 in {S}
    joints: tuple
    source: str = "<string>"


_TOP_KEYS = {"name": True, "dh_convention": True, "base_frame": False, "tool_frame": False,
             "station": False, "tool": False, "gravity": False, "joints": True,
             "description": False, "sources": False}
_JOINT_KEYS = {"name": True, "type": True, "alpha": True, "a": True, "d": True, "theta": True,
               "limits": True, "inertial": False, "actuator": False}
_LIMIT_KEYS = ("lower", "upper", "velocity", "acceleration", "jerk", "effort")
_ACTUATOR_KEYS = ("gear_ratio", "rotor_inertia", "rotor_damping", "viscous_friction",
                  "coulomb_friction")


class _Reader:
    """Typed access to a parsed YAML tree, every error naming file and key path."""

    def __init__(self, source, strict=False):
        self.source, self.strict = source, strict
        self.doubtful = []     # (key, reason) of faults loaded as given

    def fail(self, key, reason):
        raise RobotDescriptionError(self.source, key, reason)

    def doubt(self, key, reason):
        """A fault that published data has: an error under strict, else noted for the warning."""
        if self.strict:
            self.fail(key, reason + " (strict)")
        self.doubtful.append((key, reason))

    def mapping(self, node, key, schema):
        if not isinstance(node, dict):
            self.fail(key, f"must be a mapping, got {type(node).__name__}")
        for k in node:
            if k not in schema:
                self.fail(_join(key, k), f"unknown key (allowed: {', '.join(schema)})")
        for k, required in schema.items():
            if required and k not in node:
                self.fail(_join(key, k), "missing required key")
        return node

    def number(self, node, key, minimum=None, exclusive=False):
        if isinstance(node, bool) or not isinstance(node, (int, float)):
            self.fail(key, f"must be a number, got {type(node).__name__} {node!r}")
        value = float(node)
        if not math.isfinite(value):
            self.fail(key, f"must be finite, got {value}")
        if minimum is not None and (value < minimum or (exclusive and value == minimum)):
            self.fail(key, f"must be {'>' if exclusive else '>='} {minimum}, got {value}")
        return value

    def string(self, node, key, choices=None):
        if not isinstance(node, str) or not node:
            self.fail(key, f"must be a non-empty string, got {node!r}")
        if choices and node not in choices:
            self.fail(key, f"must be one of {', '.join(choices)}, got {node!r}")
        return node

    def vector(self, node, key, length):
        if not isinstance(node, (list, tuple)) or len(node) != length:
            self.fail(key, f"must be a list of {length} numbers, got {node!r}")
        return np.array([self.number(v, f"{key}[{i}]") for i, v in enumerate(node)])

    def pose(self, node, key):
        self.mapping(node, key, {"xyz": False, "rpy": False})
        xyz = self.vector(node.get("xyz", [0, 0, 0]), _join(key, "xyz"), 3)
        rpy = self.vector(node.get("rpy", [0, 0, 0]), _join(key, "rpy"), 3)
        return transform_from_xyz_rpy(xyz, rpy)


def _join(key, sub):
    return f"{key}.{sub}" if key else str(sub)


def _read_limits(r, node, key):
    r.mapping(node, key, {k: True for k in _LIMIT_KEYS})
    lower = r.number(node["lower"], _join(key, "lower"))
    upper = r.number(node["upper"], _join(key, "upper"))
    if not lower < upper:
        r.fail(_join(key, "upper"), f"must be greater than lower ({lower}), got {upper}")
    positive = {k: r.number(node[k], _join(key, k), 0.0, exclusive=True) for k in _LIMIT_KEYS[2:]}
    return JointLimits(lower=lower, upper=upper, **positive)


def inertia_matrix_from_urdf_entries(ixx, iyy, izz, ixy, ixz, iyz):
    """The 3×3 tensor of the URDF entries (products are matrix entries, as in URDF)."""
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def _read_inertial(r, node, key):
    r.mapping(node, key, {"mass": True, "com": True, "inertia": True})
    mass = r.number(node["mass"], _join(key, "mass"), 0.0)
    if mass == 0.0:
        r.doubt(_join(key, "mass"), "is 0: the link carries no mass (its inertia tensor still counts)")
    com = r.vector(node["com"], _join(key, "com"), 3)
    inertia = inertia_matrix_from_urdf_entries(*r.vector(node["inertia"], _join(key, "inertia"), 6))
    check_inertia_tensor(r, inertia, _join(key, "inertia"))
    return Inertial(mass=mass, com=com, inertia=inertia)


def check_inertia_tensor(r, inertia, key):
    """A physical tensor is positive semi-definite (else an error) and its principal moments
    obey the triangle inequality I1 + I2 >= I3 (else doubtful: r.doubt). Small slack for
    rounded published data. r: a reader with fail(key, reason) and doubt(key, reason)."""
    principal = np.linalg.eigvalsh(inertia)
    slack = 1e-9 * max(1.0, float(np.max(np.abs(principal))))
    if principal[0] < -slack:
        r.fail(key, f"must be positive semi-definite, principal moments {principal}")
    if principal[0] + principal[1] < principal[2] - slack:
        r.doubt(key, f"principal moments {principal} break the triangle inequality I1 + I2 >= I3")


class DoubtfulDataReader(_Reader):
    """fail / doubt for other readers (the URDF loader): collect doubts, warn once."""

    def warn_once(self):
        if self.doubtful:
            warnings.warn(RobotDataWarning(self.source, self.doubtful), stacklevel=3)


def _read_actuator(r, node, key):
    r.mapping(node, key, {k: False for k in _ACTUATOR_KEYS})
    values = {}
    for k in _ACTUATOR_KEYS:
        if k in node:
            values[k] = r.number(node[k], _join(key, k), 0.0, exclusive=(k == "gear_ratio"))
    return Actuator(**values)


def _read_joint(r, node, key):
    r.mapping(node, key, _JOINT_KEYS)
    return JointSpec(
        name=r.string(node["name"], _join(key, "name")),
        type=r.string(node["type"], _join(key, "type"), JOINT_TYPES),
        alpha=r.number(node["alpha"], _join(key, "alpha")),
        a=r.number(node["a"], _join(key, "a")),
        d=r.number(node["d"], _join(key, "d")),
        theta=r.number(node["theta"], _join(key, "theta")),
        limits=_read_limits(r, node["limits"], _join(key, "limits")),
        inertial=_read_inertial(r, node["inertial"], _join(key, "inertial")) if "inertial" in node else None,
        actuator=_read_actuator(r, node["actuator"], _join(key, "actuator")) if "actuator" in node else None,
    )


def description_from_dict(tree, source="<string>", strict=False):
    """Validate a parsed YAML tree and return a :class:`RobotDescription`.

    Zero masses and triangle-breaking tensors: one RobotDataWarning, or errors when strict.
    """
    r = _Reader(source, strict)
    r.mapping(tree, "", _TOP_KEYS)
    joints_node = tree["joints"]
    if not isinstance(joints_node, list) or not joints_node:
        r.fail("joints", f"must be a non-empty list of joints, got {joints_node!r}")
    joints = tuple(_read_joint(r, j, f"joints[{i}]") for i, j in enumerate(joints_node))
    names = [j.name for j in joints]
    for i, name in enumerate(names):
        if names.index(name) != i:
            r.fail(f"joints[{i}].name", f"duplicate joint name {name!r}")
    base_frame = r.string(tree.get("base_frame", "base_link"), "base_frame")
    tool_frame = r.string(tree.get("tool_frame", "tool0"), "tool_frame")
    description = RobotDescription(
        name=r.string(tree["name"], "name"),
        dh_convention=r.string(tree["dh_convention"], "dh_convention", CONVENTIONS),
        base_frame=base_frame,
        tool_frame=tool_frame,
        S_B_T=r.pose(tree.get("station", {}), "station"),
        N_T_T=r.pose(tree.get("tool", {}), "tool"),
        gravity=r.vector(tree.get("gravity", [0.0, 0.0, -9.81]), "gravity", 3),
        joints=joints,
        source=source,
    )
    if r.doubtful:
        warnings.warn(RobotDataWarning(source, r.doubtful), stacklevel=3)
    return description


def read_yaml_file(path):
    """(path as str, parsed YAML); RobotDescriptionError when unreadable or not YAML."""
    path = os.fspath(path)
    try:
        with open(path, encoding="utf-8") as f:
            return path, yaml.safe_load(f)
    except OSError as e:
        raise RobotDescriptionError(path, "<file>", f"cannot be read: {e.strerror}") from e
    except yaml.YAMLError as e:
        raise RobotDescriptionError(path, "<file>", f"is not valid YAML: {e}") from e


def load_description(path, strict=False):
    """Read a robot YAML file; raises :class:`RobotDescriptionError` naming file, key, reason."""
    path, tree = read_yaml_file(path)
    return description_from_dict(tree, source=path, strict=strict)
