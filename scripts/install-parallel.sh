#!/usr/bin/env bash
# Installs Debian's GNU parallel, the engine that runs a sweep's jobs on a workstation
# (`bash DIR/parallel.sh` after `ballast sweep plan SWEEP --out DIR`).
set -euo pipefail
exec bash "$(dirname "$0")/install-debian.sh" parallel=parallel
