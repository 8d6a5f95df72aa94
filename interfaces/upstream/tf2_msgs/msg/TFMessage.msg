# A batch of transforms, each a parent frame -> child frame at one time (/tf, /tf_static).
geometry_msgs/TransformStamped[] transforms
