#!/usr/bin/env bash
# Install what is missing on a Debian 12 machine: Debian packages (skipped when present) and the
# web app's npm packages (skipped when web/node_modules exists). Nothing else is downloaded.
# Usage: scripts/setup.sh [--run | --test]
#   --run   what building from source, running and packaging need (scripts/run.sh,
#           scripts/package.sh): the C++ toolchain, the libraries, emscripten, node, dpkg-dev
#   --test  (the default) that plus what the tests, sanitizers, fuzzers, plots and the package test
#           need (scripts/test.sh, .ci/run)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# Building from source and running (the build compiles the doctest suites too: doctest-dev), and
# packaging (dpkg-dev: dpkg-shlibdeps computes the package's Depends).
run_packages=(cmake ninja-build g++ pkg-config libeigen3-dev nlohmann-json3-dev libcpp-httplib-dev libcli11-dev doctest-dev
              libboost-dev libsqlite3-dev libssl-dev emscripten node-acorn nodejs npm dpkg-dev)
# Testing on top: browser tests (chromium), fuzzers and sanitizers (clang, libclang-rt-14-dev),
# accuracy plots (python3-matplotlib), python3-websockets (WebSocket scripting; no suite imports it
# today), the package and docs tests (python3; systemd for systemd-analyze verify).
test_packages=(chromium clang libclang-rt-14-dev python3 python3-matplotlib python3-websockets systemd)

mode=test
case "${1:-}" in
  --run) mode=run ;;
  --test|"") mode=test ;;
  *) echo "setup: unknown argument \"$1\" (expected --run or --test)" >&2; exit 2 ;;
esac
packages=("${run_packages[@]}")
[ "$mode" = test ] && packages+=("${test_packages[@]}")

missing=()
for p in "${packages[@]}"; do
  # node and npm may come from elsewhere than Debian; any working one will do
  if [ "$p" = nodejs ] && command -v node >/dev/null 2>&1; then continue; fi
  if [ "$p" = npm ] && command -v npm >/dev/null 2>&1; then continue; fi
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "setup ($mode): installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}"
fi
# npm ci when web/node_modules is missing or older than the lock file (a package was added)
if [ ! -d "$root/web/node_modules" ] || [ "$root/web/package-lock.json" -nt "$root/web/node_modules/.package-lock.json" ]; then
  echo "setup: npm ci (web/)"
  (cd "$root/web" && npm ci --no-audit --no-fund)
fi
