#!/usr/bin/env bash
# Build and run every test: core, CLI, accuracy, server (real sockets on 127.0.0.1), wasm vs native,
# and the browser app in Debian's chromium. All through ctest. Usage: scripts/test.sh [ctest args]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/setup.sh" --test
build="${HOOKE_BUILD:-$root/build}"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DHOOKE_CORE_ONLY=OFF >/dev/null
cmake --build "$build" -j "${HOOKE_JOBS:-2}"
cd "$build"
# Without arguments: every suite but those labelled "open" (work in progress that does not pass yet;
# `ctest -L open` in the build folder runs them), two at a time (HOOKE_JOBS); the browser, server and
# package suites run alone (RUN_SERIAL). With arguments: ctest with those.
if [ $# -eq 0 ]; then set -- -LE open -j "${HOOKE_JOBS:-2}"; fi
ctest --output-on-failure "$@"
