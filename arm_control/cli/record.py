"""Record topics into an MCAP bag: runs bag_recorder in the foreground until Ctrl-C.

The bag (rosbag2 Jazzy layout) is complete and indexed after Ctrl-C / SIGINT / SIGTERM, which
are forwarded to the recorder; its exit code is this command's. `arm-suite bag info OUTPUT`
reads it. The recorder's other parameters: `bag_recorder --help`.
ros2 CLI equivalent: ros2 bag record -s mcap -o OUTPUT [TOPIC ...]   (or -a)
"""
import os

from arm_control.bag.writer import COMPRESSION  # pure (no rclpy): the recorder's own choices
from arm_control.cli._node_process import run_node

EXAMPLES = """\
  arm-suite record run1                                    # every topic, until Ctrl-C
  arm-suite record run2 --topics /joint_states /ft_sensor/wrench
  arm-suite record run3 --compression zstd"""


def add_arguments(parser):
    parser.add_argument("output", help="bag directory to create (must not exist)")
    parser.add_argument("--topics", nargs="+", metavar="TOPIC", help="topics to record (default every topic)")
    parser.add_argument("--compression", default="none", choices=sorted(COMPRESSION),
                        help="MCAP chunk compression (default none)")


def run(args):
    # the path the user typed, made absolute here ('../run' is theirs to choose: the recorder
    # itself refuses '..')
    return run_node("bag_recorder", {"output": os.path.abspath(args.output), "topics": args.topics or [""],
                                     "compression": args.compression})
