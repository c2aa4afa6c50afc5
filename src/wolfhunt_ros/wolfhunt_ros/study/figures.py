"""The results page's figures: capture iterations, capture rates, the sweeps (matplotlib)."""

from __future__ import annotations

import io
import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402 - after the backend is chosen
from matplotlib.patches import Rectangle  # noqa: E402
from matplotlib.ticker import NullLocator, ScalarFormatter  # noqa: E402

from ..core.io import write_bytes  # noqa: E402
from .runs import Rows  # noqa: E402


def _strategies(summary: dict[str, Any]) -> list[str]:
    return list(summary["strategies"])


def _diff_drive(spec: dict[str, Any]) -> bool:
    return spec.get("drive") == "diff_drive"



FIGURE_DPI = 80


ITERATION_TICKS = (0, 5, 10, 20, 50, 100)


def _save(figure: Any, path: Path) -> None:
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=FIGURE_DPI)
    plt.close(figure)
    write_bytes(path, buffer.getvalue())


def capture_iteration_figure(summary: dict[str, Any], rows: Rows, path: Path) -> None:
    """Per set without a sweep, the fraction of runs captured by each iteration.

    One line per strategy.
    """
    sets = [s["name"] for s in summary["sets"] if not s["sweep"]]
    columns = min(4, len(sets))
    lines = math.ceil(len(sets) / columns)
    figure, axes = plt.subplots(lines, columns, figsize=(3.2 * columns, 2.6 * lines),
                                squeeze=False, sharey=True)
    for ax, name in zip(axes.flat, sets, strict=False):
        for strategy in _strategies(summary):
            runs = [r for r in rows if r.set == name and r.strategy == strategy]
            if not runs:
                continue
            captured = sorted(r.capture_iteration for r in runs
                              if r.capture_iteration is not None)
            limit = max(r.iterations for r in runs)
            xs = [0, *captured, limit]
            ys = [0.0, *((i + 1) / len(runs) for i in range(len(captured))),
                  len(captured) / len(runs)]
            ax.step(xs, ys, where="post", label=strategy)
        ax.set_title(name, fontsize=9)
        ax.set_xscale("symlog", linthresh=10)
        ax.set_xticks([t for t in ITERATION_TICKS if t <= limit] + [limit])
        ax.xaxis.set_major_formatter(ScalarFormatter())
        ax.set_xlabel("iteration (log scale beyond 10)", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    for ax in axes.flat[len(sets):]:
        ax.set_visible(False)
    for ax in axes[:, 0]:
        ax.set_ylabel("fraction captured", fontsize=8)
    axes.flat[0].legend(fontsize=7)
    figure.tight_layout()
    _save(figure, path)


def _rate_figure(summary: dict[str, Any], sets: list[tuple[float, str]], xlabel: str,
                 path: Path) -> None:
    figure, ax = plt.subplots(figsize=(5, 3.2))
    groups = {(g["set"], g["strategy"]): g for g in summary["groups"]}
    strategies = _strategies(summary)
    ticks = sorted({x for x, _ in sets})
    dodge = 0.015 * ((ticks[-1] - ticks[0]) or 1.0)  # side by side, not on top
    for i, strategy in enumerate(strategies):
        points = [(x, groups[(name, strategy)]) for x, name in sets
                  if (name, strategy) in groups]
        xs = [x + dodge * (i - (len(strategies) - 1) / 2) for x, _ in points]
        rates = [g["capture_rate"] for _, g in points]
        low = [g["capture_rate"] - g["capture_rate_ci95"][0] for _, g in points]
        high = [g["capture_rate_ci95"][1] - g["capture_rate"] for _, g in points]
        ax.errorbar(xs, rates, yerr=[low, high], marker="o", capsize=3, label=strategy)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("capture rate (95% CI)")
    ax.set_ylim(-0.02, 1.02)
    ax.set_xticks(ticks)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    figure.tight_layout()
    _save(figure, path)


def _numeric(values: Sequence[Any]) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)


def _label(summary: dict[str, Any], set_name: str, strategy: str) -> str:
    """A set's name, with the strategy when the set ran several."""
    several = len({g["strategy"] for g in summary["groups"] if g["set"] == set_name}) > 1
    return f"{set_name} / {strategy}" if several else set_name


def _collided(g: dict[str, Any]) -> float:
    return g["runs_with_collisions"] / g["runs"]


def _series(groups: Sequence[Any], value: Callable[[Any], float | None]) -> list[float]:
    """A value of each group, NaN (a gap in a line) where a group or its value is None."""
    out = []
    for g in groups:
        v = None if g is None else value(g)
        out.append(math.nan if v is None else v)
    return out


