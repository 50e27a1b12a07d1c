# A visible region: remembered objects sharing a region class, and how it ranks for the target.
string label                  # region class, e.g. "kitchen"
float32 probability           # mean probability its objects give the class
geometry_msgs/Point centroid  # map frame
float32 score                 # cosine similarity of the class embedding with the target's
string[] evidence             # classes of the objects it was estimated from
