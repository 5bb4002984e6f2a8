#!/usr/bin/env bash
# Install what is missing on a Debian 12 machine: Debian packages (skipped when present) and the
# web app's npm packages (skipped when web/node_modules exists). Nothing else is downloaded.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
packages=(cmake ninja-build g++ clang pkg-config libeigen3-dev nlohmann-json3-dev libcpp-httplib-dev doctest-dev
          libboost-dev libsqlite3-dev emscripten node-acorn nodejs npm chromium python3-websockets
          python3-matplotlib libclang-rt-14-dev)
missing=()
for p in "${packages[@]}"; do
  # node and npm may come from elsewhere than Debian; any working one will do
  if [ "$p" = nodejs ] && command -v node >/dev/null 2>&1; then continue; fi
  if [ "$p" = npm ] && command -v npm >/dev/null 2>&1; then continue; fi
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}"
fi
if [ ! -d "$root/web/node_modules" ]; then
  echo "setup: npm ci (web/)"
  (cd "$root/web" && npm ci --no-audit --no-fund)
fi
