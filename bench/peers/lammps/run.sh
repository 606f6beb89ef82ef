#!/usr/bin/env bash
# Ballast against LAMMPS on the same grains, one after the other in this run, one core each
# (docs/benchmarks.md, "The peer"):
#
#   bash bench/peers/lammps/run.sh [SCENE...]      (default: pile-disks-1000 pile-disks-10000)
#
# installs Debian's lammps when it is missing, builds ballast, then runs each scene twice:
# Ballast at its automatic step and at LAMMPS's step, LAMMPS at its step each time. TIME
# (model seconds, default 1) and PEER_STEP (s, default 5e-5, the step LAMMPS runs these
# grains at stably) change the run; OUT (default out/peers) is where the decks, logs,
# comparison.json files and the tables land.
set -euo pipefail
cd "$(dirname "$0")/../../.."
time="${TIME:-1}"
step="${PEER_STEP:-5e-5}"
out="${OUT:-out/peers}"
if [ "$#" -eq 0 ]; then set -- pile-disks-1000 pile-disks-10000; fi
bash bench/peers/lammps/install.sh >&2
cargo build --release >&2
mkdir -p "$out"
echo "== Ballast at its automatic step, LAMMPS at $step s"
./target/release/ballast --threads 1 bench "$@" --time "$time" --peer lammps \
    --peer-step "$step" --peer-dir "$out/auto" --json "$out/auto/ballast.json" | tee "$out/auto.txt"
echo "== both at $step s"
./target/release/ballast --threads 1 bench "$@" --time "$time" --step "$step" --peer lammps \
    --peer-dir "$out/same-step" --json "$out/same-step/ballast.json" | tee "$out/same-step.txt"
