#!/usr/bin/env bash
# Installs Debian's lammps package (the `lmp` command), the peer that `ballast bench --peer
# lammps` runs on the same grains.
set -euo pipefail
if command -v lmp >/dev/null; then
    echo "lammps is already installed: $(command -v lmp)"
    exit 0
fi
sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
$sudo apt-get update
$sudo apt-get install -y --no-install-recommends lammps
