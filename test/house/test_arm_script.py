"""The ./arm entry point: idempotent set-up, and clear messages for missing prerequisites."""
import os
import pathlib
import re
import shutil
import subprocess
import time

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
ARM = str(ROOT / "arm")


def path_without(tmp_path, *missing):
    """A PATH holding every tool of the real PATH except `missing` (symlinks in tmp_path)."""
    shadow = tmp_path / "bin"
    shadow.mkdir()
    for directory in os.environ["PATH"].split(os.pathsep):
        if not os.path.isdir(directory):
            continue
        for name in os.listdir(directory):
            if name in missing or (shadow / name).exists():
                continue
            (shadow / name).symlink_to(os.path.join(directory, name))
    return str(shadow)


def run_arm(*args, path=None):
    env = dict(os.environ)
    if path is not None:
        env["PATH"] = path
    return subprocess.run([ARM, *args], capture_output=True, text=True, env=env, timeout=600)


def test_second_setup_with_nothing_changed_is_quick():
    run_arm("setup")
    start = time.monotonic()
    result = run_arm("setup")
    assert result.returncode == 0, result.stderr
    assert time.monotonic() - start < 10.0
    assert "installing" not in result.stderr, "nothing changed, so nothing is reinstalled"


def test_missing_cmake_is_named_with_what_to_install(tmp_path):
    result = run_arm("setup", path=path_without(tmp_path, "cmake"))
    assert result.returncode == 1
    assert "cmake (apt-get install cmake)" in result.stderr


def test_missing_compilers_are_named(tmp_path):
    result = run_arm("setup", path=path_without(tmp_path, "c++", "g++", "cc", "gcc"))
    assert result.returncode == 1
    assert "C++ compiler" in result.stderr and "C compiler" in result.stderr


def test_unknown_command_fails_with_the_list_of_commands():
    result = run_arm("fly")
    assert result.returncode != 0
    assert "setup, demo, test, bench" in result.stderr


def test_env_twice_adds_each_path_entry_once():
    script = f'eval "$({ARM} env)"; eval "$({ARM} env)"; printf "%s\\n%s\\n" "$PATH" "$AMENT_PREFIX_PATH"'
    env = dict(os.environ, PATH="/usr/bin:/bin", AMENT_PREFIX_PATH="/opt/other")
    result = subprocess.run(["bash", "-c", script], capture_output=True, text=True, env=env, timeout=60)
    assert result.returncode == 0, result.stderr
    path, ament = result.stdout.splitlines()
    venv = str(ROOT / ".venv")
    assert path.split(":") == [venv + "/bin", "/usr/bin", "/bin"]
    assert ament.split(":") == [venv, "/opt/other"]


# ---- the set-up's per-step stamps (tools/arm_setup.sh), on a copy of the checkout's inputs ----
def step_keys(root):
    """Each set-up step's input key for the checkout copy `root` (no ROS install on the path)."""
    script = f"""
        ROOT={root}; VENV={root}/.venv; UPSTREAM_INTERFACES=(tf2_msgs control_msgs)
        say() {{ :; }}; die() {{ echo "$*" >&2; exit 1; }}; system_has_package() {{ return 1; }}
        PYTHON_VERSION="Python 3.11.7"
        source {ROOT}/tools/arm_setup.sh
        for name in tf2_msgs control_msgs; do
            echo "$name $(interface_inputs $name $ROOT/interfaces/upstream/$name)"; done
        echo "arm_interfaces $(interface_inputs arm_interfaces $ROOT/interfaces)"
        echo "wheels $(wheels_inputs)"; echo "patch $(patch_inputs)"; echo "arm_suite $(suite_inputs)"
    """
    result = subprocess.run(["bash", "-c", script], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    return dict(line.split() for line in result.stdout.splitlines())


@pytest.fixture
def inputs_copy(tmp_path):
    root = tmp_path / "checkout"
    for name in ("interfaces", "tools", "resource"):
        shutil.copytree(ROOT / name, root / name)
    shutil.copytree(ROOT / "arm_kinematics" / "_native", root / "arm_kinematics" / "_native",
                    ignore=shutil.ignore_patterns("*.so", "__pycache__"))
    for name in ("requirements.txt", "setup.py", "setup.cfg", "package.xml"):
        shutil.copy(ROOT / name, root / name)
    return root


def append(path, text):
    with open(path, "a") as f:
        f.write(text)


@pytest.mark.parametrize("edit, redone", [
    (lambda r: append(r / "requirements.txt", "\nmore-itertools==10.8.0\n"), {"wheels", "patch"}),
    (lambda r: (r / "requirements.txt").write_text(
        (r / "requirements.txt").read_text().replace("ros-jazzy-rclpy==7.1.6", "ros-jazzy-rclpy==7.1.7")),
     {"wheels", "patch", "tf2_msgs", "control_msgs", "arm_interfaces"}),
    (lambda r: append(r / "interfaces/msg/ErrorCode.msg", "\n# a comment\n"), {"arm_interfaces"}),
    (lambda r: append(r / "interfaces/upstream/control_msgs/msg/JointTolerance.msg", "\n# a comment\n"),
     {"control_msgs"}),
    (lambda r: append(r / "tools/rosidl_python_only.cmake", "\n# a comment\n"),
     {"tf2_msgs", "control_msgs", "arm_interfaces"}),
    (lambda r: append(r / "arm_kinematics/_native/chain.cpp", "\n// a comment\n"), {"arm_suite"}),
], ids=["other pin", "ROS pin", "arm_interfaces msg", "control_msgs msg", "build recipe", "kernel"])
def test_an_edit_redoes_only_the_steps_built_from_it(inputs_copy, edit, redone):
    before = step_keys(inputs_copy)
    edit(inputs_copy)
    after = step_keys(inputs_copy)
    assert {step for step in before if before[step] != after[step]} == redone


def test_the_step_times_are_printed_one_per_step_in_order():
    script = f"""
        say() {{ printf '[arm] %s\\n' "$*"; }}; ROOT={ROOT}; VENV=/nonexistent
        source {ROOT}/tools/arm_setup.sh
        SETUP_TIMES="$(mktemp -d)"; SETUP_START="$(now)"
        timed arm_suite true; timed wheels sleep 0.2; print_step_times; rm -rf "$SETUP_TIMES"
    """
    result = subprocess.run(["bash", "-c", script], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    steps, total = result.stdout.splitlines()
    step = r"(\d+\.\d) s \(CPU \d+\.\d s\)"
    match = re.fullmatch(rf"\[arm\] set-up: wheels {step}, arm_suite {step}", steps)
    assert match and float(match.group(1)) >= 0.2, steps
    assert re.fullmatch(r"\[arm\] set-up: \d+\.\d s wall, CPU \(user\+sys\) \d+\.\d s", total), total
