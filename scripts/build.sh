#!/usr/bin/env bash
# Build everything in Release: the native core, CLI, server, tests and benchmarks (build/), then the
# browser app (wasm core + Vite site in build-wasm/site). Usage: scripts/build.sh [extra cmake args]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${HOOKE_BUILD:-$root/build}"
jobs="${HOOKE_JOBS:-2}"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DHOOKE_CORE_ONLY=OFF "$@" >/dev/null
cmake --build "$build" -j "$jobs"
bash "$root/scripts/build-web.sh"
