"""``wolfhunt-experiments``: Monte-Carlo evaluation of the strategies, headless.

An experiment is a list of *sets*: one scenario file run over many seeds, or many random
scenes (one run each, its seed the scene's), each with an optional prey model and an
optional parameter sweep (:mod:`wolfhunt_ros.study.sweep`: every scene at every grid point).
Every run of a set is made with every strategy asked for, so the strategies and the grid
points are compared on the same scenes and seeds. The runs are spread over worker processes,
or over the workers of a Dask cluster (:mod:`wolfhunt_ros.study.cluster`); each depends only on
its scenario, strategy, seed and grid point, so the results depend neither on the number of
workers nor on the backend.

Written into ``--out`` (a new or empty folder), each file atomically:

* ``runs.csv``: one row per run in a fixed order, a :class:`~wolfhunt_ros.study.runs.RunRow`
  (:func:`~wolfhunt_ros.study.runs.write_runs`: its columns, then a column per swept field);
* ``summary.json``: the sets, and per set, strategy and grid point the capture rate with
  its 95% Wilson interval, the median capture iteration with its 95% interval, the p90,
  collisions, minimum clearances, mean path length, the failures by kind and the capture
  under the walls rule (:func:`aggregate`), the wall time, and ``complete``;
* ``figures/*.png`` and, with ``--doc``, the results page (:mod:`wolfhunt_ros.study.report`) or
  the preset's own page (``sensitivity``: :mod:`wolfhunt_ros.study.sensitivity`; ``open``:
  :mod:`wolfhunt_ros.study.open_field`).

Interrupted (Ctrl-C, SIGTERM), or stopped by a cluster worker that runs other code, it
writes the runs finished so far with ``complete: false`` in ``summary.json``, draws no
figures, says so, and exits 1. Bad input exits 2.
"""

from __future__ import annotations

import dataclasses
import multiprocessing
import multiprocessing.connection
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import FrameType
from typing import Any

from tqdm import tqdm

from ..cli import (
    EXIT_BAD_INPUT,
)
from ..core.config import ConfigError, default_scenario_path
from ..core.engine import run
from ..core.geometry import flush
from ..core.io import write_json
from ..core.scenario import Scenario
from ..core.strategy import STRATEGIES
from ..core.trace import TraceRecord
from .arguments import argument_parser, check_out, make_folders, specs_from_args
from .cluster import CHUNK, ClusterBackend, WorkerCodeMismatch
from .figures import write_figures
from .open_field import OpenFieldWatch
from .open_field import bound as open_field_bound
from .outcomes import (
    aggregate,
    failure_kind,
    wall_capture_iteration,
)
from .presets import (
    PRESETS,
    SetSpec,
)
from .report import terminal_table, write_doc
from .runs import RunRow, write_runs
from .sweep import Point

EXIT_STOPPED = 1


@dataclass(frozen=True)
class Job:
    """One run: a scenario of a set, under one strategy, with one seed, at a grid point."""

    set_name: str
    label: str
    scenario: Scenario
    strategy: str
    seed: int
    point: Point = ()
    start: str | None = None
    """The open field's start (``inside``, ``outside``), or ``None`` for other scenes."""


def run_job(job: Job) -> RunRow:
    """Run one job; its row."""
    scenario = dataclasses.replace(job.scenario, strategy=job.strategy)
    # An open-field job (it has a start kind) is watched for the prey leaving the hull.
    watch = OpenFieldWatch(scenario) if job.start is not None else None
    result = run(scenario, job.seed, watch)
    summary = result.summary
    one_prey = len(scenario.target.starts) == 1
    end = TraceRecord.from_line(result.trace[-1]).target
    captured_at = summary["capture_position"]
    position: list[float | None] = [None, None] if captured_at is None else list(captured_at)
    paths = list(summary["path_length"].values())
    prey_captured = (sum(p["captured"] for p in summary["prey"]) if "prey" in summary
                     else int(summary["captured"]))
    return RunRow(
        set=job.set_name, scenario=job.label, strategy=job.strategy, seed=job.seed,
        robots=len(scenario.robots), obstacles=len(scenario.obstacles),
        prey_count=len(scenario.target.starts), prey=scenario.prey.motion,
        speed_ratio=scenario.prey.speed_ratio if scenario.prey.motion != "random" else None,
        captured=summary["captured"], capture_iteration=summary["capture_iteration"],
        capture_x=position[0], capture_y=position[1], iterations=summary["iterations"],
        prey_captured=prey_captured, collisions=summary["collisions"],
        min_obstacle_clearance=summary["min_obstacle_clearance"],
        min_robot_separation=summary["min_robot_separation"],
        mean_path_length=sum(paths) / len(paths), complete=summary["complete"],
        failure=failure_kind(end, scenario) if one_prey and not summary["captured"]
        else None,
        flush=flush(end, scenario.workspace, scenario.robot.radius) if one_prey else None,
        wall_capture_iteration=wall_capture_iteration(result.trace, scenario)
        if one_prey else None,
        escaped=None if watch is None else watch.escaped,
        left_hull=None if watch is None else watch.left_hull,
        capture_bound=None if job.start is None else open_field_bound(scenario, job.start),
        point=dict(job.point))


