"""This folder's tests run ROS 2 graphs: the fixtures of ``ros_fixtures``."""

from ros_fixtures import ros_context, ros_executor, ros_node  # noqa: F401
