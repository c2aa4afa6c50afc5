"""``wolfhunt-experiments``: end to end, against wolfhunt-sim, workers, interruption."""

from __future__ import annotations

import dataclasses
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
from contextlib import contextmanager, suppress
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from ros_testing import process_alive, process_state
from wolfhunt_ros.core.config import default_scenario_path, load_scenario, with_drive
from wolfhunt_ros.core.engine import run
from wolfhunt_ros.core.generate import random_scenario
from wolfhunt_ros.core.geometry import flush
from wolfhunt_ros.study import experiments, outcomes, presets, report, runs, stats
from wolfhunt_ros.tools import sim as sim_cli

WAIT_SEC = 120.0
FEW = ["--max-iterations", "40", "--strategies", "paper", "pursuit", "no-apf"]
SMALL = ["--seeds", "3", *FEW]


def read_rows(folder):
    return runs.read_runs(folder / "runs.csv").rows


def a_run(**fields):
    """A row of a captured run of the paper's scene, with these fields changed."""
    return dataclasses.replace(runs.RunRow(
        set="paper", scenario="paper", strategy="paper", seed=0, robots=4, obstacles=6,
        prey_count=1, prey="random", speed_ratio=None, captured=True, capture_iteration=9,
        capture_x=4.5, capture_y=11.25, iterations=9, prey_captured=1, collisions=0,
        min_obstacle_clearance=0.5, min_robot_separation=0.75, mean_path_length=7.5,
        complete=True, failure=None, flush=False, wall_capture_iteration=9), **fields)


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("small") / "out"
    doc = out.parent / "docs" / "results.md"
    code = experiments.main([*SMALL, "--out", str(out), "--jobs", "1", "--doc", str(doc),
                             "--random", "2", "--robots", "4", "5", "--config",
                             str(default_scenario_path())])
    assert code == 0
    return out, doc


def test_rows_match_single_wolfhunt_sim_runs(small_run, tmp_path):
    out, _ = small_run
    rows = [r for r in read_rows(out) if r.set == "paper"]
    assert [(r.strategy, r.seed) for r in rows] == [
        (s, seed) for seed in range(3) for s in ("paper", "pursuit", "no-apf")]
    for row in rows:
        path = tmp_path / f"{row.strategy}-{row.seed}.json"
        assert sim_cli.main(["--seed", str(row.seed), "--strategy", row.strategy,
                             "--max-iterations", "40", "--summary", str(path)]) == 0
        summary = json.loads(path.read_text())
        assert row.captured == summary["captured"]
        assert row.capture_iteration == summary["capture_iteration"]
        assert row.iterations == summary["iterations"]
        assert row.collisions == summary["collisions"]
        assert row.min_obstacle_clearance == summary["min_obstacle_clearance"]
        assert row.min_robot_separation == summary["min_robot_separation"]
        assert [row.capture_x, row.capture_y] == (summary["capture_position"] or [None, None])
        paths = list(summary["path_length"].values())
        assert row.mean_path_length == sum(paths) / len(paths)


def test_random_scene_rows_are_runs_of_the_generated_scenes(small_run):
    out, _ = small_run
    rows = [r for r in read_rows(out) if r.set == "random-4" and r.strategy == "paper"]
    base = dataclasses.replace(load_scenario(default_scenario_path()), max_iterations=40)
    for row in rows:
        scenario = random_scenario(row.seed, 4, (6, 12), base=base)
        assert row.scenario == f"random-{row.seed}"
        assert row.obstacles == len(scenario.obstacles)
        assert row.iterations == run(scenario, row.seed).summary["iterations"]


