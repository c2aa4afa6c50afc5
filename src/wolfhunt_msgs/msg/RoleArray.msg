# The roles of all robots, decided once per decision iteration.

std_msgs/Header header          # stamp: sim time of the decision; frame_id: "map"
uint32 iteration                # decision iteration these roles belong to (0-based)
uint64 step                     # control step of the world state the roles were computed from
string leader                   # name of the leader robot ("" if none)
RoleAssignment[] assignments    # one entry per robot, in the world's robot order
