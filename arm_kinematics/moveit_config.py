"""The MoveIt 2 (Jazzy) configuration files of a robot model, as text. Pure, no ROS.

Three files a MoveIt launch (moveit_configs_utils) loads beside the robot's URDF and SRDF:

- ``moveit_controllers.yaml``: moveit_simple_controller_manager with one FollowJointTrajectory
  controller, ``arm_controller`` with ``action_ns: follow_joint_trajectory`` (the action server
  ``arm_controller/follow_joint_trajectory`` of the suite), over the model's joints;
- ``joint_limits.yaml``: the model's velocity, acceleration, jerk and effort limits under
  MoveIt's keys (``has_*_limits`` / ``max_*``; an unbounded limit is ``has_*: false``), the
  format :func:`arm_kinematics.joint_limits.read_moveit_joint_limits` reads back;
- ``kinematics.yaml``: a KDL solver for the planning group (the SRDF's chain base → tool).

MoveIt's simple controller manager reaches ``<controller name>/<action_ns>`` relative to the
move_group node. A move_group in the suite's namespace uses the files as they are; for a
move_group outside it, ``namespace="/left"`` names the controller ``left/arm_controller`` so
that it reaches ``/left/arm_controller/follow_joint_trajectory``.
"""
import textwrap

import yaml

from arm_kinematics.joint_limits import moveit_joint_limits_yaml

CONTROLLER = "arm_controller"
ACTION_NS = "follow_joint_trajectory"
GROUP = "arm"
FILES = ("moveit_controllers.yaml", "joint_limits.yaml", "kinematics.yaml")
# moveit_setup_assistant's defaults: what MoveIt uses when a file has none.
SCALING = {"default_velocity_scaling_factor": 0.1, "default_acceleration_scaling_factor": 0.1}
KDL = {"kinematics_solver": "kdl_kinematics_plugin/KDLKinematicsPlugin",
       "kinematics_solver_search_resolution": 0.005, "kinematics_solver_timeout": 0.005}
EXECUTION = {"allowed_execution_duration_scaling": 1.2, "allowed_goal_duration_margin": 0.5,
             "allowed_start_tolerance": 0.01}


def controller_name(namespace=""):
    """'arm_controller', or 'left/arm_controller' for the suite of namespace '/left' or 'left'."""
    prefix = (namespace or "").strip("/")
    return f"{prefix}/{CONTROLLER}" if prefix else CONTROLLER


def _dump(tree):
    return yaml.safe_dump(tree, sort_keys=False, default_flow_style=False, width=100)


def _header(*paragraphs):
    """Comment lines of the paragraphs (wrapped at 96 columns); a tuple is kept as one line each."""
    lines = []
    for text in paragraphs:
        lines += list(text) if isinstance(text, tuple) else textwrap.wrap(text, 96, break_on_hyphens=False)
    return "".join(f"# {line}\n" for line in lines)


def _generated(model, source):
    return f"{model.name}, generated from {source} by `arm-suite moveit-config` (do not edit: regenerate)."


def moveit_controllers_yaml(model, source, namespace=""):
    """moveit_controllers.yaml: `arm_controller` (FollowJointTrajectory) over the model's joints."""
    name = controller_name(namespace)
    action = "/" + name + "/" + ACTION_NS
    tree = {"moveit_controller_manager": "moveit_simple_controller_manager/MoveItSimpleControllerManager",
            "moveit_simple_controller_manager": {
                "controller_names": [name],
                name: {"type": "FollowJointTrajectory", "action_ns": ACTION_NS, "default": True,
                       "joints": list(model.joint_names)}},
            "trajectory_execution": dict(EXECUTION)}
    where = "a move_group in the root namespace" if name != CONTROLLER else (
        "a move_group in the suite's namespace (here the root)")
    return _header(
        "MoveIt 2 (Jazzy) controllers of arm_suite for " + _generated(model, source),
        "moveit_simple_controller_manager drives arm_controller, an action server of "
        "control_msgs/action/FollowJointTrajectory at <name>/<action_ns> relative to move_group: "
        f"{action} for {where}.") + _dump(tree)


def joint_limits_yaml(model, source):
    """joint_limits.yaml: the model's velocity, acceleration, jerk and effort limits under MoveIt's
    keys, in joint order (position limits are the URDF's, which MoveIt reads there)."""
    joints = yaml.safe_load(moveit_joint_limits_yaml(model))["joint_limits"]
    return _header(
        "MoveIt joint limits of " + _generated(model, source),
        "The limits arm_suite's nodes use: velocity, acceleration, jerk, effort (rad, m, s, N m, N); "
        "has_*: false = unbounded. The scaling factors are moveit_setup_assistant's defaults.") + _dump(
        {**SCALING, "joint_limits": joints})


def kinematics_yaml(model, source):
    """kinematics.yaml: the KDL plugin for the planning group `arm`."""
    chain = f'<chain base_link="{model.base_frame}" tip_link="{model.tool_frame}"/>'
    return _header(
        "MoveIt kinematics of " + _generated(model, source),
        f"The planning group '{GROUP}' ({model.n} joints: {', '.join(model.joint_names)}) is, in the SRDF:",
        (f'  <group name="{GROUP}">{chain}</group>',)) + _dump({GROUP: dict(KDL)})


def moveit_config(model, source, namespace=""):
    """{file name: text} of the three files (see the module docstring)."""
    return {"moveit_controllers.yaml": moveit_controllers_yaml(model, source, namespace),
            "joint_limits.yaml": joint_limits_yaml(model, source),
            "kinematics.yaml": kinematics_yaml(model, source)}
