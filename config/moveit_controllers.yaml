# MoveIt 2 (Jazzy) controller configuration for arm_suite's arm_controller, loaded by the
# MoveIt launch of a full ROS 2 install (moveit_simple_controller_manager). The controller is
# an action server of control_msgs/action/FollowJointTrajectory at
# /arm_controller/follow_joint_trajectory, i.e. <name>/<action_ns> below.
# Joint names are those of the robot file (here config/robots/puma560.yaml).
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
