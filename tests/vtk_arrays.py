#!/usr/bin/env python3
"""vtk_arrays.py FILE: opens a legacy VTK file with VTK's own reader (Debian's python3-vtk9)
and prints, for test_ecosystem, its point arrays (name:components, in order) and node 1's
velocity, density and pressure. Exits 1 when VTK cannot read it or an array is missing."""
import sys

import vtk

r = vtk.vtkPolyDataReader()
r.SetFileName(sys.argv[1])
r.ReadAllScalarsOn()
r.ReadAllVectorsOn()
r.ReadAllFieldsOn()
r.Update()
if r.GetErrorCode() != 0 or not r.IsFilePolyData():
    print("VTK could not read", sys.argv[1])
    sys.exit(1)
pd = r.GetOutput().GetPointData()
names = ["%s:%d" % (pd.GetArrayName(i), pd.GetArray(i).GetNumberOfComponents())
         for i in range(pd.GetNumberOfArrays())]
v, d, p = pd.GetArray("velocity"), pd.GetArray("density"), pd.GetArray("pressure")
if not (v and d and p):
    print("arrays:", ",".join(names))
    sys.exit(1)
print("%s %.9g %.9g %.9g %.9g %.9g" % (",".join(names), v.GetComponent(1, 0), v.GetComponent(1, 1),
                                      v.GetComponent(1, 2), d.GetValue(1), p.GetValue(1)))
