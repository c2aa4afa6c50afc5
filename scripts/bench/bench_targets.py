#!/usr/bin/env python3
"""The issues' measured targets, each met or missed, from the JSON files of ``bench.sh``.

``python scripts/bench/bench_targets.py DIR`` reads what ``scripts/bench.sh`` wrote into ``DIR``
(``core.json``, ``engines.json``, ``graph.json``, ``demo.json``, ``worlds.json``,
``crowd.json``, ``crowd_realtime.json``, ``play/play.json``, ``foreign.json``,
``demos.json``, ``stop.json``) and prints one line per target: what it asks, what was
measured, and ``met``, ``missed`` or ``not judged`` (not run, or at sizes below the
target's, as in ``bench.sh --quick``). It judges; it asserts nothing. Exit 0 whatever the
verdicts, 2 if ``DIR`` is missing.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

#: Issue 14's reference: the lockstep step with 4 hunter processes before the graph moved
#: to the standard topics (docs/performance.md, "Measured", 2026-12-12).
LOCKSTEP_BEFORE_SEC = 3.05e-3
#: Issue 18's reference: paper hunts per second on one core when it was filed.
HUNTS_BEFORE = 62.0
#: VMAS's cost per agent-step, batched over 1024 environments (issue 18).
VMAS_AGENT_STEP_SEC = 3.7e-6

Verdict = tuple[str, str]  # what was measured, and met | missed | not judged
#: The verdict of a target whose sizes the run did not reach (``bench.sh --quick``).
SMALL = "not judged: sizes below the target's"


def _load(folder: Path, name: str) -> dict[str, Any] | None:
    path = folder / name
    return json.loads(path.read_text(encoding="utf-8")) if path.is_file() else None


def _met(ok: bool) -> str:
    return "met" if ok else "missed"


def demo(folder: Path) -> Verdict | None:
    """Issue 18: a paper demo with its recording and picture under 4 s, at most 15x headless."""
    data = _load(folder, "demo.json")
    if data is None:
        return None
    wall, ratio = data["demo_wall_sec"], data["ratio"]
    return (f"{wall:.2f} s wall, {ratio:.1f}x the headless run",
            _met(wall < 4.0 and ratio <= 15.0))


def _lockstep_four(folder: Path) -> tuple[dict[str, Any], dict[str, Any]] | None:
    data = _load(folder, "graph.json")
    if data is None:
        return None
    row = next((r for r in data["lockstep"] if r["robots"] == 4
                and r["processes"] == "separate"), None)
    return None if row is None else (row, data["round_trip"])


def lockstep_floor(folder: Path) -> Verdict | None:
    """Issue 18: lockstep with 4 hunter processes at most 5x the round-trip floor."""
    found = _lockstep_four(folder)
    if found is None:
        return None
    row, floor = found
    return (f"{row['step_sec'] * 1e3:.2f} ms a step, {row['ratio_to_floor']:.1f}x the "
            f"{floor['median_sec'] * 1e3:.3f} ms floor", _met(row["ratio_to_floor"] <= 5.0))


def lockstep_before(folder: Path) -> Verdict | None:
    """Issue 14: the 4-hunter lockstep step at most 1.5x the one before standard topics."""
    found = _lockstep_four(folder)
    if found is None:
        return None
    step = found[0]["step_sec"]
    return (f"{step * 1e3:.2f} ms a step, {step / LOCKSTEP_BEFORE_SEC:.2f}x the "
            f"{LOCKSTEP_BEFORE_SEC * 1e3:.2f} ms before", _met(step <= 1.5 * LOCKSTEP_BEFORE_SEC))


def realtime(hunters: int) -> Callable[[Path], Verdict | None]:
    """Issue 18: real time at 20 Hz with ``hunters`` hunter processes, under 1% late."""
    def verdict(folder: Path) -> Verdict | None:
        data = _load(folder, "graph.json")
        if data is None:
            return None
        row = next((r for r in data["realtime"] if r["hunters"] == hunters), None)
        if row is None:
            return (f"ran with {', '.join(str(r['hunters']) for r in data['realtime'])} "
                    "hunters", SMALL)
        return (f"{100 * row['late_share']:.2f}% late ({row['late']} of {row['commands']}), "
                f"{row['control_steps_per_sec']:.1f} steps/s", _met(row["late_share"] < 0.01))
    verdict.__doc__ = f"Issue 18: real time at 20 Hz, {hunters} hunters, under 1% late."
    return verdict


def hunts(folder: Path) -> Verdict | None:
    """Issue 18: paper hunts at least 3x the issue's 62/s on one core, and at least 180/s."""
    data = _load(folder, "core.json")
    if data is None:
        return None
    rate = data["paper_runs_per_second"]
    return (f"{rate:.0f} hunts/s ({rate / HUNTS_BEFORE:.1f}x)",
            _met(rate >= 3 * HUNTS_BEFORE and rate >= 180.0))


def agent_step(folder: Path) -> Verdict | None:
    """Issue 18 (stretch): a paper hunt's cost per agent-step below VMAS's batched 3.7 µs."""
    data = _load(folder, "core.json")
    if data is None:
        return None
    # An agent-step: one robot's control step (10 per iteration, 4 robots on the paper scene).
    cost = 1.0 / (data["paper_iterations_per_second"] * 10 * 4)
    return (f"{cost * 1e6:.1f} µs an agent-step (VMAS {VMAS_AGENT_STEP_SEC * 1e6:.1f} µs)",
            _met(cost < VMAS_AGENT_STEP_SEC))


