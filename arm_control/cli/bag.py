"""Bags without ROS: info, export to CSV, recover a killed recorder's bag (the arm-bag tool).

`arm-suite bag ...` runs `arm-bag ...` (arm_control.bag.cli) in this process: the same output,
the same errors (exit 1 naming the file), no node needed.
ros2 CLI equivalent: ros2 bag info BAG; ros2 bag reindex BAG (recover); export has none.
"""
import argparse
import contextlib
import io
import json

from arm_control.cli.common import CliError, Result

EXAMPLES = """\
  arm-suite bag info run1
  arm-suite bag info run1 --json
  arm-suite bag export run1 --topic /joint_states --fields position,velocity[0] --output q.csv
  arm-suite bag recover run1"""


def add_arguments(parser):
    sub = parser.add_subparsers(dest="bag_command", metavar="{info,export,recover}", required=True)
    for name, summary in (("info", "topics, types, counts, duration, size, compression"),
                          ("export", "fields of one topic to CSV, one row per message"),
                          ("recover", "make a killed recorder's bag readable again")):
        example = "\n".join(line for line in EXAMPLES.splitlines() if f" bag {name} " in line)
        p = sub.add_parser(name, help=summary, description=summary, epilog="examples:\n" + example,
                           formatter_class=argparse.RawDescriptionHelpFormatter)
        p.add_argument("bag", help="bag directory (or .mcap file for info/export)")
        # SUPPRESS: `arm-suite bag --json info X` keeps the --json given before the subcommand.
        p.add_argument("--json", action="store_true", default=argparse.SUPPRESS,
                       help="print the result as one JSON object")
        if name == "export":
            p.add_argument("--topic", required=True, help="topic to export, e.g. /joint_states")
            p.add_argument("--fields", required=True,
                           help="comma-separated field paths, e.g. position,header.stamp.sec,velocity[0]")
            p.add_argument("--output", required=True, help="CSV file to write (must not exist)")


def run(args):
    from arm_control.bag.cli import main as arm_bag

    argv = [args.bag_command, args.bag]
    if args.bag_command == "export":
        argv += ["--topic", args.topic, "--fields", args.fields, "--output", args.output]
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = arm_bag(argv + (["--json"] if args.json else []))
    if code != 0:
        message = err.getvalue().strip().removeprefix(f"arm-bag {args.bag_command}: error: ")
        raise CliError(message or f"arm-bag {args.bag_command} failed", code)
    text = out.getvalue().rstrip("\n")
    if not args.json:
        return Result({}, text)
    parsed = json.loads(text)
    return Result(parsed if isinstance(parsed, dict) else {"files": parsed}, text)
