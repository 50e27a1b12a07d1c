# An oriented box in space.
geometry_msgs/Pose center    # the box's centre and orientation
geometry_msgs/Vector3 size   # edge lengths along the box's own x, y and z axes, metres
