"""``wolfhunt-view`` with a client no one here wrote: Foxglove's ``@foxglove/ws-protocol``.

The client (``node_client/client.mjs``: ``FoxgloveClient`` on the ``ws`` package, decoding
with ``@foxglove/rosmsg2-serialization`` from each channel's advertised schema) runs under
Node, installed from npm at the versions of ``node_client/package-lock.json`` into
``build/node_client`` the first time. Without Node or npm the test fails and says so: it
is never silently green (CI has both).
"""

from __future__ import annotations

import hashlib
import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from ros_testing import DEMO, demo_env, processes_mentioning, reserved_domain_id
from wolfhunt_ros.core.config import default_scenario_path
from wolfhunt_ros.graph.topics import MARKERS, ROBOT_POSE
from wolfhunt_ros.tools.bagfile import read_bag

REPO = Path(__file__).resolve().parents[2]
SOURCE = Path(__file__).resolve().parent / "node_client"
INSTALLED = REPO / "build" / "node_client"
WAIT_SEC = 300
#: A real-time hunt of 20 iterations, about 20 s (a capture radius of 1 cm: no capture).
ITERATIONS, SEED = 20, 1
SUBPROTOCOLS = ("foxglove.websocket.v1", "foxglove.sdk.v1")
POSE = ROBOT_POSE.of("robot_1")


@pytest.fixture(scope="module")
def node_client() -> Path:
    """The client's folder, its packages installed with ``npm ci`` (once per lock file)."""
    missing = [tool for tool in ("node", "npm") if shutil.which(tool) is None]
    if missing:
        pytest.fail(f"{' and '.join(missing)} not found: this test needs Node 20 and npm "
                    "(https://nodejs.org) to run Foxglove's own client")
    lock = (SOURCE / "package-lock.json").read_bytes()
    stamp = INSTALLED / ".installed"
    wanted = hashlib.sha256(lock).hexdigest()
    if not (stamp.is_file() and stamp.read_text() == wanted):
        shutil.rmtree(INSTALLED, ignore_errors=True)
        INSTALLED.mkdir(parents=True)
        for name in ("package.json", "package-lock.json"):
            shutil.copy(SOURCE / name, INSTALLED / name)
        result = subprocess.run(["npm", "ci", "--no-audit", "--no-fund"], cwd=INSTALLED,
                                capture_output=True, text=True, timeout=WAIT_SEC)
        assert result.returncode == 0, f"npm ci failed:\n{result.stdout}{result.stderr}"
        stamp.write_text(wanted)
    shutil.copy(SOURCE / "client.mjs", INSTALLED / "client.mjs")
    return INSTALLED


def test_both_subprotocols_decode_every_marker_array_of_a_real_time_hunt(node_client,
                                                                         tmp_path):
    out, config = tmp_path / "run", tmp_path / "endless.yaml"
    config.write_text(default_scenario_path().read_text(encoding="utf-8")
                      + "capture: {radius: 0.01}\n")
    with reserved_domain_id() as domain_id:
        demo = subprocess.Popen(
            [str(DEMO), "--config", str(config), "--realtime", "--view", "--view-port", "0",
             "--seed", str(SEED),
             "--max-iterations", str(ITERATIONS), "--no-plot", "--out", str(out),
             "--timeout", str(WAIT_SEC)],
            env=demo_env(domain_id), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
            text=True)
        clients, lines = [], []
        try:
            for line in demo.stdout:  # bounded: --timeout ends the run
                lines.append(line)
                found = re.search(r"live view on (ws://\S+)", line)
                if found:  # the graph starts once the view serves
                    clients = [subprocess.Popen(
                        ["node", "client.mjs", found.group(1), subprotocol, str(WAIT_SEC),
                         MARKERS.name, POSE], cwd=node_client, stdout=subprocess.PIPE,
                        stderr=subprocess.PIPE, text=True) for subprotocol in SUBPROTOCOLS]
            demo.wait(timeout=WAIT_SEC)
            # the view stopped with the run: each client ends on the server's close
            results = [client.communicate(timeout=WAIT_SEC) for client in clients]
        finally:
            for process in (demo, *clients):
                if process.poll() is None:
                    process.kill()
        leftovers = processes_mentioning(str(tmp_path))
    output = "".join(lines)
    assert demo.returncode == 0, output
    assert len(results) == 2, output
    recorded = [m.msg for m in read_bag(out / "bag", [MARKERS.name]) if m.msg.markers]
    stamps = [[a.markers[0].header.stamp.sec, a.markers[0].header.stamp.nanosec]
              for a in recorded]
    last_pose = [m.msg for m in read_bag(out / "bag", [POSE])][-1].position
    for subprotocol, (stdout, stderr) in zip(SUBPROTOCOLS, results, strict=True):
        got = json.loads(stdout)
        assert got["subprotocol"] == subprotocol and got["errors"] == [], (got, stderr)
        assert {MARKERS.name, POSE} <= set(got["advertised"])
        # from the first array it got, every one the world sent, in order: none lost
        received = got["stamps"][MARKERS.name]
        first = stamps.index(received[0])
        assert received == stamps[first:], subprotocol
        assert len(received) >= ITERATIONS // 2  # it watched most of the hunt
        assert got["markersPerArray"] == max(len(a.markers) for a in recorded)
        # the poses at the full rate, the last one decoded exactly as recorded
        assert got["counts"][POSE] >= 5 * ITERATIONS
        assert got["last"][POSE] == [last_pose.x, last_pose.y]
    assert leftovers == []
