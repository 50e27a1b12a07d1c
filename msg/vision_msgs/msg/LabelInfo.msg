# A detector's class table, usually latched (transient local) beside its detections.
std_msgs/Header header
VisionClass[] class_map   # number -> name
float32 threshold         # the score below which the detector drops detections
