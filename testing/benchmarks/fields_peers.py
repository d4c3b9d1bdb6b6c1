#!/usr/bin/python3
"""Error-bounded peers for time series of point / cell fields.

    /usr/bin/python3 testing/benchmarks/fields_peers.py SERIES.pvd --rel 1e-3,1e-4 --json OUT.json
        [--velocity-from-positions] [--markdown OUT.md] [--arrays A,B] [--include-points]
        [--peers sz3,zfp,fpzip,zstd] [--scopes per-frame,series] [--layouts interleaved,planar]
        [--repeats 3] [--step N] [--dataset NAME] [--sz3 PATH] [--sz3-mode auto|cli|lib]

    SZ3_DIR=/path/to/sz3-install (or its build directory) enables SZ3.
    Self-test on a generated series: testing/benchmarks/fields_selftest.py.

Reads every floating-point point and cell array of a .pvd series of XML
VTK files, as float32 (float64 arrays are cast first); with
--velocity-from-positions also a velocity point array from the positions by
central differences over the .pvd timesteps (one-sided at the first and
last frame).  For each array and each rel it measures the peers at the
absolute error bound

    eps = rel x (max - min over all values of that array in the whole series)

on (a) each frame separately ('per-frame': one stream per frame, sizes
summed) and (b) the whole series as one 2-D array of frames x values
('series').  Every decoded result is compared with the original here:
max abs error, RMSE, and meets_bound = (max_error <= eps).  A peer that
does not meet eps is reported with meets_bound false, never dropped.

Peers (each row's note says what its speed includes):

  SZ3         absolute error bound eps (ABS), 1-D per frame, 2-D frames x
              values for the series, SZ3's default configuration.  Found
              from the `sz3` binary (SZ3_DIR/bin/sz3, SZ3_DIR/sz3 or
              SZ3_DIR/tools/sz3/sz3; or --sz3 PATH); skipped, with a line
              in the output, when there is none.  Run through the CLI
              `sz3 -f -i -z -o -M ABS -A eps -1 n | -2 values frames`
              (per frame: one process per frame), timed by its own timers around SZ_compress / SZ_decompress
              (no process start-up, no file I/O).  The 3.3.2 CLI aborts on
              inputs below about 1000 floats (it allocates 2 x input bytes,
              less than SZ3's own size bound): those go through libSZ3c.so
              next to it (SZ3's C API, the same code and default Config;
              in-process, timed around the calls) and the note says so.
              Not the library for everything: it allocates exactly SZ3's
              size bound, and on poorly compressible input (ratio < ~2)
              SZ3 then runs out of room in its lossy path and silently
              stores zstd-lossless, larger than the CLI's lossy stream.
              SZ3 also stores a stream zstd-lossless on purpose when that
              is smaller than its lossy stream at ratio < 3.  Rows with
              such streams have error 0 and say so.
  ZFP         zfpy fixed-accuracy mode (1-D per frame, 2-D series).  zfp
              rounds the tolerance down to a power of two, 2^floor(log2 tol),
              and its bound is not a hard guarantee, so two rows:
              'tol=eps' (what a user would set) and 'tuned' (largest 2^m
              whose verified max error is <= eps; search not timed).
  fpzip       precision (bits kept, 2-32), not an error bound: the smallest
              precision whose verified max error is <= eps (per frame its
              own precision; one for the series); plus lossless (32 bits).
              In-process through libfpzip.so.1 (ctypes) when present, else
              the `fpzip` CLI (then speed includes process start-up and
              file I/O, and the note says so).
  zstd        float32 bytes, level 19, lossless; plain and byte-shuffled
              (4 byte planes); zstandard in-process; interleaved only.

Lossless rows (zstd, fpzip lossless) are measured once per array and
repeated for each rel (their eps and meets_bound differ).

Layouts: values are tuples x components, component-interleaved as VTK
stores them ('interleaved').  For components > 1 every lossy peer is also
run 'planar' (each frame's values reordered component-major, x..x y..y z..z,
a lossless permutation, not timed); the method name then ends in
' [planar]'.

Speeds are M values / s (frames x values / seconds / 1e6), the median of
--repeats runs (per frame: of the sum over the frames).  Sizes include each
format's own header (zfpy: its header, fpzip: its header, SZ3: its file).

Row schema (the JSON's "rows"; awc_field_benchmark emits the same keys):

  dataset        str    series name (the .pvd's base name or --dataset)
  array          str    array name ("Velocity (central differences)" for
                        the derived velocity, "Points" with --include-points)
  association    str    'point' | 'cell'
  components     int    components per tuple
  rel            float  the bound relative to the array's range
  eps            float  absolute max error bound = rel x (max - min)
  method         str    peer and setting, e.g. 'SZ3', 'ZFP tol=eps [planar]'
  scope          str    'per-frame' | 'series'
  bits_per_value float  compressed bits / (frames x values)
  max_error      float  max |decoded - original| (float64 of float32 values)
  rmse           float  sqrt(mean((decoded - original)^2)) over all values
  meets_bound    bool   max_error <= eps
  encode_mvals   float  M values / s (null when not measured)
  decode_mvals   float  M values / s (null when not measured)
  note           str    setting found (precision, tolerance), what the
                        speed includes, anything unusual

The JSON file: {"rows": [...], "arrays": [{dataset, array, association,
components, tuples, frames, values, min, max, source_type}], "skipped":
[str], "environment": {...}}.
"""
import argparse
import ctypes
import ctypes.util
import json
import math
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

