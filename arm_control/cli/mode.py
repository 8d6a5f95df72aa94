"""Switch arm_controller's control mode (/arm_controller/set_mode); prints the previous mode.

Modes: hold, joint_pd, computed_torque, cartesian, compliance, force, hybrid (the controller
checks the name and answers INVALID_REQUEST, exit 1, for another). The switch is bumpless: the
new mode holds the measured state until a target comes. --force-axes (hybrid) selects the
force-controlled axes x y z rx ry rz of the constraint frame --frame (default the tool {T}).
ros2 CLI equivalent: ros2 service call /arm_controller/set_mode arm_interfaces/srv/SetControlMode
                     "{mode: hybrid, force_selection: [0, 0, 1, 0, 0, 0], constraint_frame: tool}"
"""
from arm_control.cli._suite import session
from arm_control.cli.common import (
    USAGE,
    CliError,
    Result,
    add_timeout_argument,
    check_answer,
)

SERVICE = "arm_controller/set_mode"     # relative: /arm_controller/set_mode, /left/arm_controller/...
EXAMPLES = """\
  arm-suite mode joint_pd                                  # prints: mode computed_torque -> joint_pd
  arm-suite mode hybrid --force-axes 0 0 1 0 0 0 --frame tool
  arm-suite mode hold --json"""


def add_arguments(parser):
    parser.add_argument("mode", help="hold | joint_pd | computed_torque | cartesian | compliance | "
                                     "force | hybrid")
    parser.add_argument("--force-axes", nargs=6, metavar="S",
                        help="hybrid: 1 = force-controlled, 0 = position-controlled, for x y z rx ry rz")
    parser.add_argument("--frame", default="", metavar="F",
                        help="constraint frame of --force-axes (default the tool frame {T})")
    add_timeout_argument(parser)


def run(args):
    from arm_interfaces.srv import SetControlMode

    axes = []
    for text in args.force_axes or []:
        if text not in ("0", "1"):
            raise CliError(f"--force-axes: {text!r} is not 0 or 1", USAGE)
        axes.append(int(text))
    request = SetControlMode.Request(mode=args.mode, force_selection=axes, constraint_frame=args.frame)
    # Not re-sent: a second request would report the new mode as the previous one.
    with session(args) as suite:
        response = suite.call(SetControlMode, SERVICE, request, "arm_controller", resend_after=None,
                              settle=0.5)
    check_answer(response, suite.name(SERVICE))
    data = {"mode": args.mode, "previous_mode": response.previous_mode, "message": response.message}
    return Result(data, f"mode {response.previous_mode} -> {args.mode}: {response.message}")
