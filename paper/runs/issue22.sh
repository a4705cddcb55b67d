#!/usr/bin/env bash
# The runs of issue 22, in the order of what they decide per core-hour; each resumes where it
# stopped (a rerun of this script runs only what is missing). Logs in paper/runs/issue22.log.
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=${BIN:-./target/release/restitution}
t=${THREADS:-2}
# Past Ψ1 = 10: the main run's 100 disks and the s = 300, σ = 0.01R cell's 50 at Ψ1 = 11–14.
$bin sweep --preset main --psi 11:14:1 --out paper/results/main-past10 --seed 1 --threads $t --quiet
$bin scan --grid paper/scan-past10.toml --out paper/results/scan-past10 --threads $t --quiet
# The small-angle transition: s = 300, σ = 0.01R, 50 seeds at Ψ1 = 0.1:0.1:1.5.
$bin scan --grid paper/scan-small-angle.toml --out paper/results/scan-small-angle --threads $t --quiet
# The deciding cells at 100 disks (copies of the 50- and 20-disk cells, grown).
$bin scan --grid paper/scan-decide-refine.toml --out paper/results/scan-decide --threads $t --quiet
$bin scan --grid paper/scan-decide.toml --out paper/results/scan-decide --threads $t --quiet
$bin scan --grid paper/scan-decide-gradient.toml --out paper/results/scan-decide --threads $t --quiet
