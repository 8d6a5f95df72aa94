"""arm_controller's parameters: one table (PARAMETERS) with each description, unit and range
(the gains' rows come from controller_parameters.GAIN_TABLE, a goal's defaults are JTC's
`constraints.*` and `allow_partial_joints_goal`, two rows of them per joint of the robot loaded)."""
from collections.abc import Sequence
from dataclasses import replace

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
    Parameter("state_timeout", 1.0, "No /joint_states for this long (wall clock): abort and report", "s",
              0.0, 1e6),
    Parameter("velocity_feedback", 10.0, "Velocity interface: q̇ = q̇_d + k (q_d − q)", "1/s", 0.0, 1e6),
    Parameter("cartesian_speed", 0.2, "Peak tool speed of ~/cartesian_target lines", "m/s", 0.0, 1e6),
    Parameter("cartesian_angular_speed", 0.5, "Peak tool angular speed of ~/cartesian_target", "rad/s",
              0.0, 1e6),
)
# ros2_controllers' joint_trajectory_controller names (jazzy joint_trajectory_controller_parameters.yaml);
# the defaults are the suite's (JTC: goal 0 = not checked, stopped_velocity_tolerance 0.01, goal_time 0
# = wait for ever), so that a goal ends at its target or with a code. Run-time changes apply from the
# next goal on (JTC: the running goal keeps the tolerances it was accepted with).
GOAL_PARAMETERS = (
    Parameter("allow_partial_joints_goal", False, "Accept goals naming only some of the joints; the "
              "others hold the reference they follow (JTC: their last command)"),
    Parameter("constraints.goal_time", 1.0, "Time after the trajectory's end to come within the goal "
              "tolerances, then GOAL_TOLERANCE_VIOLATED; 0 = wait for ever (JTC's meaning)", "s", 0.0, 1e6),
    Parameter("constraints.stopped_velocity_tolerance", 0.05, "Goal velocity tolerance of every joint: "
              "|q̇| at the end; 0 = not checked", "rad/s | m/s", 0.0, 1e6),
)
JOINT = "<joint>"
JOINT_GOAL_PARAMETERS = (
    Parameter(f"constraints.{JOINT}.trajectory", 0.0, "Path tolerance of the joint: |q_d − q| while the "
              "trajectory runs, beyond it PATH_TOLERANCE_VIOLATED; 0 = not checked", "rad | m", 0.0, 1e6),
    Parameter(f"constraints.{JOINT}.goal", 0.01, "Goal tolerance of the joint: |q_end − q| after the end; "
              "0 = not checked", "rad | m", 0.0, 1e6),
)


def joint_goal_parameters(joint_names):
    """The rows of JOINT_GOAL_PARAMETERS for each joint, `<joint>` replaced by its name."""
    return tuple(replace(row, name=row.name.replace(JOINT, name))
                 for name in joint_names for row in JOINT_GOAL_PARAMETERS)


class RobotParameterTable(Sequence):
    """A table with rows per joint of the robot the node loads. Before that (``--help``) it lists
    the rows with `<joint>`; the node binds its robot's joint names once loaded (one node per
    process), and the table then holds the rows declared, which run_node checks the declarations
    against."""

    def __init__(self, rows, joint_rows):
        self.rows, self.joint_rows = tuple(rows), tuple(joint_rows)
        self.bound = None

    def bind(self, joint_names):
        self.bound = joint_goal_parameters(joint_names)
        return self.bound

    def _all(self):
        return self.rows + (self.joint_rows if self.bound is None else self.bound)

    def __getitem__(self, index):
        return self._all()[index]

    def __len__(self):
        return len(self._all())


PARAMETERS = RobotParameterTable(ROBOT_PARAMETERS + NODE_PARAMETERS + GOAL_PARAMETERS + GAIN_TABLE,
                                 JOINT_GOAL_PARAMETERS)
