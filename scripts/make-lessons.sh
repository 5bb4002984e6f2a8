#!/usr/bin/env bash
# Regenerate every lesson's scene.json with `hooke generate` (explicit coordinates) and, with
# --expected, its golden expected.json. Golden values change only when this is run on purpose.
#   scripts/make-lessons.sh [--expected] [HOOKE_BINARY]
set -euo pipefail
cd "$(dirname "$0")/.."
expected=0
if [ "${1:-}" = "--expected" ]; then expected=1; shift; fi
hooke=${1:-build/hooke}

# lesson id | analysis kind | duration [s] | hash steps | generate arguments
lessons=(
  "01-cube-pendulum|pendulum|6|2000|cube --k 1e5 --c 10 --dt 5e-4"
  "02-top|top|4|2000|top --mass 1 --radius 0.5 --height 1 --n 12 --k 1e6 --omega 100 --tilt 30 --equilibrium 1 --dt 1.25e-4"
  "03-elongated-top|top|6|2000|top --mass 1 --radius 0.3 --height 1.5 --n 12 --k 1e6 --omega 200 --tilt 20 --precession -0.6 --equilibrium 1 --dt 8e-5"
  "04-unbalanced-top|top_unbalanced|4|2000|top --mass 1 --radius 0.5 --height 1 --n 12 --k 1e6 --omega 100 --tilt 30 --unbalance 2 --equilibrium 1 --dt 1.25e-4"
  "05-irregular-object|drop|4|2000|irregular --vertices 10 --size 0.5 --mass 1 --k 1e5 --c 5 --height 1.5 --friction 0.5 --dt 2e-4"
  "06-free-top|free_top|3|2000|top --mass 1 --radius 0.5 --height 1 --n 12 --k 1e6 --omega 100 --tilt 20 --pinned 0 --floor 1 --friction 0 --equilibrium 1 --dt 1.25e-4"
  "07-rope|pendulum|8|2000|rope --links 10 --length 2 --link-mass 0.1 --end-mass 70 --k 1e5 --c 50 --angle 30 --dt 2e-4"
  "08-stability|stability|0.1|200|top --mass 1 --radius 0.5 --height 1 --n 12 --k 1e6 --omega 100 --tilt 30 --dt 5e-4"
)
names=(
  "Cube pendulum"
  "Spinning top"
  "Elongated top, precession reversed"
  "Unbalanced top"
  "Irregular object falling on a floor"
  "Free top on the floor"
  "Rope with a 70 kg weight"
  "Stability: the top at the paper's time step"
)
for i in "${!lessons[@]}"; do
  IFS='|' read -r id kind duration steps args <<<"${lessons[$i]}"
  mkdir -p "lessons/$id"
  # shellcheck disable=SC2086
  "$hooke" generate $args --name "${names[$i]}" > "lessons/$id/scene.json"
  if [ "$expected" = 1 ]; then
    printf '{"analysis": {"kind": "%s", "duration": %s}, "hash_steps": %s}\n' "$kind" "$duration" "$steps" > "lessons/$id/expected.json"
    "$hooke" expected "lessons/$id" --write
  fi
done