import numpy as np

VELOCITY_NAME = "Velocity (central differences)"
ROW_KEYS = ("dataset", "array", "association", "components", "rel", "eps", "method", "scope",
            "bits_per_value", "max_error", "rmse", "meets_bound", "encode_mvals", "decode_mvals", "note")


# ------------------------------------------------------------- loading ---

def pvd_frames(pvd, step=1):
    """[(time, path)] of a .pvd collection, sorted by timestep as ParaView does."""
    root = ET.parse(pvd).getroot()
    base = os.path.dirname(os.path.abspath(pvd))
    sets = root.find("Collection").findall("DataSet")
    frames = [(float(d.get("timestep", i)), os.path.join(base, d.get("file"))) for i, d in enumerate(sets)]
    parts = {d.get("part", "0") for d in sets}
    if len(parts) > 1:
        raise ValueError("%s: multi-part collections are not supported" % pvd)
    frames.sort(key=lambda f: f[0])  # stable: equal timesteps keep file order
    return frames[::step]


def _read_vtk(path):
    from vtkmodules.vtkIOXML import vtkXMLGenericDataObjectReader
    r = vtkXMLGenericDataObjectReader()
    r.SetFileName(path)
    r.Update()
    out = r.GetOutput()
    if out is None:
        raise ValueError("cannot read " + path)
    return out


def load_series(pvd, step=1, include_points=False, log=print):
    """Read a .pvd series.

    Returns {"times": (F,) float64, "points": (F, V, 3) float32 or None,
             "arrays": [{"name", "association", "components", "tuples",
                         "source_type", "data": (F, tuples*components) float32}]}
    with one entry per floating-point point or cell array present with the
    same shape in every frame (others are skipped with a logged line).
    """
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkCommonCore import VTK_DOUBLE, VTK_FLOAT
    frames = pvd_frames(pvd, step)
    if not frames:
        raise ValueError("%s: no data sets" % pvd)
    times = np.array([t for t, _ in frames])
    acc, meta, pts = {}, {}, []
    bad = set()
    for fi, (_, path) in enumerate(frames):
        ds = _read_vtk(path)
        if hasattr(ds, "GetPoints") and ds.GetPoints() is not None:
            pts.append(vtk_to_numpy(ds.GetPoints().GetData()).astype(np.float32).reshape(-1, 3))
        for assoc, fd in (("point", ds.GetPointData()), ("cell", ds.GetCellData())):
            for i in range(fd.GetNumberOfArrays()):
                a = fd.GetAbstractArray(i)
                key = (assoc, a.GetName())
                if a.GetName() is None or key in bad:
                    continue
                if a.GetDataType() not in (VTK_FLOAT, VTK_DOUBLE):
                    if fi == 0:
                        log("  skipping %s array %s: type %s is not floating point"
                            % (assoc, a.GetName(), a.GetDataTypeAsString()))
                    bad.add(key)
                    continue
                shape = (a.GetNumberOfTuples(), a.GetNumberOfComponents())
                if fi == 0:
                    meta[key] = (shape, a.GetDataTypeAsString())
                    acc[key] = []
                if key not in meta or meta[key][0] != shape or len(acc[key]) != fi:
                    log("  skipping %s array %s: absent or shaped differently in %s"
                        % (assoc, a.GetName(), os.path.basename(path)))
                    bad.add(key)
                    continue
                acc[key].append(vtk_to_numpy(a).astype(np.float32).reshape(-1))
    F = len(frames)
    arrays = []
    for key, lst in acc.items():
        if key in bad or len(lst) != F:
            continue
        (tuples, comps), src = meta[key]
        arrays.append({"name": key[1], "association": key[0], "components": comps, "tuples": tuples,
                       "source_type": src, "data": np.stack(lst)})
    points = None
    if len(pts) == F and len({p.shape for p in pts}) == 1:
        points = np.stack(pts)
        if include_points:
            arrays.insert(0, {"name": "Points", "association": "point", "components": 3,
                              "tuples": points.shape[1], "source_type": "points",
                              "data": points.reshape(F, -1)})
    return {"times": times, "points": points, "arrays": arrays}


def velocity_from_positions(points, times):
    """Central-difference velocity (F, V*3) float32 of positions (F, V, 3) at times (F,).

    v[f] = (x[f+1] - x[f-1]) / (t[f+1] - t[f-1]) inside, one-sided
    (x[1] - x[0]) / (t[1] - t[0]) and (x[F-1] - x[F-2]) / (t[F-1] - t[F-2])
    at the ends; computed in float64.
    """
    x = np.asarray(points, np.float64)
    F = x.shape[0]
    x = x.reshape(F, -1)
    t = np.asarray(times, np.float64)
    if F < 2:
        raise ValueError("velocity needs at least 2 frames")
    if np.any(np.diff(t) <= 0):
        raise ValueError("velocity needs strictly increasing timesteps")
    v = np.empty_like(x)
    v[0] = (x[1] - x[0]) / (t[1] - t[0])
    v[-1] = (x[-1] - x[-2]) / (t[-1] - t[-2])
    if F > 2:
        v[1:-1] = (x[2:] - x[:-2]) / (t[2:] - t[:-2])[:, None]
    return v.astype(np.float32)


def eps_of(data, rel):
    """The benchmark's bound: rel x (max - min over the whole series), in float64."""
    return rel * (float(np.max(data)) - float(np.min(data)))


# ------------------------------------------------------------- helpers ---

