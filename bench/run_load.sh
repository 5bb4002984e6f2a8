#!/usr/bin/env bash
# The server's load benchmarks in one run, as the tables of docs/server.md "Load, measured":
#   1. hooke_load_class: 30 classes x 30 students watching at 30 Hz (frames, p99 latency)
#   2. hooke_load_sessions: saturated stepping with --sim-threads 1 and 2 (the ratio), real time,
#      and the search for the most top sessions that all keep real time
# with the machine's load average before, between and after (other processes share the cores).
# Bounded: about 4 minutes on a 2-core machine. Not a test: numbers, not pass/fail.
# Usage: bench/run_load.sh [--seconds S (20)] [--out FILE]   (HOOKE_BUILD: the build folder)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${HOOKE_BUILD:-$root/build}"
seconds=20
out=""
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    *) echo "usage: bench/run_load.sh [--seconds S] [--out FILE]" >&2; exit 2 ;;
  esac
done
cmake --build "$build" -j "${HOOKE_JOBS:-2}" --target hooke_load_class hooke_load_sessions >&2
[ -n "$out" ] && exec > >(tee "$out")

loadavg() { cut -d' ' -f1-3 /proc/loadavg; }
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//'); $(date -u +%Y-%m-%dT%H:%MZ)"
echo "load average (1, 5, 15 min) before: $(loadavg)"
echo
"$build/server/hooke_load_class" --classes 30 --students 30 --rate 30 --seconds "$seconds"
echo "load average after load_class: $(loadavg)"
echo
"$build/server/hooke_load_sessions" --sessions 50 --seconds "$((seconds / 2 > 5 ? seconds / 2 : 5))" \
  --sim-threads 1,2 --find-max --max-tries 7
echo "load average after load_sessions: $(loadavg)"
