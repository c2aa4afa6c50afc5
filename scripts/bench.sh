#!/usr/bin/env bash
# Run every benchmark: the headless core (scripts/bench_core.py), then the node graph
# (scripts/bench_graph.py: round-trip floor, lockstep, real time at 20 Hz). Prints their
# tables and writes core.json and graph.json into the output folder (default bench/;
# --out DIR names another). Takes about four minutes; run it on an otherwise idle machine.
# The graph runs in the domain ROS_DOMAIN_ID names (default 0). Sets the workspace up first.
set -euo pipefail

REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT="$REPO/bench"
if [[ $# -gt 0 ]]; then
    if [[ $# -ne 2 || $1 != --out ]]; then
        echo "bench.sh: error: usage: bench.sh [--out DIR]" >&2
        exit 2
    fi
    OUT="$2"
fi
"$REPO/scripts/setup.sh"
# shellcheck source=scripts/env.sh
source "$REPO/scripts/env.sh"
mkdir -p "$OUT"
echo "bench.sh: $(date -u '+%Y-%m-%d %H:%M UTC'), load average $(cut -d' ' -f1-3 /proc/loadavg)"
python "$REPO/scripts/bench_core.py" --out "$OUT/core.json"
echo
python "$REPO/scripts/bench_graph.py" --out "$OUT/graph.json" 2> "$OUT/graph.log" || {
    echo "bench.sh: the graph benchmark failed; see $OUT/graph.log" >&2
    exit 1
}
echo "bench.sh: results in $OUT (the graph's log lines in graph.log)"
