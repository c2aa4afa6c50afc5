"""Parameter sweeps: parsing and validation, the CSV's columns, per-point summary, figures."""

from __future__ import annotations

import dataclasses
import json

import pytest

from wolfhunt_ros.core.config import default_scenario_path, load_scenario, with_fields
from wolfhunt_ros.core.engine import run
from wolfhunt_ros.core.generate import random_scenario
from wolfhunt_ros.study import experiments, outcomes, runs, sensitivity, sensitivity_page, sweep
from wolfhunt_ros.study.stats import iterations_by_run, paired

SMALL = ["--seeds", "3", "--max-iterations", "40", "--strategies", "paper", "no-antagonists"]
SWEEP = ["--sweep", "wsa.step_factor=0.04,0.05", "apf.repulsion=0.25:0.5:2"]


def read_rows(folder):
    return runs.read_runs(folder / "runs.csv").rows


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    out = tmp_path_factory.mktemp("swept") / "out"
    code = experiments.main([*SMALL, *SWEEP, "--random", "2", "--robots", "4", "--config",
                             str(default_scenario_path()), "--out", str(out), "--jobs", "1"])
    assert code == 0
    return out


@pytest.mark.parametrize(("text", "field", "values"), [
    ("wsa.step_factor=0.02:0.1:5", "wsa.step_factor", (0.02, 0.04, 0.06, 0.08, 0.1)),
    ("wsa.directions=4:20:5", "wsa.directions", (4, 8, 12, 16, 20)),
    ("wsa.antagonism=1:2:3", "wsa.antagonism", (1.0, 1.5, 2.0)),
    ("apf.repulsion=0.25,0.5,1", "apf.repulsion", (0.25, 0.5, 1)),
    ("apf.repulsion=0.5:0.5:1", "apf.repulsion", (0.5,)),
    ("prey.motion=random,evasive", "prey.motion", ("random", "evasive")),
    ("max_iterations=50,100", "max_iterations", (50, 100)),
])
def test_an_axis_is_a_range_or_a_list(text, field, values):
    assert sweep.parse_axis(text) == (field, values)


def test_the_grid_is_the_cross_product_the_last_axis_fastest():
    axes = sweep.parse_sweep(["wsa.step_factor=0.04,0.05", "apf.repulsion=0.25,0.5,1"])
    assert sweep.grid(axes) == [
        (("wsa.step_factor", s), ("apf.repulsion", k))
        for s in (0.04, 0.05) for k in (0.25, 0.5, 1)]


