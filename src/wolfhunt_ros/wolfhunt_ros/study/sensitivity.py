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

import shutil
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..core.config import PARAM_SECTIONS
from ..core.io import write_text
from ..core.schema import params_of
from .report import (
    Figures,
    Rows,
    RunKey,
    group_table,
    iterations_by_run,
    paired,
    sweep_figure_stem,
)
from .report import where as where_run
from .runs import RunRow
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

def _ci(delta: tuple[float, float, float, int] | None) -> str:
    if delta is None:
        return "-"
    mean, low, high, _ = delta
    return f"{mean:+.2f} ({low:+.2f} to {high:+.2f})"


def _pct(value: float) -> str:
    return f"{100 * value:.1f}%"


def _rate(g: dict[str, Any]) -> str:
    low, high = g["capture_rate_ci95"]
    return f"{_pct(g['capture_rate'])} ({_pct(low)}-{_pct(high)})"


def _median(g: dict[str, Any]) -> str:
    if g["capture_iteration_median"] is None:
        return "-"
    ci = g["capture_iteration_median_ci95"]
    return f"{g['capture_iteration_median']:g}" + (f" ({ci[0]:g}-{ci[1]:g})" if ci else "")


def _clearance(value: float | None) -> str:
    return "-" if value is None else f"{value:.3f}"


def point_table(result: Result) -> list[str]:
    """A study's points on one kind of scene, a line each."""
    fields = result.study.fields
    lines = [f"| {' | '.join(symbol(f) for f in fields)} | runs | capture rate (95% CI) "
             "| median capture iteration (95% CI) | mean iterations | Δ vs default (95% CI) "
             "| collisions (runs with) | min obstacle clearance | min robot separation |",
             "| --- " * (len(fields) + 8) + "|"]
    for p in result.points:
        g = p.group
        mark = " (default)" if p is result.default else ""
        values = " | ".join(f"{v}" for v in p.values)
        lines.append(f"| {values}{mark} | {g['runs']} | {_rate(g)} | {_median(g)} "
                     f"| {p.mean:.1f} | {_ci(p.delta) if p is not result.default else '0'} "
                     f"| {g['collisions']} ({g['runs_with_collisions']}) "
                     f"| {_clearance(g['min_obstacle_clearance'])} "
                     f"| {_clearance(g['min_robot_separation'])} |")
    return lines


def _effect(result: Result) -> str:
    verdict, point = result.matters()
    if point is None or result.default is None:
        return verdict
    fields = result.study.fields
    parts = []
    if point.delta is not None and (point.faster() or point.slower()):
        parts.append(f"Δ {point.delta[0]:+.1f} iterations at {point.label(fields)} "
                     f"({100 * point.delta[0] / result.default.mean:+.0f}%)")
    lowest = min(result.points, key=lambda p: p.group["capture_rate"])
    if rate_differs(lowest.group, result.default.group):
        parts.append(f"capture rate {_pct(lowest.group['capture_rate'])} at "
                     f"{lowest.label(fields)} (default "
                     f"{_pct(result.default.group['capture_rate'])})")
    return f"{verdict}: {'; '.join(parts)}" if parts else verdict