def _run_indexed(item: tuple[int, Job]) -> tuple[int, RunRow]:
    return item[0], run_job(item[1])


def _worker_init() -> None:
    # The parent handles Ctrl-C and SIGTERM; a worker is stopped by the pool. A worker is
    # in a process group of its own, so that a signal to the parent's group (a terminal's
    # Ctrl-C, `timeout`, a CI's stop) reaches the parent alone: a worker killed while it
    # holds the pool's task queue lock would hang the parent's Pool.terminate forever.
    # Out of the group, it ends when its parent does (a parent killed outright, SIGKILL,
    # leaves no worker behind): its parent's sentinel, a pipe, is closed by the parent's end.
    os.setpgrp()
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    parent = multiprocessing.parent_process()
    if parent is not None:
        threading.Thread(target=_end_with, args=(parent.sentinel,), daemon=True).start()


def _end_with(sentinel: int) -> None:
    multiprocessing.connection.wait([sentinel])
    os._exit(1)


def _raise_interrupt(signum: int, frame: FrameType | None) -> None:
    raise KeyboardInterrupt


Imap = Callable[[Callable[[Any], Any], Iterable[Any]], Iterator[Any]]
"""``imap(function, items)``: ``function`` of every item, in any order."""


class LocalBackend:
    """``imap_unordered`` over a pool of worker processes, or the built-in ``map`` for one."""

    def __init__(self, workers: int) -> None:
        self.jobs = workers
        self.where = f"{workers} worker process{'es' if workers > 1 else ''}"
        self._pool: Any = None

    def __enter__(self) -> Imap:
        """Start the pool; its ``imap``."""
        if self.jobs == 1:
            return map
        pool = self._pool = multiprocessing.Pool(self.jobs, initializer=_worker_init)
        return lambda function, items: pool.imap_unordered(function, items, chunksize=CHUNK)

    def __exit__(self, *exc: object) -> None:
        """Stop the pool."""
        if self._pool is not None:
            self._pool.terminate()
            self._pool.join()


Backend = LocalBackend | ClusterBackend


def execute(sets: Sequence[tuple[SetSpec, list[Job]]], backend: Backend
            ) -> tuple[list[RunRow | None], dict[str, float], str | None]:
    """Run every set's jobs; their rows, each set's wall time, why the runs stopped early.

    A job's row is None if it did not run; the reason is None if the runs did not stop. An
    interruption (``KeyboardInterrupt``, which SIGTERM raises too) or a cluster worker
    with other code stops the runs; the rows finished so far are kept.
    """
    rows: list[RunRow | None] = [None] * sum(len(jobs) for _, jobs in sets)
    times: dict[str, float] = {}
    previous = signal.signal(signal.SIGTERM, _raise_interrupt)
    bar = tqdm(total=len(rows), unit="run", disable=None, file=sys.stderr)
    stopped = None
    try:
        with backend as imap:
            offset = 0
            for spec, jobs in sets:
                bar.set_description(spec.name)
                start = time.perf_counter()
                for index, row in imap(_run_indexed, enumerate(jobs, start=offset)):
                    rows[index] = row
                    bar.update()
                times[spec.name] = time.perf_counter() - start
                offset += len(jobs)
                bar.write(f"{spec.name}: {len(jobs)} runs in {times[spec.name]:.1f} s",
                          file=sys.stderr)
    except KeyboardInterrupt:
        stopped = "interrupted"
    except WorkerCodeMismatch as exc:
        stopped = str(exc)
    finally:
        bar.close()
        signal.signal(signal.SIGTERM, previous)
    return rows, times, stopped


def swept_fields(specs: Sequence[SetSpec]) -> tuple[str, ...]:
    """Every swept field of the sets, in order of appearance: the CSV's last columns."""
    return tuple(dict.fromkeys(field for spec in specs for field, _ in spec.sweep))


def set_strategies(spec: SetSpec, strategies: Sequence[str]) -> list[str]:
    """The strategies a set runs: those of the command's that it compares, in its order."""
    if spec.strategies is None:
        return list(strategies)
    return [strategy for strategy in spec.strategies if strategy in strategies]


def summarize_experiment(specs: Sequence[SetSpec], strategies: Sequence[str],
                         rows: Sequence[RunRow]) -> list[dict[str, Any]]:
    """One entry per set, strategy and grid point with runs: :func:`aggregate` of its rows.

    A swept set's entries carry their ``point`` (field to value), in grid order.
    """
    groups = []
    for spec in specs:
        fields = [field for field, _ in spec.sweep]
        for strategy in set_strategies(spec, strategies):
            points: dict[tuple[Any, ...], list[RunRow]] = {}
            for r in rows:
                if r.set == spec.name and r.strategy == strategy:
                    points.setdefault(tuple(r.point[f] for f in fields), []).append(r)
            for values, members in points.items():
                point = ({"point": dict(zip(fields, values, strict=True))} if fields else {})
                groups.append({"set": spec.name, "strategy": strategy, **point,
                               **aggregate(members)})
    return groups


