#!/usr/bin/env bash
# Build the browser app if needed and run its tests (wasm-vs-native hash, Chromium browser tests)
# through ctest in the native build folder (default build/; it must be configured already).
# Usage: scripts/test-web.sh [BUILD_DIR]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
bash "$root/scripts/build-web.sh"
cmake --build "$build" -j "${HOOKE_JOBS:-2}" --target hooke $(cmake --build "$build" --target help 2>/dev/null | grep -q hooke-server && echo hooke-server)
ctest --test-dir "$build" --output-on-failure -R '^web_'
