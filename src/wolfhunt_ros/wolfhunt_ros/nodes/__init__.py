"""The ROS 2 nodes: the world, the coordinator and the hunter, thin adapters around the core.

Each node declares its parameters, creates its endpoints from ``graph/``'s declarations,
and turns each message into a call of the core and the core's answer into messages;
:mod:`.inprocess` builds a whole graph in one process for tests and benchmarks. It may
import the core and ``graph/``; never ``tools/``, ``launch/`` or ``study/``.
"""
