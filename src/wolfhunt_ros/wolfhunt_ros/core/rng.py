"""Per-agent random streams derived from the run's seed and the agent's name.

Each robot and the prey draw from their own stream, a PCG64 generator seeded with
``SeedSequence([seed, crc32(name)])``. A hunter process in the node graph therefore draws
exactly the numbers the headless simulator draws for the same robot, whatever the other
processes do. The robots' streams are also *counter-addressed*: every decision consumes the
same number of draws whatever the robot's role, so the draws of iteration ``i`` can be
reached directly (a restarted hunter jumps to the current iteration).
"""

from __future__ import annotations

import zlib

import numpy as np

DRAWS_PER_DECISION = 2
"""Uniform draws a robot consumes at every decision, whatever its role."""


def agent_generator(seed: int, name: str) -> np.random.Generator:
    """The generator of agent ``name`` for run ``seed``."""
    key = zlib.crc32(name.encode("utf-8"))
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence([seed, key])))


class DecisionStream:
    """A robot's decision draws: two uniforms in ``[0, 1)`` per iteration."""

    def __init__(self, seed: int, name: str) -> None:
        self._seed = seed
        self._name = name
        self._generator = agent_generator(seed, name)
        self._next_iteration = 0

    def draws(self, iteration: int) -> tuple[float, float]:
        """The two uniforms of ``iteration`` (any order of calls gives the same values)."""
        if iteration < 0:
            raise ValueError(f"iteration must be >= 0, got {iteration}")
        if iteration < self._next_iteration:
            self._generator = agent_generator(self._seed, self._name)
            self._next_iteration = 0
        if iteration > self._next_iteration:
            skipped = (iteration - self._next_iteration) * DRAWS_PER_DECISION
            bit_generator = self._generator.bit_generator
            assert isinstance(bit_generator, np.random.PCG64)
            bit_generator.advance(skipped)
        first, second = self._generator.random(DRAWS_PER_DECISION).tolist()
        self._next_iteration = iteration + 1
        return first, second
