"""The graph's contract: what every node, tool and user of the ROS graph agrees on.

The topics (names, types, QoS: :mod:`.topics`), the conversions between the core's values
and the messages (:mod:`.convert`), the checks of every message a node takes in
(:mod:`.validate`), the live view's markers (:mod:`.markers`), every node's parameters
(:mod:`.params`) and what the nodes share to subscribe to poses and run (:mod:`.support`).
It may import the core, ROS and the messages; never ``nodes/``, ``tools/``, ``launch/`` or
``study/``, which all build on it.
"""
