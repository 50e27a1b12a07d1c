# One detected object in 3D.
std_msgs/Header header
ObjectHypothesisWithPose[] results   # class guesses, any number
BoundingBox3D bbox                   # the object's extent
string id                            # a tracker's identity for the object, empty when untracked
