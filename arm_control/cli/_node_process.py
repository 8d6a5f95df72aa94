"""Run one of the suite's executables (bag_recorder, bag_player) in the foreground for record/play.

SIGINT and SIGTERM are forwarded to the node (which then closes its bag cleanly) and its exit code
becomes arm-suite's; Ctrl-C in a terminal reaches both anyway, so the node sees it once either way.
"""
import os
import signal
import subprocess
import sys

from arm_control.cli.common import UNAVAILABLE, CliError, Result


def parameter_text(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple)):
        return "[" + ",".join(parameter_text(v) for v in value) + "]"
    if isinstance(value, str):
        # YAML-quoted: a name such as "2026" or "true" stays a string
        return "'" + value.replace("'", "''") + "'"
    return repr(value)


def run_node(executable, parameters):
    """Run `executable` -p name:=value... until it exits; Result, or CliError with its exit code."""
    path = os.path.join(os.path.dirname(sys.executable), executable)
    if not os.access(path, os.X_OK):
        raise CliError(f"{path} not found: install the suite (./arm setup) in this Python environment",
                       UNAVAILABLE)
    cmd = [path, "--ros-args"]
    for name, value in parameters.items():
        cmd += ["-p", f"{name}:={parameter_text(value)}"]
    child = subprocess.Popen(cmd)
    forward = lambda signum, _frame: child.send_signal(signum)   # noqa: E731
    previous = {s: signal.signal(s, forward) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        code = child.wait()
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
    if code != 0:
        raise CliError(f"{executable} exited with code {code} (its log above says why)",
                       code if code > 0 else 1)
    return Result({"executable": executable, "exit_code": code}, f"{executable} finished (exit 0)")
