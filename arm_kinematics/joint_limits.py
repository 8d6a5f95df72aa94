"""Joint limits a URDF cannot state: MoveIt's joint_limits.yaml, else named defaults. Pure, no ROS.

A URDF ``<limit>`` has position, velocity and effort only. Trajectory generation (F38–F43, Ruckig)
needs acceleration and jerk limits too. They come from a MoveIt-format ``joint_limits.yaml``
when one is given (the file moveit_setup_assistant writes)::

    joint_limits:
      shoulder_pan_joint:
        has_velocity_limits: true
        max_velocity: 3.15
        has_acceleration_limits: true
        max_acceleration: 5.0
        has_jerk_limits: false      # has_* false: keep the URDF's value / the default

otherwise from defaults scaled by the joint's velocity limit (``a = 5·v_max``: full speed in 0.2 s;
``j = 25·v_max``: full acceleration in 0.2 s), which a warning names.
"""
import dataclasses
import math

import yaml

from arm_kinematics.robot_description import RobotDescriptionError, read_yaml_file

DEFAULT_ACCELERATION_PER_VELOCITY = 5.0   # 1/s: a_max = 5 v_max
DEFAULT_JERK_PER_VELOCITY = 25.0          # 1/s^2: j_max = 25 v_max
# Where the velocity limit itself is unbounded (a continuous joint without <limit>).
DEFAULT_ACCELERATION = 10.0               # rad/s^2 | m/s^2
DEFAULT_JERK = 50.0                       # rad/s^3 | m/s^3

# MoveIt key → (JointLimits field, has_* switch); position limits use min/max_position.
_MOVEIT_KEYS = {"max_velocity": ("velocity", "has_velocity_limits"),
                "max_acceleration": ("acceleration", "has_acceleration_limits"),
                "max_jerk": ("jerk", "has_jerk_limits"),
                "max_effort": ("effort", "has_effort_limits"),
                "min_position": ("lower", "has_position_limits"),
                "max_position": ("upper", "has_position_limits")}
_SWITCHES = {switch for _, switch in _MOVEIT_KEYS.values()}
_SCALING = ("default_velocity_scaling_factor", "default_acceleration_scaling_factor")


def read_moveit_joint_limits(path):
    """{joint: {JointLimits field: value}} of a MoveIt joint_limits.yaml (only has_* = true entries)."""
    path, tree = read_yaml_file(path)
    if not isinstance(tree, dict) or not isinstance(tree.get("joint_limits"), dict):
        raise RobotDescriptionError(path, "joint_limits", "missing: a MoveIt joint_limits.yaml has "
                                    "a mapping joint_limits: {joint name: {max_velocity: ...}}")
    for key in tree:
        if key != "joint_limits" and key not in _SCALING:
            raise RobotDescriptionError(path, key,
                                        f"unknown key (allowed: joint_limits, {', '.join(_SCALING)})")
    out = {}
    for joint, entry in tree["joint_limits"].items():
        where = f"joint_limits.{joint}"
        if not isinstance(entry, dict):
            raise RobotDescriptionError(path, where, f"must be a mapping, got {entry!r}")
        values = {}
        for key, value in entry.items():
            if key in _SWITCHES:
                if not isinstance(value, bool):
                    raise RobotDescriptionError(path, f"{where}.{key}",
                                                f"must be true or false, got {value!r}")
                continue
            if key not in _MOVEIT_KEYS:
                raise RobotDescriptionError(path, f"{where}.{key}", "unknown key (allowed: "
                                            + ", ".join([*_MOVEIT_KEYS, *sorted(_SWITCHES)]) + ")")
            field, switch = _MOVEIT_KEYS[key]
            if not entry.get(switch, False):
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise RobotDescriptionError(path, f"{where}.{key}", f"must be a finite number, got {value!r}")
            if field not in ("lower", "upper") and value <= 0:
                raise RobotDescriptionError(path, f"{where}.{key}", f"must be > 0, got {value}")
            values[field] = float(value)
        out[joint] = values
    return out


def complete_limits(description, joint_limits_path=""):
    """(description with finite acceleration and jerk limits, [warning texts]).

    Values of the joint_limits file replace the description's; limits still infinite afterwards
    get the defaults, and the warning names them and the joints.
    """
    given = read_moveit_joint_limits(joint_limits_path) if joint_limits_path else {}
    names = [j.name for j in description.joints]
    notes = []
    unknown = sorted(set(given) - set(names))
    if unknown:
        notes.append(f"{joint_limits_path}: joint_limits: ignored joint(s) {', '.join(unknown)} "
                     f"that the model does not have (model joints: {', '.join(names)})")
    joints, defaulted = [], {}
    for j in description.joints:
        limits = dataclasses.replace(j.limits, **given.get(j.name, {}))
        if not limits.lower < limits.upper:
            raise RobotDescriptionError(joint_limits_path, f"joint_limits.{j.name}",
                                        f"min_position ({limits.lower}) must be below "
                                        f"max_position ({limits.upper})")
        fill = {}
        v, bounded = limits.velocity, math.isfinite(limits.velocity)
        if not math.isfinite(limits.acceleration):
            fill["acceleration"] = DEFAULT_ACCELERATION_PER_VELOCITY * v if bounded else DEFAULT_ACCELERATION
        if not math.isfinite(limits.jerk):
            fill["jerk"] = DEFAULT_JERK_PER_VELOCITY * v if bounded else DEFAULT_JERK
        for field in fill:
            defaulted.setdefault(field, []).append(j.name)
        joints.append(dataclasses.replace(j, limits=dataclasses.replace(limits, **fill)))
    if defaulted:
        missing = "; ".join(f"no {field} limit for {', '.join(names)}" for field, names in defaulted.items())
        notes.append(f"{description.source}: {missing} (a URDF cannot state them); using the defaults "
                     "a_max = 5·v_max, j_max = 25·v_max (10 and 50 where v_max is unbounded). Give a "
                     "MoveIt joint_limits.yaml (parameter joint_limits) to set them")
    return dataclasses.replace(description, joints=tuple(joints)), notes


def moveit_joint_limits_yaml(model):
    """A MoveIt joint_limits.yaml of `model`'s limits: the companion of ``model.to_urdf()`` that
    carries what a URDF cannot (acceleration and jerk); reading both back gives every limit."""
    limits = {}
    for i, name in enumerate(model.joint_names):
        entry = {}
        for key, value in (("velocity", model.velocity_limits[i]),
                           ("acceleration", model.acceleration_limits[i]),
                           ("jerk", model.jerk_limits[i]), ("effort", model.effort_limits[i])):
            entry[f"has_{key}_limits"] = bool(math.isfinite(value))
            entry[f"max_{key}"] = float(value) if math.isfinite(value) else 0.0
        limits[name] = entry
    return yaml.safe_dump({"joint_limits": limits}, sort_keys=False)