def test_summary_figures_and_page(small_run):
    out, doc = small_run
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] and summary["runs_done"] == summary["runs_planned"] == 21
    groups = {(g["set"], g["strategy"]): g for g in summary["groups"]}
    paper = groups[("paper", "paper")]
    rows = [r for r in read_rows(out) if r.set == "paper" and r.strategy == "paper"]
    assert paper["runs"] == 3
    assert paper["captured"] == sum(r.captured for r in rows)
    low, high = paper["capture_rate_ci95"]
    assert 0.0 <= low <= paper["capture_rate"] <= high <= 1.0
    assert groups[("paper", "no-apf")]["collisions"] > 0
    assert {p.name for p in (out / "figures").iterdir()} == {"capture_iterations.png",
                                                             "rate_vs_robots.png"}
    text = doc.read_text()
    assert "--strategies paper pursuit no-apf" in text
    assert "![Capture rate vs number of robots (random scenes)](results/rate_vs_robots.png)" \
        in text
    assert (doc.parent / "results" / "rate_vs_robots.png").stat().st_size > 1000
    assert not list(out.rglob("*.partial"))


def test_the_results_are_printed_as_a_table_of_the_summary(tmp_path, capsys):
    out = tmp_path / "out"
    assert experiments.main(["--out", str(out), "--max-iterations", "40",
                             "--strategies", "paper", "pursuit", "--random", "2",
                             "--robots", "4", "--jobs", "1"]) == 0
    printed = capsys.readouterr().out.splitlines()
    groups = json.loads((out / "summary.json").read_text())["groups"]
    header = next(k for k, line in enumerate(printed) if line.startswith("set "))
    assert printed[header].split() == ["set", "strategy", "runs", "capture", "rate", "(95%",
                                       "CI)", "median", "capture", "collisions"]
    for line, g in zip(printed[header + 1:header + 1 + len(groups)], groups, strict=True):
        low, high = g["capture_rate_ci95"]
        assert line.split() == [g["set"], g["strategy"], str(g["runs"]),
                                f"{100 * g['capture_rate']:.1f}%",
                                f"({100 * low:.1f}%-{100 * high:.1f}%)",
                                f"{g['capture_iteration_median']:g}", str(g["collisions"])]


def test_results_do_not_depend_on_the_number_of_workers(tmp_path):
    argv = [*FEW, "--prey", "evasive", "--prey-speed-ratio", "0.5", "--random", "2",
            "--robots", "6", "--prey-count", "2"]
    assert experiments.main([*argv, "--out", str(tmp_path / "one"), "--jobs", "1"]) == 0
    assert experiments.main([*argv, "--out", str(tmp_path / "two"), "--jobs", "2"]) == 0
    one = (tmp_path / "one" / "runs.csv").read_text()
    assert one == (tmp_path / "two" / "runs.csv").read_text()
    rows = read_rows(tmp_path / "one")
    assert {r.set for r in rows} == {"random-6-2prey-evasive-0.5"}
    assert {r.prey_count for r in rows} == {2} and {r.speed_ratio for r in rows} == {0.5}


def test_an_interrupted_experiment_writes_what_it_has_and_says_so(tmp_path, monkeypatch,
                                                                  capsys):
    real = experiments.run_job
    calls = []

    def interrupted_on_the_fourth(job):
        calls.append(job)
        if len(calls) == 4:
            raise KeyboardInterrupt
        return real(job)

    monkeypatch.setattr(experiments, "run_job", interrupted_on_the_fourth)
    out = tmp_path / "out"
    assert experiments.main([*SMALL, "--out", str(out), "--jobs", "1"]) == 1
    assert len(read_rows(out)) == 3
    summary = json.loads((out / "summary.json").read_text())
    assert not summary["complete"]
    assert (summary["runs_done"], summary["runs_planned"]) == (3, 9)
    assert not (out / "figures").exists()
    assert "interrupted: 3 of 9 runs" in capsys.readouterr().err


def _group_leaders(pid: int) -> list[int]:
    """The children of ``pid`` (from /proc) that lead a process group of their own.

    A child can exit (and be reaped) between the listing and the group lookup: the killed
    worker does, while the pool forks its successor. It is then not listed.
    """
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rpartition(")")[2].split()
            child = int(stat.parent.name)
            if int(fields[1]) == pid and os.getpgid(child) == child:
                found.append(child)
        except (OSError, IndexError):  # it exited meanwhile
            continue
    return found


