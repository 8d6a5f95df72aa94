"""Message definitions and type hashes of ROS 2 interface types, read from the ament index.

What rosbag2's LocalMessageDefinitionSource does (rosbag2_cpp, Jazzy), so a schema this suite
writes is byte-for-byte the one `ros2 bag record` writes: the top-level ``.msg`` text, then for
each dependency, depth first in sorted order and each type once, a newline, a line of 80 ``=``,
``MSG: pkg/Type`` and that type's ``.msg`` text. A type with no ``.msg`` (IDL only) gets the
``ros2idl`` form (``IDL: pkg/msg/Type`` blocks, dependencies from the ``#include`` lines); a
service event ``pkg/srv/Type_Event`` gets rosbag2's ``SRV: pkg/srv/Type`` block (the ``.srv``
text) and its dependencies. rosbag2 leaves the schema of action types empty; here they get a
full ros2msg definition, built as rosidl builds the type (``Type_FeedbackMessage`` = goal_id +
the feedback section of the ``.action``, ...), so a reader without ROS can decode them.
The type hash (RIHS01) comes from the ``share/<pkg>/<msg|srv|action>/<Name>.json`` rosidl writes.
Pure: no rclpy; needs AMENT_PREFIX_PATH to contain the prefix that holds ``share/<pkg>``.
"""
import functools
import json
import os
import re

SCHEMA_ENCODING = "ros2msg"
IDL_ENCODING = "ros2idl"
DELIMITER = "=" * 80 + "\n"
# The regular expressions of local_message_definition_source.cpp, unchanged.
PACKAGE_TYPENAME = re.compile(r"^([a-zA-Z0-9_]+)/(?:msg/|srv/)?([a-zA-Z0-9_]+)$")
MSG_FIELD_TYPE = re.compile(r"(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+")
IDL_FIELD_TYPE = re.compile(r"(?:^|\n)#include\s+(?:\"|<)([a-zA-Z0-9_/]+)\.idl(?:\"|>)")
PRIMITIVE_TYPES = frozenset(("bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16",
                             "uint16", "int32", "uint32", "int64", "uint64", "string"))
# Any interface type a topic can carry: pkg/Type, pkg/msg/Type, pkg/srv/Type_Event,
# pkg/action/Type_FeedbackMessage (the middle part says where its definition lives).
INTERFACE_TYPENAME = re.compile(r"^([a-zA-Z0-9_]+)/(?:(msg|srv|action)/)?([a-zA-Z0-9_]+)$")
SERVICE_PARTS = ("_Request", "_Response", "_Event")
# The types rosidl generates for an action `Name`, as .msg text ({a}: 'pkg/action/Name'). The
# generated types keep their full names (pkg/action/Name_Feedback, pkg/srv/Name_Request) in
# field types and MSG lines: a reader that hashes the schema (rosbags) then gets rosidl's RIHS01.
ACTION_PARTS = {
    "_FeedbackMessage": "unique_identifier_msgs/UUID goal_id\n{a}_Feedback feedback\n",
    "_SendGoal_Request": "unique_identifier_msgs/UUID goal_id\n{a}_Goal goal\n",
    "_SendGoal_Response": "bool accepted\nbuiltin_interfaces/Time stamp\n",
    "_GetResult_Request": "unique_identifier_msgs/UUID goal_id\n",
    "_GetResult_Response": "int8 status\n{a}_Result result\n",
}
EVENT_TEXT = ("service_msgs/ServiceEventInfo info\n{s}_Request[<=1] request\n"
              "{s}_Response[<=1] response\n")


class UnknownTypeError(LookupError):
    """A message type whose definition is not installed; the message names the type."""


def split_type_name(type_name):
    """'sensor_msgs/msg/JointState' (or 'sensor_msgs/JointState', 'std_srvs/srv/Trigger_Event',
    'control_msgs/action/FollowJointTrajectory_FeedbackMessage') -> (package, name)."""
    match = INTERFACE_TYPENAME.match(type_name)
    if match is None:
        raise UnknownTypeError(f"message type name {type_name!r} is not of the form pkg/msg/Type "
                               "(or pkg/srv/Type_Event, pkg/action/Type_FeedbackMessage)")
    return match.group(1), match.group(3)


def interface_kind(type_name):
    """'msg', 'srv' or 'action': the folder that holds the type's definition."""
    match = INTERFACE_TYPENAME.match(type_name)
    if match is None:
        split_type_name(type_name)          # raises, naming the type
    return match.group(2) or "msg"


def _share_dirs(package):
    for prefix in filter(None, os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep)):
        marker = os.path.join(prefix, "share", "ament_index", "resource_index", "packages", package)
        if os.path.exists(marker):
            yield os.path.join(prefix, "share", package)


def _find(package, folder, file_name):
    for share in _share_dirs(package):
        path = os.path.join(share, folder, file_name)
        if os.path.isfile(path):
            return path
    return None


def _missing(type_name, relative):
    return UnknownTypeError(
        f"no definition of message type {type_name!r}: {relative} is not in any prefix of "
        f"AMENT_PREFIX_PATH ({os.environ.get('AMENT_PREFIX_PATH', 'unset')})")


def _read(path):
    with open(path, encoding="utf-8") as f:
        return f.read()


def _sections(package, folder, name, extension, count):
    """The `---`-separated sections of a .srv (2) or .action (3) file; None when not installed."""
    path = _find(package, folder, name + extension)
    if path is None:
        return None
    parts = re.split(r"^---[ \t]*\n?", _read(path), flags=re.MULTILINE)
    return parts + [""] * (count - len(parts))


