"""The ROS-free hunting core: scenario, WSA roles, APF, drives, prey, world, headless loop.

It imports the standard library, NumPy and PyYAML only: no ROS and no other room of the
package, so that the algorithm runs and is tested wherever NumPy does. Its modules import
one another only from the bottom up (``types`` and ``schema`` below, ``engine``'s headless
loop near the top); ``test/meta/test_layers.py`` holds the order.
"""
