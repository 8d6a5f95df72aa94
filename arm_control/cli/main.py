"""arm-suite's entry point: the subcommand registry, --json output, and the exit codes."""
import argparse
import importlib
import json
import math
import os
import pkgutil
import re
import sys

from arm_control import cli
from arm_control.cli._suite import normalize_namespace
from arm_control.cli.common import USAGE, CliError

DESCRIPTION = """\
Command-line client of the arm_suite nodes (no ros2 CLI needed). Each command is a thin client
of the suite's own ROS interfaces, on the DDS domain of ROS_DOMAIN_ID.

  arm-suite fk --q 0 -0.5 0.3 0 0.4 0           # pose of the tool {T} in the base {B}
  arm-suite ik --xyz 0.5 0.15 0.3 --rpy 0 3.1416 0 --all   # every solution within the limits
  arm-suite move --to 0.5 -0.8 0.5 0.3 0.6 0.4 --duration 2   # FollowJointTrajectory, waits
  arm-suite estop                               # emergency stop of sim_driver (--release)
  arm-suite check config/robots/panda.yaml
  arm-suite --namespace left estop              # the suite started in /left (arm_bringup --namespace left)
  arm-suite robot                               # which robot the running suite drives
  arm-suite COMMAND --help                      # options and an example

Joint names come from the running suite's robot_description (or --robot FILE; --tip-link for a
URDF with several leaves). Every name is relative to --namespace: none reaches /compute_ik,
--namespace left reaches /left/compute_ik.

Exit codes: 0 ok, 1 the suite answered with an error, 2 bad arguments, 3 no answer (is the
suite running on this ROS_DOMAIN_ID?), 130 interrupted."""


NAMESPACE_HELP = ("namespace of the suite (arm_bringup --namespace, -r __ns:=): every name is relative to "
                  "it, e.g. left -> /left/compute_ik (default: none, /compute_ik)")


def commands():
    """name -> module of every command module in this package (see the package docstring)."""
    found = {}
    for info in pkgutil.iter_modules(cli.__path__):
        if info.name in ("main", "common") or info.name.startswith("_"):
            continue
        module = importlib.import_module(f"{cli.__name__}.{info.name}")
        if hasattr(module, "add_arguments") and hasattr(module, "run"):
            found[info.name.replace("_", "-")] = module
    return found


# argparse takes "-3.9e-05" for an option (its negative-number pattern has no exponent); joint
# values and torques are often printed that way, so every parser accepts them as numbers.
NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|nan)$")


def build_parser():
    parser = argparse.ArgumentParser(prog="arm-suite", description=DESCRIPTION,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser._negative_number_matcher = NEGATIVE_NUMBER
    parser.add_argument("--namespace", default="/", metavar="NS", help=NAMESPACE_HELP)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name, module in sorted(commands().items()):
        summary, _, details = (module.__doc__ or name).strip().partition("\n")
        epilog = details.strip()
        if getattr(module, "EXAMPLES", ""):
            epilog += "\n\nexamples:\n" + module.EXAMPLES.rstrip()
        p = sub.add_parser(name, help=summary, description=summary, epilog=epilog,
                           formatter_class=argparse.RawDescriptionHelpFormatter)
        p._negative_number_matcher = NEGATIVE_NUMBER
        p.add_argument("--json", action="store_true", help="print the result as one JSON object")
        # SUPPRESS: `arm-suite --namespace left mode hold` keeps the namespace given before the command.
        p.add_argument("--namespace", default=argparse.SUPPRESS, metavar="NS", help=NAMESPACE_HELP)
        module.add_arguments(p)
        p.set_defaults(module=module)
    return parser


def main(argv=None):
    try:
        args = build_parser().parse_args(sys.argv[1:] if argv is None else argv)
    except SystemExit as e:   # --help, or argparse's usage error: its text is out, flush it here
        return quiet_flush() or (e.code if isinstance(e.code, int) else USAGE)
    try:
        args.namespace = normalize_namespace(args.namespace)
        result = args.module.run(args)
    except CliError as e:
        return fail(args, str(e), e.exit_code)
    except KeyboardInterrupt:
        return fail(args, "interrupted", 130)
    except Exception as e:   # never a traceback for a user; ARM_SUITE_DEBUG=1 shows it
        if os.environ.get("ARM_SUITE_DEBUG"):
            raise
        return fail(args, f"unexpected {type(e).__name__}: {e} (ARM_SUITE_DEBUG=1 shows where)", 1)
    try:
        print(json.dumps(json_safe({"ok": True, **result.data})) if args.json else result.text)
    except BrokenPipeError:
        pass
    quiet_flush()
    return 0


def quiet_flush():
    """Flush stdout now; `arm-suite ... | head`: the reader left, which is not an error of ours.

    Without this the flush at interpreter exit raises BrokenPipeError with a traceback. stdout is
    pointed at /dev/null so that last flush has nowhere to fail.
    """
    try:
        sys.stdout.flush()
    except BrokenPipeError:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())


def json_safe(value):
    """JSON has no infinity or NaN (an unlimited joint, say): they become null."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    return value


def fail(args, message, code):
    print(f"arm-suite {args.command}: error: {message}", file=sys.stderr)
    if args.json:
        try:
            print(json.dumps({"ok": False, "error": message, "exit_code": code}))
        except BrokenPipeError:
            pass
        quiet_flush()
    return code if code else USAGE


if __name__ == "__main__":
    sys.exit(main())
