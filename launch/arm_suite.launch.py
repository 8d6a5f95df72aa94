"""Launch the arm_suite nodes on a full ROS 2 Jazzy install (launch_ros is not on PyPI, so on
wheel-only machines use `arm_bringup`, which starts the same set).

    ros2 launch arm_suite arm_suite.launch.py robot:=/path/to/panda.yaml
    ros2 launch arm_suite arm_suite.launch.py command_interface:=effort   # torque control
"""
import os

from ament_index_python.packages import get_package_share_directory
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from launch import LaunchDescription

# (executable, node name), in arm_bringup's start order.
NODES = (("sim_driver", "sim_driver"), ("fk_publisher", "forward_kinematics"),
         ("robot_markers", "robot_markers"), ("ik_server", "inverse_kinematics"),
         ("dynamics_server", "dynamics"),
         ("trajectory_server", "trajectory_planner"), ("arm_controller", "arm_controller"))
# Driver and controller must agree on the command interface (position, velocity, effort).
SHARES_INTERFACE = ("sim_driver", "arm_controller")


def generate_launch_description():
    default_robot = os.path.join(get_package_share_directory("arm_suite"), "config", "robots", "puma560.yaml")
    robot = LaunchConfiguration("robot")
    interface = LaunchConfiguration("command_interface")
    return LaunchDescription(
        [DeclareLaunchArgument("robot", default_value=default_robot,
                               description="Robot description file (YAML or URDF)"),
         DeclareLaunchArgument("command_interface", default_value="position",
                               description="sim_driver and arm_controller: position, velocity or effort")]
        + [Node(package="arm_suite", executable=exe, name=name, output="screen",
                parameters=[{"robot": robot, **({"command_interface": interface} if exe in SHARES_INTERFACE
                                                else {})}]) for exe, name in NODES])
