"""The sensitivity page (docs/sensitivity.md): each parameter's effect, read from its runs.

The studies and their results are :mod:`~wolfhunt_ros.study.sensitivity`'s; this module
writes the page from them: a table per parameter, the verdicts, the ranking, safety, the
antagonists' comparison and the interactions of the swept pairs.
"""

from __future__ import annotations

import shutil
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ..core.io import write_text
from . import sensitivity
from .figures import Rows, sweep_figure_stem
from .report import Figures, group_table
from .report import where as where_run
from .sensitivity import (
    ANTAGONIST_FIELDS,
    BASELINE,
    MATTERS,
    SCENES,
    STRATEGY,
    Point,
    Result,
    _events,
    rate_differs,
    results,
    set_name,
    symbol,
)
from .stats import RunKey, iterations_by_run, paired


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
    for study in sensitivity.STUDIES:
        if len(study.axes) == 2:
            stem = sweep_figure_stem(study.fields)
            if stem in by_stem:
                shutil.copyfile(by_stem[stem], folder / by_stem[stem].name)
                lines += [f"![{' × '.join(symbol(f) for f in study.fields)}]"
                          f"({folder.name}/{by_stem[stem].name})", ""]
    lines += ["## Each parameter", ""]
    for study in sensitivity.STUDIES:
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
