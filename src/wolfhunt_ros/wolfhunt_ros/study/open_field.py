"""The ``open`` preset and its page: encirclement where walls cannot help.

The scenes (:func:`~wolfhunt_ros.core.generate.open_scene`) put the prey at the centre of
a field whose walls it cannot reach in a run, the hunters on a ring of radius 4-12 around
it (``inside``: every angular gap below π, the prey inside their hull; ``outside``: the
hunters on one side). Per control step a run is watched (:class:`OpenFieldWatch`) for an
escape (the prey within the capture radius of a wall: never a capture) and for the prey
leaving the hunters' hull. The preset (:func:`open_preset`) crosses :data:`STRATEGIES`,
:data:`PREY`, :data:`RATIOS`, :data:`TEAMS` and both starts, :data:`SEEDS` seeds each; the
page (:func:`write_page`, ``docs/open.md``) has, per row, the capture rate by the paper's
rule with its interval, the median and p90 capture time, how often the prey left the hull,
and the capture times against ``hull``'s bound (eq. H5), and marks the targets.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from ..core.config import default_scenario_path, load_scenario
from ..core.generate import OPEN_RING, OPEN_STARTS
from ..core.geometry import wall_distance, widest_gap
from ..core.hull import capture_time_bound
from ..core.io import write_text
from ..core.scenario import DIFF_DRIVE, Scenario
from ..core.types import Array, Point
from ..core.world import World
from .outcomes import wilson
from .report import Figures, _pct, generated, sealing_robots
from .runs import Rows, RunRow

STRATEGIES = ("hull", "encircle", "voronoi", "pursuit", "paper")
PREY = ("gap", "maxmin", "voronoi", "evasive")
RATIOS = (0.8, 1.0, 1.2)
TEAMS = (4, 5, 6, 8)
SEEDS = 200
ITERATIONS = 60
"""The open field's iteration limit: 60 s, more than twice the bound (eq. H5) of the
slowest closing the preset has a bound for (ratio 0.8, a hunter 12 away: 26 s)."""
SPARSE = 6
"""Obstacles of the ``-obst`` sets' scenes (radius 0.5-1, within the hunters' ring:
``open_scene``); the other sets have none."""
OBSTACLE_PREY = PREY
OBSTACLE_RATIOS = (0.8, 1.0)
OBSTACLE_TEAMS = (4, 6)
OBSTACLE_STRATEGIES = ("hull", "encircle")
"""The ``inside`` sets run again among :data:`SPARSE` obstacles (``-obst``)."""
DIFF_PREY = ("gap", "maxmin")
DIFF_RATIOS = (0.8, 1.0)
DIFF_TEAMS = (4, 6)
"""The ``inside`` sets run again with diff-drive robots, ``hull`` alone (``-diff``)."""
TARGET_RATE = 0.95
"""``inside``, ratio 1.2, 6 hunters: the capture rate the target asks against each prey."""


def set_name(start: str, prey: str, ratio: float, robots: int, drive: str | None = None,
             obstacles: int = 0) -> str:
    """A set's name: ``open-inside-gap-1-4`` (start, prey, speed ratio, hunters).

    With ``-diff`` at the end for diff-drive robots, ``-obst`` for a scene with obstacles.
    """
    return (f"open-{start}-{prey}-{ratio:g}-{robots}" + ("-diff" if drive else "")
            + ("-obst" if obstacles else ""))


class OpenFieldWatch:
    """What a run's trace does not show, watched at every control step (one prey).

    ``escaped``: the prey came within the capture radius of a wall before it was caught;
    ``left_hull``: it was outside the robots' convex hull (an angular gap of π or more,
    :func:`~wolfhunt_ros.core.geometry.widest_gap`) at a control step after it had been
    inside it (the start counts).
    """

    def __init__(self, scenario: Scenario) -> None:
        self._scenario = scenario
        self.escaped = False
        self.left_hull = False
        self._inside = False
        self.observe(scenario.target.starts[0],
                     np.array([r.start for r in scenario.robots], dtype=np.float64))

    def observe(self, prey: Point, robots: Array) -> None:
        """Watch one state."""
        if wall_distance(prey, self._scenario.workspace) < self._scenario.capture.radius:
            self.escaped = True
        inside = widest_gap(prey, robots)[0] < math.pi
        self.left_hull = self.left_hull or (self._inside and not inside)
        self._inside = self._inside or inside

    def __call__(self, world: World) -> None:
        """Watch the world after a control step, while its prey is hunted."""
        if world.caught[0] is None:
            self.observe(world.target, world.positions)


def bound(scenario: Scenario, start: str) -> float | None:
    """Eq. H5's bound for the scene (s): ``None`` for an ``outside`` start."""
    if start != "inside":
        return None
    return capture_time_bound(scenario.target.starts[0], [r.start for r in scenario.robots],
                              scenario.prey.speed_ratio, scenario.robot.max_speed,
                              scenario.capture.radius,
                              scenario.control_period * scenario.steps_per_iteration)


