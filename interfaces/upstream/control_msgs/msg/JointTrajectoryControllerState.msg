# State of a joint trajectory controller.

# Stamp: the controller's update time.
std_msgs/Header header

string[] joint_names
# Set-point.
trajectory_msgs/JointTrajectoryPoint reference
# Measurement.
trajectory_msgs/JointTrajectoryPoint feedback
# reference - feedback.
trajectory_msgs/JointTrajectoryPoint error
# What the controller commands.
trajectory_msgs/JointTrajectoryPoint output

string[] multi_dof_joint_names
# The same four for multi-DOF joints.
trajectory_msgs/MultiDOFJointTrajectoryPoint multi_dof_reference
trajectory_msgs/MultiDOFJointTrajectoryPoint multi_dof_feedback
trajectory_msgs/MultiDOFJointTrajectoryPoint multi_dof_error
trajectory_msgs/MultiDOFJointTrajectoryPoint multi_dof_output
# Factor the trajectory's time is currently scaled by (1 = as planned).
float64 speed_scaling_factor
