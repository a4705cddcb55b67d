#!/usr/bin/env bash
# How much of the spring kernel's time its gathers take (issue 10, item 5): builds this tree
# and a copy with benches/gather-bound.patch applied, which replaces every gather of the
# kernel (the second points' positions in the spring pass, the incoming slots in the AVX-512
# point pass) by loads of contiguous data. The patched build computes wrong forces; it is the
# same arithmetic without the gathers, so its speed bounds what any layout of the network
# could gain. Runs `restitution bench` on both, alternating, $ROUNDS times, and prints the best
# and the median time per Verlet step and per force evaluation of each.
#
# Usage: benches/gather-bound.sh      (ROUNDS=12 STEPS=5000 by default; needs AVX-512)
set -euo pipefail
cd "$(dirname "$0")/.."
ROUNDS=${ROUNDS:-12}
STEPS=${STEPS:-5000}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cargo build --release --quiet
cp target/release/restitution "$dir/kernel"
mkdir -p "$dir/tree/paper"
cp -r Cargo.toml Cargo.lock src benches tests validation examples "$dir/tree/"
cp paper/claims.toml "$dir/tree/paper/"
(cd "$dir/tree" && patch -s -p1 <benches/gather-bound.patch && cargo build --release --quiet --bin restitution)
cp "$dir/tree/target/release/restitution" "$dir/bound"
for k in $(seq 1 "$ROUNDS"); do
  for b in kernel bound; do
    "$dir/$b" bench --steps "$STEPS" --json |
      grep -o '"steps_per_second":[-0-9.eE+]*\|"evaluations_per_second":[-0-9.eE+]*' |
      cut -d: -f2 | paste -sd' ' | awk '{print 1e6 / $1, 1e6 / $2}' >>"$dir/$b.txt"
  done
done
stats() { sort -g | awk '{v[NR] = $1} END {printf "best %.1f µs, median %.1f µs", v[1], v[int((NR + 1) / 2)]}'; }
echo "CPU: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//'), kernel $("$dir/kernel" bench --steps 1 --json | grep -o '"kernel":"[a-z0-9]*"' | cut -d'"' -f4)"
for b in kernel bound; do
  echo "$b: Verlet step $(cut -d' ' -f1 "$dir/$b.txt" | stats); force evaluation $(cut -d' ' -f2 "$dir/$b.txt" | stats)"
done
