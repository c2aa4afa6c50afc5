# Progress and outcome of the hunt.

# States (values of `state`).
uint8 RUNNING=0          # the hunt goes on
uint8 CAPTURED=1         # the prey was captured
uint8 ITERATION_LIMIT=2  # the hunt stopped at the iteration limit without a capture
uint8 ABORTED=3          # the hunt was stopped for another reason (e.g. a robot stopped answering)

std_msgs/Header header            # stamp: sim time of this status; frame_id: "map"
uint8 state                       # one of the state constants above
uint32 iteration                  # current decision iteration (0-based)
uint64 step                       # current control step
bool captured                     # true once the prey has been captured
int32 capture_iteration           # iteration at which the prey was captured, -1 if none
geometry_msgs/Point capture_position  # prey position at capture, map frame, distance units (zero if none)
string leader                     # name of the current leader robot ("" if none)
string[] encircling               # names of the robots within the capture radius of the prey
float64 best_cost                 # distance from the closest robot to the prey, distance units
