#!/usr/bin/env bash
# Installs Debian's ffmpeg package, which `ballast play` uses to make an MP4 of a recording.
set -euo pipefail
if command -v ffmpeg >/dev/null; then
    echo "ffmpeg is already installed: $(command -v ffmpeg)"
    exit 0
fi
sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
$sudo apt-get update
$sudo apt-get install -y --no-install-recommends ffmpeg
