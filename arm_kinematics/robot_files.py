"""Find and load the robot a node or script is asked for (YAML, URDF, xacro). Pure, no ROS.

Relative paths are tried against the working directory, then the source tree this package was
installed from (editable install), then ``share/arm_suite`` of the install prefix — so the
default ``config/robots/puma560.yaml`` works from any directory.

Sources: a robot YAML file (docs/design.md), a URDF file (``.urdf``, ``.xml``), a xacro file
(``.xacro``, ``.urdf.xacro``: expanded by the ``xacro`` package with ``name:=value``
arguments), or URDF XML given as a string (``robot_description``; xacro markup in it is
expanded too). ``<visual>`` / ``<collision>`` meshes (``package://`` paths) are never opened.
A URDF's missing acceleration and jerk limits come from a MoveIt ``joint_limits.yaml`` or from
named defaults (:mod:`arm_kinematics.joint_limits`). Its inertia tensors get the robot-YAML
checks (indefinite: error; triangle inequality broken: warning, error under strict).

A warning someone already showed the user is not repeated: arm_bringup loads the robot once,
prints its warnings, and starts the nodes with their texts in ``ARM_SUITE_REPORTED_ROBOT_NOTES``
(separated by ASCII RS, 0x1e); a node whose loader finds the same text drops it, so a suite
prints e.g. the defaulted acceleration/jerk limits of a URDF once, not once per node. A node
given another robot (or other joint limits) gets other texts, which it still logs.
"""
import dataclasses
import os
import pathlib
import sys
import warnings
from dataclasses import dataclass

from arm_kinematics.joint_limits import complete_limits
from arm_kinematics.model import RobotModel
from arm_kinematics.robot_description import (
    DoubtfulDataReader,
    RobotDataWarning,
    RobotDescriptionError,
    check_inertia_tensor,
    load_description,
)

DEFAULT_ROBOT = "config/robots/puma560.yaml"
REPORTED_NOTES_ENV = "ARM_SUITE_REPORTED_ROBOT_NOTES"
NOTE_SEPARATOR = "\x1e"
SOURCE_ROOT = pathlib.Path(__file__).resolve().parent.parent
SHARE_ROOT = pathlib.Path(sys.prefix) / "share" / "arm_suite"
URDF_SUFFIXES = (".urdf", ".xml")


def resolve_robot_path(path):
    """The existing file `path` names; raises RobotDescriptionError listing where it looked."""
    candidate = pathlib.Path(os.path.expanduser(path))
    if candidate.is_absolute():
        tried = [candidate]
    else:
        tried = [pathlib.Path.cwd() / candidate, SOURCE_ROOT / candidate, SHARE_ROOT / candidate]
    for p in tried:
        if p.is_file():
            return p
    raise RobotDescriptionError(str(path), "<file>",
                                "not found (looked in " + ", ".join(str(p) for p in tried)
                                + "); give an existing robot YAML, URDF or xacro file")


def parse_xacro_arguments(arguments):
    """{name: value} of "name:=value" items (a list, or one string of space-separated items)."""
    items = arguments.split() if isinstance(arguments, str) else list(arguments)
    out = {}
    for item in items:
        name, sep, value = item.partition(":=")
        if not sep or not name:
            raise RobotDescriptionError("xacro_arguments", item, "must be name:=value")
        out[name] = value
    return out


def expand_xacro(path_or_xml, arguments=()):
    """URDF XML of a xacro file or string, with the xacro arguments given."""
    import xml.dom.minidom

    import xacro
    mappings = parse_xacro_arguments(arguments)
    source = "<robot_description string>" if _is_xml(path_or_xml) else os.fspath(path_or_xml)
    try:
        if _is_xml(path_or_xml):
            doc = xml.dom.minidom.parseString(path_or_xml)
            xacro.process_doc(doc, mappings=mappings)
        else:
            doc = xacro.process_file(source, mappings=mappings)
    except Exception as e:   # xacro raises XacroException, ExpatError, NameError, OSError …
        raise RobotDescriptionError(source, "<xacro>", f"xacro could not expand it: {e}") from e
    return doc.toprettyxml(indent="  ")


def _is_xml(text):
    return isinstance(text, str) and text.lstrip().startswith("<")