def _median_time(fn, repeats):
    """(last result, median seconds) of fn() run repeats times."""
    ts, res = [], None
    for _ in range(max(1, repeats)):
        t0 = time.perf_counter()
        res = fn()
        ts.append(time.perf_counter() - t0)
    return res, float(np.median(ts))


def _errors(orig, dec):
    d = np.abs(np.asarray(dec, np.float64).reshape(orig.shape) - orig.astype(np.float64))
    return float(d.max()) if d.size else 0.0, float(np.sqrt(np.mean(d * d))) if d.size else 0.0


def to_planar(data, components):
    F = data.shape[0]
    return np.ascontiguousarray(data.reshape(F, -1, components).transpose(0, 2, 1).reshape(F, -1))


def from_planar(data, components):
    F = data.shape[0]
    return np.ascontiguousarray(data.reshape(F, components, -1).transpose(0, 2, 1).reshape(F, -1))


def _chunks(data, scope):
    """The arrays one stream each codes: rows (per-frame) or the whole 2-D array."""
    return [np.ascontiguousarray(r) for r in data] if scope == "per-frame" else [np.ascontiguousarray(data)]


# Each peer: f(data (F, N) float32, eps, scope, ctx) -> [partial row]
#   {"method", "bytes", "decoded" (F, N) float32, "encode_s", "decode_s", "note"}
# encode_s / decode_s None when not measured.

# ---------------------------------------------------------------- SZ3 ----

def find_sz3(explicit=None):
    """The sz3 binary: explicit, else SZ3_DIR/bin/sz3, SZ3_DIR/sz3, SZ3_DIR/tools/sz3/sz3; or None."""
    cands = [explicit] if explicit else []
    d = os.environ.get("SZ3_DIR")
    if d:
        cands += [os.path.join(d, "bin", "sz3"), os.path.join(d, "sz3"), os.path.join(d, "tools", "sz3", "sz3")]
    for c in cands:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return os.path.abspath(c)
    return None


def find_sz3c(sz3):
    """libSZ3c.so (SZ3's C API) next to the sz3 binary (install: ../lib, build: ../sz3c), or None."""
    if not sz3:
        return None
    b = os.path.dirname(sz3)
    for c in (os.path.join(b, "..", "lib", "libSZ3c.so"), os.path.join(b, "..", "lib64", "libSZ3c.so"),
              os.path.join(b, "..", "sz3c", "libSZ3c.so"), os.path.join(b, "tools", "sz3c", "libSZ3c.so"),
              os.path.join(b, "libSZ3c.so")):
        if os.path.isfile(c):
            return os.path.abspath(c)
    return None


