"""The ROS-free hunting core: configuration, WSA roles, APF, world, headless loop.

Its modules import one another only from the bottom up (``types`` and ``geometry`` below,
``engine``'s headless loop near the top); ``test/meta/test_layers.py`` holds the order.
"""
