#!/usr/bin/env python3
"""Benchmark the node graph against the middleware's own floor.

Three measurements, in one run, printed as tables and written to ``--out`` (JSON):

* **floor**: the publish→subscribe round trip between two processes (a robot's
  ``nav_msgs/Odometry`` out, a ``geometry_msgs/Twist`` back, the graph's stream QoS and
  the nodes' executor): the least any lockstep step pays;
* **lockstep**: control steps per second of a hunt that runs its full ``--iterations``
  (capture radius 1 cm), all nodes in one process and as separate processes
  (``wolfhunt_ros.launch.demo`` without recorder), and the step time over the floor;
* **real time** at a 20 Hz control rate with N hunter processes: the share of late or
  missing commands (the world's count: at a tick, a robot from which no ``cmd_vel`` came
  since the previous tick's poses), the control rate achieved, and each process's CPU use
  (``/proc/<pid>/stat``) and resident memory (``/proc/<pid>/status``) during the hunt; the
  processes are the ones the launcher lists in the run's ``logs/pids.json``.

Every measurement runs under ``SCHED_BATCH``, as the launcher runs the graph's processes
(``launch.processes.batch_scheduled``). Not a test: the defaults take about three minutes
(``--quick``: every table at small sizes, about half a minute). ``ROS_DOMAIN_ID`` picks the
domain.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import rclpy
import yaml
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from rclpy.context import Context
from soak import processes_of, rss_kib

from wolfhunt_ros.core.config import default_scenario_path, load_scenario, scenario_to_dict
from wolfhunt_ros.core.generate import random_scenario
from wolfhunt_ros.graph.convert import odometry_to_msg, pose_from_msg, step_from_stamp
from wolfhunt_ros.graph.support import STREAM_QOS, NodeExecutor
from wolfhunt_ros.launch.demo import DEFAULT_ENV
from wolfhunt_ros.launch.processes import batch_scheduled
from wolfhunt_ros.nodes.inprocess import build_graph

PING_TOPIC, PONG_TOPIC = "/bench/ping", "/bench/pong"
HUNT_OVER = re.compile(r"hunt over: .*; (\d+) iterations in ([\d.]+) s")
LATE = re.compile(r"realtime: (\d+) of (\d+) commands late or missing")
TICKS = os.sysconf("SC_CLK_TCK")
WAIT_SEC = 60.0


#: The ping's stamp that tells the pong process to end.
STOP_STEP = 10_000_000
PERIOD = 0.1


def pong() -> None:
    """The echo side of the round trip (a child process): answer each pose with its step."""
    rclpy.init()
    node = rclpy.create_node("bench_pong")
    publisher = node.create_publisher(Twist, PONG_TOPIC, STREAM_QOS)
    done = []

    def on_ping(msg: Odometry) -> None:
        step = step_from_stamp(pose_from_msg(msg)[2] or 0, PERIOD)
        if step == STOP_STEP:
            done.append(True)
        answer = Twist()
        answer.linear.x = float(step)
        publisher.publish(answer)

    node.create_subscription(Odometry, PING_TOPIC, on_ping, STREAM_QOS)
    executor = NodeExecutor()
    executor.add_node(node)
    deadline = time.monotonic() + 600.0
    while not done and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.1)
    node.destroy_node()
    rclpy.try_shutdown()


def round_trip(samples: int) -> dict[str, Any]:
    """Median and p99 of ``samples`` round trips to a child process (after 100 warm-up)."""
    child = subprocess.Popen([sys.executable, __file__, "--pong"], env=graph_env())
    context = Context()
    rclpy.init(context=context)
    node = rclpy.create_node("bench_ping", context=context)
    executor = NodeExecutor(context=context)
    executor.add_node(node)
    answered = [-1]
    publisher = node.create_publisher(Odometry, PING_TOPIC, STREAM_QOS)
    node.create_subscription(Twist, PONG_TOPIC,
                             lambda msg: answered.__setitem__(0, int(msg.linear.x)), STREAM_QOS)
    start_point = load_scenario(default_scenario_path()).robots[0].start
    times, lost = [], 0
    cpu = 0.0
    try:
        deadline = time.monotonic() + WAIT_SEC
        while (publisher.get_subscription_count() == 0
               or node.count_publishers(PONG_TOPIC) == 0):
            if time.monotonic() > deadline:
                raise RuntimeError("the pong process did not appear")
            executor.spin_once(timeout_sec=0.05)
        for k in range(samples + 100):
            if k == 100:
                cpu = time.process_time() + (cpu_ticks(child.pid) or 0) / TICKS
            msg = odometry_to_msg(start_point, (0.0, 0.0, 0.0), k, PERIOD, "robot_1/base_link")
            start = time.perf_counter()
            publisher.publish(msg)
            deadline = time.monotonic() + 1.0
            while answered[0] != k and time.monotonic() < deadline:
                executor.spin_once(timeout_sec=0.1)
            if answered[0] != k:
                lost += 1
            elif k >= 100:
                times.append(time.perf_counter() - start)
        cpu = time.process_time() + (cpu_ticks(child.pid) or 0) / TICKS - cpu
        publisher.publish(odometry_to_msg(start_point, (0.0, 0.0, 0.0), STOP_STEP, PERIOD, "stop"))
        child.wait(timeout=10.0)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    times.sort()
    return {"samples": len(times), "lost": lost, "median_sec": statistics.median(times),
            "p99_sec": times[int(0.99 * (len(times) - 1))], "executor": NodeExecutor.__name__,
            "cpu_sec_per_round_trip": cpu / samples}


def graph_env() -> dict[str, str]:
    """The environment of the graph's processes (what ``run_demo.sh`` gives them)."""
    return {**DEFAULT_ENV, **os.environ}


