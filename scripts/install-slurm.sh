#!/usr/bin/env bash
# Installs Debian's Slurm (the controller slurmctld, the node daemon slurmd, the client
# commands sbatch, squeue, scancel) and MUNGE, its authentication: what
# scripts/slurm-single-node.sh starts to run a sweep's job array on this machine.
set -euo pipefail
exec bash "$(dirname "$0")/install-debian.sh" \
    slurmctld=slurmctld slurmd=slurmd sbatch=slurm-client munged=munge
