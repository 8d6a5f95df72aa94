"""Message definitions and type hashes of ROS 2 interface types, read from the ament index.

What rosbag2's LocalMessageDefinitionSource does (rosbag2_cpp, Jazzy), so a schema this suite
writes is byte-for-byte the one `ros2 bag record` writes: the top-level ``.msg`` text, then for
each dependency, depth first in sorted order and each type once, a newline, a line of 80 ``=``,
``MSG: pkg/Type`` and that type's ``.msg`` text. The type hash (RIHS01) comes from the
``share/<pkg>/msg/<Type>.json`` file rosidl generates next to the ``.msg``.
Pure: no rclpy; needs AMENT_PREFIX_PATH to contain the prefix that holds ``share/<pkg>``.
"""
import functools
import json
import os
import re

SCHEMA_ENCODING = "ros2msg"
DELIMITER = "=" * 80 + "\n"
# The three regular expressions of local_message_definition_source.cpp, unchanged.
PACKAGE_TYPENAME = re.compile(r"^([a-zA-Z0-9_]+)/(?:msg/|srv/)?([a-zA-Z0-9_]+)$")
MSG_FIELD_TYPE = re.compile(r"(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+")
PRIMITIVE_TYPES = frozenset(("bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16",
                             "uint16", "int32", "uint32", "int64", "uint64", "string"))


class UnknownTypeError(LookupError):
    """A message type whose definition is not installed; the message names the type."""


def split_type_name(type_name):
    """'sensor_msgs/msg/JointState' (or 'sensor_msgs/JointState') -> ('sensor_msgs', 'JointState')."""
    match = PACKAGE_TYPENAME.match(type_name)
    if match is None:
        raise UnknownTypeError(f"message type name {type_name!r} is not of the form pkg/msg/Type")
    return match.group(1), match.group(2)


def _share_dirs(package):
    for prefix in filter(None, os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep)):
        marker = os.path.join(prefix, "share", "ament_index", "resource_index", "packages", package)
        if os.path.exists(marker):
            yield os.path.join(prefix, "share", package)


def _interface_file(type_name, extension):
    package, name = split_type_name(type_name)
    for share in _share_dirs(package):
        path = os.path.join(share, "msg", name + extension)
        if os.path.isfile(path):
            return path
    raise UnknownTypeError(
        f"no definition of message type {type_name!r}: {package}/msg/{name}{extension} is not in "
        f"any prefix of AMENT_PREFIX_PATH ({os.environ.get('AMENT_PREFIX_PATH', 'unset')})")


@functools.lru_cache(maxsize=None)
def msg_text(type_name):
    """The .msg file of a type, exactly as installed."""
    with open(_interface_file(type_name, ".msg"), encoding="utf-8") as f:
        return f.read()


def msg_dependencies(text, package):
    """Non-primitive field types of a .msg text, as rosbag2 spells them (sorted, unique)."""
    found = set()
    for match in MSG_FIELD_TYPE.finditer(text):
        field_type = match.group(1)
        if field_type in PRIMITIVE_TYPES:
            continue
        found.add(field_type if "/" in field_type else f"{package}/{field_type}")
    return sorted(found)


@functools.lru_cache(maxsize=None)
def full_definition(type_name):
    """The ros2msg schema text of a type: its definition followed by every dependency."""
    seen = set()

    def append(name):
        text = msg_text(name)
        result = text
        for dep in msg_dependencies(text, split_type_name(name)[0]):
            if dep not in seen:
                seen.add(dep)
                result += "\n" + DELIMITER + f"MSG: {dep}\n" + append(dep)
        return result

    return append(type_name)


@functools.lru_cache(maxsize=None)
def type_hash(type_name):
    """The RIHS01 type description hash of a type ('' when rosidl wrote no .json for it)."""
    package, name = split_type_name(type_name)
    try:
        path = _interface_file(type_name, ".json")
    except UnknownTypeError:
        return ""
    with open(path, encoding="utf-8") as f:
        hashes = json.load(f).get("type_hashes", [])
    wanted = f"{package}/msg/{name}"
    return next((h["hash_string"] for h in hashes if h.get("type_name") == wanted), "")
