"""Reads an export's VTK files with VTK's own reader, as ParaView does, and prints what it read.

python check_vtk.py DIR: for each collection DIR/NAME.pvd, each data set's time and file, and
what vtkXMLPolyDataReader finds in the file: points, polygons, lines, the cell-data arrays
with their components, the field data TimeValue, and every array's values for the first cell.
Floating-point numbers are printed as Python's repr in strings, which read back to their bits
(a JSON number need not).
"""

import json
import os
import sys
import xml.etree.ElementTree as ET

from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader


def exact(x):
    """A float as the text that reads back to it, an integer as itself."""
    if isinstance(x, list):
        return [exact(v) for v in x]
    return repr(float(x)) if isinstance(x, float) else x


def read(path):
    r = vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    if r.GetErrorCode() != 0:
        raise SystemExit(f"{path}: VTK error {r.GetErrorCode()}")
    d = r.GetOutput()
    cells = d.GetCellData()
    arrays = {}
    first = {}
    for k in range(cells.GetNumberOfArrays()):
        a = cells.GetArray(k)
        arrays[a.GetName()] = a.GetNumberOfComponents()
        if d.GetNumberOfCells() > 0:
            first[a.GetName()] = exact(vtk_to_numpy(a)[0].tolist())
    time = d.GetFieldData().GetArray("TimeValue")
    return {
        "points": d.GetNumberOfPoints(),
        "polys": d.GetNumberOfPolys(),
        "lines": d.GetNumberOfLines(),
        "arrays": arrays,
        "first": first,
        "time_value": None if time is None else exact(time.GetValue(0)),
    }


def main(directory):
    out = {}
    for name in sorted(os.listdir(directory)):
        if not name.endswith(".pvd"):
            continue
        sets = ET.parse(os.path.join(directory, name)).getroot().iter("DataSet")
        out[name[: -len(".pvd")]] = [
            dict(t=exact(float(s.get("timestep"))), file=s.get("file"),
                 **read(os.path.join(directory, s.get("file"))))
            for s in sets
        ]
    json.dump(out, sys.stdout)


main(sys.argv[1])
