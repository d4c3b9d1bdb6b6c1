# pvpython testing/benchmarks/peers_vtk_helper.py dump IN.pvd OUT.npz [--step N]
# pvpython testing/benchmarks/peers_vtk_helper.py xml IN.pvd OUTDIR OUT.json [--step N]
# pvpython testing/benchmarks/peers_vtk_helper.py strip IN.pvd OUTDIR NAME
#
# VTK side of peers_benchmark.py (which runs under a Python with numpy but
# without VTK).  "dump" reads every N-th frame of a .pvd series into
# points (F x V x 3, float32) + triangles; "xml" rewrites those frames with
# vtkXMLPolyDataWriter (appended raw binary, as ParaView writes it) with the
# zlib, lz4 and lzma compressors, and times vtkXMLPolyDataReader per frame;
# "strip" writes OUTDIR/NAME.pvd + NAME_NNNN.vtp with points and cells only
# (zlib, inline binary), so that every method in the benchmark codes the
# same thing: none of the simulated scenes' point, cell or field arrays
# (Velocity, Acceleration, Stretch, Pressure, Contact/Pinned, AreaRatio) is
# part of the comparison.
import json
import os
import sys
import time
import xml.etree.ElementTree as ET

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader, vtkXMLPolyDataWriter


def frames_of(pvd, step):
    root = ET.parse(pvd).getroot()
    base = os.path.dirname(os.path.abspath(pvd))
    sets = root.find("Collection").findall("DataSet")
    out = [(float(d.get("timestep", i)), os.path.join(base, d.get("file")))
           for i, d in enumerate(sets)]
    return out[::step]


def read(path):
    r = vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    return r.GetOutput()


def points_of(pd):
    return vtk_to_numpy(pd.GetPoints().GetData()).astype(np.float32).reshape(-1, 3)


def triangles_of(pd):
    polys = pd.GetPolys()
    offs = vtk_to_numpy(polys.GetOffsetsArray())
    conn = vtk_to_numpy(polys.GetConnectivityArray())
    if not np.all(np.diff(offs) == 3):
        raise SystemExit("non-triangle polys")
    return conn.reshape(-1, 3).astype(np.int64)


def write_series(frames, outdir, name, strip):
    """OUTDIR/NAME.pvd + NAME_NNNN.vtp from (time, path) frames: zlib, inline
    binary (Debian's ParaView reads appended raw data back unreliably); with
    strip, points and cells only.  Returns the bytes of the .vtp files."""
    os.makedirs(outdir, exist_ok=True)
    lines = ['<?xml version="1.0"?>', '<VTKFile type="Collection" version="0.1">', "<Collection>"]
    total = 0
    for i, (t, f) in enumerate(frames):
        pd = read(f)
        if strip:
            pd.GetPointData().Initialize()
            pd.GetCellData().Initialize()
            pd.GetFieldData().Initialize()
        w = vtkXMLPolyDataWriter()
        w.SetInputData(pd)
        fname = "%s_%04d.vtp" % (name, i)
        w.SetFileName(os.path.join(outdir, fname))
        w.SetDataModeToBinary()
        w.SetCompressorTypeToZLib()
        if not w.Write():
            raise SystemExit("cannot write " + fname)
        total += os.path.getsize(os.path.join(outdir, fname))
        lines.append('<DataSet timestep="%r" group="" part="0" file="%s"/>' % (t, fname))
    lines += ["</Collection>", "</VTKFile>"]
    with open(os.path.join(outdir, name + ".pvd"), "w") as fh:
        fh.write("\n".join(lines) + "\n")
    return total


def main():
    mode, pvd = sys.argv[1], sys.argv[2]
    step = int(sys.argv[sys.argv.index("--step") + 1]) if "--step" in sys.argv else 1
    frames = frames_of(pvd, step)
    if mode == "dump":
        pds = [read(f) for _, f in frames]
        pts = np.stack([points_of(p) for p in pds])
        arrays = pds[0].GetPointData().GetNumberOfArrays() + pds[0].GetCellData().GetNumberOfArrays()
        np.savez(sys.argv[3], points=pts, triangles=triangles_of(pds[0]), arrays=arrays,
                 times=np.array([t for t, _ in frames]),
                 files=np.array([f for _, f in frames]))
        return
    if mode == "strip":
        write_series(frames, sys.argv[3], sys.argv[4], strip=True)
        return
    if mode != "xml":
        raise SystemExit("unknown mode " + mode)
    outdir, out_json = sys.argv[3], sys.argv[4]
    os.makedirs(outdir, exist_ok=True)
    pds = [read(f) for _, f in frames]
    result = {}
    for comp in ("ZLib", "LZ4", "LZMA"):
        total = 0
        paths = []
        t0 = time.perf_counter()
        for i, pd in enumerate(pds):
            w = vtkXMLPolyDataWriter()
            w.SetInputData(pd)
            path = os.path.join(outdir, "%s_%04d.vtp" % (comp, i))
            w.SetFileName(path)
            w.SetDataModeToAppended()
            w.EncodeAppendedDataOff()
            getattr(w, "SetCompressorTypeTo" + comp)()
            w.Write()
            total += os.path.getsize(path)
            paths.append(path)
        enc = time.perf_counter() - t0
        # decode: one untimed pass (page cache), then timed; also check lossless
        for p in paths:
            read(p)
        t0 = time.perf_counter()
        back = [read(p) for p in paths]
        dec = time.perf_counter() - t0
        maxdiff = max(float(np.abs(points_of(b) - points_of(a)).max())
                      for a, b in zip(pds, back))
        result[comp] = {"bytes": total, "encode_s": enc, "decode_s": dec,
                        "frames": len(paths), "max_abs_diff": maxdiff}
        for p in paths:
            os.remove(p)
    with open(out_json, "w") as f:
        json.dump(result, f)


if __name__ == "__main__":
    main()
