"""The sensitivity study of the paper's free parameters: ``docs/sensitivity.md``.

``wolfhunt-experiments --preset sensitivity`` sweeps each free parameter of the paper
(:data:`PARAMETERS`) alone around its default, and the pairs that interact
(:data:`PAIRS`) on a grid, on the paper's scene and on random scenes, with the ``paper``
strategy; ``no-antagonists`` runs once per scene kind, unswept, as the baseline of the
antagonist. :func:`write_page` writes the page, every statement computed from the numbers:

* Δ, a point against the default point of its study: the paired difference, run by run
  (same scene, same seed), of the iterations a run took (an uncaptured run counts as its
  iteration limit), with its 95% Student's t interval; *detectable* when the interval
  excludes 0.
* A capture rate differs detectably from another when their 95% Wilson intervals do not
  overlap.
* A parameter *matters* on a kind of scene when some point's Δ is detectable and at least
  :data:`MATTERS` of the default's mean iterations, or its capture rate differs detectably;
  it *matters little* when some Δ is detectable but smaller; else no effect is detectable.
* The *best* point of a study is the one of fewest mean iterations among those without a
  collision whose capture rate is not detectably below the default's. The default is *the
  best* when no such point is detectably faster, *near the best* when the best is faster by
  less than :data:`MATTERS` of its mean iterations, else *safe, not the best*.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from ..core.scenario import PARAM_SECTIONS
from ..core.schema import params_of
from .runs import Rows, RunRow
from .stats import RunKey, iterations_by_run, paired
from .sweep import Axis

SEEDS = 100
"""Seeds of the paper's scene, and random scenes, per grid point."""
RANDOM_ROBOTS = (4, 8)
RANDOM_OBSTACLES = (6, 12)
STRATEGY = "paper"
BASELINE = "no-antagonists"
SCENES = {"paper": "the paper's scene", "random": "random scenes"}
MATTERS = 0.10
"""A change of mean iterations below this fraction of the default's counts as little."""
ANTAGONIST_FIELDS = ("wsa.antagonism", "wsa.directions", "wsa.sector_low",
                     "wsa.sector_high")
"""The fields only the antagonists use: ``no-antagonists`` runs the same at every value."""


@dataclass(frozen=True)
class Study:
    """One sweep of the study: a parameter alone, or a pair on a grid."""

    name: str
    axes: tuple[Axis, ...]

    @property
    def fields(self) -> list[str]:
        """The swept fields."""
        return [field for field, _ in self.axes]


PARAMETERS: tuple[Axis, ...] = (
    ("apf.attraction", (0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 5.0)),
    ("apf.repulsion", (0.1, 0.25, 0.5, 1.0, 2.0, 4.0)),
    ("apf.obstacle_influence", (0.3, 0.5, 1.0, 1.5, 2.0, 3.0)),
    ("apf.robot_influence", (0.2, 0.4, 0.8, 1.2, 1.6, 2.4)),
    ("wsa.convergence", (0.0, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0)),
    ("wsa.step_factor", (0.01, 0.02, 0.035, 0.05, 0.075, 0.1, 0.2)),
    ("wsa.directions", (4, 6, 8, 12, 16, 24, 36)),
    ("wsa.sector_low", (1, 2, 3, 4, 6)),
    ("wsa.sector_high", (1, 2, 3, 4, 6)),
    ("wsa.antagonism", (1.0, 1.25, 1.5, 1.75, 2.0)),
)
"""The paper's free parameters (ξ, K_rep, ρo, ρr, σ, S, ψ, l1, l2, λ), each around its
default; λ only up to 2, N/2 for the 4 robots of the paper's scene."""
PAIRS: tuple[tuple[Axis, Axis], ...] = (
    (("wsa.step_factor", (0.02, 0.035, 0.05, 0.075, 0.1)),
     ("wsa.convergence", (0.0, 0.15, 0.3, 0.5, 0.7))),
    (("apf.repulsion", (0.1, 0.25, 0.5, 1.0, 2.0)),
     ("apf.obstacle_influence", (0.5, 0.75, 1.0, 1.5, 2.0))),
)
"""The pairs that interact: S with σ (how far a step goes, and where followers stop
summoning), K_rep with ρo (how hard, and from how far, an obstacle pushes)."""


def _key(field: str) -> str:
    return field.rpartition(".")[2]


STUDIES: tuple[Study, ...] = (
    *(Study(_key(field), ((field, values),)) for field, values in PARAMETERS),
    *(Study("-".join(_key(f) for f, _ in pair), pair) for pair in PAIRS),
)


def set_name(scene: str, study: str) -> str:
    """The name of the set of a study (or of the baseline) on a kind of scene."""
    return f"{scene}-{study}"


def symbol(field: str) -> str:
    """The paper's symbol of a field (its own name if it has none)."""
    section, _, key = field.rpartition(".")
    for spec in params_of(PARAM_SECTIONS[section]):
        if spec.name == key and spec.symbol:
            return spec.symbol
    return key


# --- The numbers of one study on one kind of scene ----------------------------------------

