"""Wolf-pack hunting of a moving prey by a team of ROS 2 robots."""
