"""What a trajectory goal leaves unsaid, as ROS parameters named as ros2_controllers'
joint_trajectory_controller names them: ``allow_partial_joints_goal``, ``constraints.goal_time``,
``constraints.stopped_velocity_tolerance`` and per joint ``constraints.<joint>.trajectory`` /
``constraints.<joint>.goal`` (rows of arm_controller_parameters, declared for the joints of the
robot loaded). All apply at run time, from the next goal on: a goal's tolerances are resolved
when it is accepted (JTC does the same)."""
import math

import numpy as np
from rcl_interfaces.msg import SetParametersResult

from arm_control.goal_validation import GoalDefaults, Tolerances
from arm_control.nodes.arm_controller_parameters import GOAL_PARAMETERS, PARAMETERS
from arm_ros.common import declare_parameters


class GoalParameters:
    def __init__(self, node, model):
        self.names = list(model.joint_names)
        rows = GOAL_PARAMETERS + PARAMETERS.bind(self.names)
        declared = declare_parameters(node, rows)
        self.values = {row.name: getattr(declared, row.name) for row in rows}
        self._defaults = None
        node.add_on_set_parameters_callback(self.on_set)

    def on_set(self, parameters):
        """Ranges and types are rclpy's (the descriptors); NaN is refused here."""
        changes = {p.name: p.value for p in parameters if p.name in self.values}
        for name, value in changes.items():
            if isinstance(value, float) and not math.isfinite(value):
                return SetParametersResult(successful=False, reason=f"{name}: {value} is not a number of "
                                           "seconds or a tolerance")
        self.values.update(changes)
        if changes:
            self._defaults = None
        return SetParametersResult(successful=True)

    def defaults(self):
        """The GoalDefaults of the parameters now (rebuilt only after a change)."""
        if self._defaults is None:
            v, n = self.values, len(self.names)
            path = Tolerances.of(n, [v[f"constraints.{j}.trajectory"] for j in self.names])
            goal = Tolerances.of(n, [v[f"constraints.{j}.goal"] for j in self.names],
                                 v["constraints.stopped_velocity_tolerance"])
            self._defaults = GoalDefaults(path, goal, v["constraints.goal_time"] or np.inf,
                                          v["allow_partial_joints_goal"])
        return self._defaults