@dataclass(eq=False)
class Point:
    """A grid point of a study on one kind of scene: its group and its runs."""

    values: tuple[Any, ...]
    group: dict[str, Any]
    runs: dict[RunKey, float]
    delta: tuple[float, float, float, int] | None = None

    def label(self, fields: Sequence[str]) -> str:
        """``σ=0.3`` or ``S=0.05, σ=0.3``."""
        return ", ".join(f"{symbol(f)}={v:g}" if isinstance(v, (int, float)) else
                         f"{symbol(f)}={v}" for f, v in zip(fields, self.values, strict=True))

    @property
    def mean(self) -> float:
        """Mean iterations, an uncaptured run counting as its limit."""
        return float(self.group["mean_iterations"])

    @property
    def safe(self) -> bool:
        """No contact in any run."""
        return int(self.group["runs_with_collisions"]) == 0

    def faster(self) -> bool:
        """Detectably fewer iterations than the default."""
        return self.delta is not None and self.delta[2] < 0

    def slower(self) -> bool:
        """Detectably more iterations than the default."""
        return self.delta is not None and self.delta[1] > 0


def rate_differs(a: dict[str, Any], b: dict[str, Any]) -> bool:
    """The two capture rates' 95% Wilson intervals do not overlap."""
    return a["capture_rate_ci95"][1] < b["capture_rate_ci95"][0] or \
        b["capture_rate_ci95"][1] < a["capture_rate_ci95"][0]


def rate_below(a: dict[str, Any], b: dict[str, Any]) -> bool:
    """``a``'s capture rate is detectably below ``b``'s."""
    return a["capture_rate_ci95"][1] < b["capture_rate_ci95"][0]



def _events(g: dict[str, Any]) -> str:
    count = g["collisions"]
    return (f"{count} contact event{'' if count == 1 else 's'} in "
            f"{g['runs_with_collisions']} of {g['runs']} runs")


@dataclass(eq=False)
class Result:
    """A study on one kind of scene: its points in grid order and its default point."""

    study: Study
    scene: str
    spec: dict[str, Any]
    points: list[Point]
    default: Point | None

    def matters(self) -> tuple[str, Point | None]:
        """``matters``, ``matters little`` or ``no effect detectable``, and where.

        The point is that of the largest detectable effect: the largest |Δ|, or else a
        capture rate that differs.
        """
        if self.default is None:
            return "no default point", None
        detectable = [p for p in self.points if p.faster() or p.slower()]
        rates = [p for p in self.points if rate_differs(p.group, self.default.group)]
        largest = max(detectable, key=lambda p: abs(p.delta[0]) if p.delta else 0.0,
                      default=None)
        big = largest is not None and largest.delta is not None and \
            abs(largest.delta[0]) >= MATTERS * self.default.mean
        if big or rates:
            return "matters", largest if big or not rates else \
                min(rates, key=lambda p: p.group["capture_rate"])
        if largest is not None:
            return "matters little", largest
        return "no effect detectable", None

    def best(self) -> Point | None:
        """The fastest safe point whose capture rate is not detectably below the default's."""
        if self.default is None:
            return None
        default = self.default
        allowed = [p for p in self.points if p.safe and not rate_below(p.group, default.group)]
        return min(allowed, key=lambda p: p.mean, default=None)

    def standing(self) -> str:
        """Where the default stands.

        ``no default``, ``collides``, ``best``, ``near`` (the best is faster by less than
        :data:`MATTERS`) or ``not the best``.
        """
        default, best = self.default, self.best()
        if default is None:
            return "no default"
        if not default.safe:
            return "collides"
        if best is None or best is default or not best.faster() or best.delta is None:
            return "best"
        return "near" if -best.delta[0] < MATTERS * default.mean else "not the best"

    def default_verdict(self) -> str:
        """:meth:`standing` in words, with the best point's gain."""
        standing, default, best = self.standing(), self.default, self.best()
        if standing == "no default" or default is None:
            return "no default point in the sweep"
        if standing == "collides":
            return f"**the default collides** ({_events(default.group)})"
        if standing == "best" or best is None or best.delta is None:
            return "the best: no safe value is detectably faster"
        gain = -best.delta[0]
        text = (f"{best.label(self.study.fields)} is {gain:.2f} iterations faster (95% CI "
                f"{-best.delta[2]:.2f} to {-best.delta[1]:.2f}, "
                f"{100 * gain / default.mean:.0f}% of the default's {default.mean:.1f})")
        return f"near the best: {text}" if standing == "near" else \
            f"safe, **not the best**: {text}"

    def unsafe_speedups(self) -> list[Point]:
        """Points detectably faster than the default that have collisions."""
        return [p for p in self.points if p.faster() and not p.safe]


def _by_point(rows: Rows, set_name: str, strategy: str, fields: Sequence[str]
              ) -> dict[tuple[Any, ...], list[RunRow]]:
    found: dict[tuple[Any, ...], list[RunRow]] = {}
    for r in rows:
        if r.set == set_name and r.strategy == strategy:
            found.setdefault(tuple(r.point[f] for f in fields), []).append(r)
    return found


def results(summary: dict[str, Any], rows: Rows) -> list[Result]:
    """Every study on every kind of scene that the experiment ran."""
    specs = {s["name"]: s for s in summary["sets"]}
    out = []
    for study in STUDIES:
        for scene in SCENES:
            spec = specs.get(set_name(scene, study.name))
            if spec is None:
                continue
            fields = study.fields
            by_point = _by_point(rows, spec["name"], STRATEGY, fields)
            groups = [g for g in summary["groups"]
                      if g["set"] == spec["name"] and g["strategy"] == STRATEGY]
            points = [Point(values, g, iterations_by_run(by_point[values]))
                      for g in groups
                      for values in [tuple(g["point"][f] for f in fields)]]
            base = tuple(a["base"] for a in spec["sweep"])
            default = next((p for p in points if p.values == base), None)
            if default is not None:
                for p in points:
                    p.delta = paired(p.runs, default.runs)
            out.append(Result(study, scene, spec, points, default))
    return out


# --- The page ---------------------------------------------------------------------------


