"""What arm_control's nodes share on the ROS side: the controller's link to the driver, its
FollowJointTrajectory server, request handlers, message buffers, and the bag nodes' QoS and
message-type helpers. The executables themselves and their parameter tables are in `nodes/`."""
