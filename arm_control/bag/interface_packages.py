"""Interface packages rebuilt from the definitions a bag carries (what `arm-bag types` builds).

A ros2msg schema is the type's own ``.msg`` text followed by one block per dependency
(a line of 80 ``=``, ``MSG: pkg/Type``, that type's ``.msg`` text); a service event's schema is
its ``.srv`` text (rosbag2 writes it as the top block, this suite as an ``SRV: pkg/srv/Type``
block). Those texts are the sources rosidl generated the type from, so a package of them,
generated again, gives the same type (the same RIHS01 hash, which `arm-bag types` checks).
Not rebuildable, and said so: action types (the schema holds the generated messages, not the
``.action``), ros2idl schemas, empty schemas of a non-empty type. Pure: no ROS.
"""
import dataclasses
import re

from arm_control.bag.definitions import (
    INTERFACE_TYPENAME,
    MSG_FIELD_TYPE,
    PRIMITIVE_TYPES,
    SCHEMA_ENCODING,
)

BLOCK_SPLIT = re.compile(r"(?:^|\n)={80}\n")
BLOCK_HEADER = re.compile(r"^(MSG|SRV|IDL): ([a-zA-Z0-9_]+)/(?:(msg|srv)/)?([a-zA-Z0-9_]+)\n")
# rosidl adds these to any package with a service (its _Event type uses them)
SERVICE_DEPENDENCIES = ("builtin_interfaces", "service_msgs")


@dataclasses.dataclass
class Package:
    name: str
    files: dict = dataclasses.field(default_factory=dict)      # 'msg/Name.msg' -> text
    dependencies: set = dataclasses.field(default_factory=set)
    types: set = dataclasses.field(default_factory=set)        # the bag's types it provides

    def add(self, relpath, text, owner):
        known = self.files.get(relpath)
        if known is not None and known != text:
            raise ValueError(f"{self.name}/{relpath}: two different definitions in the bag "
                             f"(the second one from {owner}); not rebuilt")
        self.files[relpath] = text
        kind = relpath.split("/")[0]
        for field_type in MSG_FIELD_TYPE.findall(text.replace("---", "")):
            base = field_type.split("[")[0].split("<")[0]
            if base in PRIMITIVE_TYPES or base in ("wstring", "duration", "time"):
                continue
            package = base.split("/")[0] if "/" in base else self.name
            if package != self.name:
                self.dependencies.add(package)
        if kind == "srv":
            self.dependencies.update(SERVICE_DEPENDENCIES)


def _blocks(schema_text):
    """[(kind 'MSG'|'SRV', package, name, text)] of a ros2msg schema; the top block's
    header is None (it is the channel's own type)."""
    parts = BLOCK_SPLIT.split(schema_text)
    blocks = [(None, None, None, parts[0])] if parts[0].strip() or len(parts) == 1 else []
    for part in parts[1:]:
        match = BLOCK_HEADER.match(part)
        if match is None:
            raise ValueError(f"schema block without a MSG:/SRV: header: {part[:40]!r}")
        kind, package, _, name = match.groups()
        blocks.append((kind, package, name, part[match.end():].rstrip("\n") + "\n"))
    return blocks


def packages_for(channels, is_installed):
    """The packages to build for the channels whose type is not installed.

    channels: objects with .type, .schema_encoding, .schema_text (bytes or str), .topic;
    is_installed(package): whether a package is already in the ROS install (its definitions
    are then used, not rebuilt). Returns ({package name: Package}, {type: reason} of the types
    that cannot be rebuilt from the bag)."""
    packages, refused = {}, {}
    for channel in sorted(channels, key=lambda c: c.topic):
        match = INTERFACE_TYPENAME.match(channel.type)
        if match is None:
            refused[channel.type] = "not a ROS interface type name"
            continue
        package, kind, name = match.group(1), match.group(2) or "msg", match.group(3)
        text = channel.schema_text.decode() if isinstance(channel.schema_text, bytes) else channel.schema_text
        if kind == "action":
            refused[channel.type] = "an action type: the bag holds its messages, not the .action"
            continue
        if channel.schema_encoding != SCHEMA_ENCODING:
            refused[channel.type] = f"its schema is {channel.schema_encoding or 'missing'}, not ros2msg"
            continue
        if kind == "srv" and not name.endswith("_Event"):
            refused[channel.type] = "a service part other than _Event"
            continue
        try:
            blocks = _blocks(text)
        except ValueError as e:
            refused[channel.type] = str(e)
            continue
        top = f"srv/{name[:-len('_Event')]}.srv" if kind == "srv" else f"msg/{name}.msg"
        if kind == "srv" and blocks and blocks[0][0] is None and "---" not in blocks[0][3]:
            refused[channel.type] = "its schema is not the .srv text (no '---')"
            continue
        for block_kind, block_package, block_name, block_text in blocks:
            if block_kind is None:
                target, relpath = package, top
            elif block_kind == "SRV":
                target, relpath = block_package, f"srv/{block_name}.srv"
            elif block_kind == "MSG":
                target, relpath = block_package, f"msg/{block_name}.msg"
            else:
                refused[channel.type] = "its schema has IDL blocks"
                break
            if target != package and is_installed(target):
                continue                  # a dependency the install has: used as it is
            pkg = packages.setdefault(target, Package(target))
            pkg.add(relpath, block_text, channel.type)
        else:
            packages.setdefault(package, Package(package)).types.add(channel.type)
    return packages, refused


def build_order(packages):
    """Package names so that each comes after the generated packages it depends on."""
    order, visiting = [], set()

    def visit(name):
        if name in order or name not in packages:
            return
        if name in visiting:
            raise ValueError(f"interface packages depend on each other in a cycle through {name}")
        visiting.add(name)
        for dep in sorted(packages[name].dependencies):
            visit(dep)
        order.append(name)
    for name in sorted(packages):
        visit(name)
    return order


def cmake_lists(package):
    files = "\n".join(f'  "{f}"' for f in sorted(package.files))
    deps = sorted(package.dependencies)
    finds = "".join(f"find_package({d} REQUIRED)\n" for d in deps)
    return (f"cmake_minimum_required(VERSION 3.16)\nproject({package.name})\n\n"
            "find_package(ament_cmake REQUIRED)\nfind_package(rosidl_default_generators REQUIRED)\n"
            f"{finds}\nrosidl_generate_interfaces(${{PROJECT_NAME}}\n{files}\n"
            + (f"  DEPENDENCIES {' '.join(deps)}\n" if deps else "")
            + ")\n\nament_export_dependencies(rosidl_default_runtime)\nament_package()\n")


def package_xml(package):
    deps = "".join(f"  <depend>{d}</depend>\n" for d in sorted(package.dependencies))
    return ('<?xml version="1.0"?>\n<package format="3">\n'
            f"  <name>{package.name}</name>\n  <version>0.0.0</version>\n"
            f"  <description>{package.name}, generated again by arm-bag types from the "
            "definitions recorded in a bag</description>\n"
            '  <maintainer email="arm-suite@example.org">arm-bag types</maintainer>\n'
            "  <license>unknown (the original package's)</license>\n"
            "  <buildtool_depend>ament_cmake</buildtool_depend>\n"
            "  <buildtool_depend>rosidl_default_generators</buildtool_depend>\n"
            f"{deps}  <exec_depend>rosidl_default_runtime</exec_depend>\n"
            "  <member_of_group>rosidl_interface_packages</member_of_group>\n"
            "  <export>\n    <build_type>ament_cmake</build_type>\n  </export>\n</package>\n")