def _poll(predicate, what: str) -> None:
    deadline = time.monotonic() + WAIT_SEC
    while not predicate():
        assert time.monotonic() < deadline, f"timed out waiting for {what}"
        time.sleep(0.05)


@contextmanager
def _never_ending_experiment(out):
    """Two runs that do not end, on two workers: one works, one waits for a task."""
    never_ending = ["--seeds", "2", "--strategies", "pursuit", "--prey", "evasive",
                    "--prey-speed-ratio", "1.5", "--max-iterations", "100000"]
    proc = subprocess.Popen(
        [sys.executable, "-m", "wolfhunt_ros.study.experiments", *never_ending, "--jobs", "2",
         "--out", str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
        start_new_session=True)
    workers: list[int] = []
    try:
        def started() -> bool:
            assert proc.poll() is None, proc.communicate()[1]
            workers[:] = _group_leaders(proc.pid)
            return len(workers) == 2
        _poll(started, "two workers in process groups of their own")
        yield proc, workers
    finally:
        for pid in (proc.pid, *workers):
            with suppress(ProcessLookupError):
                os.killpg(pid, signal.SIGKILL)
        proc.wait()


def test_a_signal_to_the_whole_process_group_stops_the_runs(tmp_path):
    """`timeout`, a terminal or a CI signal the group; the workers must not take it.

    A pool worker killed while it waits for a task holds the pool's queue lock, and the
    parent's Pool.terminate then waited for it forever (it did, with an idle worker).
    """
    out = tmp_path / "out"
    with _never_ending_experiment(out) as (proc, workers):
        os.killpg(proc.pid, signal.SIGTERM)
        _, err = proc.communicate(timeout=WAIT_SEC)
    assert proc.returncode == 1, err
    assert "interrupted: 0 of 2 runs" in err
    assert not json.loads((out / "summary.json").read_text())["complete"]
    assert not any(process_alive(worker) for worker in workers)  # joined


def test_a_worker_the_pool_respawned_stops_as_the_first_ones_do(tmp_path):
    """A worker that died (a crash, the OOM killer) is forked again by the pool's thread."""
    with _never_ending_experiment(tmp_path / "out") as (proc, workers):
        busy: list[int] = []

        def running() -> bool:  # the one worker with the runs; the other waits for a task
            busy[:] = [w for w in workers if process_state(w) == "R"]
            return len(busy) == 1
        _poll(running, "the worker with the runs to run")
        os.kill(busy[0], signal.SIGKILL)
        first = set(workers)

        def respawned() -> bool:
            new = [w for w in _group_leaders(proc.pid) if w not in first]
            workers.extend(new)
            return bool(new)
        _poll(respawned, "the pool to fork a worker again")
        os.kill(proc.pid, signal.SIGTERM)
        _, err = proc.communicate(timeout=WAIT_SEC)
    assert proc.returncode == 1, err
    assert "interrupted: 0 of 2 runs" in err
    assert not any(process_alive(worker) for worker in workers)


def test_a_parent_killed_outright_leaves_no_worker_behind(tmp_path):
    with _never_ending_experiment(tmp_path / "out") as (proc, workers):
        proc.kill()
        proc.wait()
        _poll(lambda: not any(process_alive(w) for w in workers),
              "the workers to die with their parent")


@pytest.mark.parametrize(("argv", "words"), [
    (["--strategies", "greedy"], "--strategies: 'greedy' is not a known strategy"),
    (["--seeds", "0"], "--seeds: 0 is too small"),
    (["--random", "2", "--robots", "5", "--prey-count", "2"], "--robots: 5 is too small"),
    (["--random", "2", "--prey-count", "2"], "--prey-count: 2 prey need at least 6 robots a "
     "scene, and the default --robots 4 6 8 has 4; allowed: --robots N ... with every N >= 6"),
    (["--random", "0", "--robots", "4"], "--random: 0 is too small; allowed: an integer >= 1"),
    (["--seeds", "2", "--obstacles", "6", "12"], "--obstacles: given without --random: it "
     "shapes the random scenes; allowed: --random N --obstacles ..."),
    (["--config", "x.yaml", "--prey-count", "2"], "--prey-count: given without --random"),
    (["--preset", "open", "--size", "30"], "--preset: it sets the experiments itself, but "
     "--size was given"),
    (["--prey-speed-ratio", "0.5"], "given without a prey that flees"),
    (["--prey", "evasive", "--prey-speed-ratio", "-1"], "--prey-speed-ratio: -1.0 is out"),
    (["--max-iterations", "0"], "--max-iterations: 0 is out of range"),
    (["--preset", "results", "--seeds", "3", "--config", "x.yaml"], "--preset: it sets"),
    (["--config", "/nonexistent.yaml"], "--config /nonexistent.yaml: cannot be read (No such "
     "file or directory); allowed: a readable YAML file"),
    (["--obstacles", "5", "2", "--random", "1"], "--obstacles"),
    (["--jobs", "0"], "--jobs: 0 is too small"),
    (["--random", "3", "--seeds", "50"], "--seeds: given with --random alone"),
    (["--prey", "stuck"], "--prey: 'stuck' is not a known choice; allowed: random, evasive"),
    (["--preset", "everything"], "--preset: 'everything' is not a known preset; allowed: "
     "open, results"),
    (["--preset", "open", "--first-seed", "-1"], "--first-seed: -1 is too small"),
    (["--strategies", "paper", "paper"], "--strategies: paper is given twice"),
    (["--prey", "maxmin", "--prey-speed-ratio", "0.8", "0.8"], "--prey-speed-ratio: 0.8 is "
     "given twice"),
    (["--random", "2", "--size", "inf"], "--size: inf is not a side; allowed: a finite"),
    (["--seeds", "1", "--doc", "."], "--doc: '.' is not a file path"),
    (["--random", "1", "--robots", "4", "--size", "2"], "--size: 2: could not place "),
    (["--preset", "open", "--sets", "open-inside-gap-1.0-4"], "--sets: open-inside-gap-1.0-4: "
     "not a set of the preset open (did you mean open-inside-gap-1-4?); allowed: "),
    (["--preset", "open", "--max-iterations", "9"], "allowed: --preset with only --sets, "
     "--seeds, --first-seed, --out, --jobs, --cluster, --doc"),
    (["--preset", "results", "--max-iterations", "9"], "allowed: --preset with only --sets, "
     "--seeds, --first-seed, --out, --strategies, "),
    (["--bogus"], "unrecognized arguments"),
])
def test_bad_input_exits_2_with_a_message(tmp_path, capsys, argv, words):
    with pytest.raises(SystemExit) as info:
        raise SystemExit(experiments.main([*argv, "--out", str(tmp_path / "out")]))
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert words in err and "Traceback" not in err
    if words.startswith("--"):  # the option comes first in the line
        assert f"wolfhunt-experiments: error: {words}" in err
    assert not (tmp_path / "out").exists()


def test_an_option_refused_on_a_set_s_file_names_the_file(tmp_path, capsys):
    holonomic = tmp_path / "holo.yaml"
    shutil.copy(default_scenario_path(), holonomic)
    assert experiments.main(["--config", str(holonomic), "--yaw-noise", "0.1", "--out",
                             str(tmp_path / "out")]) == 2
    assert capsys.readouterr().err.startswith(
        f"wolfhunt-experiments: error: --config {holonomic}: --yaw-noise: 0.1 is a heading's "
        "noise")
    # the file named as it is read: ./x.yaml is x.yaml
    assert experiments.main(["--config", "./nowhere.yaml", "--out", str(tmp_path / "out")]) == 2
    assert "error: --config nowhere.yaml: cannot be read" in capsys.readouterr().err


@pytest.mark.parametrize("where", ["out", "doc"])
def test_an_output_folder_that_cannot_be_made_is_refused_before_any_run(tmp_path, capsys,
                                                                         monkeypatch, where):
    monkeypatch.setattr(experiments, "execute", lambda *_: pytest.fail("it ran"))
    (tmp_path / "afile").write_text("")
    out, doc = tmp_path / "out", tmp_path / "doc.md"
    if where == "out":
        out = tmp_path / "afile" / "deeper" / "out"
    else:
        doc = tmp_path / "afile" / "doc.md"
    assert experiments.main([*SMALL, "--out", str(out), "--doc", str(doc)]) == 2
    err = capsys.readouterr().err
    assert f"--{where}: {tmp_path / 'afile'}" in err
    assert f"{tmp_path / 'afile'} is a file, not a folder" in err


def test_an_error_in_one_of_several_scenario_files_names_that_file(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text(default_scenario_path().read_text().replace("seed: 0", "seed: north"))
    assert experiments.main(["--config", str(default_scenario_path()), str(bad), "--seeds",
                             "1", "--out", str(tmp_path / "out")]) == 2
    assert f"error: --config {bad}: seed: expected an integer" in capsys.readouterr().err


def test_earlier_results_are_never_overwritten(tmp_path, capsys):
    (tmp_path / "runs.csv").write_text("earlier\n")
    assert experiments.main([*SMALL, "--out", str(tmp_path)]) == 2
    assert "not an empty folder" in capsys.readouterr().err
    assert (tmp_path / "runs.csv").read_text() == "earlier\n"


SWEPT = ("wsa.step_factor", "wsa.directions", "prey.motion", "apf.repulsion")


def test_rows_read_back_exactly_as_written_and_write_the_same_file(tmp_path):
    rows = [a_run(),
            a_run(set="random-4-evasive-0.8", scenario="random-12", strategy="no-apf",
                  seed=12, prey="evasive", speed_ratio=0.8, captured=False,
                  capture_iteration=None, capture_x=None, capture_y=None, iterations=200,
                  prey_captured=0, collisions=3, min_obstacle_clearance=None, failure="corner",
                  flush=True, wall_capture_iteration=None, mean_path_length=0.1 + 0.2,
                  point={"wsa.step_factor": 0.06000000000000001, "wsa.directions": 12,
                         "prey.motion": "evasive", "apf.repulsion": 1.0}),
            a_run(prey_count=2, prey_captured=1, flush=None, wall_capture_iteration=None,
                  min_robot_separation=5e-324, capture_x=-0.0, point={"wsa.directions": 4}),
            a_run(set="open-inside-gap-1-4", escaped=False, left_hull=True,
                  capture_bound=math.inf),
            a_run(set="open-inside-gap-0.8-4", escaped=False, left_hull=False,
                  capture_bound=26.000000000000004)]
    path = tmp_path / "runs.csv"
    runs.write_runs(path, rows, SWEPT)
    assert runs.read_runs(path) == (rows, SWEPT)
    lines = path.read_text().splitlines()
    assert lines[0] == (  # the format is an API: these columns in this order
        "set,scenario,strategy,seed,robots,obstacles,prey_count,prey,speed_ratio,captured,"
        "capture_iteration,capture_x,capture_y,iterations,prey_captured,collisions,"
        "min_obstacle_clearance,min_robot_separation,mean_path_length,complete,failure,flush,"
        "wall_capture_iteration,escaped,left_hull,capture_bound,wsa.step_factor,"
        "wsa.directions,prey.motion,apf.repulsion")
    assert ",0.30000000000000004,True,corner,True,," in lines[2]  # 17 digits, exact
    assert lines[2].endswith(",0.06000000000000001,12,evasive,1.0")
    assert lines[3].endswith(",,4,,")
    again = tmp_path / "again.csv"
    runs.write_runs(again, *runs.read_runs(path))
    assert again.read_bytes() == path.read_bytes()


finite_or_none = st.none() | st.floats(allow_nan=False)


@given(st.floats(allow_nan=False), finite_or_none, finite_or_none,
       st.none() | st.booleans(), st.none() | st.integers(0, 10**6), st.booleans())
def test_any_float_bool_and_none_reads_back(tmp_path_factory, length, clearance, ratio, flush,
                                            iteration, captured):
    row = a_run(mean_path_length=length, min_obstacle_clearance=clearance, speed_ratio=ratio,
                flush=flush, capture_iteration=iteration, captured=captured,
                point={"apf.repulsion": length})
    path = tmp_path_factory.mktemp("rows") / "runs.csv"
    runs.write_runs(path, [row], ("apf.repulsion",))
    assert runs.read_runs(path).rows == [row]


@pytest.mark.parametrize(("edit", "words"), [
    (lambda lines: [], "runs.csv: empty, not a runs.csv (no header line)"),
    (lambda lines: [lines[0].replace("captured,capture_iteration", "caught,capture_iteration"),
                    *lines[1:]],
     "runs.csv: line 1 (the header), column 10: 'caught' where 'captured' belongs"),
    (lambda lines: [lines[0].rpartition(",")[0], *lines[1:]],
     "runs.csv: line 1 (the header), column 26: missing where 'capture_bound' belongs"),
    (lambda lines: [lines[0] + ",wsa.bogus", *(line + "," for line in lines[1:])],
     "runs.csv: line 1 (the header), column 27: 'wsa.bogus' is not a swept field"),
    (lambda lines: [*lines[:2], lines[2].rpartition(",")[0]],
     "runs.csv: line 3: 25 cells, the header has 26"),
    (lambda lines: [lines[0], lines[1].replace(",True,9,", ",yes,9,"), lines[2]],
     "runs.csv: line 2, column captured: 'yes' is not True or False"),
    (lambda lines: [*lines[:2], lines[2].replace("paper,1,4,", "paper,1.5,4,")],
     "runs.csv: line 3, column seed: '1.5' is not an integer"),
    (lambda lines: [lines[0], lines[1].replace(",11.25,9,", ",11.25,,"), lines[2]],
     "runs.csv: line 2, column iterations: empty, but the column always has a value "
     "(an integer)"),
    (lambda lines: [lines[0], lines[1].replace(",7.5,", ",far,"), lines[2]],
     "runs.csv: line 2, column mean_path_length: 'far' is not a number"),
])
def test_a_bad_runs_file_is_refused_naming_the_line_column_and_problem(tmp_path, edit, words):
    path = tmp_path / "runs.csv"
    runs.write_runs(path, [a_run(), a_run(seed=1)])
    path.write_text("".join(f"{line}\n" for line in edit(path.read_text().splitlines())))
    with pytest.raises(runs.RunsFileError) as info:
        runs.read_runs(path)
    message = str(info.value)
    assert message.startswith(f"{tmp_path}/{words}"), message
    assert "\n" not in message and info.value.__cause__ is None


def test_a_missing_or_binary_runs_file_is_refused(tmp_path):
    with pytest.raises(runs.RunsFileError, match=r"/missing.csv: cannot be read \(No such"):
        runs.read_runs(tmp_path / "missing.csv")
    (tmp_path / "runs.csv").write_bytes(b"\xff\xfe\x00")
    with pytest.raises(runs.RunsFileError, match=r"/runs.csv: not a CSV file in UTF-8"):
        runs.read_runs(tmp_path / "runs.csv")


def test_wilson_interval_by_hand():
    # 8 of 10, z = 1.96, z² = 3.8416: centre (0.8 + 3.8416/20) / (1 + 3.8416/10)
    # = 0.99208 / 1.38416 = 0.716738; half-width 1.96 sqrt(0.8 x 0.2/10 + 3.8416/400)
    # / 1.38416 = 1.96 x 0.160012 / 1.38416 = 0.226580: [0.490158, 0.943318].
    low, high = outcomes.wilson(8, 10)
    assert low == pytest.approx(0.490158, abs=1e-5)
    assert high == pytest.approx(0.943318, abs=1e-5)
    assert outcomes.wilson(0, 5)[0] == 0.0 and outcomes.wilson(5, 5)[1] == 1.0


def test_student_t_against_hand_worked_quantiles():
    # df = 1: P(|T| <= t) = 2 atan(t)/π, so t = tan(0.475π) = 12.706205 at 95%.
    # df = 2: P(|T| <= t) = t/sqrt(t² + 2), so t² = 2 x 0.95²/(1 - 0.95²): t = 4.302653.
    assert stats.t_quantile(0.95, 1) == pytest.approx(12.706205, abs=1e-6)
    assert stats.t_quantile(0.95, 2) == pytest.approx(4.302653, abs=1e-6)
    # Printed tables (e.g. NIST/SEMATECH): 2.571 for 5, 2.228 for 10, 2.042 for 30,
    # 1.984 for 100; towards the normal 1.960.
    for df, table in ((5, 2.571), (10, 2.228), (30, 2.042), (100, 1.984), (5000, 1.960)):
        assert stats.t_quantile(0.95, df) == pytest.approx(table, abs=5e-4)
    assert stats.t_within(stats.t_quantile(0.99, 7), 7) == pytest.approx(0.99)


def test_paired_difference_by_hand():
    # Iterations of a: 10, 20, 30; of b: 12, 21, 35 on the same runs. Differences -2, -1,
    # -5: mean -8/3 = -2.6667; sample sd sqrt(((2/3)² + (5/3)² + (7/3)²) / 2) = sqrt(13/3)
    # = 2.081666; Student's t for 2 degrees of freedom 4.302653 (above); half-width
    # 4.302653 x 2.081666 / sqrt(3) = 5.171145: [-7.837812, 2.504478].
    rows = [a_run(set="s", strategy=strategy, scenario="x", seed=seed, iterations=value)
            for strategy, values in (("a", (10, 20, 30)), ("b", (12, 21, 35)))
            for seed, value in enumerate(values)]
    mean, low, high, n = stats.paired_difference(rows, "s", "a", "b")
    assert n == 3
    assert mean == pytest.approx(-2.6667, abs=1e-4)
    assert (low, high) == (pytest.approx(-7.837812, abs=1e-5),
                           pytest.approx(2.504478, abs=1e-5))


def test_the_results_preset_runs_its_main_sets_on_both_drives():
    specs = presets.results_preset()
    diff = [s for s in specs if s.drive == "diff_drive"]
    assert [s.name for s in diff] == [f"{name}-diff" for name in presets.DIFF_DRIVE_SETS]
    described = [{**s.describe(), "wall_time_s": None} for s in specs]
    for spec in diff:
        twin = report._holonomic_twin({**spec.describe(), "wall_time_s": None}, described)
        assert twin is not None and f"{twin['name']}-diff" == spec.name
        _, scenario, _, _ = spec.runs()[0]
        assert scenario.robot.drive == "diff_drive"


def test_a_preset_runs_the_seeds_from_first_seed_on(tmp_path, monkeypatch):
    paper = str(default_scenario_path())
    monkeypatch.setitem(presets.PRESETS, "results", presets.Preset(lambda: [
        presets.SetSpec("paper", paper, seeds=3, max_iterations=5)], report.write_doc))
    out = tmp_path / "out"
    assert experiments.main(["--preset", "results", "--strategies", "paper", "--seeds", "2",
                             "--first-seed", "7", "--out", str(out), "--jobs", "1"]) == 0
    assert [r.seed for r in read_rows(out)] == [7, 8]
    assert json.loads((out / "summary.json").read_text())["sets"][0]["first_seed"] == 7


def test_diff_drive_sets_are_compared_with_their_holonomic_twins(tmp_path, monkeypatch):
    paper = str(default_scenario_path())
    monkeypatch.setitem(presets.PRESETS, "results", presets.Preset(lambda: [
        presets.SetSpec("paper", paper, seeds=3, max_iterations=40),
        presets.SetSpec("paper-diff", paper, seeds=3, max_iterations=40,
                        drive="diff_drive")], report.write_doc))
    out, doc = tmp_path / "out", tmp_path / "results.md"
    assert experiments.main(["--preset", "results", "--strategies", "paper", "encircle",
                             "--out", str(out), "--jobs", "1", "--doc", str(doc)]) == 0
    rows = [r for r in read_rows(out) if r.set == "paper-diff"]
    diff = with_drive(load_scenario(default_scenario_path()), "diff_drive")
    for row in rows:
        scenario = dataclasses.replace(diff, strategy=row.strategy, max_iterations=40)
        assert row.iterations == run(scenario, row.seed).summary["iterations"]
    summary = json.loads((out / "summary.json").read_text())
    groups = {(g["set"], g["strategy"]): g for g in summary["groups"]}
    text = doc.read_text()
    assert "### What the robot model costs (`diff_drive` against `holonomic`)" in text
    for strategy in ("paper", "encircle"):
        hol, dd = groups[("paper", strategy)], groups[("paper-diff", strategy)]
        mean = sum(r.iterations for r in rows if r.strategy == strategy) / 3 \
            - hol["mean_iterations"]
        assert (f"| paper | `{strategy}` | {report._pct(hol['capture_rate'])} -> "
                f"{report._pct(dd['capture_rate'])} | "
                f"{report._it(hol['capture_iteration_median'])} -> "
                f"{report._it(dd['capture_iteration_median'])} | {mean:+.2f} (") in text
        assert f"- `{strategy}`, diff_drive, paper scene: capture rate " in text


def test_flee_sets_report_failures_the_walls_rule_and_the_sealing_geometry(tmp_path):
    out, doc = tmp_path / "out", tmp_path / "results.md"
    argv = ["--random", "3", "--robots", "4", "5", "--prey", "maxmin", "--prey-speed-ratio",
            "1.0", "1.2", "--max-iterations", "12", "--strategies", "encircle", "voronoi",
            "--out", str(out), "--jobs", "1", "--doc", str(doc)]
    assert experiments.main(argv) == 0
    rows = read_rows(out)
    assert {r.set for r in rows} == {f"random-{n}-maxmin-{r}" for n in (4, 5)
                                     for r in ("1", "1.2")}
    for row in rows:
        assert (row.failure is None) == row.captured
        assert row.captured or row.failure in outcomes.FAILURES
        if row.captured:  # the paper's capture is one for the walls rule too
            assert row.wall_capture_iteration <= row.capture_iteration
    summary = json.loads((out / "summary.json").read_text())
    for group in summary["groups"]:
        assert sum(group["failures"].values()) == group["runs"] - group["captured"]
        assert group["flush_failures"] <= group["runs"] - group["captured"]
    text = doc.read_text()
    assert "### Prey that flee: failures, and the walls rule beside the paper's" in text
    assert "### A prey faster than the hunters: how many can seal it" in text
    assert "4 hunters at 1, 5 hunters at 1.2" in text
    assert "![Capture rate vs maxmin prey speed (random scenes)]" \
           "(results/rate_vs_speed_maxmin_random.png)" in text


def test_failure_kinds_flush_and_the_walls_rule_by_hand():
    scenario = load_scenario(default_scenario_path())  # 20 x 20, capture radius 2
    assert outcomes.failure_kind((1.0, 1.5), scenario) == "corner"
    assert outcomes.failure_kind((1.0, 10.0), scenario) == "wall"
    # The obstacle at (10, 10) of radius 0.7: its surface 0.3 from (11, 10), within a
    # robot's diameter (0.4).
    assert outcomes.failure_kind((11.0, 10.0), scenario) == "obstacle"
    assert outcomes.failure_kind((13.0, 7.0), scenario) == "stalemate"
    assert flush((0.1, 10.0), scenario.workspace, scenario.robot.radius)
    assert not flush((0.3, 10.0), scenario.workspace, scenario.robot.radius)
    # A prey flush on the west wall, robots north and south of it along the wall and one
    # east: the walls rule holds at the second line, the paper's never.
    def at(x: float, y: float) -> dict[str, object]:
        return {"position": [x, y], "role": "follower", "behaviour": "preying",
                "virtual_target": [x, y]}

    lines = [{"iteration": 0, "target": [0.0, 10.0], "leader": "c",
              "robots": {"a": at(3.0, 13.0), "b": at(3.0, 7.0), "c": at(5.0, 10.0)}},
             {"iteration": 1, "target": [0.0, 10.0], "leader": "c",
              "robots": {"a": at(0.2, 11.0), "b": at(0.2, 9.0), "c": at(1.5, 10.0)}}]
    assert outcomes.wall_capture_iteration(lines, scenario) == 1