def _runs_of(spec: SetSpec) -> list[tuple[str, Scenario, int, Point]]:
    """The set's runs, its errors named by the option behind them.

    An error in its scenario file names the file (once: a file that cannot be read names
    itself), also an option's error (``--sweep``, ``--yaw-noise``) on it, but for the
    paper's scenario that runs when no ``--config`` is given; a random scene that cannot
    be drawn (obstacles that do not fit) names ``--size``.
    """
    try:
        return spec.runs()
    except ConfigError as exc:
        if spec.config is None or (exc.field_path.startswith("--")
                                   and Path(spec.config) == default_scenario_path()):
            raise
        where = str(Path(spec.config))
        field = "" if exc.field_path == where else f": {exc.field_path}"
        raise ConfigError(f"--config {where}{field}", exc.problem, exc.allowed) from None
    except ValueError as exc:
        if spec.config is not None or spec.start is not None:
            raise
        raise ConfigError("--size", f"{spec.size:g}: {exc}", "a workspace that the "
                          "--obstacles and robots fit in") from None


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; 0 done, 1 stopped early (partial results written), 2 bad input."""
    args = argument_parser().parse_args(argv)
    out = Path(args.out)
    try:
        for name in args.strategies or ():
            if name not in STRATEGIES:
                raise ConfigError("--strategies", f"{name!r} is not a known strategy",
                                  ", ".join(STRATEGIES))
        for option, values in (("--strategies", args.strategies or []),
                               ("--prey-speed-ratio", args.prey_speed_ratio)):
            twice = [v for k, v in enumerate(values) if v in values[:k]]
            if twice:
                raise ConfigError(option, f"{twice[0]} is given twice", "each value once")
        if args.jobs is not None and args.cluster:
            raise ConfigError("--jobs", "given with --cluster, whose workers run the runs",
                              "--jobs N for local processes, or --cluster ADDRESS")
        if args.jobs is not None and args.jobs < 1:
            raise ConfigError("--jobs", f"{args.jobs} is too small", "an integer >= 1")
        check_out(out)
        specs = specs_from_args(args)
        strategies = args.strategies or list(STRATEGIES)
        sets = [(spec, [Job(spec.name, label, scenario, strategy, seed, point, spec.start)
                        for label, scenario, seed, point in _runs_of(spec)
                        for strategy in set_strategies(spec, strategies)]) for spec in specs]
        planned = sum(len(jobs) for _, jobs in sets)
        jobs = args.jobs or os.cpu_count() or 1
        backend = (ClusterBackend(args.cluster) if args.cluster
                   else LocalBackend(min(jobs, planned)))
        try:
            make_folders(out, args.doc)
        except ConfigError:
            backend.__exit__(None, None, None)  # a cluster's client is connected
            raise
    except (ConfigError, ValueError) as exc:
        print(f"wolfhunt-experiments: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    load = os.getloadavg()
    start = time.perf_counter()
    results, times, stopped = execute(sets, backend)
    wall = time.perf_counter() - start
    rows = [row for row in results if row is not None]
    used = dict.fromkeys(s for spec in specs for s in set_strategies(spec, strategies))
    summary = {
        "command": " ".join(["wolfhunt-experiments", *(argv if argv is not None
                                                        else sys.argv[1:])]),
        "complete": stopped is None, "runs_planned": planned, "runs_done": len(rows),
        "jobs": backend.jobs if args.cluster else jobs, "cluster": args.cluster,
        "where": backend.where, "cpu_count": os.cpu_count(), "wall_time_s": wall,
        "load_average": {"start": list(load), "end": list(os.getloadavg())},
        "strategies": {name: STRATEGIES[name].description for name in used},
        "sets": [{**spec.describe(), "wall_time_s": times.get(spec.name)} for spec in specs],
        "groups": summarize_experiment(specs, strategies, rows),
    }
    write_runs(out / "runs.csv", rows, swept_fields(specs))
    write_json(out / "summary.json", summary)
    if stopped is not None:
        print(f"wolfhunt-experiments: {stopped}: {len(rows)} of {planned} runs written to "
              f"{out / 'runs.csv'}, summary marked incomplete", file=sys.stderr)
        return EXIT_STOPPED
    figures = write_figures(summary, rows, out / "figures")
    if args.doc:
        page = PRESETS[args.preset].page if args.preset else write_doc
        page(Path(args.doc), summary, rows, figures)
    print(terminal_table(summary["groups"]))
    print(f"{planned} runs in {wall:.1f} s on {backend.where}; wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
