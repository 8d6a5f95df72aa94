"""Which robot the running suite drives: its robot_description in --namespace, as the nodes load it.

Reads `robot_description` (std_msgs/String, transient local; fk_publisher publishes it) of the
namespace and prints what `check` prints for a file: name, frames, joints and limits of the
chain --base-link -> --tip-link (default: the URDF's root and its only moved leaf). This is
the robot whose joint names fk, ik, plan and move use when no --robot FILE is given. A URDF
has no acceleration or jerk limits: those shown are the loader's defaults (a note says so),
unless the nodes were given a joint_limits file, which robot_description does not carry.
ros2 CLI equivalent: ros2 topic echo --once --qos-durability transient_local /robot_description
"""
from arm_control.cli._suite import DESCRIPTION_TOPIC, session
from arm_control.cli.check import describe
from arm_control.cli.common import Result, add_timeout_argument

EXAMPLES = """\
  arm-suite robot                                  # the suite in the root namespace
  arm-suite --namespace left robot --json          # the one started with arm_bringup --namespace left
  arm-suite robot --tip-link panda_hand_tcp        # a URDF with fingers: name the chain's tip"""


def add_arguments(parser):
    parser.add_argument("--base-link", default="", metavar="LINK", help="base link of the URDF chain")
    parser.add_argument("--tip-link", default="", metavar="LINK",
                        help="tip link of the URDF chain (needed when several leaves are moved)")
    parser.add_argument("--urdf", action="store_true", help="also print the URDF itself")
    add_timeout_argument(parser)


def run(args):
    with session(args) as suite:
        loaded = suite.robot()
        topic = suite.name(DESCRIPTION_TOPIC)
    data, lines = describe(loaded.model, topic)
    data.update(namespace=suite.namespace, topic=topic, notes=loaded.notes)
    lines[0] = lines[0].replace(": valid — ", ": ", 1)
    lines += [f"  note: {note}" for note in loaded.notes]
    if args.urdf:
        data["urdf"] = loaded.urdf
        lines.append(loaded.urdf)
    return Result(data, "\n".join(lines))
