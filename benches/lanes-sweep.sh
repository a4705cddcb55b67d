#!/usr/bin/env bash
# Whole sweeps at each lane count, alternating (issue 32): `restitution sweep --preset $PRESET
# --disks $DISKS --threads $THREADS --lanes L` into a scratch folder (removed before each run),
# for every binary of $BINS and every L of $LANES, $ROUNDS rounds. Prints one line a run: the
# time, the binary, the lanes (for auto, the count chosen and the calibration's µs per network
# step), the wall seconds and the md5 of results.csv, which must be the same in every run.
# Nothing is paused: run it on a quiet machine.
#
# Usage: benches/lanes-sweep.sh   (PRESET=main DISKS=2 THREADS=2 LANES="auto 8 4 1" ROUNDS=2,
#                                  BINS=target/release/restitution, built first)
set -euo pipefail
cd "$(dirname "$0")/.."
PRESET=${PRESET:-main}
DISKS=${DISKS:-2}
THREADS=${THREADS:-2}
LANES=${LANES:-"auto 8 4 1"}
ROUNDS=${ROUNDS:-2}
if [ -z "${BINS:-}" ]; then
  cargo build --release --quiet
  BINS=target/release/restitution
fi
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for round in $(seq "$ROUNDS"); do
  for lanes in $LANES; do
    for bin in $BINS; do
      rm -rf "$out/run"
      t0=$(date +%s.%N)
      "$bin" sweep --preset "$PRESET" --disks "$DISKS" --threads "$THREADS" --lanes "$lanes" \
        --out "$out/run" --quiet >/dev/null 2>"$out/stderr" || { cat "$out/stderr"; exit 1; }
      t1=$(date +%s.%N)
      chosen=$(python3 -c "
import json
l = json.load(open('$out/run/run.json')).get('lanes') or {}
t = ', '.join('%d: %.0f' % (x['lanes'], x['us_per_network_step']) for x in l.get('timings', []))
print(l.get('lanes'), l.get('chosen_by'), ('(' + t + ' µs)') if t else '')")
      printf '%s round %d %s --lanes %s: %s; %.1f s; results.csv md5 %s\n' "$(date -u +%H:%M:%S)" \
        "$round" "$bin" "$lanes" "$chosen" "$(awk -v a="$t0" -v b="$t1" 'BEGIN {print b - a}')" \
        "$(md5sum <"$out/run/results.csv" | cut -c1-32)"
    done
  done
done
