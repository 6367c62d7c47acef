#!/usr/bin/python3
"""Reads a run's ParaView output with VTK's own XML readers (the ones ParaView uses).

Usage: check_paraview.py STEMDEM_BINARY SCENARIO

Runs the scenario into a temporary folder, then, for each collection paraview/*.pvd:
every listed file is read by vtkXMLPolyDataReader without a VTK error or warning, its
TimeValue is the collection's timestep, its point and cell arrays have one tuple per point or
cell, and the expected arrays are there (stems: the node and segment arrays; bodies: radius and
contact_force; contacts: force; anchors: moment, rotation, released; cables: tension, broken). A terrain's paraview/terrain.vtp is read too: triangles, a
height per point, TimeValue 0. Exits 1 with a message on the first problem.
"""
import os
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

import vtk

EXPECTED = {
    "stems": ({"radius", "displacement", "velocity", "angular_velocity", "stem"},
              {"normal_force", "shear_force", "bending_moment", "utilisation", "yielded", "broken",
               "plastic_work", "stem", "bond"}),
    "bodies": ({"radius", "velocity", "body"}, {"body", "shape", "free", "contact_force"}),
    "contacts": ({"force", "normal", "normal_force", "tangential_force", "overlap", "collider_a",
                  "collider_b"}, set()),
    "terrain": ({"height"}, set()),
    "anchors": ({"moment", "rotation", "plastic_rotation", "utilisation", "reaction_force", "yielded",
                 "released", "stem", "node", "anchor"}, set()),
    "cables": ({"cable"}, {"tension", "peak_tension", "extension", "broken", "cable"}),
}


class ErrorCatcher:
    def __init__(self):
        self.messages = []

    def __call__(self, caller, event):
        self.messages.append(f"{event} from {caller.GetClassName()}")


def fail(message):
    print(f"check_paraview: {message}", file=sys.stderr)
    sys.exit(1)


def names(data):
    return {data.GetArrayName(i) for i in range(data.GetNumberOfArrays())}


def check_file(path, kind, timestep):
    reader = vtk.vtkXMLPolyDataReader()
    catcher = ErrorCatcher()
    reader.AddObserver("ErrorEvent", catcher)
    reader.AddObserver("WarningEvent", catcher)
    reader.SetFileName(path)
    reader.Update()
    if catcher.messages:
        fail(f"{path}: VTK says {catcher.messages}")
    poly = reader.GetOutput()
    points, cells = poly.GetNumberOfPoints(), poly.GetNumberOfCells()
    time = poly.GetFieldData().GetArray("TimeValue")
    if time is None or time.GetValue(0) != timestep:
        fail(f"{path}: TimeValue {None if time is None else time.GetValue(0)}, the .pvd says {timestep}")
    point_names, cell_names = EXPECTED[kind]
    if points and not point_names <= names(poly.GetPointData()):
        fail(f"{path}: point arrays {sorted(names(poly.GetPointData()))}, expected {sorted(point_names)}")
    if cells and not cell_names <= names(poly.GetCellData()):
        fail(f"{path}: cell arrays {sorted(names(poly.GetCellData()))}, expected {sorted(cell_names)}")
    for data, count, what in ((poly.GetPointData(), points, "point"), (poly.GetCellData(), cells, "cell")):
        for i in range(data.GetNumberOfArrays()):
            array = data.GetArray(i)
            if array.GetNumberOfTuples() != count:
                fail(f"{path}: {what} array {array.GetName()} has {array.GetNumberOfTuples()} tuples for {count} {what}s")
    if kind == "stems" and (points == 0 or poly.GetNumberOfLines() == 0):
        fail(f"{path}: no nodes or segments")
    if kind == "bodies" and cells == 0:
        fail(f"{path}: no bodies")
    if kind == "terrain" and (points == 0 or poly.GetNumberOfPolys() == 0):
        fail(f"{path}: no triangles")
    return points


def main():
    if len(sys.argv) != 3:
        fail(__doc__)
    binary, scenario = sys.argv[1], sys.argv[2]
    with tempfile.TemporaryDirectory(prefix="stemdem_paraview_") as out:
        run = subprocess.run([binary, "run", scenario, "--quiet", "--out", out],
                             capture_output=True, text=True)
        if run.returncode != 0:
            fail(f"stemdem run exited {run.returncode}: {run.stderr}")
        folder = os.path.join(out, "paraview")
        collections = sorted(f for f in os.listdir(folder) if f.endswith(".pvd"))
        if not collections:
            fail(f"no .pvd in {folder}")
        for pvd in collections:
            kind = pvd[:-4]
            if kind not in EXPECTED:
                fail(f"unexpected collection {pvd}")
            datasets = ET.parse(os.path.join(folder, pvd)).getroot().find("Collection").findall("DataSet")
            if len(datasets) < 2:
                fail(f"{pvd}: {len(datasets)} frames")
            times = [float(d.get("timestep")) for d in datasets]
            if any(b <= a for a, b in zip(times, times[1:])):
                fail(f"{pvd}: timesteps not increasing")
            largest = 0
            for d in datasets:
                largest = max(largest, check_file(os.path.join(folder, d.get("file")), kind, float(d.get("timestep"))))
            if kind == "contacts" and largest == 0:
                fail(f"{pvd}: no frame has a contact")
            print(f"{pvd}: {len(datasets)} frames read by VTK {vtk.vtkVersion.GetVTKVersion()}, t = {times[0]:g} .. {times[-1]:g} s")
        terrain = os.path.join(folder, "terrain.vtp")
        if os.path.exists(terrain):
            triangles = check_file(terrain, "terrain", 0.0)
            print(f"terrain.vtp: {triangles} points read by VTK")


if __name__ == "__main__":
    main()
