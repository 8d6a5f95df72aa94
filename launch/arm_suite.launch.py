"""Launch the arm_suite nodes on a full ROS 2 Jazzy install: the same nodes with the same
parameters as `arm_bringup` (launch_ros is not on PyPI, so on wheel-only machines use that).

    ros2 launch arm_suite arm_suite.launch.py robot:=/path/to/panda.yaml
    ros2 launch arm_suite arm_suite.launch.py command_interface:=effort   # torque control
    ros2 launch arm_suite arm_suite.launch.py params_file:=demo_output/params.yaml record:=run1

The arguments match arm_bringup's: `robot` (--robot), `params_file` (--params-file: one ROS
parameter YAML for every node, sections by node name; `./arm demo` writes the one it used to
<output>/params.yaml), `record` (--record DIR: also start bag_recorder into DIR), and
`command_interface` (`-- -p command_interface:=...`), `namespace` (--namespace: every node in it,
/clock remapped into it) and `frame_prefix` (--frame-prefix: fk_publisher's and robot_markers').

    ros2 launch arm_suite arm_suite.launch.py namespace:=left frame_prefix:=left/
"""
import os

from ament_index_python.packages import get_package_share_directory
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from launch import LaunchDescription

# Executables in arm_bringup's start order (arm_control.bringup.START_ORDER); every node keeps
# its own name (sim_driver, forward_kinematics, ...) so a params file's sections apply to both.
NODES = ("sim_driver", "fk_publisher", "robot_markers", "ik_server", "dynamics_server",
         "trajectory_server", "arm_controller")
RECORDER = "bag_recorder"            # started only with record:=DIR, last, as arm_bringup --record
# Driver and controller must agree on the command interface (position, velocity, effort).
SHARES_INTERFACE = ("sim_driver", "arm_controller")
FRAME_PREFIXED = ("fk_publisher", "robot_markers")      # arm_control.bringup.FRAME_PREFIXED


def nodes(context):
    robot = LaunchConfiguration("robot").perform(context)
    params_file = LaunchConfiguration("params_file").perform(context)
    record = LaunchConfiguration("record").perform(context)
    interface = LaunchConfiguration("command_interface").perform(context)
    namespace = LaunchConfiguration("namespace").perform(context).strip("/")
    frame_prefix = LaunchConfiguration("frame_prefix").perform(context)
    # rclpy's time source reads the absolute /clock: a namespaced suite reads its own driver's.
    remappings = [("/clock", f"/{namespace}/clock")] if namespace else []
    executables = NODES + ((RECORDER,) if record else ())
    out = []
    for exe in executables:
        # arm_bringup's order: the params file first, then -p robot:=..., then the rest.
        parameters = [os.path.abspath(params_file)] if params_file else []
        parameters.append({"robot": os.path.abspath(robot)})
        if exe in SHARES_INTERFACE and interface:
            parameters.append({"command_interface": interface})
        if exe in FRAME_PREFIXED and frame_prefix:
            parameters.append({"frame_prefix": frame_prefix})
        if exe == RECORDER:
            parameters.append({"output": os.path.abspath(record)})
        out.append(Node(package="arm_suite", executable=exe, output="screen", parameters=parameters,
                        namespace=namespace, remappings=remappings))
    return out


def generate_launch_description():
    default_robot = os.path.join(get_package_share_directory("arm_suite"), "config", "robots", "puma560.yaml")
    return LaunchDescription([
        DeclareLaunchArgument("robot", default_value=default_robot,
                              description="Robot description file (YAML, URDF or xacro)"),
        DeclareLaunchArgument("params_file", default_value="",
                              description="ROS parameter YAML for every node (arm_bringup --params-file)"),
        DeclareLaunchArgument("record", default_value="",
                              description="Bag directory: also start bag_recorder (arm_bringup --record)"),
        DeclareLaunchArgument("command_interface", default_value="",
                              description="sim_driver and arm_controller: position, velocity or effort "
                              "(empty = the params file's or the nodes' default, position)"),
        DeclareLaunchArgument("namespace", default_value="",
                              description="Namespace of every node (arm_bringup --namespace); '' = none"),
        DeclareLaunchArgument("frame_prefix", default_value="",
                              description="Prefix of the frame ids on /tf (arm_bringup --frame-prefix)"),
        OpaqueFunction(function=nodes),
    ])
