"""Fixtures for tests that run real ROS 2 graphs (rclpy, Fast DDS) in the test process.

``ros_context``
    An initialised :class:`rclpy.context.Context` of the test's own, on a ROS domain no
    other test on the machine uses, with localhost-only discovery over UDP; shut down after
    the test, whatever happens.
``ros_executor``
    A :class:`~rclpy.executors.SingleThreadedExecutor` on ``ros_context``.
``ros_node``
    A factory ``ros_node(name, **kwargs)`` of :class:`~rclpy.node.Node` objects on
    ``ros_context``; every node it made is destroyed after the test.

Spin with :func:`ros_testing.spin_until` (bounded), never with an unbounded ``spin()``.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import Any

import pytest
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from ros_testing import apply_isolation_env, isolated_context, reserved_domain_id

apply_isolation_env()


@pytest.fixture
def ros_context() -> Iterator[Context]:
    """Give the test its own initialised rclpy context on an isolated ROS domain."""
    with reserved_domain_id() as domain_id, isolated_context(domain_id) as context:
        yield context


@pytest.fixture
def ros_executor(ros_context: Context) -> Iterator[SingleThreadedExecutor]:
    """Give the test a single-threaded executor on its context."""
    executor = SingleThreadedExecutor(context=ros_context)
    try:
        yield executor
    finally:
        executor.shutdown(timeout_sec=5.0)


@pytest.fixture
def ros_node(ros_context: Context) -> Iterator[Callable[..., Node]]:
    """Give the test a factory of nodes on its context; they are destroyed afterwards."""
    nodes: list[Node] = []

    def make(name: str, **kwargs: Any) -> Node:
        node = Node(name, context=ros_context, **kwargs)
        nodes.append(node)
        return node

    try:
        yield make
    finally:
        for node in reversed(nodes):
            node.destroy_node()
