#!/usr/bin/python3
"""Self-test of fields_peers.py on a generated series.

    /usr/bin/python3 testing/benchmarks/fields_selftest.py [WORKDIR] [--keep]

Writes a small .pvd series with VTK (a sphere of 482 points deforming over
24 frames, time step 0.05; point arrays Temperature (1 component, float32),
Displacement (3, float32) and Id (int, must be skipped); cell array
Pressure (1, float64)), checks the loader and the central-difference
velocity against their closed forms, runs the CLI at rel 1e-3 and 1e-4
and checks the rows: schema, eps = rel x range, every lossless row exact,
SZ3 (when SZ3_DIR has it) and the tuned ZFP and fpzip rows within eps.
Exits non-zero on a failed check.
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import fields_peers as fp  # noqa: E402

FRAMES, DT = 24, 0.05


def positions(p0, t):
    """Smooth deformation of the unit sphere's points p0 at time t."""
    s = 1.0 + 0.15 * np.sin(2.0 * t + 3.0 * p0[:, 2:3])
    return p0 * s + np.array([0.3 * t, 0.0, 0.1 * np.sin(t)])


def write_series(outdir):
    from vtkmodules.util.numpy_support import numpy_to_vtk
    from vtkmodules.vtkCommonCore import vtkPoints
    from vtkmodules.vtkFiltersSources import vtkSphereSource
    from vtkmodules.vtkIOXML import vtkXMLPolyDataWriter
    os.makedirs(outdir, exist_ok=True)
    src = vtkSphereSource()
    src.SetThetaResolution(24)
    src.SetPhiResolution(22)
    src.Update()
    base = src.GetOutput()
    from vtkmodules.util.numpy_support import vtk_to_numpy
    p0 = vtk_to_numpy(base.GetPoints().GetData()).astype(np.float64)
    lines = ['<?xml version="1.0"?>', '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
             "<Collection>"]
    for f in range(FRAMES):
        t = f * DT
        from vtkmodules.vtkCommonDataModel import vtkPolyData
        pd = vtkPolyData()
        pd.DeepCopy(base)
        pd.GetPointData().Initialize()
        pd.GetCellData().Initialize()
        pts = vtkPoints()
        pts.SetData(numpy_to_vtk(positions(p0, t).astype(np.float32), deep=True))
        pd.SetPoints(pts)
        temp = (np.sin(3 * p0[:, 0] + t) + 0.5 * np.cos(2 * p0[:, 1] - 2 * t)).astype(np.float32)
        disp = (positions(p0, t) - p0).astype(np.float32)
        for name, arr in (("Temperature", temp), ("Displacement", disp),
                          ("Id", np.arange(len(p0), dtype=np.int32))):
            a = numpy_to_vtk(np.ascontiguousarray(arr), deep=True)
            a.SetName(name)
            pd.GetPointData().AddArray(a)
        nc = pd.GetNumberOfCells()
        press = 100.0 + 5.0 * np.sin(np.arange(nc) * 0.05 + 3 * t)
        a = numpy_to_vtk(press.astype(np.float64), deep=True)
        a.SetName("Pressure")
        pd.GetCellData().AddArray(a)
        w = vtkXMLPolyDataWriter()
        w.SetInputData(pd)
        name = "sphere_%04d.vtp" % f
        w.SetFileName(os.path.join(outdir, name))
        w.SetDataModeToAppended()
        w.EncodeAppendedDataOff()
        if not w.Write():
            raise SystemExit("cannot write " + name)
        lines.append('<DataSet timestep="%r" group="" part="0" file="%s"/>' % (t, name))
    lines += ["</Collection>", "</VTKFile>"]
    pvd = os.path.join(outdir, "sphere.pvd")
    with open(pvd, "w") as fh:
        fh.write("\n".join(lines) + "\n")
    return pvd, p0


def check(cond, what, failures):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    work = os.path.abspath(args[0]) if args else tempfile.mkdtemp(prefix="fields_selftest_")
    failures = []
    pvd, p0 = write_series(os.path.join(work, "series"))
    s = fp.load_series(pvd)
    names = sorted((a["association"], a["name"]) for a in s["arrays"])
    check(names == [("cell", "Pressure"), ("point", "Displacement"), ("point", "Temperature")],
          "loader: floating-point arrays only %s" % names, failures)
    disp = [a for a in s["arrays"] if a["name"] == "Displacement"][0]
    check(disp["data"].shape == (FRAMES, 3 * len(p0)) and disp["components"] == 3,
          "loader: Displacement is frames x (tuples*3)", failures)
    check(np.allclose(s["times"], np.arange(FRAMES) * DT), "loader: times from the pvd", failures)
    v = fp.velocity_from_positions(s["points"], s["times"]).reshape(FRAMES, -1, 3)
    # closed form derivative at an interior frame, and central difference of the exact positions
    f = FRAMES // 2
    cd = (positions(p0, (f + 1) * DT) - positions(p0, (f - 1) * DT)) / (2 * DT)
    check(np.abs(v[f] - cd).max() < 1e-3, "velocity: central difference inside (%.2g)" % np.abs(v[f] - cd).max(),
          failures)
    one = (positions(p0, DT) - positions(p0, 0)) / DT
    check(np.abs(v[0] - one).max() < 1e-3, "velocity: one-sided at the first frame", failures)
    out = os.path.join(work, "out.json")
    cmd = [sys.executable, os.path.join(HERE, "fields_peers.py"), pvd, "--rel", "1e-3,1e-4", "--json", out,
           "--velocity-from-positions", "--repeats", "1", "--markdown", os.path.join(work, "out.md")]
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    print(p.stdout[-4000:])
    check(p.returncode == 0, "CLI exit status %d" % p.returncode, failures)
    doc = json.load(open(out))
    rows = doc["rows"]
    check(all(tuple(r) == fp.ROW_KEYS for r in rows), "rows have exactly the schema keys", failures)
    check({r["array"] for r in rows} == {"Temperature", "Displacement", "Pressure", fp.VELOCITY_NAME},
          "rows for every array and the velocity", failures)
    for info in doc["arrays"]:
        for rel in (1e-3, 1e-4):
            rs = [r for r in rows if r["array"] == info["array"] and r["rel"] == rel]
            check(rs and all(abs(r["eps"] - rel * (info["max"] - info["min"])) <= 1e-12 * abs(r["eps"]) for r in rs),
                  "%s rel %g: eps = rel x range" % (info["array"], rel), failures)
    lossless = [r for r in rows if "zstd" in r["method"] or "lossless" in r["method"]]
    check(lossless and all(r["max_error"] == 0 for r in lossless), "lossless rows exact", failures)
    bounded = [r for r in rows if r["method"].startswith(("SZ3", "ZFP tuned", "fpzip min"))]
    check(bounded and all(r["meets_bound"] for r in bounded),
          "SZ3, ZFP tuned and fpzip min-precision rows meet eps", failures)
    has_sz3 = any(r["method"].startswith("SZ3") for r in rows)
    check(has_sz3 == (fp.find_sz3() is not None), "SZ3 rows present iff the binary is found (%s)" % has_sz3,
          failures)
    if "--keep" not in sys.argv and not args:
        shutil.rmtree(work, ignore_errors=True)
    print("%d check(s) failed" % len(failures) if failures else "all checks passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