def _sweep_lines(summary: dict[str, Any], sets: Sequence[dict[str, Any]], path: Path) -> None:
    """One swept field: capture rate, median capture iteration and collisions against it.

    A line per set and strategy, with its 95% band (not for the collisions); the sets'
    base values dotted.
    """
    axis = sets[0]["sweep"][0]
    field, values = axis["field"], axis["values"]
    numeric = _numeric(values)
    xs = values if numeric else list(range(len(values)))
    figure, (rate_ax, median_ax, collided_ax) = plt.subplots(1, 3, figsize=(13, 3.4))
    for spec in sets:
        for strategy in _strategies(summary):
            found = {g["point"][field]: g for g in summary["groups"]
                     if g["set"] == spec["name"] and g["strategy"] == strategy}
            if not found:
                continue
            groups = [found.get(v) for v in values]
            label = _label(summary, spec["name"], strategy)
            line, = rate_ax.plot(xs, _series(groups, lambda g: g["capture_rate"]),
                                 marker="o", label=label)
            colour = line.get_color()
            rate_ax.fill_between(xs, _series(groups, lambda g: g["capture_rate_ci95"][0]),
                                 _series(groups, lambda g: g["capture_rate_ci95"][1]),
                                 alpha=0.2, color=colour)
            median_ax.plot(xs, _series(groups, lambda g: g["capture_iteration_median"]),
                           marker="o", color=colour)
            interval = [g and g["capture_iteration_median_ci95"] for g in groups]
            median_ax.fill_between(xs, _series(interval, lambda ci: ci[0]),
                                   _series(interval, lambda ci: ci[1]), alpha=0.2,
                                   color=colour)
            collided_ax.plot(xs, _series(groups, _collided), marker="o", color=colour)
    for ax, ylabel in ((rate_ax, "capture rate (95% CI)"),
                       (median_ax, "median capture iteration (95% CI)"),
                       (collided_ax, "fraction of runs with a collision")):
        for base in dict.fromkeys(s["sweep"][0]["base"] for s in sets):
            if base in values or numeric and _numeric([base]):
                ax.axvline(base if numeric else values.index(base), color="grey",
                           linestyle=":", label="base value")
        if numeric and min(values) > 0 and max(values) >= 10 * min(values):
            ax.set_xscale("log")
        ax.set_xticks(xs, [f"{v:g}" if numeric else str(v) for v in values], fontsize=7)
        ax.xaxis.set_minor_locator(NullLocator())
        ax.set_xlabel(field)
        ax.set_ylabel(ylabel, fontsize=8)
        ax.grid(alpha=0.3)
    rate_ax.set_ylim(-0.02, 1.02)
    collided_ax.set_ylim(bottom=-0.02)
    rate_ax.legend(fontsize=7)
    figure.tight_layout()
    _save(figure, path)


def _sweep_heatmaps(summary: dict[str, Any], sets: Sequence[dict[str, Any]], path: Path
                    ) -> None:
    """Two swept fields: heatmaps of capture rate, median capture iteration, collisions.

    A row per set and strategy, the collisions as the fraction of runs with one; the base
    point outlined.
    """
    (rows_field, rows_values), (cols_field, cols_values) = (
        (a["field"], a["values"]) for a in sets[0]["sweep"])
    panels = [(spec, strategy) for spec in sets for strategy in _strategies(summary)
              if any(g["set"] == spec["name"] and g["strategy"] == strategy
                     for g in summary["groups"])]
    figure, axes = plt.subplots(len(panels), 3, figsize=(13, 3.6 * len(panels)),
                                squeeze=False)
    maps: list[tuple[str, Callable[[dict[str, Any]], float | None], str, float | None]] = [
        ("capture rate", lambda g: g["capture_rate"], "viridis", 1.0),
        ("median capture iteration", lambda g: g["capture_iteration_median"], "viridis_r",
         None),
        ("runs with a collision", _collided, "Reds", 1.0)]
    for (spec, strategy), row in zip(panels, axes, strict=True):
        found = {(g["point"][rows_field], g["point"][cols_field]): g
                 for g in summary["groups"]
                 if g["set"] == spec["name"] and g["strategy"] == strategy}
        base = tuple(a["base"] for a in spec["sweep"])
        for ax, (label, value, cmap, top) in zip(row, maps, strict=True):
            grid = [_series([found.get((r, c)) for c in cols_values], value)
                    for r in rows_values]
            image = ax.imshow(grid, cmap=cmap, vmin=0.0 if top else None, vmax=top,
                              origin="lower", aspect="auto")
            figure.colorbar(image, ax=ax, fraction=0.05)
            for i, line in enumerate(grid):
                for j, v in enumerate(line):
                    if not math.isnan(v):
                        red, green, blue, _ = image.cmap(image.norm(v))
                        dark = 0.299 * red + 0.587 * green + 0.114 * blue < 0.5
                        ax.text(j, i, f"{v:g}" if label.startswith("median") else
                                f"{100 * v:.0f}%", ha="center", va="center", fontsize=7,
                                color="white" if dark else "black")
            if base[0] in rows_values and base[1] in cols_values:
                ax.add_patch(Rectangle((cols_values.index(base[1]) - 0.5,
                                        rows_values.index(base[0]) - 0.5), 1, 1, fill=False,
                                       edgecolor="red" if cmap != "Reds" else "blue",
                                       linewidth=2))
            ax.set_xticks(range(len(cols_values)), [str(v) for v in cols_values], fontsize=7)
            ax.set_yticks(range(len(rows_values)), [str(v) for v in rows_values], fontsize=7)
            ax.set_xlabel(cols_field, fontsize=8)
            ax.set_ylabel(rows_field, fontsize=8)
            ax.set_title(f"{_label(summary, spec['name'], strategy)}: {label}", fontsize=9)
    figure.tight_layout()
    _save(figure, path)