def write_config(folder: Path, n_robots: int, iterations: int, control_rate: float) -> Path:
    """A scenario file for a hunt of ``n_robots`` that cannot end in capture.

    The paper's scene for 4 robots, a random one with 6 obstacles (``core/generate.py``,
    seed 1) for more; capture radius 1 cm.
    """
    if n_robots == 4:
        scenario = load_scenario(default_scenario_path())
    else:
        size = 20.0 * max(1.0, (n_robots / 8) ** 0.5)
        scenario = random_scenario(1, n_robots, 6, size=size)
    data = scenario_to_dict(scenario)
    data["capture"]["radius"] = 0.01
    data["max_iterations"] = iterations
    data["timing"]["control_rate"] = control_rate
    path = folder / f"robots{n_robots}-rate{control_rate:g}-it{iterations}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


def lockstep_in_process(config: Path) -> dict[str, Any]:
    """One lockstep hunt with every node in this process, on one executor; its CPU time."""
    for key, value in DEFAULT_ENV.items():
        os.environ.setdefault(key, value)
    context = Context()
    rclpy.init(context=context)
    graph = build_graph(context, str(config))
    executor = NodeExecutor(context=context)
    try:
        graph.add_to(executor)
        deadline = time.monotonic() + 600.0
        cpu = None
        while not graph.world.finished and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.1)
            if cpu is None and graph.world.started:
                cpu = time.process_time()
        if not graph.world.finished or cpu is None:
            raise RuntimeError(f"the in-process hunt of {config.name} did not end in 600 s")
        elapsed = time.monotonic() - graph.world.started_at
        cpu = time.process_time() - cpu
        steps = graph.world.hunt.world.step
    finally:
        executor.shutdown(timeout_sec=5.0)
        graph.destroy()
        rclpy.try_shutdown(context=context)
    return {"steps": steps, "seconds": elapsed, "cpu_seconds": cpu}


