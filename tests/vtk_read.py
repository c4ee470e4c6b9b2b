#!/usr/bin/env python3
"""vtk_read.py FILE: opens a legacy VTK file with VTK's own reader (Debian's python3-vtk9)
and prints one line for test_files: points, vertex cells, radius[5], speed[5], the TIME field,
and point 5's coordinates. Exits 1 when VTK cannot read it."""
import sys

import vtk

r = vtk.vtkPolyDataReader()
r.SetFileName(sys.argv[1])
r.ReadAllScalarsOn()
r.ReadAllFieldsOn()
r.Update()
if r.GetErrorCode() != 0 or not r.IsFilePolyData():
    print("VTK could not read", sys.argv[1])
    sys.exit(1)
o = r.GetOutput()
pd = o.GetPointData()
t = o.GetFieldData().GetArray("TIME")
p = o.GetPoint(5)
print("%d %d %.9g %.9g %.17g %.9g %.9g %.9g" % (
    o.GetNumberOfPoints(), o.GetNumberOfVerts(), pd.GetArray("radius").GetValue(5),
    pd.GetArray("speed").GetValue(5), t.GetValue(0) if t else -1, p[0], p[1], p[2]))