def sweep_figure_stem(fields: Sequence[str]) -> str:
    """The file name (without ``.png``) of a sweep's figure."""
    return "sweep_" + "_x_".join(fields)


def sweep_figures(summary: dict[str, Any], folder: Path) -> list[tuple[str, Path]]:
    """A figure per sweep of one or two fields (sets of the same axes together)."""
    sweeps: dict[tuple[Any, ...], list[dict[str, Any]]] = {}
    for spec in summary["sets"]:
        if 1 <= len(spec["sweep"]) <= 2:
            key = tuple((a["field"], tuple(a["values"])) for a in spec["sweep"])
            sweeps.setdefault(key, []).append(spec)
    figures: list[tuple[str, Path]] = []
    for key, sets in sweeps.items():
        fields = [field for field, _ in key]
        stem = sweep_figure_stem(fields)
        taken = sum(p.stem == stem or p.stem.startswith(f"{stem}-") for _, p in figures)
        path = folder / (f"{stem}-{taken + 1}.png" if taken else f"{stem}.png")
        figures.append((f"Sweep of {' x '.join(fields)}", path))
        (_sweep_lines if len(fields) == 1 else _sweep_heatmaps)(summary, sets, path)
    return figures


def write_figures(summary: dict[str, Any], rows: Rows, folder: Path) -> list[tuple[str, Path]]:
    """Draw every figure the experiment's sets allow; their titles and paths.

    Capture-iteration distributions when there are sets without a sweep; capture rate
    against the number of robots when there are random-scene sets of one prey with the
    paper's random walk and at least two numbers of robots (one is a single point);
    against the speed ratio of each prey that flees, on the paper's
    scene and on random scenes (holonomic sets only: the diff-drive sets are compared with
    them in the reading; not the open field's sets, whose starts and teams one line would
    mix: their page is its tables); a figure per sweep (:func:`sweep_figures`).
    """
    figures = []
    unswept = [s for s in summary["sets"] if not s["sweep"]]
    if unswept:
        figures.append(("Capture-iteration distributions", folder / "capture_iterations.png"))
        capture_iteration_figure(summary, rows, figures[0][1])
    holonomic = [s for s in unswept if not _diff_drive(s) and s.get("start") is None]
    by_robots = [(float(s["robots"]), s["name"]) for s in holonomic
                 if s["config"] is None and isinstance(s["robots"], int)
                 and s["prey_count"] == 1 and s["prey"] is None]
    if len({robots for robots, _ in by_robots}) > 1:
        figures.append(("Capture rate vs number of robots (random scenes)",
                        folder / "rate_vs_robots.png"))
        _rate_figure(summary, by_robots, "robots", figures[-1][1])
    motions = sorted({s["prey"] for s in holonomic if s["speed_ratio"] is not None})
    for motion in motions:
        for scenes, label, suffix in ((False, "the paper's scene", ""),
                                      (True, "random scenes", "_random")):
            by_speed = [(float(s["speed_ratio"]), s["name"]) for s in holonomic
                        if s["prey"] == motion and s["speed_ratio"] is not None
                        and (s["config"] is None) == scenes]
            if by_speed:
                figures.append((f"Capture rate vs {motion} prey speed ({label})",
                                folder / f"rate_vs_speed_{motion}{suffix}.png"))
                _rate_figure(summary, by_speed, f"{motion} prey speed / hunter max speed",
                             figures[-1][1])
    return figures + sweep_figures(summary, folder)