def _split_suffix(name, suffixes):
    for suffix in suffixes:
        if name.endswith(suffix) and len(name) > len(suffix):
            return name[:-len(suffix)], suffix
    return None, None


def _generated_text(package, name):
    """.msg text of a type rosidl generates from a .srv or .action (None if `name` is none)."""
    base, suffix = _split_suffix(name, SERVICE_PARTS)
    if base and suffix != "_Event":
        sections = _sections(package, "srv", base, ".srv", 2)
        if sections is not None:
            return sections[SERVICE_PARTS.index(suffix)]
    if base and suffix == "_Event":
        action, _ = _split_suffix(base, ("_SendGoal", "_GetResult"))
        if _find(package, "srv", base + ".srv"):
            return EVENT_TEXT.format(s=f"{package}/srv/{base}")
        if action and _find(package, "action", action + ".action"):
            return EVENT_TEXT.format(s=f"{package}/action/{base}")
    action, part = _split_suffix(name, tuple(ACTION_PARTS) + ("_Goal", "_Result", "_Feedback"))
    if action:
        sections = _sections(package, "action", action, ".action", 3)
        if sections is not None:
            if part in ACTION_PARTS:
                return ACTION_PARTS[part].format(a=f"{package}/action/{action}")
            return sections[("_Goal", "_Result", "_Feedback").index(part)]
    return None


@functools.lru_cache(maxsize=None)
def msg_text(type_name):
    """The .msg text of a type: the installed .msg file, or the text of a type rosidl generates
    from a .srv / .action (Type_Request, Type_Event, Type_FeedbackMessage, ...)."""
    package, name = split_type_name(type_name)
    path = _find(package, "msg", name + ".msg")
    if path is not None:
        return _read(path)
    text = _generated_text(package, name)
    if text is None:
        raise _missing(type_name, f"{package}/msg/{name}.msg")
    return text


def msg_dependencies(text, package):
    """Non-primitive field types of a .msg text, as rosbag2 spells them (sorted, unique)."""
    found = set()
    for match in MSG_FIELD_TYPE.finditer(text):
        field_type = match.group(1)
        if field_type in PRIMITIVE_TYPES:
            continue
        found.add(field_type if "/" in field_type else f"{package}/{field_type}")
    return sorted(found)


def _append_msg(name, seen):
    text = msg_text(name)
    for dep in msg_dependencies(text, split_type_name(name)[0]):
        if dep not in seen:
            seen.add(dep)
            text += "\n" + DELIMITER + f"MSG: {dep}\n" + _append_msg(dep, seen)
    return text


def _idl_text(type_name):
    package, name = split_type_name(type_name)
    path = _find(package, "msg", name + ".idl")
    if path is None:
        raise _missing(type_name, f"{package}/msg/{name}.msg (nor .idl)")
    return _read(path)


def _append_idl(name, seen):
    text = _idl_text(name)
    for dep in sorted(set(IDL_FIELD_TYPE.findall(text))):
        if dep not in seen:
            seen.add(dep)
            text += "\n" + DELIMITER + f"IDL: {dep}\n" + _append_idl(dep, seen)
    return text


@functools.lru_cache(maxsize=None)
def schema(type_name):
    """(encoding, text) of the schema rosbag2 Jazzy writes for a type (actions: a full one)."""
    package, name = split_type_name(type_name)
    kind = interface_kind(type_name)
    base, suffix = _split_suffix(name, ("_Event",))
    if kind == "srv" and base and _find(package, "srv", base + ".srv"):
        srv = f"{package}/srv/{base}"
        text = DELIMITER + f"SRV: {srv}\n" + _read(_find(package, "srv", base + ".srv"))
        seen = {srv}
        for dep in msg_dependencies(text.split("\n", 2)[2], package):
            if dep not in seen:
                seen.add(dep)
                text += "\n" + DELIMITER + f"MSG: {dep}\n" + _append_msg(dep, seen)
        return SCHEMA_ENCODING, text
    if kind == "msg" and not _find(package, "msg", name + ".msg") and _find(package, "msg", name + ".idl"):
        root = f"{package}/msg/{name}"
        return IDL_ENCODING, DELIMITER + f"IDL: {root}\n" + _append_idl(root, {root})
    return SCHEMA_ENCODING, _append_msg(type_name, set())


def full_definition(type_name):
    """The schema text of a type (see `schema`); UnknownTypeError when it is not installed."""
    return schema(type_name)[1]


@functools.lru_cache(maxsize=None)
def type_hash(type_name):
    """The RIHS01 type description hash of a type ('' when rosidl wrote no .json for it)."""
    package, name = split_type_name(type_name)
    kind = interface_kind(type_name)
    # the .json of the .srv / .action a generated type belongs to: the longest prefix of its
    # name before an underscore that has one (FollowJointTrajectory_SendGoal_Event -> ...)
    prefixes = [name] + [name[:i] for i in range(len(name) - 1, 0, -1) if name[i] == "_"]
    base = next((b for b in prefixes if _find(package, kind, b + ".json")), name)
    path = _find(package, kind, base + ".json")
    if path is None:
        return ""
    with open(path, encoding="utf-8") as f:
        hashes = json.load(f).get("type_hashes", [])
    wanted = f"{package}/{kind}/{name}"
    return next((h["hash_string"] for h in hashes if h.get("type_name") == wanted), "")
