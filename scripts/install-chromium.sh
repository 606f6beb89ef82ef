#!/usr/bin/env bash
# Installs Debian's chromium package, the headless browser that tests/view.rs drives to check
# the page `ballast view` writes, and Node.js with npm when they are missing (the test's driver;
# scripts/browser-env.sh installs its one npm package).
set -euo pipefail
packages=()
command -v chromium >/dev/null || packages+=(chromium fonts-dejavu-core)
command -v node >/dev/null || packages+=(nodejs)
command -v npm >/dev/null || packages+=(npm)
if [ ${#packages[@]} -eq 0 ]; then
    echo "chromium is already installed: $(command -v chromium)"
    exit 0
fi
sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
$sudo apt-get update
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y --no-install-recommends "${packages[@]}"