def engines(folder: Path) -> Verdict | None:
    """Issue 28: MuJoCo headless at most 3x the kinematic engine per control step."""
    data = _load(folder, "engines.json")
    if data is None:
        return None
    mujoco = [r for r in data["rows"] if r["engine"] == "mujoco"]
    ratios = {r["drive"]: r["ratio"] for r in mujoco}
    measured = ", ".join(f"{drive} {ratio:.1f}x" for drive, ratio in ratios.items())
    contacts = sum(r.get("engine_contacts") or 0 for r in mujoco)
    return (f"{measured}; {contacts} contacts between bodies reported by MuJoCo",
            _met(all(ratio <= 3.0 for ratio in ratios.values())))


def worlds(folder: Path) -> Verdict | None:
    """Issue 14: in real time, the stand-in world's capture rate and collisions as ours."""
    data = _load(folder, "worlds.json")
    if data is None:
        return None
    ours, standin = data["figures"]["ours"], data["figures"]["standin"]
    overlap = ours["rate_ci"][0] <= standin["rate_ci"][1] \
        and standin["rate_ci"][0] <= ours["rate_ci"][1]
    return (f"ours {100 * ours['rate']:.0f}% ({ours['collisions']} collisions), stand-in "
            f"{100 * standin['rate']:.0f}% ({standin['collisions']}), {ours['runs']} runs each",
            SMALL if ours["runs"] < 30 else
            _met(overlap and ours["collisions"] == standin["collisions"] == 0))


def crowd(folder: Path) -> Verdict | None:
    """Issue 15: the crowd stress counts no contact, on both drives, 16 to 64 robots."""
    data = _load(folder, "crowd.json")
    if data is None:
        return None
    measured = f"{data['contacts']} contacts in {data['runs']} runs"
    if data["contacts"]:
        return measured, "missed"
    return measured, SMALL if data["quick"] else "met"


def crowd_realtime(folder: Path) -> Verdict | None:
    """Issue 28: real time, a 16-robot crowd with poses 0.1 s late, no contact."""
    data = _load(folder, "crowd_realtime.json")
    if data is None:
        return None
    row = next((r for r in data["crowds"] if r["robots"] == 16 and r["complete"]), None)
    if row is None:
        return "the 16-robot run did not complete", "missed"
    measured = (f"{row['contacts']} contacts in {row['iterations']} iterations, poses "
                f"{data['delay']:g} s late; " + ", ".join(
                    f"{r['robots']} robots: {r['contacts']}" for r in data["crowds"]
                    if r["complete"] and r["robots"] != 16))
    if row["contacts"] or data["delay"] < 0.1:
        return measured.rstrip("; "), "missed" if row["contacts"] else SMALL
    return measured.rstrip("; "), SMALL if data["quick"] else "met"


def play(folder: Path) -> Verdict | None:
    """Issue 16: play-back with the same messages in order, pace within 5% at rate 1."""
    data = _load(folder, "play/play.json")
    if data is None:
        return None
    deviation, same = data["worst_span_deviation"], data["same_in_order"]
    measured = (f"same messages in order: {same}, worst span {100 * deviation:.2f}% off over "
                f"{data['recorded_sec']:.0f} s")
    if not (same and deviation <= 0.05):
        return measured, "missed"
    return measured, SMALL if data["recorded_sec"] < 20.0 else "met"


def foreign(folder: Path) -> Verdict | None:
    """Issue 29: every foreign publisher, on any watched topic, named within 1 s."""
    data = _load(folder, "foreign.json")
    if data is None:
        return None
    measured = f"{data['named']} of {data['topics']} named" + (
        f", the slowest in {1e3 * data['max_sec']:.0f} ms" if data["max_sec"] is not None
        else "")
    if data["missed"] or data["max_sec"] > 1.0:
        return measured, "missed"
    return measured, SMALL if data["quick"] else "met"


def demos(folder: Path) -> Verdict | None:
    """Issue 33: 30 real-time demos in a row, no outage, no node killed at exit."""
    data = _load(folder, "demos.json")
    if data is None:
        return None
    measured = (f"{data['runs']} demos: {data['outages']} outages, {data['killed']} killed, "
                f"{data['failed']} not exiting 0")
    if data["outages"] or data["killed"] or data["failed"]:
        return measured, "missed"
    return measured, SMALL if data["runs"] < 30 else "met"


def stops(folder: Path) -> Verdict | None:
    """Issue 33: 50 lockstep graphs stopped at once, 2 busy loops beside, all end on SIGINT."""
    data = _load(folder, "stop.json")
    if data is None:
        return None
    measured = (f"{data['graphs']} graphs: {data['unclean']} processes not ended on SIGINT "
                f"({data['killed']} killed), {data['problems']} graphs with a traceback or "
                "'context is invalid'")
    if data["unclean"] or data["problems"] or data["unstarted"]:
        return measured, "missed"
    return measured, SMALL if data["graphs"] < 50 else "met"


TARGETS: list[Callable[[Path], Verdict | None]] = [
    demo, lockstep_floor, lockstep_before, realtime(16), realtime(32), hunts, agent_step,
    engines, worlds, crowd, crowd_realtime, play, foreign, demos, stops]


def main() -> int:
    """Print every target's verdict."""
    if len(sys.argv) != 2 or not Path(sys.argv[1]).is_dir():
        print("bench_targets: error: usage: bench_targets.py DIR (the folder bench.sh wrote)",
              file=sys.stderr)
        return 2
    folder = Path(sys.argv[1])
    print("targets:")
    for target in TARGETS:
        verdict = target(folder)
        what = (target.__doc__ or "").strip().splitlines()[0]
        measured, status = verdict if verdict is not None else ("-", "not judged: not run")
        print(f"  [{status}] {what} {measured}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
