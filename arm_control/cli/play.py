"""Play a bag back: runs bag_player in the foreground until the end (or Ctrl-C).

Messages are published with their recorded timing scaled by --rate; --loop starts again at the
end (until Ctrl-C). SIGINT and SIGTERM are forwarded; bag_player's exit code is this command's.
The player's other parameters (topics, remap, clock, start_offset): `bag_player --help`.
ros2 CLI equivalent: ros2 bag play BAG [--rate R] [--loop] [--delay S]
"""
from arm_control.cli._node_process import run_node
from arm_control.cli.common import USAGE, CliError

EXAMPLES = """\
  arm-suite play run1
  arm-suite play run1 --rate 0.5 --loop
  arm-suite play run1 --delay 2           # give late subscribers time to match"""


def add_arguments(parser):
    parser.add_argument("bag", help="bag directory or .mcap file")
    parser.add_argument("--rate", type=float, default=1.0, metavar="R", help="speed factor (default 1)")
    parser.add_argument("--loop", action="store_true", help="start again at the end")
    parser.add_argument("--delay", type=float, default=0.0, metavar="S",
                        help="wait this long before playing, so subscribers match (default 0)")


def run(args):
    if not 0.001 <= args.rate <= 1000.0:
        raise CliError(f"--rate: {args.rate:g} is outside [0.001, 1000]", USAGE)
    if not 0.0 <= args.delay <= 3600.0:
        raise CliError(f"--delay: {args.delay:g} s is outside [0, 3600]", USAGE)
    return run_node("bag_player", {"bag": args.bag, "rate": float(args.rate), "loop": args.loop,
                                   "delay": float(args.delay)})
