#!/usr/bin/env bash
# A Python environment with numpy for the tests that run the documented Python readers:
# scripts/python-env.sh DIR creates (once) a virtual environment in DIR and prints its python.
set -euo pipefail
dir="${1:?usage: scripts/python-env.sh DIR}"
if [ ! -x "$dir/bin/python" ] || ! "$dir/bin/python" -c "import numpy" 2>/dev/null; then
    python3 -m venv "$dir" >&2
    "$dir/bin/python" -m pip install --quiet --disable-pip-version-check "numpy>=1.26,<3" >&2
fi
echo "$dir/bin/python"
