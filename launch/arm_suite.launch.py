"""Launch the arm_suite nodes on a full ROS 2 Jazzy install (launch_ros is not on PyPI, so on
wheel-only machines use `arm_bringup`, which starts the same set).

    ros2 launch arm_suite arm_suite.launch.py robot:=/path/to/panda.yaml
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
         ("trajectory_server", "trajectory_planner"))


def generate_launch_description():
    default_robot = os.path.join(get_package_share_directory("arm_suite"), "config", "robots", "puma560.yaml")
    robot = LaunchConfiguration("robot")
    return LaunchDescription(
        [DeclareLaunchArgument("robot", default_value=default_robot,
                               description="Robot description file (YAML or URDF)")]
        + [Node(package="arm_suite", executable=exe, name=name, output="screen",
                parameters=[{"robot": robot}]) for exe, name in NODES])
