# The navigator's current decision.
uint8 EXPLORING=0             # going to the chosen region
uint8 SEARCHING=1             # no unexplored region in view and no map: look around or explore
uint8 APPROACHING=2           # the target is seen: going to it
uint8 REACHED=3               # within the success distance of the target
uint8 GAVE_UP=4               # budget used up
uint8 IDLE=5                  # no target
uint8 FRONTIER=6              # no unexplored region in view: going to the cheapest reachable frontier of the map
uint8 EXHAUSTED=7             # no unexplored region in view and no reachable frontier: nothing left to explore

std_msgs/Header header
string target                 # object class sought
string region                 # region class of the goal (the target's class when approaching, empty for a frontier)
geometry_msgs/PoseStamped goal
RegionEstimate[] candidates   # unexplored candidate regions, best first
uint8 mode
bool look_around              # just arrived at an explored region: a turn on the spot shows the rest of it
string explanation            # one line saying why
