#!/usr/bin/env bash
# Where a batch step's time goes (issue 32, part 2): `restitution bench` under `perf record`
# with the software clock (no hardware counters needed), at each lane count of $LANES, and the
# samples of the whole step (not the bare force evaluations that bench also times) split by
# where they fall in the source:
#
# - kicks and drifts: the batch's loops over points that only move them (`kick_drift_first`,
#   `kick_by`, `drift_by` in src/model/batch/passes.rs);
# - point visits: the fused pass's per-point work once a point's forces are summed (the sum of
#   its slots, then the kick, and the drift where fused: `force`, `fast`, `visit`);
# - contact: src/model/forces/contact.rs;
# - spring pass: the rest of the step (the spring loop, its square roots and gathers).
#
# Prints, per lane count, each part's share of the step's samples and that share of the step's
# time per network (bench's own timing, which perf slows a little). The build goes into
# target/profile (release with line tables, so samples map to source lines); the bits are the
# release build's.
#
# Usage: benches/profile.sh            (STEPS=3000 LANES="4 8" INTEGRATOR=verlet by default)
set -euo pipefail
cd "$(dirname "$0")/.."
STEPS=${STEPS:-3000}
LANES=${LANES:-"4 8"}
INTEGRATOR=${INTEGRATOR:-verlet}
command -v perf >/dev/null || { echo "benches/profile.sh: no perf on PATH"; exit 0; }
CARGO_TARGET_DIR=target/profile CARGO_PROFILE_RELEASE_DEBUG=line-tables-only \
  cargo build --release --quiet
BIN=target/profile/release/restitution
PASSES=src/model/batch/passes.rs
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# The function of passes.rs each line belongs to: the last `fn NAME` at or above it.
awk '/^ *(pub(\([a-z]+\))? )?(unsafe )?fn [a-z_]+/ { match($0, /fn [a-z_]+/); name = substr($0, RSTART + 3, RLENGTH - 3) }
     { print NR, (name == "" ? "-" : name) }' "$PASSES" > "$work/fns"
$BIN --version
"$BIN" bench --steps 1 --lanes 1 --json | grep -o '"cpu":{[^}]*}' || true
for L in $LANES; do
  perf record -q -e cpu-clock -F 4000 -o "$work/perf.$L" \
    "$BIN" bench --steps "$STEPS" --lanes "$L" --integrator "$INTEGRATOR" --json > "$work/bench.$L" 2>/dev/null
  perf report -i "$work/perf.$L" --stdio --no-children --sort symbol,srcline 2>/dev/null \
    | grep -E '^ +[0-9.]+%' > "$work/lines.$L" || true
  step_us=$(grep -o '"steps_per_second":[0-9.e+-]*' "$work/bench.$L" | cut -d: -f2 \
    | awk -v l="$L" '{ printf "%.1f", 1e6 / $1 }')
  echo "== --lanes $L, --integrator $INTEGRATOR: a step $step_us µs a network (bench, under perf)"
  awk -v fns="$work/fns" -v step_us="$step_us" '
    BEGIN { while ((getline line < fns) > 0) { split(line, a, " "); fn_of[a[1]] = a[2] } }
    {
      pct = $1; sub(/%/, "", pct)
      sym = $3; src = $4
      if (sym !~ /step/) next
      split(src, s, ":"); file = s[1]; ln = s[2] + 0
      part = "spring pass"
      if (file == "passes.rs") {
        f = fn_of[ln]
        if (f == "kick_drift_first" || f == "kick_by" || f == "drift_by" || f == "kick" || f == "drift") part = "kicks and drifts"
        else if (f == "force" || f == "fast" || f == "visit") part = "point visits"
      } else if (file == "contact.rs") part = "contact"
      share[part] += pct; total += pct
    }
    END {
      n = split("spring pass,point visits,kicks and drifts,contact", order, ",")
      for (i = 1; i <= n; i++) {
        p = order[i]
        printf "   %-17s %5.1f%% of the step  %6.1f µs a network\n", p, 100 * share[p] / total, step_us * share[p] / total
      }
    }' "$work/lines.$L"
done
