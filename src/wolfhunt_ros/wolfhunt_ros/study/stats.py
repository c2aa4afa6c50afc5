"""The statistics the pages share: t intervals, paired differences of two strategies' runs."""

from __future__ import annotations

import math
from collections.abc import Mapping

from .runs import Rows

RunKey = tuple[str, int]
"""A run's scenario and seed: what pairs the runs of two groups."""


def iterations_by_run(rows: Rows) -> dict[RunKey, float]:
    """The iterations of each run, by its :data:`RunKey`."""
    return {(r.scenario, r.seed): float(r.iterations) for r in rows}


def t_within(t: float, df: int) -> float:
    """``P(|T| <= t)`` for Student's ``T`` with ``df`` degrees of freedom.

    Abramowitz & Stegun 26.7.3-4, exact for whole ``df``: with ``θ = atan(t/√df)``,
    ``(2/π)(θ + sin θ cos θ (1 + 2/3 cos²θ + (2·4)/(3·5) cos⁴θ + ...))`` for odd ``df``
    (the sum to the power ``df - 3``; ``2θ/π`` for 1), ``sin θ (1 + 1/2 cos²θ +
    (1·3)/(2·4) cos⁴θ + ...)`` for even ``df`` (to the power ``df - 2``).
    """
    theta = math.atan(t / math.sqrt(df))
    c2 = math.cos(theta) ** 2
    odd = df % 2 == 1
    term = total = 1.0
    for k in range(1, (df - 1) // 2 if odd else df // 2):
        term *= c2 * (2 * k if odd else 2 * k - 1) / (2 * k + 1 if odd else 2 * k)
        total += term
    if odd:
        tail = math.sin(theta) * math.cos(theta) * total if df > 1 else 0.0
        return 2.0 / math.pi * (theta + tail)
    return math.sin(theta) * total


def t_quantile(confidence: float, df: int) -> float:
    """The ``t`` with ``P(|T| <= t) = confidence`` (two-sided), by bisection of :func:`t_within`.

    E.g. 12.706 for ``df = 1``, 4.303 for 2, 2.228 for 10, 1.984 for 100 at 95%.
    """
    low, high = 0.0, 1.0
    while t_within(high, df) < confidence:
        high *= 2.0
    for _ in range(100):
        middle = 0.5 * (low + high)
        low, high = (middle, high) if t_within(middle, df) < confidence else (low, middle)
    return 0.5 * (low + high)


def paired_difference(rows: Rows, set_name: str, first: str, second: str
                      ) -> tuple[float, float, float, int] | None:
    """Mean of ``iterations(first) - iterations(second)`` over paired runs: :func:`paired`."""
    return paired_runs(rows, (set_name, first), (set_name, second))


def paired_runs(rows: Rows, first: tuple[str, str], second: tuple[str, str]
                ) -> tuple[float, float, float, int] | None:
    """:func:`paired` of two ``(set, strategy)`` groups of the same runs (scene, seed)."""
    def by_run(group: tuple[str, str]) -> dict[RunKey, float]:
        return iterations_by_run([r for r in rows if (r.set, r.strategy) == group])

    return paired(by_run(first), by_run(second))


def paired(a: Mapping[RunKey, float], b: Mapping[RunKey, float]
           ) -> tuple[float, float, float, int] | None:
    """Mean of ``a - b`` over the runs both have, its 95% interval, and n.

    The interval is Student's: ``mean ± t(0.95, n - 1) s/√n``.
    """
    keys = sorted(a.keys() & b.keys())
    if len(keys) < 2:
        return None
    diffs = [a[k] - b[k] for k in keys]
    mean = sum(diffs) / len(diffs)
    sd = math.sqrt(sum((d - mean) ** 2 for d in diffs) / (len(diffs) - 1))
    half = t_quantile(0.95, len(diffs) - 1) * sd / math.sqrt(len(diffs))
    return (mean, mean - half, mean + half, len(diffs))
