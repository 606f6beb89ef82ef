#!/usr/bin/env bash
# The Node driver of headless Chromium for tests/view.rs: scripts/browser-env.sh DIR installs
# (once) playwright-core into DIR with npm and prints the folder of its node_modules. The
# browser itself is Debian's chromium (scripts/install-chromium.sh); playwright-core downloads
# none.
set -euo pipefail
dir="${1:?usage: scripts/browser-env.sh DIR}"
if [ ! -f "$dir/node_modules/playwright-core/package.json" ]; then
    mkdir -p "$dir"
    PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm install --prefix "$dir" --no-audit --no-fund \
        --loglevel=error "playwright-core@1" >&2
fi
echo "$dir/node_modules"
