# MoveIt 2 (Jazzy) controllers of arm_suite for puma560, generated from config/robots/puma560.yaml
# by `arm-suite moveit-config` (do not edit: regenerate).
# moveit_simple_controller_manager drives arm_controller, an action server of
# control_msgs/action/FollowJointTrajectory at <name>/<action_ns> relative to move_group:
# /arm_controller/follow_joint_trajectory for a move_group in the suite's namespace (here the
# root).
moveit_controller_manager: moveit_simple_controller_manager/MoveItSimpleControllerManager
moveit_simple_controller_manager:
  controller_names:
  - arm_controller
  arm_controller:
    type: FollowJointTrajectory
    action_ns: follow_joint_trajectory
    default: true
    joints:
    - joint_1
    - joint_2
    - joint_3
    - joint_4
    - joint_5
    - joint_6
trajectory_execution:
  allowed_execution_duration_scaling: 1.2
  allowed_goal_duration_margin: 0.5
  allowed_start_tolerance: 0.01
