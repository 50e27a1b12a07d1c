# The 3D detections of one sensor frame.
std_msgs/Header header
Detection3D[] detections
