# A heartbeat of one side of a bond (bond_core's layout, ROS 2 Jazzy): Nav2's lifecycle manager
# and the nodes it manages each send these on /bond and watch for the other's.
std_msgs/Header header
string id                  # the bond's name: the managed node's name
string instance_id         # this side's own id, different from the other side's
bool active                # false: this side is breaking the bond

# each side's timing, sent so that mismatches show
float32 heartbeat_timeout
float32 heartbeat_period
