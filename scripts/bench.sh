#!/usr/bin/env bash
# Run every benchmark, then say which of the issues' targets are met: the headless core
# (bench_core.py), the world's engines side by side (bench_engines.py), the demo's profile
# (bench_demo.py), the node graph (bench_graph.py: round-trip floor, lockstep, real time
# at 20 Hz), our brains in our world and in a stand-in world (bench_worlds.py), the crowd
# stress (crowd_stress.py) and its real-time twin with late poses (crowd_realtime.py), bag
# play-back (bench_play.py), how soon a foreign publisher is named (bench_foreign.py),
# real-time demos in a row (bench_demos.py), lockstep graphs stopped at once beside busy
# loops (stop_stress.py), a short soak (soak.py: 2000 lockstep iterations and 60 s in real
# time; the long one is soak.py's defaults), and the targets (bench_targets.py). Writes
# each one's JSON into the output folder (default bench/; --out DIR names another).
# --quick runs every one at small sizes (about two minutes; the test suite runs it, so
# that a change that breaks a benchmark breaks CI; a figure it prints is never asserted).
# The full run takes about 27 minutes: run it on an otherwise idle machine. The graph runs
# in the domain ROS_DOMAIN_ID names (default 0). Sets the workspace up first. Exit 0 when
# every benchmark ran (met or missed), 1 if one failed, 2 on bad options.
set -euo pipefail

REPO="$(cd "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")/.." && pwd)"
OUT="$REPO/bench"
QUICK=()
while [[ $# -gt 0 ]]; do
    case "$1" in
        --quick) QUICK=(--quick); shift ;;
        --out)
            [[ $# -ge 2 ]] || { echo "bench.sh: error: --out needs a folder" >&2; exit 2; }
            OUT="$2"; shift 2 ;;
        *) echo "bench.sh: error: usage: bench.sh [--quick] [--out DIR]" >&2; exit 2 ;;
    esac
done
"$REPO/scripts/setup.sh" >/dev/null
# shellcheck source=scripts/env.sh
source "$REPO/scripts/env.sh"
mkdir -p "$OUT"
rm -rf "$OUT/play" "$OUT/soak"
echo "bench.sh: $(date -u '+%Y-%m-%d %H:%M UTC'), load average $(cut -d' ' -f1-3 /proc/loadavg)" \
    "${QUICK[*]:+(quick)}"

run() {  # run NAME COMMAND...: run one benchmark, its log in $OUT/NAME.log
    local name="$1"; shift
    echo
    if ! "$@" 2> "$OUT/$name.log"; then
        echo "bench.sh: the $name benchmark failed; see $OUT/$name.log" >&2
        exit 1
    fi
}

if [[ ${#QUICK[@]} -gt 0 ]]; then
    run core python "$REPO/scripts/bench/bench_core.py" --iterations 3 --runs 10 --out "$OUT/core.json"
else
    run core python "$REPO/scripts/bench/bench_core.py" --out "$OUT/core.json"
fi
run engines python "$REPO/scripts/bench/bench_engines.py" "${QUICK[@]}" --out "$OUT/engines.json"
# The demo before the graph: its 32 real-time hunters leave a loaded machine behind.
run demo python "$REPO/scripts/bench/bench_demo.py" "${QUICK[@]}" --out "$OUT/demo.json"
run graph python "$REPO/scripts/bench/bench_graph.py" "${QUICK[@]}" --out "$OUT/graph.json"
run worlds python "$REPO/scripts/bench/bench_worlds.py" "${QUICK[@]}" --out "$OUT/worlds.json"
run crowd python "$REPO/scripts/stress/crowd_stress.py" "${QUICK[@]}" --out "$OUT/crowd.json"
run crowd_realtime python "$REPO/scripts/stress/crowd_realtime.py" "${QUICK[@]}" \
    --out "$OUT/crowd_realtime.json"
run play python "$REPO/scripts/bench/bench_play.py" "${QUICK[@]}" --out "$OUT/play"
run foreign python "$REPO/scripts/bench/bench_foreign.py" "${QUICK[@]}" --out "$OUT/foreign.json"
run demos python "$REPO/scripts/bench/bench_demos.py" "${QUICK[@]}" --out "$OUT/demos.json"
run stop python "$REPO/scripts/stress/stop_stress.py" "${QUICK[@]}" --graphs 50 --busy 2 \
    --out "$OUT/stop.json"
if [[ ${#QUICK[@]} -gt 0 ]]; then
    run soak python "$REPO/scripts/bench/soak.py" --iterations 30 --realtime-seconds 5 --sample 1 \
        --out "$OUT/soak"
else
    run soak python "$REPO/scripts/bench/soak.py" --iterations 2000 --realtime-seconds 60 \
        --out "$OUT/soak"
fi
echo
python "$REPO/scripts/bench/bench_targets.py" "$OUT"
echo "bench.sh: results in $OUT (each benchmark's log lines in NAME.log)"
