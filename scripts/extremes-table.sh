#!/bin/sh
# Regenerates the grid table of docs/accuracy.md ("Stability at the extremes"): the full extremes
# grid of tests/diagnostics/extremes_test.cpp with every point's measured threshold (bisection on dt for the step at
# which 3000 steps first break the grid's criterion), run in JOBS parallel shards and merged in
# the grid's order. Exits 1 (table left as it was) when a shard's assertions fail.
#   scripts/extremes-table.sh [BUILD_DIR]   (default: build; needs its tests/test_extremes)
# Environment: JOBS (shards run at once, default 2).
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${1:-$ROOT/build}
BIN=$BUILD/tests/test_extremes
JOBS=${JOBS:-2}
[ -x "$BIN" ] || { echo "extremes-table.sh: $BIN not built (cmake --build $BUILD --target test_extremes)" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
start=$(date +%s)
i=0
pids=""
while [ "$i" -lt "$JOBS" ]; do
    HOOKE_SOURCE_DIR=$ROOT HOOKE_EXTREMES_TABLE=1 HOOKE_EXTREMES_THRESHOLD=1 HOOKE_EXTREMES_SHARD=$i/$JOBS \
        "$BIN" --force-colors=false --no-skip --test-case='*full_grid*' > "$tmp/shard$i.out" 2>&1 &
    pids="$pids $!"
    i=$((i + 1))
done
failed=0
for p in $pids; do wait "$p" || failed=1; done
wall=$(( $(date +%s) - start ))
if [ "$failed" -ne 0 ]; then
    grep -hv '^@' "$tmp"/shard*.out >&2
    echo "extremes-table.sh: a shard failed (above); docs/accuracy.md left as it was" >&2
    exit 1
fi
/usr/bin/python3 - "$ROOT/docs/accuracy.md" "$wall" "$JOBS" "$tmp"/shard*.out <<'PY'
import re, sys
target, wall, jobs, outs = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4:]
rows, tally = [], [0] * 7
pattern = re.compile(r"full grid: (\d+) scenes \((\d+) warned\), (\d+) runs; half-step runs that broke: (\d+) "
                     r"unwarned, (\d+) warned; twice-step runs stopped with advice: (\d+) of (\d+)")
for path in outs:
    for line in open(path):
        if line.startswith("@"):
            tag, rest = line.split(" ", 1)
            rows.append((int(tag[1:]), len(rows), rest.rstrip("\n")))
        elif (m := pattern.search(line)):
            tally = [a + int(b) for a, b in zip(tally, m.groups())]
rows.sort()
scenes, warned, runs, broke_u, broke_w, caught, twice = tally
table = [
    f"Measured by `scripts/extremes-table.sh` ({jobs} shards, {wall // 60} min {wall % 60} s wall on the shared "
    f"2-core machine): {scenes} scenes ({warned} warned), {runs} runs at half and twice the advice; half-step runs "
    f"that broke: {broke_u} unwarned, {broke_w} warned; twice-limit runs stopped with advice: {caught} of {twice}.",
    "",
    "| scene | integrator | warnings | linear dt | advised | basis | measured (/ advised) | drift | at 2x |",
    "|---|---|---|---|---|---|---|---|---|",
] + [r[2] for r in rows]
begin, end = "<!-- extremes-table: scripts/extremes-table.sh -->", "<!-- /extremes-table -->"
text = open(target).read()
i, j = text.find(begin), text.find(end)
if i < 0 or j < i:
    sys.exit("extremes-table.sh: markers not found in " + target)
open(target, "w").write(text[: i + len(begin)] + "\n" + "\n".join(table) + "\n" + text[j:])
print(f"wrote {len(rows)} rows to docs/accuracy.md ({wall} s)")
PY