def verdict_table(found: Sequence[Result]) -> list[str]:
    """A line per one-parameter study: what it changes on each kind of scene."""
    lines = ["| parameter | field | default | values swept | scene | effect | the default is |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    for r in found:
        if len(r.study.axes) != 1:
            continue
        (field, values), = r.study.axes
        base = r.spec["sweep"][0]["base"]
        lines.append(f"| {symbol(field)} | `{field}` | {base:g} | "
                     f"{', '.join(f'{v:g}' for v in values)} | {SCENES[r.scene]} "
                     f"| {_effect(r)} | {r.default_verdict()} |")
    return lines


def ranking(found: Sequence[Result]) -> list[str]:
    """The one-parameter studies ranked by their largest detectable |Δ|.

    In % of the default's mean iterations, over both kinds of scene.
    """
    scored = []
    for r in found:
        if len(r.study.axes) != 1 or r.default is None:
            continue
        deltas = [abs(p.delta[0]) for p in r.points
                  if p.delta is not None and (p.faster() or p.slower())]
        scored.append((max(deltas, default=0.0) / r.default.mean, r))
    by_field: dict[str, list[tuple[float, Result]]] = {}
    for score, r in scored:
        by_field.setdefault(r.study.fields[0], []).append((score, r))
    order = sorted(by_field.items(), key=lambda item: -max(s for s, _ in item[1]))
    lines = []
    for i, (field, entries) in enumerate(order, start=1):
        parts = [f"{100 * s:.0f}% on {SCENES[r.scene]} ({r.matters()[0]})" for s, r in entries]
        lines.append(f"{i}. {symbol(field)} (`{field}`): {', '.join(parts)}")
    return lines


def _events(g: dict[str, Any]) -> str:
    count = g["collisions"]
    return (f"{count} contact event{'' if count == 1 else 's'} in "
            f"{g['runs_with_collisions']} of {g['runs']} runs")


def safety(found: Sequence[Result]) -> list[str]:
    """Collisions: every point that had any, and the faster points that pay with them."""
    lines = []
    for r in found:
        fields = r.study.fields
        for p in r.unsafe_speedups():
            lines.append(f"- **speed for safety**: {r.spec['name']}, {p.label(fields)}: "
                         f"Δ {_ci(p.delta)} iterations, but {_events(p.group)}.")
    hits = [(r, p) for r in found for p in r.points if not p.safe]
    for r, p in hits:
        g = p.group
        lines.append(f"- {r.spec['name']}, {p.label(r.study.fields)}: {_events(g)}, smallest "
                     f"obstacle clearance {_clearance(g['min_obstacle_clearance'])}, robot "
                     f"separation {_clearance(g['min_robot_separation'])} (negative: two "
                     "robots' bodies overlap).")
    runs = sum(p.group["runs"] for r in found for p in r.points)
    clearances = [(p.group["min_obstacle_clearance"], r, p) for r in found for p in r.points
                  if p.group["min_obstacle_clearance"] is not None]
    if not hits:
        lines.append(f"- No contact in any of the {runs} runs of the sweeps.")
    if clearances:
        value, r, p = min(clearances, key=lambda c: c[0])
        lines.append(f"- The smallest obstacle clearance of all the sweeps: {value:.3f} "
                     f"({r.spec['name']}, {p.label(r.study.fields)}; negative: inside an "
                     "obstacle).")
    return lines


def _verdict(delta: tuple[float, float, float, int] | None) -> str:
    if delta is None:
        return "-"
    word = " **helps**" if delta[2] < 0 else " **hurts**" if delta[1] > 0 else ""
    return _ci(delta) + word


Comparison = tuple[Result, Point, tuple[float, float, float, int] | None]


def antagonist_comparisons(found: Sequence[Result], rows: Rows) -> list[Comparison]:
    """Each point of the antagonist's parameters against ``no-antagonists``, paired."""
    baselines = {scene: iterations_by_run([r for r in rows
                                           if r.set == set_name(scene, BASELINE)
                                           and r.strategy == BASELINE])
                 for scene in SCENES}
    return [(r, p, paired(p.runs, baselines[r.scene])) for field in ANTAGONIST_FIELDS
            for r in found if r.study.fields == [field] and baselines[r.scene]
            for p in r.points]


def antagonist(found: Sequence[Result], rows: Rows) -> list[str]:
    """``paper`` against ``no-antagonists`` on the same runs, per antagonist parameter.

    What helps and what hurts, then a table per parameter: its values, the kinds of scene.
    """
    comparisons = antagonist_comparisons(found, rows)
    tables: list[str] = []
    helps: list[str] = []
    hurts: list[str] = []
    at_default: list[str] = []
    for field in ANTAGONIST_FIELDS:
        mine = list(dict.fromkeys(r for r, _, _ in comparisons if r.study.fields == [field]))
        if not mine:
            continue
        values = mine[0].study.axes[0][1]
        deltas = {(r.scene, p.values[0]): (p, delta) for r, p, delta in comparisons
                  if r in mine}
        tables += [f"{symbol(field)} (`{field}`):", "",
                   f"| {symbol(field)} | " + " | ".join(SCENES[r.scene] for r in mine) + " |",
                   "| --- " * (len(mine) + 1) + "|"]
        for value in values:
            default = any(deltas[(r.scene, value)][0] is r.default for r in mine
                          if (r.scene, value) in deltas)
            cells = [_verdict(deltas[(r.scene, value)][1]) if (r.scene, value) in deltas
                     else "-" for r in mine]
            tables.append(f"| {value:g}{' (default)' if default else ''} | "
                          + " | ".join(cells) + " |")
        tables.append("")
        for r in mine:
            for p in r.points:
                delta = deltas[(r.scene, p.values[0])][1]
                if delta is None:
                    continue
                where = f"{symbol(field)}={p.values[0]:g} on {SCENES[r.scene]} ({_ci(delta)})"
                if delta[2] < 0:
                    helps.append(where)
                elif delta[1] > 0:
                    hurts.append(where)
                if p is r.default and field == ANTAGONIST_FIELDS[0]:
                    at_default.append(f"{SCENES[r.scene]} {_verdict(delta)}")
    nowhere = "no value swept, on either kind of scene"
    return [f"- At the defaults: {'; '.join(at_default) or '-'} (**helps**, **hurts**: "
            "detectable; no marker: no difference detectable).",
            f"- The antagonists help at: {'; '.join(helps) or nowhere}.",
            f"- They hurt at: {'; '.join(hurts) or nowhere}.", "", *tables]


def _interaction(result: Result) -> list[str]:
    """The change over the first field's range at each value of the second, paired.

    And whether it differs between the second field's ends: the interaction contrast.
    """
    (first, first_values), (second, second_values) = result.study.axes
    at = {p.values: p for p in result.points}
    low, high = first_values[0], first_values[-1]

    def change(b: Any) -> dict[RunKey, float]:
        if (low, b) not in at or (high, b) not in at:
            return {}
        a, c = at[(high, b)].runs, at[(low, b)].runs
        return {k: a[k] - c[k] for k in a.keys() & c.keys()}

    changes = {b: change(b) for b in second_values}
    parts = [f"{_ci(paired(runs, dict.fromkeys(runs, 0.0)))} at {symbol(second)}={b:g}"
             for b, runs in changes.items()]
    contrast = paired(changes[second_values[-1]], changes[second_values[0]])
    if contrast is None:
        verdict = "not measurable"
    elif contrast[1] > 0 or contrast[2] < 0:
        verdict = "detectable: they interact"
    else:
        verdict = "not detectable"
    return [f"- From {symbol(first)}={low:g} to {symbol(first)}={high:g} the mean "
            f"iterations change by {', '.join(parts)}.",
            f"- The interaction (that change at {symbol(second)}={second_values[-1]:g} less "
            f"at {symbol(second)}={second_values[0]:g}): {_ci(contrast)}, {verdict}."]


def pair_lines(result: Result) -> list[str]:
    """A pair's grid on one kind of scene: its mean iterations, the default, interaction."""
    (first, first_values), (second, second_values) = result.study.axes
    at = {p.values: p for p in result.points}
    lines = [f"Mean iterations ({symbol(first)} down, {symbol(second)} across; "
             "* has a collision):", "",
             f"| {symbol(first)} \\ {symbol(second)} | "
             + " | ".join(f"{v:g}" for v in second_values) + " |",
             "| --- " * (len(second_values) + 1) + "|"]
    for a in first_values:
        cells = []
        for b in second_values:
            p = at.get((a, b))
            cells.append("-" if p is None else f"{p.mean:.1f}{'' if p.safe else '*'}"
                         + (" (default)" if p is result.default else ""))
        lines.append(f"| {a:g} | " + " | ".join(cells) + " |")
    lines += ["", f"- The default: {result.default_verdict()}.", *_interaction(result)]
    return lines


def in_short(found: Sequence[Result], rows: Rows) -> list[str]:
    """The page's answers in a few lines, from the same rules as the sections below."""
    by_field: dict[str, list[Result]] = {}
    for r in found:
        if len(r.study.axes) == 1:
            by_field.setdefault(r.study.fields[0], []).append(r)
    everywhere, somewhere, nowhere = [], [], []
    for field, mine in by_field.items():
        where = [r for r in mine if r.matters()[0] == "matters"]
        if len(where) == len(mine):
            everywhere.append(symbol(field))
        elif where:
            somewhere.append(f"{symbol(field)} (on {', '.join(SCENES[r.scene] for r in where)})")
        else:
            nowhere.append(symbol(field))
    not_best = [f"{symbol(r.study.fields[0])} on {SCENES[r.scene]} ({best.label(r.study.fields)})"
                for r in found if len(r.study.axes) == 1 and r.standing() == "not the best"
                for best in [r.best()] if best is not None]
    unsafe = [f"{p.label(r.study.fields)} on {SCENES[r.scene]}" for r in found
              for p in r.unsafe_speedups()]
    comparisons = antagonist_comparisons(found, rows)
    helps = [f"{p.label(r.study.fields)} on {SCENES[r.scene]}" for r, p, d in comparisons
             if d is not None and d[2] < 0]
    hurts = len([d for _, _, d in comparisons if d is not None and d[1] > 0])
    none = "none"
    return [
        f"- **Matter** (a change of at least {100 * MATTERS:.0f}%, or of the capture rate) "
        f"on both kinds of scene: {', '.join(everywhere) or none}; on one: "
        f"{', '.join(somewhere) or none}; no such effect: {', '.join(nowhere) or none}.",
        f"- **Defaults not the best** (a safe value at least {100 * MATTERS:.0f}% faster): "
        f"{'; '.join(not_best) or none}; every other default is the best or near it.",
        f"- **Faster but less safe** (detectably faster than the default, with a "
        f"collision): {'; '.join(unsafe) or none}.",
        f"- **The antagonist helps** (against `{BASELINE}`) at: {'; '.join(helps) or none}; "
        f"it hurts at {hurts} of the {len(comparisons)} (parameter, value, kind of scene) "
        "compared, the default point counted once per parameter.",
    ]


def caveats(found: Sequence[Result], rows: Rows) -> list[str]:
    """What the numbers cannot say, with the numbers of this run."""
    runs = sorted({p.group["runs"] for r in found for p in r.points})
    tests = sum(len(r.points) - 1 + (len(r.study.axes) == 2) for r in found) + \
        len(antagonist_comparisons(found, rows))
    missed = [r for r in rows if not r.captured]
    limits = sorted({r.iterations for r in missed})
    return [
        "- Each parameter was swept with the others at their defaults; the two pairs are "
        "the only interactions measured. Values outside the ranges swept are not covered.",
        f"- {', '.join(map(str, runs))} runs per point: an effect well under the widths of "
        "the intervals above is not detectable with this sample. The page makes "
        f"{tests} comparisons at 95% each: about {0.05 * tests:.0f} of them would come out "
        "detectable by chance alone where nothing changes, so a lone detectable difference "
        "near its interval's edge is weak evidence.",
        f"- An uncaptured run ({len(missed)} of {len(rows)}) counts as its iteration limit "
        f"({', '.join(map(str, limits)) or '-'}): the mean iterations of a setting that "
        "often fails are a lower bound of its mean time to capture.",
        "- λ was swept only up to 2 = N/2 for the paper's N = 4 robots, so that every "
        "random scene takes every value; with more robots larger λ are allowed.",
        "- Only the random-walk prey: the evasive prey (docs/results.md) may weigh the "
        "parameters differently.",
    ]


def scenes_line(summary: dict[str, Any]) -> str:
    """The scenes the study ran, from the baseline sets' descriptions."""
    specs = {s["name"]: s for s in summary["sets"]}
    parts = []
    for scene, text in SCENES.items():
        spec = specs.get(set_name(scene, BASELINE))
        if spec is None:
            continue
        seeds = f"{spec['first_seed']}-{spec['first_seed'] + spec['seeds'] - 1}"
        if spec["config"] is not None:
            parts.append(f"{text} (`{Path(spec['config']).name}`), seeds {seeds}")
        else:
            robots, obstacles = spec["robots"], spec["obstacles"]
            parts.append(f"{text} ({spec['size']:g} x {spec['size']:g}, {robots[0]}-"
                         f"{robots[1]} robots, {obstacles[0]}-{obstacles[1]} obstacles), "
                         f"scenes {seeds}")
    return "; ".join(parts)


def write_page(path: Path, summary: dict[str, Any], rows: Rows, figures: Figures) -> None:
    """Write ``docs/sensitivity.md`` and copy its figures into ``<path stem>/`` beside it."""
    folder = path.parent / path.stem
    folder.mkdir(parents=True, exist_ok=True)
    by_stem = {p.stem: p for _, p in figures}
    found = results(summary, rows)
    load = summary["load_average"]
    lines = [
        "# Sensitivity of the paper's free parameters", "",
        "Generated by `wolfhunt-experiments` from a fresh run; do not edit by hand. The "
        "command:", "", "```bash", summary["command"], "```", "",
        f"{summary['runs_done']} runs in {summary['wall_time_s']:.0f} s wall time on "
        f"{where_run(summary)}; load average (1 min) {load['start'][0]:.2f} at the start, "
        f"{load['end'][0]:.2f} at the end.", "",
        "## What was run", "",
        "The paper gives no values for its free parameters. Each was swept alone around our "
        "default (the others at theirs), and the pairs S × σ and K_rep × ρo on a grid:",
        "",
        f"- **Scenes**: {scenes_line(summary)}. Every grid point runs the same scenes and "
        "seeds.",
        f"- **Strategy** `{STRATEGY}` at every point; `{BASELINE}` once per kind of scene, "
        "unswept: λ, ψ, l1 and l2 act only through the antagonists, so it is the same run "
        "at every value of those.",
        "- **Δ**: a point against its study's default point, paired run by run (same scene, "
        "same seed), in iterations (an uncaptured run counts as its limit), 95% Student's t "
        "interval; *detectable* when the interval excludes 0. Negative: faster.",
        "- **Capture rate** with its 95% Wilson interval; **median capture iteration** over "
        "the captured runs with a distribution-free 95% interval (order statistics); "
        "**collisions**: contact events (a body entering an obstacle or another body).",
        f"- A parameter **matters** where some Δ is detectable and at least "
        f"{100 * MATTERS:.0f}% of the default's mean iterations, or a capture rate differs "
        "detectably (the Wilson intervals do not overlap); it **matters little** where a Δ "
        "is detectable but smaller. The **best** point is the fastest without a collision "
        "whose capture rate is not detectably below the default's; the default is *near "
        f"the best* when that is under {100 * MATTERS:.0f}% faster, else *not the best*.",
        "",
        "## In short", "", *in_short(found, rows), "",
        "## Which parameters matter, and where the defaults stand", "",
        *verdict_table(found), "",
        "Ranked by the largest detectable change of the mean iterations, in % of the "
        "default's:", "", *ranking(found), "",
        "## Safety: collisions", "",
        *safety(found), "",
        "## Does the antagonist help at some λ, ψ, l1 or l2?", "",
        f"`{STRATEGY}` at each value against `{BASELINE}` on the same scenes and seeds: "
        "Δ in iterations (95% CI); negative means the antagonists capture sooner.", "",
        *antagonist(found, rows),
        "## The pairs", "",
    ]
    for r in found:
        if len(r.study.axes) == 2:
            lines += [f"### {' × '.join(symbol(f) for f in r.study.fields)}, "
                      f"{SCENES[r.scene]}", "", *pair_lines(r), ""]
    for study in STUDIES:
        if len(study.axes) == 2:
            stem = sweep_figure_stem(study.fields)
            if stem in by_stem:
                shutil.copyfile(by_stem[stem], folder / by_stem[stem].name)
                lines += [f"![{' × '.join(symbol(f) for f in study.fields)}]"
                          f"({folder.name}/{by_stem[stem].name})", ""]
    lines += ["## Each parameter", ""]
    for study in STUDIES:
        if len(study.axes) != 1:
            continue
        field = study.fields[0]
        lines += [f"### {symbol(field)} (`{field}`)", ""]
        stem = sweep_figure_stem(study.fields)
        if stem in by_stem:
            shutil.copyfile(by_stem[stem], folder / by_stem[stem].name)
            lines += [f"![{symbol(field)}]({folder.name}/{by_stem[stem].name})", ""]
        for r in found:
            if r.study is study:
                lines += [f"{SCENES[r.scene]}:", "", *point_table(r), ""]
    lines += [f"### The baseline, `{BASELINE}`", ""]
    for scene, text in SCENES.items():
        mine = [g for g in summary["groups"] if g["set"] == set_name(scene, BASELINE)]
        if mine:
            lines += [f"{text}:", "", group_table(mine), ""]
    lines += ["## What these numbers cannot say", "", *caveats(found, rows)]
    write_text(path, "\n".join(lines).rstrip("\n") + "\n")
