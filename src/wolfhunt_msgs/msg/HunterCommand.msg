# A hunter's answer to one WorldState: the velocity it commands and why.

std_msgs/Header header          # stamp: sim time of the answered WorldState; frame_id: "map"
string robot                    # name of the commanding robot, e.g. "robot_1"
uint64 step                     # the WorldState step this command answers
geometry_msgs/Twist cmd_vel     # commanded velocity, distance units/s (linear) and rad/s (angular), map frame
geometry_msgs/Point virtual_target  # the virtual target the robot steers to, map frame, distance units
uint8 role                      # the robot's role (RoleAssignment LEADER/FOLLOWER/ANTAGONIST)
uint8 behaviour                 # the robot's behaviour (RoleAssignment BEHAVIOUR_* constants)
