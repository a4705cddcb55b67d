#!/usr/bin/env bash
# Network steps of two or more binaries, alternating (issue 32): `restitution bench --steps
# $STEPS --seed 1 --integrator $INTEGRATOR --lanes $LANES --json` for every binary of $BINS,
# $ROUNDS rounds, the binaries back to back in each round. Prints every run's network steps a
# second (whole steps, and bare force evaluations), then each binary's medians as µs a network.
# A change that keeps the bits is judged by the medians and by how many rounds it wins. Nothing
# is paused: run it on a quiet machine.
#
# Usage: BINS="old/restitution new/restitution" benches/bench-ab.sh
#        (LANES=8 INTEGRATOR=verlet STEPS=3000 ROUNDS=7)
set -euo pipefail
cd "$(dirname "$0")/.."
LANES=${LANES:-8}
INTEGRATOR=${INTEGRATOR:-verlet}
STEPS=${STEPS:-3000}
ROUNDS=${ROUNDS:-7}
if [ -z "${BINS:-}" ]; then
  echo "benches/bench-ab.sh: name the binaries to compare in BINS" >&2
  exit 2
fi
out=$(mktemp)
trap 'rm -f "$out"' EXIT
field() { grep -o "\"$1\":[-0-9.eE+]*" | head -1 | cut -d: -f2; }
for round in $(seq "$ROUNDS"); do
  for bin in $BINS; do
    json=$("$bin" bench --steps "$STEPS" --seed 1 --integrator "$INTEGRATOR" --lanes "$LANES" --json)
    sps=$(echo "$json" | field steps_per_second)
    eps=$(echo "$json" | field evaluations_per_second)
    echo "$bin $sps $eps" >>"$out"
    printf 'round %d %s: %.0f network steps/s, %.0f evaluations/s\n' "$round" "$bin" "$sps" "$eps"
  done
done
median() { sort -g | awk '{v[NR] = $1} END {print v[int((NR + 1) / 2)]}'; }
for bin in $BINS; do
  s=$(awk -v b="$bin" '$1 == b {print $2}' "$out" | median)
  e=$(awk -v b="$bin" '$1 == b {print $3}' "$out" | median)
  awk -v b="$bin" -v s="$s" -v e="$e" -v l="$LANES" -v i="$INTEGRATOR" -v r="$ROUNDS" \
    'BEGIN {printf "%s: %s, --lanes %s, median of %d: %.1f µs a network step, %.1f µs a network evaluation\n", b, i, l, r, 1e6 / s, 1e6 / e}'
done
