#!/usr/bin/env bash
# Side-by-side speed of this project and LAMMPS on the same spring network (issue 10).
#
# Exports the network of `restitution export-lammps --seed $SEED`, then runs LAMMPS
# (`lmp -in in.verlet`, velocity Verlet, one process, one thread) and `restitution bench`
# (velocity Verlet, springs only, one thread) $RUNS times each, alternating, $STEPS steps a run.
# `restitution bench` runs twice a round: one network (`--lanes 1`, the single-impact path) and
# a batch of networks, one per SIMD lane (`--lanes $LANES`, auto by default: the count a
# calibration of this network finds fastest, as a sweep's auto), as a sweep runs a disk's angles;
# its rates count network steps summed over the lanes, per core, against LAMMPS's one network per
# core. Prints the medians of steps per second and of the time per force evaluation (LAMMPS: its
# Bond section over the steps), the ratios, and the CPU as PERFORMANCE.md names it: vendor,
# family and model numbers, model name, L2 a core, the kernel and its SIMD width, and the lanes
# (with auto, each run's choice). The engines share the machine with whatever else runs;
# alternating keeps drifts in that load from favouring one side.
#
# Usage: benches/lammps.sh            (STEPS=20000 SEED=1 RUNS=3 LANES=auto by default)
set -euo pipefail
cd "$(dirname "$0")/.."
STEPS=${STEPS:-20000}
SEED=${SEED:-1}
RUNS=${RUNS:-3}
LANES=${LANES:-auto}
LMP=$(command -v lmp || command -v lmp_serial || true)
if [ -z "$LMP" ]; then
  echo "benches/lammps.sh: no LAMMPS on PATH (neither lmp nor lmp_serial); install Debian's lammps to compare"
  exit 0
fi
export OMP_NUM_THREADS=1
cargo build --release --quiet
BIN=target/release/restitution
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$BIN" export-lammps --seed "$SEED" --out "$dir" >/dev/null

median() { sort -g | awk '{v[NR] = $1} END {print v[int((NR + 1) / 2)]}'; }
# The first number (or string) of key $1 in a JSON object: the top level's comes first.
field() { grep -o "\"$1\":[-0-9.eE+]*" | head -1 | cut -d: -f2; }
text() { grep -o "\"$1\":\"[^\"]*\"" | head -1 | cut -d'"' -f4; }

: >"$dir/lmp_sps"; : >"$dir/lmp_eval"; : >"$dir/our_sps"; : >"$dir/our_eval"; : >"$dir/lane_sps"; : >"$dir/lane_eval"; : >"$dir/lanes"
for k in $(seq 1 "$RUNS"); do
  (cd "$dir" && "$LMP" -in in.verlet -var nsteps "$STEPS" -log "log.$k" -screen none)
  loop=$(awk '/^Loop time of/ {print $4}' "$dir/log.$k")
  bond=$(awk '$1 == "Bond" && $2 == "|" {print $5}' "$dir/log.$k")
  awk -v n="$STEPS" -v t="$loop" 'BEGIN {print n / t}' >>"$dir/lmp_sps"
  awk -v n="$STEPS" -v t="$bond" 'BEGIN {print 1e6 * t / n}' >>"$dir/lmp_eval"
  json=$("$BIN" bench --steps "$STEPS" --seed "$SEED" --integrator verlet --lanes 1 --json)
  echo "$json" | field steps_per_second >>"$dir/our_sps"
  echo "$json" | field evaluations_per_second | awk '{print 1e6 / $1}' >>"$dir/our_eval"
  lanes_json=$("$BIN" bench --steps "$STEPS" --seed "$SEED" --integrator verlet --lanes "$LANES" --json)
  echo "$lanes_json" | field steps_per_second >>"$dir/lane_sps"
  echo "$lanes_json" | field evaluations_per_second | awk '{print 1e6 / $1}' >>"$dir/lane_eval"
  echo "$lanes_json" | field lanes >>"$dir/lanes"
  awk -v a="$(tail -1 "$dir/lmp_sps")" -v b="$(tail -1 "$dir/lmp_eval")" \
    -v c="$(tail -1 "$dir/our_sps")" -v d="$(tail -1 "$dir/our_eval")" \
    -v e="$(tail -1 "$dir/lane_sps")" -v f="$(tail -1 "$dir/lane_eval")" -v k="$k" \
    -v l="$(tail -1 "$dir/lanes")" \
    'BEGIN {printf "run %d: LAMMPS %.0f steps/s (Bond %.1f µs a step), restitution one network %.0f steps/s (%.1f µs an evaluation), %d lanes %.0f network steps/s (%.1f µs a network evaluation)\n", k, a, b, c, d, l, e, f}'
done

lane_sps=$(median <"$dir/lane_sps")
lane_eval=$(median <"$dir/lane_eval")
kernel=$(echo "$lanes_json" | text kernel)
lanes=$(sort -n "$dir/lanes" | uniq -c | sort -rn | head -1 | awk '{print $2}')
lmp_sps=$(median <"$dir/lmp_sps")
our_sps=$(median <"$dir/our_sps")
lmp_eval=$(median <"$dir/lmp_eval")
our_eval=$(median <"$dir/our_eval")
echo "CPU: $(echo "$json" | text vendor) family $(echo "$json" | field family) model $(echo "$json" | field model) ($(echo "$json" | text model_name)), L2 $(echo "$json" | field l2_kib) KiB a core; kernel: $kernel ($(echo "$json" | field simd_bits)-bit SIMD); lanes: $lanes ($LANES; each run's: $(tr '\n' ' ' <"$dir/lanes"| sed 's/ $//'))"
echo "LAMMPS: $LMP, $(grep -m1 -o 'LAMMPS ([^)]*)' "$dir/log.1" || echo 'version unknown')"
echo "network: seed $SEED, $(echo "$json" | field points) points, $(echo "$json" | field springs) springs, $STEPS velocity-Verlet steps, $RUNS runs each, alternating"
awk -v a="$our_sps" -v b="$lmp_sps" 'BEGIN {printf "Verlet step, one network:      restitution %.0f steps/s (%.1f µs), LAMMPS %.0f steps/s (%.1f µs): ratio %.2f\n", a, 1e6 / a, b, 1e6 / b, a / b}'
awk -v a="$lane_sps" -v b="$lmp_sps" -v l="$lanes" 'BEGIN {printf "Verlet step, %d lanes per core: restitution %.0f network steps/s (%.1f µs a network), LAMMPS %.0f steps/s: ratio %.2f\n", l, a, 1e6 / a, b, a / b}'
awk -v a="$our_eval" -v b="$lmp_eval" 'BEGIN {printf "force evaluation, one network: restitution %.1f µs, LAMMPS Bond %.1f µs: ratio %.2f\n", a, b, b / a}'
awk -v a="$lane_eval" -v b="$lmp_eval" -v l="$lanes" 'BEGIN {printf "force evaluation, %d lanes:    restitution %.1f µs a network, LAMMPS Bond %.1f µs: ratio %.2f\n", l, a, b, b / a}'