@pytest.mark.parametrize(("argv", "words"), [
    (["--sweep", "wsa.bogus=1,2"], "--sweep: 'wsa.bogus' is not a tunable field; allowed: "
     "max_iterations, target.max_step, wsa.antagonism"),
    (["--sweep", "seed=1,2"], "--sweep: 'seed' is not a tunable field"),
    (["--sweep", "wsa.step_factor"], "--sweep: 'wsa.step_factor' is not FIELD=VALUES"),
    (["--sweep", "wsa.step_factor=0.02:0.1"], "wsa.step_factor=0.02:0.1: not "
     "START:STOP:COUNT"),
    (["--sweep", "wsa.step_factor=a:0.1:3"], "wsa.step_factor=a:0.1:3: 'a' is not a number"),
    (["--sweep", "wsa.step_factor=0.02:0.1:1"], "0.02:0.1:1: 1 is not a valid count"),
    (["--sweep", "wsa.step_factor=0.02,,0.1"], "an empty value"),
    (["--sweep", "apf.repulsion=1,1.0"], "apf.repulsion=1,1.0: a value given twice"),
    (["--sweep", "apf.repulsion=1", "apf.repulsion=2"], "apf.repulsion is swept twice"),
    (["--sweep", "apf.repulsion=0.5,-1"], "--sweep: apf.repulsion=-1 on scene paper: -1 is "
     "out of range; allowed: a number in (0, inf)"),
    (["--sweep", "wsa.step_factor=0.5:1:3"], "--sweep: wsa.step_factor=1.0 on scene paper: "
     "1.0 is out of range; allowed: a number in (0, 1)"),
    (["--sweep", "wsa.directions=4:20:4"], "wsa.directions=9.33333333333 on scene paper: "
     "expected an integer"),
    (["--sweep", "prey.motion=random,fast"], "prey.motion=fast on scene paper: 'fast' is not "
     "a known choice; allowed: random, evasive"),
    (["--sweep", "wsa.antagonism=1,3"], "--sweep: wsa.antagonism=3 on scene paper: 3.0 is "
     "out of range for N = 4 robots; allowed: a number in [1, N/2] = [1, 2]"),
    (["--sweep", "wsa.directions=1,12"], "--sweep: wsa.directions=1 on scene paper: "
     "wsa.sector_low: 2 exceeds wsa.directions"),
    (["--random", "1", "--robots", "4", "--sweep", "wsa.antagonism=2.5"],
     "wsa.antagonism=2.5 on scene random-0: 2.5 is out of range for N = 4 robots"),
    (["--preset", "results", "--sweep", "apf.repulsion=1"], "--preset: it sets the "
     "experiments itself, but --sweep was given"),
    (["--preset", "sensitivity", "--strategies", "paper"], "--strategies: the sensitivity "
     "preset sets the strategies of each of its sets"),
])
def test_bad_sweeps_exit_2_with_one_line(tmp_path, capsys, argv, words):
    assert experiments.main([*argv, "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert words in err and "Traceback" not in err
    if words.startswith("--"):  # the option comes first in the line
        assert f"wolfhunt-experiments: error: {words}" in err
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()


def test_a_cross_field_failure_of_two_fields_names_the_point():
    scenario = load_scenario(default_scenario_path())
    point = (("wsa.directions", 3), ("wsa.sector_high", 3))
    assert sweep.apply_point(scenario, point, "paper")[1] == point
    # psi = 2 alone is fine (l1 = l2 = 2), and so is l2 = 3 alone (psi = 12): not together.
    with pytest.raises(sweep.ConfigError, match=r"^--sweep: wsa.directions=2, "
                       r"wsa.sector_high=3 on scene paper: 3 exceeds wsa.directions "):
        sweep.apply_point(scenario, (("wsa.directions", 2), ("wsa.sector_high", 3)), "paper")


def test_swept_values_are_columns_and_each_run_is_there_once(swept):
    rows, columns = runs.read_runs(swept / "runs.csv")
    assert columns == ("wsa.step_factor", "apf.repulsion")
    keys = [(r.set, r.scenario, r.strategy, r.seed, r.point["wsa.step_factor"],
             r.point["apf.repulsion"]) for r in rows]
    assert len(keys) == len(set(keys)) == 2 * (3 + 2) * 4
    paper = [(r.point["wsa.step_factor"], r.point["apf.repulsion"], r.seed, r.strategy)
             for r in rows if r.set == "paper"]
    assert paper == [(s, k, seed, strategy) for s in (0.04, 0.05)
                     for k in (0.25, 0.5) for seed in range(3)
                     for strategy in ("paper", "no-antagonists")]
    assert ",0.04,0.25\n" in (swept / "runs.csv").read_text()


def test_a_swept_row_is_the_run_of_the_scenario_with_those_values(swept):
    base = dataclasses.replace(load_scenario(default_scenario_path()), max_iterations=40)
    for row in read_rows(swept):
        if row.strategy != "paper" or row.seed != 1:
            continue
        scene = base if row.set == "paper" else random_scenario(1, 4, (6, 12), base=base)
        scenario = with_fields(dataclasses.replace(scene, strategy="paper"), row.point)
        summary = run(scenario, 1).summary
        assert row.iterations == summary["iterations"]
        assert row.mean_path_length == sum(summary["path_length"].values()) / 4


def test_the_summary_has_a_group_per_point_with_intervals(swept):
    summary = json.loads((swept / "summary.json").read_text())
    rows = read_rows(swept)
    assert summary["sets"][0]["sweep"] == [
        {"field": "wsa.step_factor", "values": [0.04, 0.05], "base": 0.05},
        {"field": "apf.repulsion", "values": [0.25, 0.5], "base": 0.5}]
    groups = [g for g in summary["groups"] if g["set"] == "random-4"]
    assert len(groups) == 2 * 4
    for g in groups:
        point = g["point"]
        members = [r for r in rows if r.set == "random-4" and r.strategy == g["strategy"]
                   and r.point == point]
        assert g["runs"] == len(members) == 2
        assert g["captured"] == sum(r.captured for r in members)
        low, high = g["capture_rate_ci95"]
        assert 0.0 <= low <= g["capture_rate"] <= high <= 1.0


def test_a_figure_per_sweep(swept, tmp_path):
    figures = swept / "figures"
    assert (figures / "sweep_wsa.step_factor_x_apf.repulsion.png").stat().st_size > 1000
    assert not (figures / "rate_vs_robots.png").exists()  # swept sets are not pooled
    out = tmp_path / "line"
    assert experiments.main([*SMALL, "--seeds", "2", "--sweep", "apf.attraction=1,1.5,3",
                             "--out", str(out), "--jobs", "1"]) == 0
    assert {p.name for p in (out / "figures").iterdir()} == {"sweep_apf.attraction.png"}


def test_no_antagonists_does_not_depend_on_the_antagonist_parameters():
    # The sensitivity page runs no-antagonists once as the baseline of lambda, psi, l1, l2.
    base = dataclasses.replace(load_scenario(default_scenario_path()), max_iterations=40,
                               strategy="no-antagonists")
    values = {"wsa.antagonism": 1.0, "wsa.directions": 4, "wsa.sector_low": 1,
              "wsa.sector_high": 3}
    assert tuple(values) == sensitivity.ANTAGONIST_FIELDS
    changed = with_fields(base, values)
    for seed in range(3):
        assert run(changed, seed).summary == run(base, seed).summary
    paper = dataclasses.replace(changed, strategy="paper")
    assert any(run(paper, seed).summary != run(dataclasses.replace(base, strategy="paper"),
                                               seed).summary for seed in range(3))


def test_median_interval_by_hand():
    # n = 10: P(B <= 1) = 11/1024, 2 x = 0.0215 <= 0.05; P(B <= 2) = 56/1024, 2 x = 0.109:
    # k = 2, the 2nd and 9th smallest. n = 6: 2 P(B <= 0) = 2/64 = 0.031: k = 1, the
    # extremes. n = 5: 2/32 = 0.0625 > 0.05: none.
    assert outcomes.median_interval([10, 1, 9, 2, 8, 3, 7, 4, 6, 5]) == (2, 9)
    assert outcomes.median_interval([6, 5, 4, 3, 2, 1]) == (1, 6)
    assert outcomes.median_interval([1, 2, 3, 4, 5]) is None
    assert outcomes.median_interval([]) is None


def _point(values, mean, collisions=0, delta=None, rate=1.0, interval=(0.95, 1.0)):
    group = {"mean_iterations": mean, "runs_with_collisions": int(collisions > 0),
             "collisions": collisions, "capture_rate": rate, "capture_rate_ci95": interval,
             "runs": 100, "min_obstacle_clearance": 0.2, "min_robot_separation": 0.1}
    return sensitivity.Point(values, group, {}, delta)


def test_the_verdicts_by_hand():
    study = sensitivity.Study("step_factor", (("wsa.step_factor", (0.04, 0.05, 0.1, 0.2)),))
    default = _point((0.05,), 20.0, delta=(0.0, 0.0, 0.0, 100))
    slow = _point((0.04,), 21.0, delta=(1.0, 0.4, 1.6, 100))  # 5%: little
    near = _point((0.1,), 19.0, delta=(-1.0, -1.5, -0.5, 100))  # safe, 5% faster
    reckless = _point((0.2,), 14.0, collisions=3, delta=(-6.0, -7.0, -5.0, 100))
    result = sensitivity.Result(study, "paper", {"name": "paper-step_factor"},
                                [slow, default, near, reckless], default)
    # The largest detectable change is the reckless point's 6 iterations = 30% >= 10%.
    assert result.matters() == ("matters", reckless)
    assert result.best() is near
    assert result.default_verdict().startswith("near the best: S=0.1 is 1.00 iterations "
                                               "faster (95% CI 0.50 to 1.50, 5%")
    assert result.unsafe_speedups() == [reckless]
    assert any("**speed for safety**" in line and "S=0.2" in line
               for line in sensitivity_page.safety([result]))
    calm = sensitivity.Result(study, "paper", {"name": "x"}, [slow, default], default)
    assert calm.matters() == ("matters little", slow)
    assert calm.default_verdict() == "the best: no safe value is detectably faster"
    worse = _point((0.04,), 20.5, rate=0.8, interval=(0.7, 0.88))
    assert sensitivity.Result(study, "paper", {}, [worse, default], default).matters() == \
        ("matters", worse)


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    folder = tmp_path_factory.mktemp("sensitivity")
    studies = (sensitivity.Study("antagonism", (("wsa.antagonism", (1.5, 2.0)),)),
               sensitivity.Study("step_factor-convergence", (
                   ("wsa.step_factor", (0.04, 0.05)), ("wsa.convergence", (0.3, 0.5)))))
    patch = pytest.MonkeyPatch()
    patch.setattr(sensitivity, "STUDIES", studies)
    patch.setattr(sensitivity, "SEEDS", 4)
    try:
        doc = folder / "docs" / "sensitivity.md"
        assert experiments.main(["--preset", "sensitivity", "--jobs", "1", "--out",
                                 str(folder / "out"), "--doc", str(doc)]) == 0
    finally:
        patch.undo()
    return folder / "out", doc


def test_the_sensitivity_page_says_what_its_numbers_say(page):
    out, doc = page
    text = doc.read_text()
    rows = read_rows(out)
    assert {r.set for r in rows} == {
        "paper-no-antagonists", "random-no-antagonists", "paper-antagonism",
        "random-antagonism", "paper-step_factor-convergence",
        "random-step_factor-convergence"}
    assert len(rows) == (2 + 2 * 2 + 2 * 4) * 4
    assert "wolfhunt-experiments --preset sensitivity --jobs 1" in text
    for heading in ("## Which parameters matter, and where the defaults stand",
                    "## Safety: collisions", "## Does the antagonist help at some λ, ψ",
                    "### S × σ, the paper's scene", "### λ (`wsa.antagonism`)",
                    "## What these numbers cannot say"):
        assert heading in text
    # The Δ of λ = 1.5 on the paper's scene, computed here from the CSV, is on the page.
    def at(value):
        return iterations_by_run([r for r in rows if r.set == "paper-antagonism"
                                  and r.point["wsa.antagonism"] == value])
    mean, low, high, _ = paired(at(1.5), at(2.0))
    assert f"| {mean:+.2f} ({low:+.2f} to {high:+.2f}) |" in text
    # So is the antagonist's comparison at the default, against the baseline set.
    baseline = iterations_by_run([r for r in rows if r.set == "paper-no-antagonists"])
    mean, low, high, _ = paired(at(2.0), baseline)
    assert f"| 2 (default) | {mean:+.2f} ({low:+.2f} to {high:+.2f})" in text
    for name in ("sweep_wsa.antagonism.png", "sweep_wsa.step_factor_x_wsa.convergence.png"):
        assert (doc.parent / "sensitivity" / name).stat().st_size > 1000
        assert f"(sensitivity/{name})" in text
