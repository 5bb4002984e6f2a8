#!/usr/bin/env bash
# Build the libFuzzer harnesses with clang (ASan + UBSan) in build-fuzz and run each for a bounded
# time, two at a time on CI's two cores (each harness is one process).
# Exit non-zero on any crash or sanitizer report.
# Usage: fuzz/run.sh [seconds per harness]   fuzz/run.sh --build-only   (what .ci/run builds early)
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
secs="${1:-60}"
build="${HOOKE_FUZZ_BUILD:-$here/build-fuzz}"
harnesses=(fuzz_scene fuzz_controller fuzz_entry)
CXX=clang++ cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only -DNDEBUG" -DHOOKE_FUZZ=ON \
  -DHOOKE_BUILD_TESTS=OFF -DHOOKE_BUILD_BENCH=OFF >/dev/null
cmake --build "$build" -j2 --target "${harnesses[@]}"
[ "$secs" = "--build-only" ] && exit 0

# Two waves, one harness per core: fuzz_scene and fuzz_entry together, then fuzz_controller alone
# (each of its inputs loads a scene and runs the stability advisor, seconds under ASan: sharing two
# cores with both others cut it from 156 to 26 executions a minute).
run_wave() {
  local h status=0
  declare -A pids
  for h in "$@"; do
    local corpus="$build/corpus/$h" seeds="$here/fuzz/corpus/${h#fuzz_}"
    mkdir -p "$corpus"
    # fuzz_entry seeds include a 70 kB deep-nesting message
    local maxlen=8192; [ "$h" = fuzz_entry ] && maxlen=131072
    echo "== $h: ${secs}s"
    # -max_len keeps messages near the protocol's sizes; artifacts (crashing inputs) land in $build.
    "$build/fuzz/$h" -max_total_time="$secs" -max_len=$maxlen -timeout=10 -rss_limit_mb=2048 \
      -artifact_prefix="$build/$h-" -print_final_stats=1 "$corpus" "$seeds" 2>"$build/$h.log" &
    pids[$h]=$!
  done
  for h in "$@"; do
    if ! wait "${pids[$h]}"; then
      echo "!! $h failed; see $build/$h.log"
      tail -40 "$build/$h.log"
      status=1
    fi
    echo "== $h"
    grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$build/$h.log" || true
  done
  return $status
}
status=0
run_wave fuzz_scene fuzz_entry || status=1
run_wave fuzz_controller || status=1
exit $status
