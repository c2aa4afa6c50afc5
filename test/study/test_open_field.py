"""The open-field preset and its page, in a quick run; the watch of escapes and the hull."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from wolfhunt_ros.core.config import default_scenario_path, load_scenario
from wolfhunt_ros.core.generate import open_scene
from wolfhunt_ros.core.scenario import RobotSpec, TargetSpec
from wolfhunt_ros.study import experiments, open_field, presets, runs

SEEDS = 3
SETS = ("open-inside-gap-0.8-4", "open-inside-gap-1-4", "open-inside-maxmin-1.2-6",
        "open-inside-maxmin-1.2-5", "open-outside-gap-1-4", "open-inside-gap-0.8-4-diff",
        "open-inside-gap-0.8-4-obst")


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    folder = tmp_path_factory.mktemp("open")
    doc = folder / "docs" / "open.md"
    assert experiments.main(["--preset", "open", "--sets", *SETS, "--seeds", str(SEEDS),
                             "--jobs", "2", "--out", str(folder / "out"),
                             "--doc", str(doc)]) == 0
    return folder / "out", doc


def test_the_preset_crosses_what_the_issue_asks():
    specs = presets.open_preset()
    # 2 starts x 4 prey x 3 ratios x 4 team sizes, 200 seeds, 5 strategies each; then
    # 2 prey x 2 ratios x 2 team sizes inside with diff-drive robots, hull alone
    holonomic = [s for s in specs if s.drive is None and s.obstacles == (0, 0)]
    assert len(holonomic) == 2 * 4 * 3 * 4
    assert all(s.seeds == 200 and s.strategies == ("hull", "encircle", "voronoi", "pursuit",
                                                   "paper") for s in holonomic)
    diff = [s for s in specs if s.drive is not None]
    assert len(diff) == 2 * 2 * 2
    assert all(s.name.endswith("-diff") and s.start == "inside" and s.strategies == ("hull",)
               and s.base().robot.drive == "diff_drive" for s in diff)
    # 4 prey x 2 ratios x 2 team sizes inside among 6 obstacles, hull and encircle
    among = [s for s in specs if s.obstacles != (0, 0)]
    assert len(among) == 4 * 2 * 2 and len(specs) == len(holonomic) + len(diff) + len(among)
    assert all(s.name.endswith("-obst") and s.strategies == ("hull", "encircle")
               and len(s.runs()[0][1].obstacles) == 6 for s in among)
    spec = next(s for s in specs if s.name == "open-outside-voronoi-1.2-8")
    label, scenario, seed, _ = spec.runs()[7]
    assert (label, seed) == ("open-outside-7", 7)
    assert scenario == open_scene(7, "outside", 8, 0, spec.base())
    assert scenario.prey.motion == "voronoi" and scenario.prey.speed_ratio == 1.2
    assert scenario.max_iterations == open_field.ITERATIONS


def test_every_row_says_whether_the_prey_escaped_or_left_the_hull_and_its_bound(page):
    out, _ = page
    rows = runs.read_runs(out / "runs.csv").rows
    assert len(rows) == (len(SETS) - 2) * SEEDS * len(open_field.STRATEGIES) + 3 * SEEDS
    assert all(r.escaped is False for r in rows)  # the walls are out of reach
    assert all(r.left_hull is not None for r in rows)
    inside = [r for r in rows if "inside" in r.set]
    assert all(r.capture_bound is not None for r in inside)
    assert all(math.isinf(r.capture_bound) == (r.speed_ratio >= 1.0) for r in inside)
    assert all(r.capture_bound is None for r in rows if "outside" in r.set)
    slow = [r for r in rows if r.set == "open-inside-gap-0.8-4" and r.strategy == "hull"]
    assert all(r.captured and r.capture_iteration <= r.capture_bound for r in slow)


def test_the_page_marks_each_target_and_has_a_line_per_set_and_strategy(page):
    _, doc = page
    text = doc.read_text()
    assert text.startswith("# Encirclement in the open field")
    for prey in ("gap",):
        assert f"`inside`, ratio 1, 4 hunters, `hull` against `{prey}`" in text
    assert "`inside`, ratio 1.2, 6 hunters, `hull` against `maxmin`" in text
    assert "- measured: `inside`, ratio 1.2, 5 hunters, `hull` against `maxmin`" in text
    assert "- reported: `outside`, ratio 1, 4 hunters, `hull` against `gap`" in text
    assert "asks for 5 hunters at ratio 1.2" in text
    # a smaller run than the preset's says so, and so does each of its verdicts
    assert f"One scene per seed (seeds 0-{SEEDS - 1}, where the preset runs 0-199: " in text
    verdicts = [line for line in text.splitlines() if line.startswith(("- **met**",
                                                                        "- **missed**"))]
    assert verdicts and all(f"(on {SEEDS} runs, not 200)" in line for line in verdicts)
    table = [line for line in text.splitlines() if line.startswith("| inside")
             or line.startswith("| outside")]
    assert len(table) == (len(SETS) - 2) * len(open_field.STRATEGIES) + 3
    assert "within |" in next(line for line in table if line.startswith(
        "| inside | gap | 0.8 | 4 | holonomic | 0 | `hull`"))
    assert any(line.startswith("| inside | gap | 0.8 | 4 | diff_drive | 0 | `hull`")
               for line in table)
    among = [line for line in table if line.startswith("| inside | gap | 0.8 | 4 | holonomic "
                                                       "| 6 |")]
    assert [line.split(" | ")[6] for line in among] == ["`hull`", "`encircle`"]
    assert all(line.endswith("| 0 |") for line in among)  # no contact among obstacles
    outside = next(line for line in table if line.startswith(
        "| outside | gap | 1 | 4 | holonomic | 0 | `hull`"))
    assert outside.split(" | ")[11] == "-"  # eq. H5 is for a prey inside the hull


def test_the_open_sets_draw_no_figure_that_would_mix_their_starts_and_teams(page):
    out, _ = page
    assert [p.name for p in (out / "figures").iterdir()] == ["capture_iterations.png"]


def watch_scene(prey, robots):
    base = load_scenario(default_scenario_path())
    scene = open_scene(0, "inside", 4, 0, base)
    return dataclasses.replace(scene, target=TargetSpec((prey,), scene.target.max_step),
                               robots=tuple(RobotSpec(f"robot_{i + 1}", p)
                                            for i, p in enumerate(robots)))


def test_the_watch_sees_the_prey_leave_the_hull_only_after_it_was_inside():
    ring = [(5.0, 0.0), (0.0, 5.0), (-5.0, 0.0), (0.0, -5.0)]
    watch = open_field.OpenFieldWatch(watch_scene((0.0, 0.0), ring))
    watch.observe((1.0, 1.0), np.array(ring))
    assert not watch.left_hull
    watch.observe((9.0, 0.0), np.array(ring))
    assert watch.left_hull and not watch.escaped
    # hunters on one side from the start: outside is not "left"
    side = [(5.0, 0.0), (5.0, 2.0), (6.0, -2.0)]
    watch = open_field.OpenFieldWatch(watch_scene((0.0, 0.0), side))
    watch.observe((-1.0, 0.0), np.array(side))
    assert not watch.left_hull


def test_the_watch_calls_a_prey_within_the_capture_radius_of_a_wall_an_escape():
    ring = [(5.0, 0.0), (0.0, 5.0), (-5.0, 0.0), (0.0, -5.0)]
    scene = watch_scene((0.0, 0.0), ring)
    watch = open_field.OpenFieldWatch(scene)
    edge = scene.workspace.x_max
    watch.observe((edge - scene.capture.radius - 0.01, 0.0), np.array(ring))
    assert not watch.escaped
    watch.observe((edge - scene.capture.radius + 0.01, 0.0), np.array(ring))
    assert watch.escaped


def test_an_open_field_set_refuses_a_range_of_robot_counts():
    spec = presets.SetSpec("open-x", start="inside", robots=(4, 6), seeds=1)
    with pytest.raises(ValueError, match=r"set open-x: an open-field set has one robot "
                                         r"count, not the range \(4, 6\)"):
        spec.runs()


def test_a_run_without_the_targets_sets_says_so_under_its_targets(tmp_path):
    doc = tmp_path / "open.md"
    assert experiments.main(["--preset", "open", "--sets", "open-inside-gap-0.8-4", "--seeds",
                             "1", "--jobs", "1", "--out", str(tmp_path / "out"),
                             "--doc", str(doc)]) == 0
    text = doc.read_text()
    assert "## Targets\n\nNone of the targets' sets was run (`--sets` chose others).\n" in text
