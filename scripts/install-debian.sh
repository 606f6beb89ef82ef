#!/usr/bin/env bash
# Installs Debian packages for the commands that are missing:
#   scripts/install-debian.sh COMMAND=PACKAGE[,PACKAGE...] ...
# e.g. `ffmpeg=ffmpeg` or `chromium=chromium,fonts-dejavu-core`. Prints what was already there.
set -euo pipefail
packages=()
for want in "$@"; do
    command="${want%%=*}"
    if command -v "$command" >/dev/null; then
        echo "$command is already installed: $(command -v "$command")"
    else
        IFS=, read -r -a more <<<"${want#*=}"
        packages+=("${more[@]}")
    fi
done
if [ ${#packages[@]} -eq 0 ]; then exit 0; fi
sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
$sudo apt-get update
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y --no-install-recommends "${packages[@]}"
