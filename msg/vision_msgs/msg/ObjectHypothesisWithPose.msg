# A class guess together with where the object would be if the guess holds.
ObjectHypothesis hypothesis
geometry_msgs/PoseWithCovariance pose   # in the frame of the enclosing detection's header
