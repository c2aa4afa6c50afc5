"""``wolfhunt-experiments --cluster``: a local Dask cluster of worker processes.

The cluster's CSV is the local one byte for byte; a worker SIGKILLed in the middle of a
task costs no run and duplicates none; a worker with other code stops the experiment.
"""

from __future__ import annotations

import json
import os
import signal
import sys
from collections import Counter

import cloudpickle
import pytest
from distributed import Client, LocalCluster
from distributed.diagnostics.plugin import WorkerPlugin

from wolfhunt_ros.core.config import default_scenario_path
from wolfhunt_ros.study import cluster, experiments, runs

ARGV = ["--seeds", "5", "--max-iterations", "40", "--strategies", "paper", "pursuit",
        "--random", "2", "--robots", "4", "--config", str(default_scenario_path()),
        "--sweep", "apf.repulsion=0.25,0.5"]
"""28 runs: 7 tasks of 4 (cluster.CHUNK), small enough for seconds, several per worker."""


@pytest.fixture
def local_cluster():
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as running:
        yield running


@pytest.fixture(scope="module")
def local_csv(tmp_path_factory):
    out = tmp_path_factory.mktemp("local") / "out"
    assert experiments.main([*ARGV, "--out", str(out), "--jobs", "1"]) == 0
    return (out / "runs.csv").read_text()


def run_key(row):
    return (row.set, row.scenario, row.strategy, row.seed, row.point["apf.repulsion"])


class CountingBar:
    """Stands in for tqdm: counts the progress the runs report."""

    updates = 0

    def __init__(self, total, **kwargs):
        self.total = total

    def update(self, n=1):
        CountingBar.updates += n

    def set_description(self, text):
        pass

    def write(self, text, file=None):
        pass

    def close(self):
        pass


def test_a_cluster_run_is_the_local_run_bit_for_bit(local_cluster, local_csv, tmp_path,
                                                     monkeypatch):
    monkeypatch.setattr(experiments, "tqdm", CountingBar)
    CountingBar.updates = 0
    out = tmp_path / "out"
    assert experiments.main([*ARGV, "--out", str(out), "--cluster",
                             local_cluster.scheduler_address]) == 0
    assert (out / "runs.csv").read_text() == local_csv
    assert CountingBar.updates == 28
    summary = json.loads((out / "summary.json").read_text())
    assert summary["cluster"] == local_cluster.scheduler_address and summary["jobs"] == 2
    assert "Dask cluster" in summary["where"]


class KillOnce(WorkerPlugin):
    """SIGKILLs the first worker process to start a task after ``after`` of its own.

    A marker file created exclusively makes it once for the whole cluster, the worker the
    nanny restarts included; it holds the pid killed.
    """

    name = "kill-once"

    def __init__(self, marker, after):
        self.marker = marker
        self.after = after
        self.started = 0

    def transition(self, key, start, finish, **kwargs):
        if finish != "executing":
            return
        self.started += 1
        if self.started <= self.after:
            return
        try:
            fd = os.open(self.marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            return
        os.write(fd, str(os.getpid()).encode())
        os.close(fd)
        os.kill(os.getpid(), signal.SIGKILL)


def test_a_killed_worker_costs_no_run_and_duplicates_none(local_cluster, local_csv,
                                                          tmp_path, monkeypatch):
    monkeypatch.setattr(experiments, "tqdm", CountingBar)
    CountingBar.updates = 0
    marker = tmp_path / "killed"
    cloudpickle.register_pickle_by_value(sys.modules[__name__])
    try:
        with Client(local_cluster.scheduler_address, set_as_default=False) as client:
            pids = set(client.run(os.getpid).values())
            client.register_plugin(KillOnce(str(marker), after=1))
            out = tmp_path / "out"
            assert experiments.main([*ARGV, "--out", str(out), "--cluster",
                                     local_cluster.scheduler_address]) == 0
    finally:
        cloudpickle.unregister_pickle_by_value(sys.modules[__name__])
    killed = int(marker.read_text())
    assert killed in pids, "the plugin killed no worker of the cluster"
    processing = Counter(entry[0] for entry in local_cluster.scheduler.transition_log
                         if entry[2] == "processing")
    assert max(processing.values()) >= 2, "no task was run again"
    keys = [run_key(r) for r in runs.read_runs(out / "runs.csv").rows]
    assert len(keys) == len(set(keys)) == 28
    assert (out / "runs.csv").read_text() == local_csv
    assert CountingBar.updates == 28


def test_a_worker_with_other_code_stops_the_experiment(local_cluster, tmp_path, monkeypatch,
                                                       capsys):
    monkeypatch.setattr(cluster, "code_fingerprint", lambda: "0123456789abcdef")
    out = tmp_path / "out"
    assert experiments.main([*ARGV, "--out", str(out), "--cluster",
                             local_cluster.scheduler_address]) == 1
    err = capsys.readouterr().err
    assert "runs other wolfhunt_ros code" in err and "the client's 0123456789abcdef" in err
    summary = json.loads((out / "summary.json").read_text())
    assert not summary["complete"] and summary["runs_done"] == 0


def test_a_task_refuses_other_code():
    with pytest.raises(cluster.WorkerCodeMismatch, match="runs other wolfhunt_ros code"):
        cluster.run_chunk([1, 2], str, "not this code")
    assert cluster.run_chunk([1, 2], str, cluster.code_fingerprint()) == ["1", "2"]


@pytest.mark.parametrize(("address", "words"), [
    ("scheduler:8786", "--cluster: 'scheduler:8786' is not an address; allowed: a Dask "
     "scheduler's address, tcp://HOST:PORT"),
    ("http://scheduler:8786", "'http://scheduler:8786' is not an address"),
    ("tcp://scheduler", "'tcp://scheduler' is not an address"),
    ("tcp://scheduler:99999", "'tcp://scheduler:99999' is not an address"),
])
def test_a_bad_cluster_address_exits_2(tmp_path, capsys, address, words):
    assert experiments.main(["--seeds", "1", "--out", str(tmp_path / "out"), "--cluster",
                             address]) == 2
    err = capsys.readouterr().err
    assert words in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()


def test_no_scheduler_at_the_address_exits_2(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(cluster, "CONNECT_TIMEOUT_S", 0.5)
    assert experiments.main(["--seeds", "1", "--out", str(tmp_path / "out"), "--cluster",
                             "tcp://127.0.0.1:1"]) == 2
    err = capsys.readouterr().err
    assert "--cluster: cannot connect to 'tcp://127.0.0.1:1'" in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_jobs_and_cluster_together_exit_2(tmp_path, capsys):
    assert experiments.main(["--out", str(tmp_path / "out"), "--jobs", "2", "--cluster",
                             "tcp://127.0.0.1:8786"]) == 2
    assert "--jobs: given with --cluster" in capsys.readouterr().err
