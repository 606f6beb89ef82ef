#!/usr/bin/env bash
# Installs Debian's chromium package, the headless browser that tests/view.rs drives to check
# the page `ballast view` writes, and Node.js with npm when they are missing (the test's driver;
# scripts/browser-env.sh installs its one npm package).
set -euo pipefail
exec bash "$(dirname "$0")/install-debian.sh" chromium=chromium,fonts-dejavu-core node=nodejs npm=npm