@dataclass
class LoadedRobot:
    model: RobotModel
    urdf: str            # the URDF the model was read from, or to_urdf() of a YAML model
    caught: list         # the Warning objects: data loaded as given (RobotDataWarning, with its
                         # .findings), limits defaulted (UserWarning); empty = clean

    @property
    def notes(self):
        """The warnings' texts, one per warning."""
        return [str(w) for w in self.caught]

    @property
    def tree(self):
        """The whole URDF tree (arm_kinematics.robot_tree.RobotTree): every joint, the chain's and
        those off it (``.tree.off_chain(model.joint_names)``), read from ``urdf`` on first use."""
        if getattr(self, "_tree", None) is None:
            from arm_kinematics.robot_tree import tree_from_urdf
            self._tree = tree_from_urdf(self.urdf)
        return self._tree


def load_robot_source(robot=DEFAULT_ROBOT, robot_description="", base_link="", tip_link="",
                      xacro_arguments=(), joint_limits="", strict=False):
    """Load the robot and keep its URDF and every warning (see the module docstring)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", RobotDataWarning)
        if robot_description:
            xml, source = robot_description, "robot_description"
            if "xmlns:xacro" in xml:
                xml = expand_xacro(xml, xacro_arguments)
        else:
            path = resolve_robot_path(robot)
            source = str(path)
            name = path.name.lower()
            if name.endswith(".xacro"):
                xml = expand_xacro(path, xacro_arguments)
            elif name.endswith(URDF_SUFFIXES):
                xml = path.read_text(encoding="utf-8")
            else:
                description = load_description(path, strict=strict)
                if joint_limits:
                    description, _ = complete_limits(description, joint_limits)
                model = RobotModel(description)
                return _loaded(model, model.to_urdf(), caught, [])
        model, notes = _model_from_urdf(xml, source, base_link, tip_link, joint_limits)
        _check_urdf_inertias(xml, source, strict)
    return _loaded(model, xml, caught, notes)


def _loaded(model, urdf, caught, notes):
    reported = set(os.environ.get(REPORTED_NOTES_ENV, "").split(NOTE_SEPARATOR)) - {""}
    warnings_ = [w.message for w in caught] + [UserWarning(note) for note in notes]
    return LoadedRobot(model, urdf, [w for w in warnings_ if str(w) not in reported])


def reported_notes_environment(notes):
    """{REPORTED_NOTES_ENV: the notes} for the environment of processes that need not repeat them."""
    return {REPORTED_NOTES_ENV: NOTE_SEPARATOR.join(notes)} if notes else {}


def _model_from_urdf(xml, source, base_link, tip_link, joint_limits):
    from arm_kinematics.urdf import chain_from_urdf
    try:
        description, frames = chain_from_urdf(xml, base_link or None, tip_link or None)
    except RobotDescriptionError as e:
        raise RobotDescriptionError(source, e.key, e.reason) from None
    description, notes = complete_limits(dataclasses.replace(description, source=source), joint_limits)
    return RobotModel(description, extra_frames=frames), notes


def _check_urdf_inertias(xml, source, strict):
    """The robot-YAML tensor checks on every <inertial> of the URDF (a zero mass is a normal
    frame link in a URDF, so it is not doubted there)."""
    from arm_kinematics.urdf import _Urdf
    u = _Urdf(xml)
    reader = DoubtfulDataReader(source, strict)
    for link in u.links:
        part = u.inertial(link)
        if part is not None:
            check_inertia_tensor(reader, part[2], f"link[{link}].inertial.inertia")
    reader.warn_once()


def load_robot(robot=DEFAULT_ROBOT, robot_description="", base_link="", tip_link="",
               xacro_arguments=(), joint_limits="", strict=False):
    """RobotModel from a URDF string (robot_description) or a YAML/URDF/xacro file (robot).

    See :func:`load_robot_source` for the options. Each note becomes one warning.
    """
    loaded = load_robot_source(robot, robot_description, base_link, tip_link, xacro_arguments,
                               joint_limits, strict)
    for warning in loaded.caught:      # the objects themselves: RobotDataWarning needs its findings
        warnings.warn(warning, stacklevel=2)
    return loaded.model


@dataclass(frozen=True)
class Finding:
    severity: str     # "error" | "warning"
    message: str      # file: key: reason, and what to change

    def __str__(self):
        return f"{self.severity}: {self.message}"


def check_robot_file(path, strict=False, base_link="", tip_link="", xacro_arguments=(), joint_limits=""):
    """Everything wrong with a robot file, without raising: [] when it loads cleanly.

    For the `check` command and arm_bringup. strict: doubtful data (zero mass, triangle-breaking
    inertia) is an error instead of a warning.
    """
    try:
        loaded = load_robot_source(path, "", base_link, tip_link, xacro_arguments, joint_limits, strict)
    except ValueError as e:       # RobotDescriptionError and the model's own ValueErrors
        return [Finding("error", str(e))]
    return [Finding("warning", note) for note in loaded.notes]
