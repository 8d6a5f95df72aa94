"""Every executable of setup.py answers --help with its usage and parameters, and starts nothing."""
import ast
import importlib
import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
VENV_BIN = os.path.dirname(sys.executable)


def console_scripts():
    """{executable: "module:function"} of setup.py's NODES table (what setup installs)."""
    tree = ast.parse((ROOT / "setup.py").read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Assign) and any(getattr(t, "id", "") == "NODES" for t in node.targets):
            return ast.literal_eval(node.value)
    raise AssertionError("setup.py has no NODES table")


@pytest.mark.parametrize("executable, target", sorted(console_scripts().items()))
def test_help_lists_usage_and_every_parameter_without_starting(executable, target):
    # A domain id DDS cannot open (> 232): had --help reached rclpy.init and created a node, the
    # process would fail ("port number is too high") instead of exiting 0.
    env = dict(os.environ, ROS_DOMAIN_ID="999")
    result = subprocess.run([os.path.join(VENV_BIN, executable), "--help"], env=env,
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stdout + result.stderr
    out = result.stdout
    assert out.startswith("usage:") and executable in out.splitlines()[0]
    assert "[INFO]" not in out + result.stderr, "a node started"
    assert "no parameter table" not in out, f"{executable} does not list its parameters"
    module = importlib.import_module(target.split(":")[0])
    for p in getattr(module, "PARAMETERS", ()):
        assert f"  {p.name} (default {p.default!r}" in out, f"{p.name} missing from --help"
        assert " ".join(p.description.split()) in " ".join(out.split())   # wrapped to 96 columns
        if p.unit:
            assert f"unit {p.unit}" in out
        if p.minimum is not None:
            assert f"range [{p.minimum:g}," in out


def test_a_declaration_outside_the_table_stops_the_node():
    import rclpy

    from arm_ros.common import Parameter, check_declared, declare, declare_parameters
    table = (Parameter("rate", 10.0, "A rate", "Hz", 0.0, 100.0),)
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=int(os.environ.get("ARM_TEST_DOMAIN_ID", "0")))
    try:
        node = rclpy.create_node("table_check", context=context, start_parameter_services=False)
        assert declare_parameters(node, table).rate == 10.0
        check_declared(node, table)
        declare(node, "hidden", 1.0, "Not in the table")
        with pytest.raises(ValueError, match="hidden"):
            check_declared(node, table)
        node.destroy_node()
    finally:
        rclpy.try_shutdown(context=context)
