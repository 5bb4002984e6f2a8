#!/usr/bin/env bash
# The main job: install what is missing, build everything (Release), print every lesson's
# observables against theory, and serve the class simulator at http://localhost:8080.
# Options are passed to hooke-server, e.g.  scripts/run.sh --host 0.0.0.0
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/setup.sh" --run
bash "$root/scripts/build.sh"
build="${HOOKE_BUILD:-$root/build}"
echo
echo "== every lesson, headless: the flexible model against rigid-body theory"
"$build/hooke" lessons --dir "$root/lessons" || echo "(a golden value differs or an observable is outside its tolerance: see above)"
echo
mkdir -p "$root/data"
echo "== hooke is at http://localhost:8080/  (Ctrl-C stops the server)"
exec "$build/server/hooke-server" --port 8080 --ws-port 8081 --web-root "$root/build-wasm/site" \
  --lessons-dir "$root/lessons" --data-dir "$root/data" "$@"
