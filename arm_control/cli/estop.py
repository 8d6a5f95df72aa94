"""Emergency stop of sim_driver (/sim_driver/emergency_stop), or --release it (/sim_driver/release).

The stop brakes the joints and latches: the driver ignores /joint_commands until a release.
The driver's ~/status (diagnostic_msgs/DiagnosticStatus) says which state it is in.
ros2 CLI equivalent: ros2 service call /sim_driver/emergency_stop std_srvs/srv/Trigger
                     ros2 service call /sim_driver/release std_srvs/srv/Trigger
"""
from arm_control.cli._suite import session
from arm_control.cli.common import FAILED, CliError, Result, add_timeout_argument

EXAMPLES = """\
  arm-suite estop                 # brake and latch now
  arm-suite estop --release       # the joints follow their commands again
  arm-suite estop --json"""


def add_arguments(parser):
    parser.add_argument("--release", action="store_true",
                        help="release a latched emergency stop (/sim_driver/release) instead")
    add_timeout_argument(parser)


def run(args):
    from std_srvs.srv import Trigger

    relative = "sim_driver/release" if args.release else "sim_driver/emergency_stop"
    # Trigger is idempotent here (a second stop or release changes nothing): re-sending is safe.
    with session(args) as suite:
        response = suite.call(Trigger, relative, Trigger.Request(), "sim_driver")
    service = suite.name(relative)
    if not response.success:
        raise CliError(f"{service} refused: {response.message or 'no message'}", FAILED)
    return Result({"service": service, "message": response.message}, f"{service}: {response.message}")
