"""House rules that keep the project what docs/design.md says it is."""
import ast
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
PURE_PACKAGES = ("arm_kinematics", "arm_dynamics", "arm_control")
ROS_SUBPACKAGES = ("nodes", "ros")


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
            ros_imports = [m for m in imported_modules(path)
                           if m.split(".")[0] in ("rclpy", "rosidl_runtime_py", "arm_interfaces")]
            if ros_imports:
                offenders.append(f"{path.relative_to(ROOT)} imports {', '.join(ros_imports)}")
    assert not offenders, "pure modules importing ROS:\n" + "\n".join(offenders)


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
