#!/usr/bin/env bash
# Installs Debian's lammps package (the `lmp` command), the peer that `ballast bench --peer
# lammps` runs on the same grains.
set -euo pipefail
exec bash "$(dirname "$0")/../../../scripts/install-debian.sh" lmp=lammps
