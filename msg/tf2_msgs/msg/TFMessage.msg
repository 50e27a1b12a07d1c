# A batch of frame-to-frame transforms, as carried on /tf and /tf_static.
geometry_msgs/TransformStamped[] transforms
