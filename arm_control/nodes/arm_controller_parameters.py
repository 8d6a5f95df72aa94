"""arm_controller's parameters: one table (PARAMETERS) with each description, unit and range
(the gains' rows come from controller_parameters.GAIN_TABLE)."""
from arm_control.controllers import CONTROLLERS
from arm_control.nodes.controller_parameters import GAIN_TABLE
from arm_control.ros.driver_link import AUTO
from arm_control.simulation import COMMAND_INTERFACES
from arm_ros.common import ROBOT_PARAMETERS, Parameter

MODES = ("hold",) + tuple(CONTROLLERS)
TRAJECTORY_MODES = ("joint_pd", "computed_torque", "compliance")
CARTESIAN_MODES = ("cartesian", "force", "hybrid")
FORCE_MODES = ("force", "hybrid")
NODE_PARAMETERS = (
    Parameter("mode", "computed_torque", "Control mode at start-up (then ~/set_mode)", choices=MODES,
              read_only=True),
    # The same name as sim_driver's, so one `-p command_interface:=...` sets both.
    Parameter("command_interface", AUTO, "Field of /joint_commands: the driver's command interface; auto = "
              "the one the driver announces on driver_status_topic", choices=(AUTO,) + COMMAND_INTERFACES,
              read_only=True),
    Parameter("driver_status_topic", "sim_driver/status", "The driver's latched status: its command "
              "interface, time mode and why its brakes are on", read_only=True),
    Parameter("model_mass_scale", 1.0, "Scale of every link mass and inertia in the controller's model "
              "(1 = exact; 1.1 = a 10 % error)", "", 0.1, 10.0, read_only=True),
    Parameter("match_timeout", 2.0, "At start-up, answer no state until the readers on the graph of "
              "/joint_commands and ~/controller_state (and one of /joint_commands at least) have matched, "
              "for this long at most; 0 = answer at once", "s", 0.0, 60.0, read_only=True),
    # From here on (not read-only, applied at run time): read into ArmController.tolerance by name.
    Parameter("path_position_tolerance", 0.0, "Default path tolerance per joint; 0 = none", "rad | m",
              0.0, 1e6),
    Parameter("goal_position_tolerance", 0.01, "Default goal tolerance per joint; 0 = none", "rad | m",
              0.0, 1e6),
    Parameter("stopped_velocity_tolerance", 0.05, "Default goal velocity tolerance; 0 = none", "rad/s | m/s",
              0.0, 1e6),
    Parameter("goal_time_tolerance", 1.0, "Default time after the end to reach the goal tolerance", "s",
              0.0, 1e6),
    Parameter("state_timeout", 1.0, "No /joint_states for this long (wall clock): abort and report", "s",
              0.0, 1e6),
    Parameter("velocity_feedback", 10.0, "Velocity interface: q̇ = q̇_d + k (q_d − q)", "1/s", 0.0, 1e6),
    Parameter("cartesian_speed", 0.2, "Peak tool speed of ~/cartesian_target lines", "m/s", 0.0, 1e6),
    Parameter("cartesian_angular_speed", 0.5, "Peak tool angular speed of ~/cartesian_target", "rad/s",
              0.0, 1e6),
)
PARAMETERS = ROBOT_PARAMETERS + NODE_PARAMETERS + GAIN_TABLE
