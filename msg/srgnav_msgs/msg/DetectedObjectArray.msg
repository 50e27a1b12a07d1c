# The objects detected in one frame.
std_msgs/Header header        # frame_id: the frame of the positions; stamp: capture time
DetectedObject[] objects
