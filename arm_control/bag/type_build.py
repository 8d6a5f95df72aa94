"""`arm-bag types BAG`: build the message types a bag uses but the install lacks, from the
definitions the bag carries, into a prefix of their own (never into the venv itself).

The packages (arm_control.bag.interface_packages) are generated with the rosidl pipeline
`./arm setup` uses for arm_interfaces (cmake, rosidl_default_generators, the Python-only
generators of tools/rosidl_python_only.cmake), installed into PREFIX (default
$ARM_BAG_TYPES, else ~/.cache/arm_suite/bag_types) with its libraries found through the
RUNPATH; bag_player (parameter `type_prefix`, the same default) and bag_recorder add that
prefix to the process, after the installed packages, so an installed type always wins.
No rclpy here: the build needs only cmake and the ROS wheels' CMake files.
"""
import ctypes
import importlib
import importlib.util
import os
import pathlib
import re
import subprocess
import sys

from arm_control.bag.interface_packages import build_order, cmake_lists, package_xml, packages_for

ROOT = pathlib.Path(__file__).resolve().parents[2]
PYTHON_ONLY = ROOT / "tools" / "rosidl_python_only.cmake"
SITE = f"lib/python{sys.version_info.major}.{sys.version_info.minor}/site-packages"


class TypeBuildError(RuntimeError):
    """A package could not be generated or built; the message names it and its log."""


def default_prefix():
    return os.environ.get("ARM_BAG_TYPES") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "arm_suite", "bag_types")


def use_prefix(prefix):
    """Make the types built into `prefix` importable in this process, after everything already
    on the paths (an installed package is never shadowed). False if the prefix holds none."""
    prefix = os.path.abspath(prefix or default_prefix())
    site = os.path.join(prefix, SITE)
    if not os.path.isdir(site):
        return False
    if site not in sys.path:
        sys.path.append(site)
    # The C type support dispatch dlopen()s its libraries by bare name when a publisher is
    # created; the dynamic linker's search path was fixed at process start, but a library
    # already loaded answers to its name: load them now, by path (their RUNPATH finds the rest).
    lib = os.path.join(prefix, "lib")
    for name in sorted(os.listdir(lib)) if os.path.isdir(lib) else ():
        if name.endswith(".so"):
            ctypes.CDLL(os.path.join(lib, name))
    for var, path in (("LD_LIBRARY_PATH", lib), ("AMENT_PREFIX_PATH", prefix)):
        parts = [p for p in os.environ.get(var, "").split(os.pathsep) if p]
        if path not in parts:
            os.environ[var] = os.pathsep.join(parts + [path])
    importlib.invalidate_caches()
    return True


def package_installed(package, prefix):
    """Whether the install (AMENT_PREFIX_PATH, PREFIX excluded) has the package."""
    prefix = os.path.abspath(prefix)
    for base in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep):
        if base and os.path.abspath(base) != prefix and os.path.exists(
                os.path.join(base, "share", "ament_index", "resource_index", "packages", package)):
            return True
    return False


def generated_module(name):
    """rosidl's module of a type: BasicTypes -> _basic_types (its camel-case rule)."""
    name = re.sub(r"(.)([A-Z][a-z]+)", r"\1_\2", name)
    return "_" + re.sub(r"([a-z0-9])([A-Z])", r"\1_\2", name).lower()


def type_installed(type_name):
    """Whether the type's generated Python module is on the path (found, not imported: no rclpy).
    A service event lives in its service's module."""
    from arm_control.bag.definitions import UnknownTypeError, interface_kind, split_type_name
    try:
        package, name = split_type_name(type_name)
        kind = interface_kind(type_name)
        if kind == "srv":
            name = name.rsplit("_", 1)[0]
        elif kind == "action":
            name = name.split("_", 1)[0]
        return importlib.util.find_spec(f"{package}.{kind}.{generated_module(name)}") is not None
    except (UnknownTypeError, ImportError, ValueError):
        return False


def _merge_existing(package, src):
    """Sources built into the prefix before (from another bag) are kept beside the new ones."""
    for kind in ("msg", "srv"):
        folder = src / kind
        for path in sorted(folder.glob(f"*.{kind}")) if folder.is_dir() else ():
            package.add(f"{kind}/{path.name}", path.read_text(), f"an earlier build in {src}")


def _run(cmd, log, what):
    with open(log, "a") as f:
        f.write("$ " + " ".join(cmd) + "\n")
        f.flush()
        if subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT).returncode != 0:
            raise TypeBuildError(f"{what} failed (log: {log})")


def build_package(package, prefix):
    src, build = pathlib.Path(prefix, "src", package.name), pathlib.Path(prefix, "build", package.name)
    _merge_existing(package, src)
    for relpath, text in package.files.items():
        (src / relpath).parent.mkdir(parents=True, exist_ok=True)
        (src / relpath).write_text(text)
    (src / "CMakeLists.txt").write_text(cmake_lists(package))
    (src / "package.xml").write_text(package_xml(package))
    log = pathlib.Path(prefix, "build", f"{package.name}.log")
    build.mkdir(parents=True, exist_ok=True)
    log.write_text("")
    venv = sys.prefix
    configure = ["cmake", "-S", str(src), "-B", str(build), f"-DCMAKE_INSTALL_PREFIX={prefix}",
                 f"-DPython3_EXECUTABLE={sys.executable}", "-DBUILD_TESTING=OFF",
                 "-DCMAKE_BUILD_TYPE=Release", f"-DCMAKE_PREFIX_PATH={prefix};{venv}",
                 f"-DCMAKE_INSTALL_RPATH={prefix}/lib;{venv}/lib"]
    if PYTHON_ONLY.exists():
        configure.append(f"-DCMAKE_PROJECT_INCLUDE={PYTHON_ONLY}")
    _run(configure, log, f"configuring {package.name}")
    _run(["cmake", "--build", str(build), "-j", str(os.cpu_count() or 2)], log, f"building {package.name}")
    _run(["cmake", "--install", str(build)], log, f"installing {package.name}")


def build_types(channels, prefix=None, report=print):
    """Build the packages of the channels' missing types into prefix; returns
    ({package: sorted types}, {type: reason it cannot be built})."""
    prefix = os.path.abspath(prefix or default_prefix())
    missing = [c for c in channels if not type_installed(c.type)]
    packages, refused = packages_for(missing, lambda p: package_installed(p, prefix))
    os.makedirs(prefix, exist_ok=True)
    for name in build_order(packages):
        report(f"building {name} ({len(packages[name].files)} definitions) into {prefix}")
        build_package(packages[name], prefix)
    return {n: sorted(p.types) for n, p in packages.items()}, refused
