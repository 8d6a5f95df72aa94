"""House rules that keep the project what docs/design.md says it is."""
import ast
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
PURE_PACKAGES = ("arm_kinematics", "arm_dynamics", "arm_control")
# Folders of the pure packages where ROS code may live: node executables and their parameter
# tables (nodes/), what a package's nodes share (ros/), and the two ROS clients, the main job
# (demo/) and the command-line client (cli/). arm_ros is the ROS layer itself.
ROS_SUBPACKAGES = ("nodes", "ros", "demo", "cli")
ROS_MODULES = ("rclpy", "rosidl_runtime_py", "arm_interfaces")
# One sitting: the largest module today is 426 lines; a file past this is split by meaning.
MAX_LINES = 450


def imported_modules(path):
    tree = ast.parse(path.read_text(), filename=str(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            yield node.module


def test_pure_modules_never_import_rclpy():
    offenders = []
    for package in PURE_PACKAGES:
        for path in (ROOT / package).rglob("*.py"):
            if set(path.relative_to(ROOT / package).parts[:-1]) & set(ROS_SUBPACKAGES):
                continue
            ros_imports = [m for m in imported_modules(path) if m.split(".")[0] in ROS_MODULES]
            if ros_imports:
                offenders.append(f"{path.relative_to(ROOT)} imports {', '.join(ros_imports)}")
    assert not offenders, "pure modules importing ROS:\n" + "\n".join(offenders)


def test_nodes_folders_hold_only_executables_and_their_parameter_tables():
    # A node module has a main(); its parameter table is <node>_parameters.py or *_parameters.py.
    strays = []
    for folder in ROOT.glob("arm_*/**/nodes"):
        for path in folder.glob("*.py"):
            if path.name == "__init__.py" or path.stem.endswith("_parameters"):
                continue
            if "main" not in {n.name for n in ast.parse(path.read_text()).body
                              if isinstance(n, ast.FunctionDef)}:
                strays.append(str(path.relative_to(ROOT)))
    assert not strays, "not a node executable nor a parameter table:\n" + "\n".join(strays)


def test_the_ros_layer_stands_on_the_kinematics_floor_only():
    # arm_ros is under every package's nodes: it may use arm_kinematics' pure modules, never a
    # package above it, nor any node.
    upward = [f"{path.relative_to(ROOT)} imports {m}"
              for path in (ROOT / "arm_ros").rglob("*.py") for m in imported_modules(path)
              if m.split(".")[0] in ("arm_dynamics", "arm_control") or ".nodes" in m]
    assert not upward, "\n".join(upward)


def test_every_file_can_be_read_in_one_sitting():
    long = [f"{path.relative_to(ROOT)}: {n} lines"
            for folder in ("arm_ros", *PURE_PACKAGES, "test", "bench", "tools", "launch")
            for path in (ROOT / folder).rglob("*.py")
            if "data" not in path.relative_to(ROOT).parts
            and (n := len(path.read_text().splitlines())) > MAX_LINES]
    assert not long, f"over {MAX_LINES} lines:\n" + "\n".join(long)


def test_the_boundary_check_sees_a_violation(tmp_path):
    # The rule above must be able to fail: feed it a file that breaks it.
    bad = tmp_path / "bad.py"
    bad.write_text("import numpy\nfrom rclpy.node import Node\n")
    assert "rclpy.node" in list(imported_modules(bad))


def test_ruff_finds_no_problems():
    result = subprocess.run([sys.executable, "-m", "ruff", "check", "--no-cache", str(ROOT)],
                            capture_output=True, text=True, cwd=ROOT)
    assert result.returncode == 0, result.stdout + result.stderr


def test_every_formula_id_is_mapped_in_docs():
    spec = (ROOT.parent / "shared" / "spec" / "FORMULAS.md")
    doc = (ROOT / "docs" / "formulas.md").read_text()
    ids = [f"F{i}" for i in range(1, 60)]
    if spec.exists():
        text = spec.read_text()
        ids = [i for i in ids if f"| {i} |" in text]
    missing = [i for i in ids if f"| {i} |" not in doc]
    assert not missing, f"docs/formulas.md has no row for {', '.join(missing)}"


def test_launch_files_compile():
    # launch_ros is not on PyPI, so the launch files cannot run here; they must at least parse.
    for path in (ROOT / "launch").glob("*.launch.py"):
        compile(path.read_text(), str(path), "exec")
