"""The ROS layer under every node of every package (arm_kinematics, arm_dynamics, arm_control).

`node_runner.run_node` starts a node with the fastest working executor (`executor`), prints
`--help` from the node's parameter table and turns start-up failures into one line and exit 2;
`common` holds the parameter table type, the robot parameters every model-carrying node shares,
the joint-state subscription and the QoS profiles; `conversions` turns messages into numpy arrays
and back; `live_parameters` applies run-time parameter changes row by row. Nothing here knows a
particular node; the pure packages never import it.
"""
