"""The ROS-free hunting core: configuration, WSA roles, APF, world, headless loop."""