def _row_stats(rows: Sequence[RunRow], period: float) -> dict[str, Any]:
    n = len(rows)  # a group has a run at least
    caught = [r for r in rows if r.captured and not r.escaped]
    times = np.array([r.capture_iteration * period for r in caught
                      if r.capture_iteration is not None], dtype=float)
    bounded = [r for r in rows if r.capture_bound is not None
               and math.isfinite(r.capture_bound)]
    within = sum(r.captured and not r.escaped and r.capture_iteration is not None
                 and r.capture_iteration * period <= (r.capture_bound or 0.0) for r in bounded)
    return {"runs": n, "captured": len(caught), "rate": len(caught) / n,
            "ci": wilson(len(caught), n),
            "median": float(np.median(times)) if len(times) else None,
            "p90": float(np.percentile(times, 90)) if len(times) else None,
            "left": sum(bool(r.left_hull) for r in rows) / n,
            "bounded": len(bounded), "within": within,
            "contacts": sum(r.collisions for r in rows)}


def _time(value: float | None) -> str:
    return "-" if value is None else f"{value:g} s"


def _bound_cell(stats: dict[str, Any], start: str, ratio: float) -> str:
    if start != "inside":  # the bound is for a prey inside the hull
        return "-"
    if ratio >= 1.0:
        return "no bound (ratio >= 1)"
    if not stats["bounded"]:
        return "-"
    return f"{stats['within']}/{stats['bounded']} within"


def _seeds_run(summary: dict[str, Any]) -> str:
    """Nothing for the preset's seeds; else which ran, and that the page is of them."""
    ran = {(s["first_seed"], s["seeds"]) for s in summary["sets"]}
    if ran == {(0, SEEDS)}:
        return ""
    spans = ", ".join(f"{first}-{first + n - 1}" for first, n in sorted(ran))
    return (f" (seeds {spans}, where the preset runs 0-{SEEDS - 1}: every number and "
            "verdict below is of this run)")


def _groups(rows: Rows) -> dict[tuple[str, str], list[RunRow]]:
    groups: dict[tuple[str, str], list[RunRow]] = {}
    for row in rows:
        groups.setdefault((row.set, row.strategy), []).append(row)
    return groups


def targets(rows: Rows, period: float) -> list[str]:
    """The targets, each marked met or missed, from the runs that were made."""
    groups = _groups(rows)

    def stats(start: str, prey: str, ratio: float, robots: int) -> dict[str, Any] | None:
        found = groups.get((set_name(start, prey, ratio, robots), "hull"))
        return _row_stats(found, period) if found else None

    def verdict(met: bool, s: dict[str, Any]) -> str:
        mark = "**met**" if met else "**missed**"
        return mark if s["runs"] >= SEEDS else f"{mark} (on {s['runs']} runs, not {SEEDS})"

    lines = []
    for prey in PREY:
        s = stats("inside", prey, 1.0, 4)
        if s is None:
            continue
        ok = s["rate"] == 1.0 and s["left"] == 0.0
        lines.append(f"- {verdict(ok, s)}: `inside`, ratio 1, 4 hunters, "
                     f"`hull` against `{prey}`: {s['captured']}/{s['runs']} captured "
                     f"({_pct(s['rate'])}), the prey left the hull in {_pct(s['left'])} "
                     "of the runs (target: 100%, never; no bound holds at ratio 1).")
    for robots in (6, 5):
        for prey in PREY:
            s = stats("inside", prey, 1.2, robots)
            if s is None:
                continue
            mark = verdict(s["rate"] >= TARGET_RATE, s) if robots == 6 else "measured"
            lines.append(f"- {mark}: `inside`, ratio 1.2, {robots} hunters, `hull` against "
                         f"`{prey}`: {_pct(s['rate'])} ({_pct(s['ci'][0])}-"
                         f"{_pct(s['ci'][1])})" + (f" (target: at least "
                                                   f"{_pct(TARGET_RATE)})." if robots == 6
                                                   else "."))
    s = stats("outside", "gap", 1.0, 4)
    if s is not None:
        lines.append(f"- reported: `outside`, ratio 1, 4 hunters, `hull` against `gap`: "
                     f"{_pct(s['rate'])} captured; the `gap` prey gets away (is not "
                     f"captured) in {_pct(1.0 - s['rate'])} of the runs.")
    return lines


