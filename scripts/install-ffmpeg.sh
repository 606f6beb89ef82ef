#!/usr/bin/env bash
# Installs Debian's ffmpeg package, which `ballast play` uses to make an MP4 of a recording.
set -euo pipefail
exec bash "$(dirname "$0")/install-debian.sh" ffmpeg=ffmpeg
