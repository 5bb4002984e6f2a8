#!/usr/bin/env bash
# Build the browser app: the wasm core (emcmake, build-wasm/) and the Vite site (build-wasm/site/).
# Idempotent: npm ci only when web/node_modules is missing; cmake and vite rebuild what changed.
# Usage: scripts/build-web.sh        (env: HOOKE_JOBS=2, HOOKE_WASM_BUILD=build-wasm)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${HOOKE_WASM_BUILD:-$root/build-wasm}"
jobs="${HOOKE_JOBS:-2}"
export NODE_PATH=/usr/share/nodejs   # Debian's emscripten finds its node modules here

if [ ! -d "$root/web/node_modules" ]; then
  (cd "$root/web" && npm ci --no-audit --no-fund)
fi

if [ ! -f "$build/CMakeCache.txt" ]; then
  # Debian's Eigen / nlohmann configs point at /usr/include, which must not shadow emscripten's
  # libc headers: web/wasm/cmake has header-only configs that add just their own folders.
  emcmake cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release \
    -DEigen3_DIR="$root/web/wasm/cmake/eigen3" -Dnlohmann_json_DIR="$root/web/wasm/cmake/nlohmann_json"
fi
cmake --build "$build" -j "$jobs" --target hooke_wasm hooke_node

(cd "$root/web" && HOOKE_WASM_DIR="$build/wasm" HOOKE_SITE_DIR="$build/site" npx tsc --noEmit && \
  HOOKE_WASM_DIR="$build/wasm" HOOKE_SITE_DIR="$build/site" npx vite build --logLevel warn)
echo "web: site in $build/site (serve it with any static server, or hooke-server --web-root $build/site)"