def launch(config: Path, out: Path, realtime: bool, sample_sec: float) -> dict[str, Any]:
    """Run the graph as separate processes; sample each one's CPU time and memory.

    The samples that count are those between the world's "hunt started" and "hunt over"
    log lines.
    """
    command = [sys.executable, "-m", "wolfhunt_ros.launch.demo", "--config", str(config),
               "--out", str(out), "--no-record", "--no-plot", "--timeout", "600",
               *(["--realtime"] if realtime else [])]
    log = out.parent / f"{out.name}.out"
    first: dict[str, tuple[float, int]] = {}
    last: dict[str, tuple[float, int, int]] = {}
    with log.open("w") as stream:
        demo = subprocess.Popen(command, stdout=stream, stderr=subprocess.STDOUT,
                                env=graph_env())
        world_log = out / "logs" / "world.log"
        while demo.poll() is None:
            text = world_log.read_text() if world_log.is_file() else ""
            if "hunt started" in text and "hunt over" not in text:
                now = time.monotonic()
                for name, pid in processes_of(out).items():
                    cpu, rss = cpu_ticks(pid), rss_kib(pid)
                    if cpu is None or rss is None:
                        continue
                    first.setdefault(name, (now, cpu))
                    last[name] = (now, cpu, rss)
            time.sleep(sample_sec)
    if demo.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} exited {demo.returncode}; see {log}")
    text = (out / "logs" / "world.log").read_text()
    over = HUNT_OVER.search(text)
    if over is None:
        raise RuntimeError(f"no 'hunt over' line in {out / 'logs' / 'world.log'}")
    result: dict[str, Any] = {"iterations": int(over.group(1)),
                              "seconds": float(over.group(2)), "processes": {}}
    for name, (t1, cpu1, rss) in last.items():
        t0, cpu0 = first[name]
        if t1 > t0:
            result["processes"][name] = {"cpu_share": (cpu1 - cpu0) / TICKS / (t1 - t0),
                                         "rss_mib": rss / 1024}
    late = LATE.search(text)
    if late is not None:
        result["late"], result["commands"] = int(late.group(1)), int(late.group(2))
    return result


def cpu_ticks(pid: int) -> int | None:
    """User plus system CPU time of ``pid`` in clock ticks, or ``None`` if it is gone."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = text[text.rindex(")") + 2:].split()
    return int(fields[11]) + int(fields[12])


def hunter_figures(processes: dict[str, Any]) -> dict[str, float]:
    """Mean and max CPU share and memory of the hunter processes, and the world's."""
    hunters = [p for name, p in processes.items() if name.startswith("robot_")]
    world = processes.get("world", {})
    return {"hunter_cpu_mean": statistics.mean(p["cpu_share"] for p in hunters),
            "hunter_cpu_max": max(p["cpu_share"] for p in hunters),
            "hunter_rss_mean_mib": statistics.mean(p["rss_mib"] for p in hunters),
            "world_cpu": world.get("cpu_share"), "world_rss_mib": world.get("rss_mib"),
            "total_cpu": sum(p["cpu_share"] for p in processes.values())}