def table(rows: Rows, period: float) -> list[str]:
    """One line per set and strategy: the rate, the times, the hull, the bound."""
    lines = ["| start | prey | ratio | hunters | drive | obstacles | strategy | captured "
             "(95% CI) | median | p90 | left the hull | capture time vs bound | contacts |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    sets = {o.name: o for o in open_sets()}
    for (name, strategy), group in _groups(rows).items():
        o = sets[name]
        s = _row_stats(group, period)
        low, high = s["ci"]
        lines.append(f"| {o.start} | {o.prey} | {o.ratio:g} | {o.robots} | "
                     f"{o.drive or 'holonomic'} | {o.obstacles} | `{strategy}` | "
                     f"{_pct(s['rate'])} ({_pct(low)}-{_pct(high)}) | {_time(s['median'])} "
                     f"| {_time(s['p90'])} | {_pct(s['left'])} | "
                     f"{_bound_cell(s, o.start, o.ratio) if strategy == 'hull' else '-'} | "
                     f"{s['contacts']} |")
    return lines


def write_page(path: Path, summary: dict[str, Any], rows: Rows, figures: Figures) -> None:
    """Write the open-field page (``docs/open.md``)."""
    del figures  # the page is its tables
    base = load_scenario(default_scenario_path())
    period = base.control_period * base.steps_per_iteration
    low, high = OPEN_RING
    lines = [
        "# Encirclement in the open field", "", *generated(summary),
        "## What was run", "",
        f"- **Scenes**: the prey at the centre of a square field whose walls it cannot "
        f"reach in {ITERATIONS} iterations at its speed (`core/generate.py`, "
        f"`open_scene`); the hunters {low:g}-{high:g} units from it, at random bearings: "
        f"`inside` with every angular gap below π (the prey inside their hull), `outside` "
        f"within a half-turn (on one side, as in the paper). One scene per seed"
        f"{_seeds_run(summary)}; no "
        f"obstacles, but in the `-obst` sets: {SPARSE} of radius 0.5-1 among the hunters, "
        f"`{'` and `'.join(OBSTACLE_STRATEGIES)}` alone (the APF keeps every clearance: "
        "the contacts column).",
        "- **Rule**: the paper's (at least 3 hunters within the capture radius, 2 units, "
        "the prey inside their hull), at decisions (1 s). A prey within the capture radius "
        "of a wall has escaped, never been caught: "
        f"{sum(bool(r.escaped) for r in rows)} of the {len(rows)} runs did.",
        "- **Left the hull**: the prey outside the hunters' convex hull at a control step "
        "(0.1 s) after it had been inside.",
        "- **Bound**: eq. H5 of `hull` ([encircle](encircle.md#the-hull-strategy)), per "
        "scene, for `inside` starts at a ratio below 1; the column counts the `hull` "
        "runs captured within it, of all its runs (a run not captured broke it).",
        "- **Drives**: holonomic robots throughout; the `-diff` sets run `hull` alone with "
        "diff-drive robots, to measure what the drive costs against the proof.", "",
        "## Targets", "", *(targets(rows, period) or [
            "None of the targets' sets was run (`--sets` chose others)."]), "",
        f"The geometry (a ring of `n` hunters evenly around a prey `s` times as fast seals "
        f"it when `tan(π/n) <= 1/s`) asks for {sealing_robots(1.2)} hunters at ratio 1.2. "
        "It is a condition on one hunter closing a gap first, not on three within the "
        "capture radius; [encircle](encircle.md#the-hull-strategy) says why no strategy "
        "can promise the paper's rule at a ratio of 1 or more.", "",
        "## Every set", "", *table(rows, period), ""]
    write_text(path, "\n".join(lines).rstrip("\n") + "\n")


class OpenSet(NamedTuple):
    """One set of the preset (:func:`open_sets`)."""

    name: str
    start: str
    prey: str
    ratio: float
    robots: int
    drive: str | None
    """``diff_drive``, or ``None`` for the scenario's (holonomic) robots."""
    obstacles: int
    strategies: tuple[str, ...]


def open_sets() -> list[OpenSet]:
    """Every set of the preset: the open field's, then the diff-drive and obstacle ones."""
    plain = [OpenSet(set_name(start, prey, ratio, robots), start, prey, ratio, robots, None,
                     0, STRATEGIES)
             for start in OPEN_STARTS for prey in PREY for ratio in RATIOS
             for robots in TEAMS]
    diff = [OpenSet(set_name("inside", prey, ratio, robots, DIFF_DRIVE), "inside", prey,
                    ratio, robots, DIFF_DRIVE, 0, ("hull",))
            for prey in DIFF_PREY for ratio in DIFF_RATIOS for robots in DIFF_TEAMS]
    among = [OpenSet(set_name("inside", prey, ratio, robots, obstacles=SPARSE), "inside",
                     prey, ratio, robots, None, SPARSE, OBSTACLE_STRATEGIES)
             for prey in OBSTACLE_PREY for ratio in OBSTACLE_RATIOS
             for robots in OBSTACLE_TEAMS]
    return [*plain, *diff, *among]
