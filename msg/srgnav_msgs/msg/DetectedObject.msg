# One detected object.
string label                  # object class, an mpcat40 name such as "chair"
float32 confidence            # detector confidence in 0..1; negative when unknown
geometry_msgs/Point position  # in the array's header frame (map, or the robot frame)
string id                     # tracker id, empty when none
