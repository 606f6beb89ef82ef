#!/usr/bin/env bash
# A Python environment for the tests that read the project's files with other programs:
# numpy (the documented recording reader, docs/read_recording.py), pandas (the CSV exports)
# and VTK's own Python package (vtkXMLPolyDataReader, the reader ParaView uses, for the VTK
# exports). scripts/python-env.sh DIR creates (once) a virtual environment in DIR and prints
# its python; callers running at the same time wait for each other.
set -euo pipefail
dir="${1:?usage: scripts/python-env.sh DIR}"
mkdir -p "$(dirname "$dir")"
exec 9>"$dir.lock"
flock 9
check='import numpy, pandas; from vtkmodules.vtkIOXML import vtkXMLPolyDataReader'
if [ ! -x "$dir/bin/python" ] || ! "$dir/bin/python" -c "$check" 2>/dev/null; then
    python3 -m venv "$dir" >&2
    pip=("$dir/bin/python" -m pip install --quiet --disable-pip-version-check)
    "${pip[@]}" "numpy>=1.26,<3" "pandas>=2,<4" >&2
    # VTK's readers need none of its dependencies (matplotlib serves its plotting helpers)
    "${pip[@]}" --no-deps "vtk>=9.3,<10" >&2
fi
echo "$dir/bin/python"