def main() -> None:
    """Run the three measurements and print their tables."""
    parser = argparse.ArgumentParser(allow_abbrev=False, description=__doc__.split("\n")[0])
    parser.add_argument("--pong", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--rtt-samples", type=int, default=2000,
                        help="round trips timed (default 2000)")
    parser.add_argument("--robots", type=int, nargs="+", default=[4, 8, 16],
                        help="lockstep robot counts (default 4 8 16)")
    parser.add_argument("--iterations", type=int, default=100,
                        help="lockstep iterations per hunt, 10 control steps each "
                        "(default 100)")
    parser.add_argument("--realtime-robots", type=int, nargs="+", default=[4, 8, 16, 32],
                        help="real-time hunter counts (default 4 8 16 32)")
    parser.add_argument("--realtime-seconds", type=int, default=30,
                        help="length of each real-time hunt (default 30)")
    parser.add_argument("--out", default="bench_graph.json", help="JSON results file")
    parser.add_argument("--quick", action="store_true", help="every table at small sizes: "
                        "200 round trips, 4 robots for 10 iterations, 4 hunters for 3 s")
    args = parser.parse_args()
    if args.quick:
        args.rtt_samples, args.robots, args.iterations = 200, [4], 10
        args.realtime_robots, args.realtime_seconds = [4], 3
    if args.pong:
        pong()
        return
    results: dict[str, Any] = {"ros_domain_id": os.environ.get("ROS_DOMAIN_ID", "0"),
                               "load_before": os.getloadavg()}
    # Every measurement under the policy the launcher runs the graph's processes under.
    with batch_scheduled(), tempfile.TemporaryDirectory(prefix="wolfhunt-bench-") as tmp:
        folder = Path(tmp)
        floor = round_trip(args.rtt_samples)
        results["round_trip"] = floor
        print(f"round trip Odometry -> Twist between two processes "
              f"({floor['executor']}, {floor['samples']} samples): median "
              f"{floor['median_sec'] * 1e3:.3f} ms, p99 {floor['p99_sec'] * 1e3:.3f} ms, "
              f"{floor['lost']} lost; CPU {floor['cpu_sec_per_round_trip'] * 1e3:.3f} ms "
              "per round trip (both processes)")
        rows = []
        print(f"\nlockstep, {args.iterations} iterations of 10 steps; x floor: step time / "
              "round-trip median; CPU: of every process, per step")
        print(f"{'robots':>6} {'processes':>9} {'steps/s':>8} {'step ms':>8} {'x floor':>8} "
              f"{'CPU ms':>7}")
        for n_robots in args.robots:
            config = write_config(folder, n_robots, args.iterations, 10.0)
            for where in ("one", "separate"):
                if where == "one":
                    run = lockstep_in_process(config)
                    steps, seconds = run["steps"], run["seconds"]
                    cpu = run["cpu_seconds"] / steps
                else:
                    run = launch(config, folder / f"lockstep-{n_robots}", False, 0.1)
                    steps, seconds = run["iterations"] * 10, run["seconds"]
                    cpu = sum(p["cpu_share"] for p in run["processes"].values()) \
                        * seconds / steps
                step = seconds / steps
                rows.append({"robots": n_robots, "processes": where, "steps": steps,
                             "seconds": seconds, "step_sec": step,
                             "ratio_to_floor": step / floor["median_sec"],
                             "cpu_sec_per_step": cpu})
                print(f"{n_robots:>6} {where:>9} {1 / step:>8.0f} {step * 1e3:>8.2f} "
                      f"{step / floor['median_sec']:>8.1f} {cpu * 1e3:>7.2f}")
        results["lockstep"] = rows
        rows = []
        print(f"\nreal time at 20 Hz, {args.realtime_seconds} s per hunt; CPU in % of one "
              "core, memory RSS")
        print(f"{'hunters':>7} {'late %':>7} {'steps/s':>8} {'hunter CPU':>11} "
              f"{'world CPU':>9} {'all CPU':>8} {'hunter MiB':>10} {'world MiB':>9}")
        for n_robots in args.realtime_robots:
            config = write_config(folder, n_robots, args.realtime_seconds, 20.0)
            run = launch(config, folder / f"realtime-{n_robots}", True, 1.0)
            figures = hunter_figures(run["processes"])
            row = {"hunters": n_robots, "late": run["late"], "commands": run["commands"],
                   "late_share": run["late"] / max(run["commands"], 1),
                   "control_steps_per_sec": run["iterations"] * 20 / run["seconds"],
                   **figures, "processes": run["processes"]}
            rows.append(row)
            print(f"{n_robots:>7} {100 * row['late_share']:>7.2f} "
                  f"{row['control_steps_per_sec']:>8.1f} "
                  f"{100 * figures['hunter_cpu_mean']:>7.1f} avg "
                  f"{100 * figures['world_cpu']:>9.1f} {100 * figures['total_cpu']:>8.0f} "
                  f"{figures['hunter_rss_mean_mib']:>10.1f} {figures['world_rss_mib']:>9.1f}")
        results["realtime"] = rows
    results["load_after"] = os.getloadavg()
    Path(args.out).write_text(json.dumps(results, indent=2) + "\n", encoding="utf-8")
    print(f"\nload average before {results['load_before'][0]:.2f}, after "
          f"{results['load_after'][0]:.2f}; wrote {args.out}")


if __name__ == "__main__":
    main()
