#!/usr/bin/env bash
# Regenerate every lesson's scene.json from its lesson.json "generator" (`hooke generate --lesson`,
# explicit coordinates) and, with --expected, its golden expected.json and the observables table of
# its teacher.md (`hooke expected DIR --write`). Golden values change only when this is run on purpose.
#   scripts/make-lessons.sh [--expected] [HOOKE_BINARY]
set -euo pipefail
cd "$(dirname "$0")/.."
expected=0
if [ "${1:-}" = "--expected" ]; then expected=1; shift; fi
hooke=${1:-build/hooke}

for meta in lessons/*/lesson.json; do
  dir=$(dirname "$meta")
  "$hooke" generate --lesson "$dir" > "$dir/scene.json.new"
  mv "$dir/scene.json.new" "$dir/scene.json"
  if [ "$expected" = 1 ]; then
    "$hooke" expected "$dir" --write
  fi
done