def sz3_version(exe):
    try:
        out = subprocess.run([exe, "-v"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True).stdout
        m = re.search(r"SZ3 Version:\s*(\S+)", out)
        return m.group(1) if m else out.strip().splitlines()[0]
    except OSError as e:
        return "unknown (%s)" % e


_SZ3_CT = re.compile(r"compression time = ([0-9.eE+-]+)")
_SZ3_DT = re.compile(r"decompression time = ([0-9.eE+-]+)")


class Sz3Cli:
    """The sz3 command line: -f -M ABS -A eps -1 n | -2 values frames.

    Times are the CLI's own timers around SZ_compress / SZ_decompress (no
    process start-up, no file I/O).  The 3.3.2 CLI allocates 2 x input
    bytes for the compressed stream, less than SZ_compress_size_bound for
    small inputs (about < 1000 floats), and then aborts with 'The buffer for
    compressed data is not large enough'.
    """
    kind = "sz3 CLI, speed from its own timers (no start-up, no file I/O)"

    def __init__(self, exe, work):
        self.exe, self.work = exe, work

    def code(self, arr, eps):
        src, cmp_, out = (os.path.join(self.work, n) for n in ("sz3.in", "sz3.sz", "sz3.out"))
        arr.tofile(src)
        dims = ["-1", str(arr.size)] if arr.ndim == 1 else ["-2", str(arr.shape[1]), str(arr.shape[0])]
        p = subprocess.run([self.exe, "-f", "-i", src, "-z", cmp_, "-o", out, "-M", "ABS", "-A", repr(eps)] + dims,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if p.returncode != 0:
            raise RuntimeError("sz3 CLI failed (%d) on %d values: %s"
                               % (p.returncode, arr.size, " ".join(p.stdout.strip().splitlines()[-1:]).strip()))
        ct, dt = _SZ3_CT.search(p.stdout), _SZ3_DT.search(p.stdout)
        dec = np.fromfile(out, np.float32)
        if dec.size != arr.size:
            raise RuntimeError("sz3 decoded %d values, expected %d" % (dec.size, arr.size))
        with open(cmp_, "rb") as f:
            blob = f.read()
        return blob, dec.reshape(arr.shape), float(ct.group(1)), float(dt.group(1))


class Sz3Lib:
    """SZ3's C API (libSZ3c.so: SZ_compress_args / SZ_decompress, the same
    default Config as the CLI), in-process; times around the calls."""
    kind = "libSZ3c (ctypes), in-process"

    def __init__(self, path):
        lib = ctypes.CDLL(path)
        sz = ctypes.c_size_t
        lib.SZ_compress_args.restype = ctypes.c_void_p
        lib.SZ_compress_args.argtypes = [ctypes.c_int, ctypes.c_void_p, ctypes.POINTER(sz), ctypes.c_int,
                                         ctypes.c_double, ctypes.c_double, ctypes.c_double, sz, sz, sz, sz, sz]
        lib.SZ_decompress.restype = ctypes.c_void_p
        lib.SZ_decompress.argtypes = [ctypes.c_int, ctypes.c_void_p, sz, sz, sz, sz, sz, sz]
        lib.free_buf.argtypes = [ctypes.c_void_p]
        self.lib = lib

    def code(self, arr, eps):
        r2, r1 = (0, arr.size) if arr.ndim == 1 else arr.shape  # r1 fastest
        n = ctypes.c_size_t(0)
        t0 = time.perf_counter()
        p = self.lib.SZ_compress_args(0, arr.ctypes.data, ctypes.byref(n), 0, eps, 0.0, 0.0, 0, 0, 0, r2, r1)
        ct = time.perf_counter() - t0
        blob = ctypes.string_at(p, n.value)
        self.lib.free_buf(p)
        t0 = time.perf_counter()
        q = self.lib.SZ_decompress(0, blob, len(blob), 0, 0, 0, r2, r1)
        dt = time.perf_counter() - t0
        dec = np.ctypeslib.as_array(ctypes.cast(q, ctypes.POINTER(ctypes.c_float)), (arr.size,)).copy()
        self.lib.free_buf(q)
        return blob, dec.reshape(arr.shape), ct, dt


class Sz3:
    """SZ3 through its CLI; inputs the CLI cannot take (small ones) through
    libSZ3c.so.  mode 'auto' (that), 'cli' (CLI only: small inputs fail),
    'lib' (libSZ3c.so only)."""

    def __init__(self, exe, work, mode="auto"):
        libpath = find_sz3c(exe) if mode in ("auto", "lib") else None
        if mode == "lib" and not libpath:
            raise RuntimeError("libSZ3c.so not found next to %s" % exe)
        self.cli = Sz3Cli(exe, work) if mode in ("auto", "cli") else None
        self.lib = Sz3Lib(libpath) if libpath else None
        self.cli_fails_at = 0  # largest size the CLI failed on (it fails on every smaller one too)

    def code(self, arr, eps):
        """(blob, decoded, encode s, decode s, 'cli'|'lib')."""
        if self.cli and arr.size > self.cli_fails_at:
            try:
                return self.cli.code(arr, eps) + ("cli",)
            except RuntimeError as e:
                if "not large enough" not in str(e) or not self.lib:
                    raise
                self.cli_fails_at = max(self.cli_fails_at, arr.size)
        if not self.lib:
            raise RuntimeError("sz3 CLI cannot code %d values (its buffer bug) and libSZ3c.so is absent" % arr.size)
        return self.lib.code(arr, eps) + ("lib",)


def peer_sz3(data, eps, scope, ctx):
    be = ctx["sz3"]
    F, N = data.shape
    chunks = _chunks(data, scope)
    runs = []
    for _ in range(max(1, ctx["repeats"])):
        got = [be.code(c, eps) for c in chunks]
        runs.append((got, sum(g[2] for g in got), sum(g[3] for g in got)))
    got = runs[-1][0]
    dec = np.concatenate([g[1].reshape(-1) for g in got]).reshape(F, N)
    via = {k: sum(1 for g in got if g[4] == k) for k in ("cli", "lib")}
    how = []
    if via["cli"]:
        how.append("sz3 CLI -f -M ABS -A eps %s, speed from its own timers (no start-up, no file I/O)"
                   % ("-1 values" if scope == "per-frame" else "-2 values frames"))
    if via["lib"]:
        how.append("libSZ3c in-process%s" % (" (the CLI aborts on inputs this small)" if be.cli else ""))
    note = "%s; %s" % ("1-D per frame" if scope == "per-frame" else "2-D frames x values", " + ".join(how))
    if via["cli"] and via["lib"]:
        note += " (%d streams CLI, %d lib)" % (via["cli"], via["lib"])
    # SZ3 stores a stream zstd-lossless when that is smaller than its lossy
    # stream at ratio < 3 (SZ_compress_dispatcher): error 0 then.
    exact = sum(1 for g, c in zip(got, chunks) if np.array_equal(g[1], c))
    if exact:
        note += "; %d of %d stream(s) decoded exactly (SZ3's lossless fallback)" % (exact, len(chunks))
    return [{"method": "SZ3", "bytes": sum(len(g[0]) for g in got), "decoded": dec,
             "encode_s": float(np.median([r[1] for r in runs])), "decode_s": float(np.median([r[2] for r in runs])),
             "note": note}]


# ---------------------------------------------------------------- ZFP ----

def _zfp_code(chunks, tol, repeats):
    import zfpy
    blobs, enc = _median_time(lambda: [zfpy.compress_numpy(c, tolerance=tol) for c in chunks], repeats)
    decs, dec = _median_time(lambda: [zfpy.decompress_numpy(b) for b in blobs], repeats)
    return blobs, decs, enc, dec


def peer_zfp(data, eps, scope, ctx):
    import zfpy
    F, N = data.shape
    chunks = _chunks(data, scope)
    rows = []

    def row(label, tol, blobs, decs, enc, dec, extra):
        rows.append({"method": "ZFP " + label, "bytes": sum(len(b) for b in blobs),
                     "decoded": np.concatenate([d.reshape(-1) for d in decs]).reshape(F, N),
                     "encode_s": enc, "decode_s": dec,
                     "note": "zfpy fixed accuracy, tolerance %.6g (zfp uses 2^%d = %.6g)%s; %s; in-process"
                             % (tol, math.floor(math.log2(tol)), 2.0 ** math.floor(math.log2(tol)), extra,
                                "1-D per frame" if scope == "per-frame" else "2-D frames x values")})

    blobs, decs, enc, dec = _zfp_code(chunks, eps, ctx["repeats"])
    row("tol=eps", eps, blobs, decs, enc, dec, "")
    # tuned: largest power of two 2^m whose verified max error is <= eps
    def maxerr(tol):
        return max(float(np.max(np.abs(zfpy.decompress_numpy(zfpy.compress_numpy(c, tolerance=tol))
                                         .astype(np.float64) - c))) for c in chunks)
    m = math.floor(math.log2(eps))
    if maxerr(2.0 ** m) <= eps:
        while m < 1000 and maxerr(2.0 ** (m + 1)) <= eps:
            m += 1
    else:
        while m > -1000 and maxerr(2.0 ** m) > eps:
            m -= 1
    tol = 2.0 ** m
    blobs, decs, enc, dec = _zfp_code(chunks, tol, ctx["repeats"])
    row("tuned", tol, blobs, decs, enc, dec,
        ", tol = %g x eps: the largest power of two meeting eps, verified (search not timed)" % (tol / eps))
    return rows


# -------------------------------------------------------------- fpzip ----

class _Fpz(ctypes.Structure):
    _fields_ = [("type", ctypes.c_int), ("prec", ctypes.c_int), ("nx", ctypes.c_int),
                ("ny", ctypes.c_int), ("nz", ctypes.c_int), ("nf", ctypes.c_int)]


def _libfpzip():
    for name in ("libfpzip.so.1", ctypes.util.find_library("fpzip")):
        if not name:
            continue
        try:
            lib = ctypes.CDLL(name)
        except OSError:
            continue
        P = ctypes.POINTER(_Fpz)
        lib.fpzip_write_to_buffer.restype, lib.fpzip_write_to_buffer.argtypes = P, [ctypes.c_void_p, ctypes.c_size_t]
        lib.fpzip_write_header.argtypes = [P]
        lib.fpzip_write.restype, lib.fpzip_write.argtypes = ctypes.c_size_t, [P, ctypes.c_void_p]
        lib.fpzip_write_close.argtypes = [P]
        lib.fpzip_read_from_buffer.restype, lib.fpzip_read_from_buffer.argtypes = P, [ctypes.c_void_p]
        lib.fpzip_read_header.argtypes = [P]
        lib.fpzip_read.restype, lib.fpzip_read.argtypes = ctypes.c_size_t, [P, ctypes.c_void_p]
        lib.fpzip_read_close.argtypes = [P]
        return lib
    return None


class FpzipLib:
    """In-process fpzip (libfpzip.so.1, with its header, as the CLI writes it)."""
    kind = "libfpzip (ctypes), in-process"

    def __init__(self, lib):
        self.lib = lib

    def encode(self, arr, prec):
        ny, nx = (1, arr.size) if arr.ndim == 1 else arr.shape
        cap = arr.nbytes + 1024 + arr.nbytes // 4
        buf = ctypes.create_string_buffer(cap)
        fpz = self.lib.fpzip_write_to_buffer(buf, cap)
        fpz.contents.type, fpz.contents.prec = 0, prec
        fpz.contents.nx, fpz.contents.ny, fpz.contents.nz, fpz.contents.nf = nx, ny, 1, 1
        if not self.lib.fpzip_write_header(fpz):
            raise RuntimeError("fpzip_write_header failed")
        n = self.lib.fpzip_write(fpz, arr.ctypes.data)
        self.lib.fpzip_write_close(fpz)
        if n == 0:
            raise RuntimeError("fpzip_write failed")
        return buf.raw[:n]

    def decode(self, blob, shape):
        out = np.empty(shape, np.float32)
        fpz = self.lib.fpzip_read_from_buffer(blob)
        if not self.lib.fpzip_read_header(fpz):
            raise RuntimeError("fpzip_read_header failed")
        n = self.lib.fpzip_read(fpz, out.ctypes.data)
        self.lib.fpzip_read_close(fpz)
        if n == 0:
            raise RuntimeError("fpzip_read failed")
        return out


class FpzipCli:
    """The fpzip command line (Debian fpzip-utils); speed includes start-up and file I/O."""
    kind = "fpzip CLI: speed includes process start-up and file I/O"

    def __init__(self, exe, work):
        self.exe, self.work = exe, work

    def _dims(self, arr):
        return ["-1", str(arr.size)] if arr.ndim == 1 else ["-2", str(arr.shape[1]), str(arr.shape[0])]

    def encode(self, arr, prec):
        src, dst = os.path.join(self.work, "fpz.in"), os.path.join(self.work, "fpz.fpz")
        arr.tofile(src)
        subprocess.run([self.exe, "-q", "-t", "float", "-p", str(prec)] + self._dims(arr) + ["-i", src, "-o", dst],
                       check=True)
        with open(dst, "rb") as f:
            return f.read()

    def decode(self, blob, shape):
        src, dst = os.path.join(self.work, "fpz.fpz"), os.path.join(self.work, "fpz.out")
        with open(src, "wb") as f:
            f.write(blob)
        subprocess.run([self.exe, "-q", "-d", "-t", "float"] + self._dims(np.empty(shape, np.uint8))
                       + ["-i", src, "-o", dst], check=True)
        return np.fromfile(dst, np.float32).reshape(shape)


def _fpzip_backend(work):
    lib = _libfpzip()
    if lib is not None:
        return FpzipLib(lib)
    exe = shutil.which("fpzip")
    if exe:
        return FpzipCli(exe, work)
    raise RuntimeError("neither libfpzip.so.1 nor the fpzip CLI found (Debian fpzip-utils)")


def _fpzip_precision(be, c, eps):
    """Smallest precision (2..32) whose decoded max error is <= eps, and how many were tried."""
    ok_cache = {}

    def ok(p):
        if p not in ok_cache:
            dec = be.decode(be.encode(c, p), c.shape)
            ok_cache[p] = float(np.max(np.abs(dec.astype(np.float64) - c))) <= eps if c.size else True
        return ok_cache[p]
    amax = float(np.max(np.abs(c))) if c.size else 0.0
    # truncating a float to p bits (1 sign + 8 exponent + p-9 mantissa) errs by < |x| 2^(9-p)
    p = 32 if amax == 0 else min(32, max(2, int(math.ceil(9 + math.log2(amax / eps))) if eps > 0 else 32))
    if ok(p):
        while p > 2 and ok(p - 1):
            p -= 1
    else:
        while p < 32 and not ok(p):
            p += 1
    return p, len(ok_cache)


def peer_fpzip(data, eps, scope, ctx):
    F, N = data.shape
    be = _fpzip_backend(ctx["work"])
    chunks = _chunks(data, scope)
    rows = []
    key = ("fpzip lossless", scope, ctx.get("layout"))
    for lossless in (False, True):
        if lossless and key in ctx.get("cache", {}):  # the same at every eps
            rows.append(ctx["cache"][key])
            continue
        if lossless:
            precs = [32] * len(chunks)
        else:
            found = [_fpzip_precision(be, c, eps) for c in chunks]
            precs = [p for p, _ in found]
        blobs, enc = _median_time(lambda: [be.encode(c, p) for c, p in zip(chunks, precs)], ctx["repeats"])
        decs, dec = _median_time(lambda: [be.decode(b, c.shape) for b, c in zip(blobs, chunks)], ctx["repeats"])
        if lossless:
            setting = "32 bits (lossless)"
        elif len(set(precs)) == 1:
            setting = "precision %d bits, the smallest meeting eps (verified; search not timed)" % precs[0]
        else:
            setting = ("per-frame precision %d-%d bits (median %d), each the smallest meeting eps "
                       "(verified; search not timed)" % (min(precs), max(precs), int(np.median(precs))))
        rows.append({"method": "fpzip lossless" if lossless else "fpzip min precision",
                     "bytes": sum(len(b) for b in blobs),
                     "decoded": np.concatenate([d.reshape(-1) for d in decs]).reshape(F, N),
                     "encode_s": enc, "decode_s": dec,
                     "note": "%s; %s; %s" % (setting, "1-D per frame" if scope == "per-frame"
                                             else "2-D frames x values", be.kind),
                     "lossless": lossless})
        if lossless:
            ctx.setdefault("cache", {})[key] = rows[-1]
    return rows


# --------------------------------------------------------------- zstd ----

def _shuffle(a):
    return np.ascontiguousarray(a.view(np.uint8).reshape(-1, 4).T).tobytes()


def _unshuffle(b):
    return np.ascontiguousarray(np.frombuffer(b, np.uint8).reshape(4, -1).T).view(np.float32).reshape(-1)


def peer_zstd(data, eps, scope, ctx, level=19):
    key = ("zstd", scope, ctx.get("layout"))
    if key in ctx.get("cache", {}):  # lossless: the same at every eps
        return ctx["cache"][key]
    import zstandard
    F, N = data.shape
    chunks = _chunks(data, scope)
    cctx, dctx = zstandard.ZstdCompressor(level=level), zstandard.ZstdDecompressor()
    rows = []
    for shuffled in (False, True):
        if shuffled:
            def enc_fn():
                return [cctx.compress(_shuffle(c)) for c in chunks]

            def dec_fn():
                return [_unshuffle(dctx.decompress(b)) for b in blobs]
        else:
            def enc_fn():
                return [cctx.compress(c.tobytes()) for c in chunks]

            def dec_fn():
                return [np.frombuffer(dctx.decompress(b), np.float32) for b in blobs]
        blobs, enc = _median_time(enc_fn, ctx["repeats"])
        decs, dec = _median_time(dec_fn, ctx["repeats"])
        rows.append({"method": "zstd %d%s" % (level, " byte-shuffled" if shuffled else ""),
                     "bytes": sum(len(b) for b in blobs),
                     "decoded": np.concatenate(decs).reshape(F, N), "encode_s": enc, "decode_s": dec,
                     "note": "float32 bytes%s, lossless; zstandard in-process"
                             % (" in 4 byte planes (shuffle timed)" if shuffled else ""),
                     "lossless": True})
    ctx.setdefault("cache", {})[key] = rows
    return rows


PEERS = {"sz3": peer_sz3, "zfp": peer_zfp, "fpzip": peer_fpzip, "zstd": peer_zstd}


# ------------------------------------------------------------ measure ----

def measure(data, eps, components=1, peers=("sz3", "zfp", "fpzip", "zstd"), scopes=("per-frame", "series"),
            layouts=("interleaved", "planar"), repeats=3, sz3=None, work=None, base=None, skipped=None,
            log=print, sz3_mode="auto", cache=None):
    """Rows (dicts with ROW_KEYS) of every peer on data (F, N) float32 at absolute bound eps.

    sz3: the sz3 binary (find_sz3()); sz3_mode: 'auto' (the CLI, and
    libSZ3c.so next to it for inputs the CLI cannot take), 'cli' or 'lib'.
    cache: a dict kept across calls on the same data (other eps): lossless
    results are measured once and reused.
    base: dict of the identifying keys (dataset, array, association,
    components, rel) copied into every row.  A peer that cannot run is
    appended to skipped (a list of str) once per reason, not raised.
    """
    data = np.ascontiguousarray(data, np.float32)
    F, N = data.shape
    base = dict(base or {})
    base.setdefault("components", components)
    skipped = [] if skipped is None else skipped
    own = work is None
    work = work or tempfile.mkdtemp(prefix="fields_peers_")
    ctx = {"repeats": repeats, "sz3": Sz3(sz3, work, sz3_mode) if sz3 else None, "work": work,
           "cache": {} if cache is None else cache}
    rows = []
    if not np.all(np.isfinite(data)):
        skipped.append("%s: non-finite values, not measured" % base.get("array"))
        return rows
    lossy_ok = eps > 0
    try:
        for layout in layouts:
            if layout == "planar" and components <= 1:
                continue
            arr = to_planar(data, components) if layout == "planar" else data
            ctx["layout"] = layout
            for name in peers:
                if name == "sz3" and not sz3:
                    msg = "SZ3: binary not found (set SZ3_DIR or --sz3); SZ3 skipped"
                    if msg not in skipped:
                        skipped.append(msg)
                    continue
                if name == "zstd" and layout == "planar":
                    continue  # lossless byte coder: planar adds nothing essential
                if name in ("sz3", "zfp") and not lossy_ok:
                    skipped.append("%s %s: eps = 0 (constant array), lossy peer not run" % (base.get("array"), name))
                    continue
                for scope in scopes:
                    t0 = time.perf_counter()
                    try:
                        got = PEERS[name](arr, eps, scope, ctx)
                    except Exception as e:  # noqa: BLE001
                        msg = "%s %s %s %s: %s: %s" % (base.get("array"), name, scope, layout, type(e).__name__, e)
                        skipped.append(msg)
                        log("  skipped: " + msg)
                        continue
                    for g in got:
                        dec = g["decoded"]
                        if layout == "planar":
                            dec = from_planar(dec, components)
                        mx, rm = _errors(data, dec)
                        note = g["note"] + ("; NOT LOSSLESS" if g.get("lossless") and mx != 0 else "")
                        nvals = F * N
                        row = dict(base)
                        row.update({
                            "eps": eps, "method": g["method"] + (" [planar]" if layout == "planar" else ""),
                            "scope": scope, "bits_per_value": 8.0 * g["bytes"] / nvals,
                            "max_error": mx, "rmse": rm, "meets_bound": bool(mx <= eps),
                            "encode_mvals": nvals / g["encode_s"] / 1e6 if g.get("encode_s") else None,
                            "decode_mvals": nvals / g["decode_s"] / 1e6 if g.get("decode_s") else None,
                            "note": note})
                        rows.append({k: row.get(k) for k in ROW_KEYS})
                    log("    %-6s %-9s %-11s %.1f s" % (name, scope, layout, time.perf_counter() - t0))
    finally:
        if own:
            shutil.rmtree(work, ignore_errors=True)
    return rows


# ------------------------------------------------------------- report ----

def _f(x, fmt):
    return "-" if x is None else fmt % x


def markdown(rows, arrays, skipped):
    out = []
    for a in arrays:
        rs = [r for r in rows if r["dataset"] == a["dataset"] and r["array"] == a["array"]
              and r["association"] == a["association"]]
        out.append("### %s: %s (%s, %d component%s, %d tuples x %d frames; range [%.6g, %.6g])\n"
                   % (a["dataset"], a["array"], a["association"], a["components"],
                      "" if a["components"] == 1 else "s", a["tuples"], a["frames"], a["min"], a["max"]))
        for rel in sorted({r["rel"] for r in rs}, reverse=True):
            rr = [r for r in rs if r["rel"] == rel]
            out.append("rel %g, eps = %.6g\n" % (rel, rr[0]["eps"]))
            out.append("| method | scope | bits/value | max err / eps | RMSE / eps | meets | enc Mval/s | dec Mval/s | note |")
            out.append("|---|---|---:|---:|---:|---|---:|---:|---|")
            for r in sorted(rr, key=lambda r: (r["scope"], r["bits_per_value"])):
                out.append("| %s | %s | %.3f | %.3f | %.3f | %s | %s | %s | %s |" % (
                    r["method"], r["scope"], r["bits_per_value"], r["max_error"] / r["eps"],
                    r["rmse"] / r["eps"], "yes" if r["meets_bound"] else "**NO**",
                    _f(r["encode_mvals"], "%.1f"), _f(r["decode_mvals"], "%.1f"), r["note"]))
            out.append("")
    if skipped:
        out.append("Skipped:\n")
        out += ["- " + s for s in skipped]
        out.append("")
    return "\n".join(out)


def environment(sz3, sz3_mode="auto"):
    env = {"python": platform.python_version(), "numpy": np.__version__, "machine": platform.machine(),
           "cpus": os.cpu_count()}
    env["sz3"] = None
    if sz3:
        env["sz3"] = {"path": sz3, "version": sz3_version(sz3), "mode": sz3_mode,
                      "library": find_sz3c(sz3) if sz3_mode != "cli" else None}
    try:
        import zstandard
        env["zstandard"] = zstandard.__version__
        env["zstd"] = getattr(zstandard, "ZSTD_VERSION", None)
    except ImportError:
        env["zstandard"] = None
    try:
        import zfpy
        env["zfpy"] = getattr(zfpy, "__version__", "present")
    except ImportError:
        env["zfpy"] = None
    lib = _libfpzip()
    if lib is not None:
        env["fpzip"] = ctypes.c_char_p.in_dll(lib, "fpzip_version_string").value.decode()
    else:
        env["fpzip"] = shutil.which("fpzip")
    return env


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("series", help=".pvd series")
    ap.add_argument("--rel", default="1e-3,1e-4", help="comma-separated bounds relative to each array's range")
    ap.add_argument("--json", required=True, help="output JSON")
    ap.add_argument("--markdown", help="also write the tables here")
    ap.add_argument("--velocity-from-positions", action="store_true",
                    help="add a central-difference velocity point array from the positions")
    ap.add_argument("--include-points", action="store_true", help="also measure the positions as array Points")
    ap.add_argument("--arrays", help="comma-separated array names to measure (default: all)")
    ap.add_argument("--peers", default="sz3,zfp,fpzip,zstd")
    ap.add_argument("--scopes", default="per-frame,series")
    ap.add_argument("--layouts", default="interleaved,planar")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--step", type=int, default=1, help="every N-th frame")
    ap.add_argument("--dataset", help="dataset name (default: the .pvd's base name)")
    ap.add_argument("--sz3", help="sz3 binary (default: from SZ3_DIR)")
    ap.add_argument("--sz3-mode", choices=("auto", "lib", "cli"), default="auto",
                    help="SZ3 through its CLI, libSZ3c.so for inputs too small for the CLI (auto); CLI only; lib only")
    a = ap.parse_args(argv)

    rels = [float(r) for r in a.rel.split(",") if r]
    peers = [p for p in a.peers.split(",") if p]
    for p in peers:
        if p not in PEERS:
            ap.error("unknown peer %s (have %s)" % (p, ",".join(PEERS)))
    scopes = [s for s in a.scopes.split(",") if s]
    for s in scopes:
        if s not in ("per-frame", "series"):
            ap.error("unknown scope " + s)
    dataset = a.dataset or os.path.splitext(os.path.basename(a.series))[0]
    skipped = []
    sz3 = find_sz3(a.sz3) if "sz3" in peers else None
    if "sz3" in peers and not sz3:
        skipped.append("SZ3: binary not found (SZ3_DIR=%s%s); SZ3 skipped"
                       % (os.environ.get("SZ3_DIR", "unset"), ", --sz3 " + a.sz3 if a.sz3 else ""))
        print(skipped[-1])
        peers = [p for p in peers if p != "sz3"]
    t0 = time.perf_counter()
    series = load_series(a.series, a.step, a.include_points)
    F = len(series["times"])
    print("%s: %d frames read in %.1f s" % (dataset, F, time.perf_counter() - t0), flush=True)
    arrays = series["arrays"]
    if a.velocity_from_positions:
        if series["points"] is None:
            skipped.append("velocity: no consistent points in the series")
        else:
            arrays.append({"name": VELOCITY_NAME, "association": "point", "components": 3,
                           "tuples": series["points"].shape[1], "source_type": "derived from points",
                           "data": velocity_from_positions(series["points"], series["times"])})
    if a.arrays:
        want = set(a.arrays.split(","))
        arrays = [x for x in arrays if x["name"] in want]
    if not arrays:
        skipped.append("no floating-point arrays to measure")
    rows, info = [], []
    with tempfile.TemporaryDirectory(prefix="fields_peers_") as work:
        for arr in arrays:
            d = arr["data"]
            info.append({"dataset": dataset, "array": arr["name"], "association": arr["association"],
                         "components": arr["components"], "tuples": arr["tuples"], "frames": d.shape[0],
                         "values": d.shape[1], "min": float(d.min()), "max": float(d.max()),
                         "source_type": arr["source_type"]})
            cache = {}  # lossless results, shared by the rels of this array
            for rel in rels:
                eps = eps_of(d, rel)
                print("  %s %s rel %g eps %.6g" % (arr["association"], arr["name"], rel, eps), flush=True)
                base = {"dataset": dataset, "array": arr["name"], "association": arr["association"],
                        "components": arr["components"], "rel": rel}
                rows += measure(d, eps, arr["components"], peers, scopes,
                                [x for x in a.layouts.split(",") if x], a.repeats, sz3, work, base, skipped,
                                sz3_mode=a.sz3_mode, cache=cache)
    md = markdown(rows, info, skipped)
    print()
    print(md)
    doc = {"rows": rows, "arrays": info, "skipped": skipped, "environment": environment(sz3, a.sz3_mode),
           "series": os.path.abspath(a.series), "frame_step": a.step}
    with open(a.json, "w") as f:
        json.dump(doc, f, indent=1)
    if a.markdown:
        with open(a.markdown, "w") as f:
            f.write(md + "\n")
    bad = [r for r in rows if not r["meets_bound"] and "lossless" not in r["method"] and "zstd" not in r["method"]]
    if bad:
        print("%d row(s) do not meet their bound (reported above as NO)" % len(bad))
    return 0


if __name__ == "__main__":
    sys.exit(main())
