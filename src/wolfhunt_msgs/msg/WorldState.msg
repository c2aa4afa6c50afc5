# The state of the simulated world after one control step.

std_msgs/Header header          # stamp: sim time of this state; frame_id: "map"
uint64 step                     # control step index, 0 = initial state
uint32 iteration                # decision iteration this step belongs to (0-based)
bool decision                   # true on the first control step of an iteration: roles and virtual targets are recomputed
string[] robot_names            # names of all hunter robots, e.g. "robot_1"
geometry_msgs/Pose[] robot_poses  # pose of each robot, map frame, distance units; same order as robot_names
bool[] robot_active             # false for a robot the world stopped waiting for; same order as robot_names
geometry_msgs/Pose target_pose  # pose of the prey (target), map frame, distance units
bool finished                   # true when the hunt ended; no more steps follow
