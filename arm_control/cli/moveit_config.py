"""Write MoveIt's config files for a robot: moveit_controllers.yaml, joint_limits.yaml, kinematics.yaml.

From a robot file (as the nodes load it: YAML, URDF, xacro; --joint-limits for a URDF's
acceleration and jerk limits) or, without ROBOT, from the running suite's robot_description in
--namespace. The controller is arm_controller (FollowJointTrajectory, action_ns
follow_joint_trajectory) over the model's joints; the limits are the model's. With --namespace
the controller is named NS/arm_controller, for a move_group outside the suite's namespace.
Existing files are kept unless --force. arm_kinematics/moveit_config.py writes the text.
"""
import pathlib

from arm_control.cli._suite import DESCRIPTION_TOPIC, session
from arm_control.cli.common import FAILED, USAGE, CliError, Result, add_timeout_argument

EXAMPLES = """\
  arm-suite moveit-config config/robots/panda.yaml --output panda_moveit/config
  arm-suite moveit-config config/robots/ur5.urdf --tip-link tool0 --output ur5_moveit/config
  arm-suite --namespace left moveit-config --output left_config      # the suite running in /left
  arm-suite moveit-config config/robots/puma560.yaml --output config --only moveit_controllers.yaml --force"""


def add_arguments(parser):
    from arm_kinematics.moveit_config import FILES
    parser.add_argument("robot", nargs="?", default=None, metavar="ROBOT",
                        help="robot file (default: the running suite's robot_description in --namespace)")
    parser.add_argument("--output", required=True, metavar="DIR", help="directory to write (created)")
    parser.add_argument("--only", action="append", choices=FILES, metavar="FILE",
                        help=f"write only this file (repeatable): {', '.join(FILES)}")
    parser.add_argument("--force", action="store_true", help="overwrite files that exist")
    parser.add_argument("--base-link", default="", metavar="LINK", help="base link of a URDF chain")
    parser.add_argument("--tip-link", default="", metavar="LINK", help="tip link of a URDF chain")
    parser.add_argument("--joint-limits", default="", metavar="FILE",
                        help="MoveIt joint_limits.yaml with a URDF's acceleration / jerk limits, as the "
                             "nodes' joint_limits parameter")
    parser.add_argument("--xacro-arguments", default="", metavar="ARGS",
                        help="'name:=value ...' for a xacro robot file")
    add_timeout_argument(parser)


def load(args):
    """(LoadedRobot, the source named in the files' headers)."""
    from arm_kinematics.robot_description import RobotDescriptionError
    from arm_kinematics.robot_files import load_robot_source
    if args.robot is None:
        with session(args) as suite:
            urdf = suite.robot_description()
            source = suite.name(DESCRIPTION_TOPIC)
    else:
        urdf, source = "", args.robot
    try:
        return load_robot_source(args.robot or "", urdf, args.base_link, args.tip_link, args.xacro_arguments,
                                 args.joint_limits), source
    except (RobotDescriptionError, OSError, ValueError) as e:
        raise CliError(f"{source}: {e}", USAGE) from None


def run(args):
    from arm_kinematics.moveit_config import moveit_config
    loaded, source = load(args)
    files = moveit_config(loaded.model, source, args.namespace)
    chosen = {name: text for name, text in files.items() if not args.only or name in args.only}
    out = pathlib.Path(args.output)
    existing = [str(out / name) for name in chosen if (out / name).exists()]
    if existing and not args.force:
        raise CliError(f"{', '.join(existing)} exist(s): kept (--force overwrites)", FAILED)
    try:
        out.mkdir(parents=True, exist_ok=True)
        for name, text in chosen.items():
            (out / name).write_text(text, encoding="utf-8")
    except OSError as e:
        raise CliError(f"--output: {e}", FAILED) from None
    written = [str(out / name) for name in chosen]
    lines = [f"{path}" for path in written]
    lines += [f"note: {note}" for note in loaded.notes]
    return Result({"files": written, "robot": loaded.model.name, "joints": list(loaded.model.joint_names),
                   "notes": loaded.notes}, "\n".join(lines))
