# /usr/bin/python3 testing/benchmarks/segments_benchmark.py OUTDIR [--build DIR]
#     [--pvd PATH] [--quick] [--cloth-resolution N] [--keep]
#
# AWC on a series whose mesh changes (format 5.0 segments), next to the
# lossless .vtp series and Draco per frame.  Writes OUTDIR/segments.md and
# OUTDIR/segments.json and prints the same tables.
#
#   series   the Bullet "tear" scene at its default size (48 x 48 cloth, 100
#            frames; it tears, so its point count and cells change), simulated
#            with build/testing/simulation/awc_simulate into OUTDIR/scenes, or
#            any other .pvd given with --pvd.  Its constant-mesh runs (the
#            frames between two changes of point count or cells) are found
#            here from the frames themselves.
#   geometry every point, cell and field array stripped (as peers_benchmark.py
#            does), so that every method codes the same points and cells:
#            - the lossless .vtp series: vtkXMLPolyDataWriter, zlib, inline
#              binary (the mode of peers_vtk_helper.py "strip" and of awc
#              decode), bytes of the .vtp files;
#            - Draco per frame (peer_codecs.py's .ply writer, reader and
#              nearest-neighbour matching; -cl 7), -qp searched on the whole
#              run: the smallest -qp with RMSE <= 1e-4 x diagonal and the
#              one below it;
#            - AWC (awc encode, one segment per mesh change, its default) at
#              --rmse 1e-4 and --bpv 2, 4, 8: bytes split into the static
#              parts (sum of the segments' staticBytes), the frame streams
#              (geometryStreamBytes) and index / header / rest (awc info
#              --json); errors from awc decode's output against the
#              original, point for point (AWC keeps the points and cells;
#              checked here).
#   arrays   the series with its arrays: the .vtp series (the same writer)
#            against awc encode at its defaults (4 bpv, arrays rel-max:1e-3).
#            Also per AWC file: the mean stored bpv of the segments' first
#            frames, of the other I-frames and of the P-frames, and the
#            frame with the largest error.
#   segment  what a segment costs on a fixed mesh: the "cloth" scene (64 x
#            64, 100 frames, to keep the run short; --cloth-resolution 128
#            for the scene's default size), geometry only, at --rmse 1e-4
#            and --bpv 4, without and with --segment-at every 10 frames;
#            (bytes difference) / (extra segments), split into static part,
#            frame streams (the extra I-frames) and rest.
#
# Errors everywhere: RMSE over all vertices of all frames and max, in units
# of 1e-4 x the bounding-box diagonal of frame 0 of the series; KG error
# (per-frame centroid) and mean vertex-normal angle, as benchmark_report.py
# computes them, accumulated over the constant-mesh runs.  bpvf = bytes x 8 /
# (sum over the frames of their point counts).  Times are wall times of the
# command-line tools (file I/O included) on whatever machine runs this.
#
# --quick: a smoke run (tear --frames 80 --resolution 24, cloth 24 x 24 x 30
# frames, AWC at --rmse 1e-4 only, Draco at the settings around the target):
# about half a minute.  --keep leaves the work files in OUTDIR/work.
#
# Needs /usr/bin/python3 with numpy (scipy optional: Draco's matching is
# faster with it), pvpython on PATH, a build (awc, awc_simulate), and the
# Debian package draco (without draco_encoder / draco_decoder the Draco rows
# are skipped with a message).  Not a ctest: it prints numbers.
#
# The VTK side runs in pvpython, from this same file:
#   pvpython segments_benchmark.py --vtk prepare IN.pvd WORKDIR
#   pvpython segments_benchmark.py --vtk dump OUT.npz IN.pvd [OUT.npz IN.pvd ...]
import json
import os
import shutil
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
TARGET = 1e-4  # RMSE target, fraction of frame 0's bbox diagonal


# ------------------------------------------------------------ VTK side ---

def vtk_main(argv):
    # The reading and writing of the peers benchmark's VTK side (pvpython).
    sys.path.insert(0, HERE)
    from peers_vtk_helper import frames_of, read, write_series
    from vtkmodules.util.numpy_support import vtk_to_numpy

    def vtk_frames(pvd):
        return frames_of(pvd, 1)

    def geometry(pd, path):
        pts = vtk_to_numpy(pd.GetPoints().GetData()).astype(np.float32).reshape(-1, 3)
        polys = pd.GetPolys()
        offs = vtk_to_numpy(polys.GetOffsetsArray())
        conn = vtk_to_numpy(polys.GetConnectivityArray())
        if pd.GetNumberOfStrips() or pd.GetNumberOfLines() or pd.GetNumberOfVerts() or np.any(np.diff(offs) != 3):
            raise SystemExit("%s: cells other than triangles (not handled by this benchmark)" % path)
        return pts, conn.reshape(-1, 3).astype(np.int64)

    def dump(pvd, out):
        frames = vtk_frames(pvd)
        P, T, names = [], [], []
        for k, (_, f) in enumerate(frames):
            pd = read(f)
            p, t = geometry(pd, f)
            P.append(p)
            T.append(t)
            if k == 0:
                for data, kind in ((pd.GetPointData(), "point"), (pd.GetCellData(), "cell")):
                    names += ["%s %s" % (kind, data.GetArrayName(i)) for i in range(data.GetNumberOfArrays())]
        np.savez(out, points=np.concatenate(P), voff=np.cumsum([0] + [len(p) for p in P]),
                 tris=np.concatenate(T), toff=np.cumsum([0] + [len(t) for t in T]),
                 times=np.array([t for t, _ in frames]), arrays=np.array(names, dtype=str))

    def write(pvd, outdir, name, strip):
        return write_series(vtk_frames(pvd), outdir, name, strip)

    mode = argv[0]
    if mode == "dump":
        for out, pvd in zip(argv[1::2], argv[2::2]):
            dump(pvd, out)
    elif mode == "prepare":
        pvd, work = argv[1], argv[2]
        dump(pvd, os.path.join(work, "orig.npz"))
        info = {"input_vtp_bytes": sum(os.path.getsize(f) for _, f in vtk_frames(pvd))}
        info["geometry_vtp_bytes"] = write(pvd, os.path.join(work, "geometry"), "series", True)
        info["full_vtp_bytes"] = write(pvd, os.path.join(work, "full"), "series", False)
        # the rewritten series must be the same data (checked here, exactly)
        dump(os.path.join(work, "geometry", "series.pvd"), os.path.join(work, "geometry.npz"))
        a, b = np.load(os.path.join(work, "orig.npz")), np.load(os.path.join(work, "geometry.npz"))
        info["geometry_lossless"] = all(np.array_equal(a[k], b[k]) for k in ("points", "voff", "tris", "toff"))
        with open(os.path.join(work, "prepare.json"), "w") as fh:
            json.dump(info, fh)
    else:
        raise SystemExit("unknown --vtk mode " + mode)


if __name__ == "__main__" and len(sys.argv) > 1 and sys.argv[1] == "--vtk":
    vtk_main(sys.argv[2:])
    sys.exit(0)

sys.path.insert(0, HERE)
import benchmark_report as report  # noqa: E402
import peer_codecs  # noqa: E402


# ------------------------------------------------------------- helpers ---

def arg(name, default):
    return sys.argv[sys.argv.index(name) + 1] if name in sys.argv else default


def run_quiet(cmd, what):
    t0 = time.perf_counter()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        tail = (p.stderr.strip().splitlines() or p.stdout.strip().splitlines() or ["exit %d" % p.returncode])[-1]
        raise RuntimeError("%s failed: %s" % (what, tail))
    return p, time.perf_counter() - t0


def pvpython(*args):
    run_quiet([shutil.which("pvpython") or "pvpython", os.path.abspath(__file__), "--vtk"] + list(args),
              "pvpython " + args[0])


class Series:
    """The frames of a dump: points[f] (V_f x 3, float64), tris[f], and the
    constant-mesh runs [(first, end)] (end exclusive)."""

    def __init__(self, npz):
        d = np.load(npz)
        vo, to = d["voff"], d["toff"]
        self.points = [d["points"][vo[f]:vo[f + 1]].astype(np.float64) for f in range(len(vo) - 1)]
        self.tris = [d["tris"][to[f]:to[f + 1]] for f in range(len(to) - 1)]
        self.times = d["times"]
        self.arrays = [str(a) for a in d["arrays"]]
        self.runs, first = [], 0
        for f in range(1, len(self.points) + 1):
            if f == len(self.points) or len(self.points[f]) != len(self.points[f - 1]) or \
                    not np.array_equal(self.tris[f], self.tris[f - 1]):
                self.runs.append((first, f))
                first = f
        self.frames = len(self.points)
        self.vertex_frames = sum(len(p) for p in self.points)
        self.diag = report.diag0(self.points[0][None])


def same_mesh(orig, dec):
    """None if dec has orig's point counts and cells in every frame, else what differs."""
    if dec.frames != orig.frames:
        return "%d frames decoded, %d in the original" % (dec.frames, orig.frames)
    for f in range(orig.frames):
        if len(dec.points[f]) != len(orig.points[f]):
            return "frame %d: %d points decoded, %d in the original" % (f, len(dec.points[f]), len(orig.points[f]))
        if not np.array_equal(dec.tris[f], orig.tris[f]):
            return "frame %d: the decoded cells differ from the original's" % f
    return None


def series_metrics(orig, rec):
    """RMSE and max (1e-4 x frame 0's diagonal), KG % and mean normal angle
    over all frames; rec: a list of V_f x 3 arrays in the original's order."""
    unit = TARGET * orig.diag
    sse = n = emax = cen2 = 0.0
    ang_sum, ang_n = 0.0, 0
    for a, b in orig.runs:
        o = np.stack(orig.points[a:b])
        r = np.stack([np.asarray(x, np.float64) for x in rec[a:b]])
        d = r - o
        e2 = (d ** 2).sum(-1)
        sse, n, emax = sse + e2.sum(), n + e2.size, max(emax, float(np.sqrt(e2.max())))
        cen2 += ((o - o.mean(axis=1, keepdims=True)) ** 2).sum()
        n0, ok0 = report.vertex_normals(o, orig.tris[a])
        n1, ok1 = report.vertex_normals(r, orig.tris[a])
        ok = ok0 & ok1
        cos = np.clip((n0[ok] * n1[ok]).sum(-1), -1.0, 1.0)
        ang_sum, ang_n = ang_sum + float(np.degrees(np.arccos(cos)).sum()), ang_n + cos.size
    return {"rmse": float(np.sqrt(sse / n) / unit), "max": emax / unit,
            "kg": float(100 * np.sqrt(sse) / np.sqrt(cen2)), "normal_deg": ang_sum / ang_n if ang_n else 0.0}


def worst_frame_rmse(orig, dec, segments):
    """The largest per-frame RMSE in units of frame 0's diagonal (the unit
    of awc encode's --rmse in every segment; FORMAT.md)."""
    worst = 0.0
    for s in segments:
        for f in range(s["firstFrame"], s["firstFrame"] + s["frames"]):
            e2 = ((dec.points[f] - orig.points[f]) ** 2).sum(-1)
            worst = max(worst, float(np.sqrt(e2.mean())) / orig.diag)
    return worst


def frame_kinds(orig, dec, r):
    """Mean stored bpv of a segment's first frame (an I-frame), of the other
    I-frames (keyframes) and of the P-frames, and the frame with the largest
    vertex error (units of 1e-4 x frame 0's diagonal)."""
    starts = {s["firstFrame"] for s in r["segment_table"]}
    kinds = ["start" if f in starts else "keyframe" if t == "I" else "P" for f, t in enumerate(r["frame_types"])]
    out = {}
    for k in ("start", "keyframe", "P"):
        v = [b for b, kk in zip(r["stored_bpv"], kinds) if kk == k]
        out["bpv_" + k] = float(np.mean(v)) if v else None
    unit = TARGET * orig.diag
    worst = max(range(orig.frames), key=lambda f: float(((dec.points[f] - orig.points[f]) ** 2).sum(-1).max()))
    e2 = ((dec.points[worst] - orig.points[worst]) ** 2).sum(-1)
    out["worst_frame"] = {"frame": worst, "kind": {"start": "I, segment's first", "keyframe": "I, keyframe",
                                                   "P": "P"}[kinds[worst]],
                          "max": float(np.sqrt(e2.max())) / unit, "rmse": float(np.sqrt(e2.mean())) / unit}
    return out


def awc_info(awc, path):
    p, _ = run_quiet([awc, "info", path, "--json"], "awc info")
    js = json.loads(p.stdout)
    text, _ = run_quiet([awc, "info", path], "awc info")
    types, bpv = [], []
    for line in text.stdout.splitlines():  # the per-frame table: frame time type stored reference [segment]
        w = line.split()
        if len(w) >= 5 and w[0].isdigit() and w[2] in ("I", "P"):
            types.append(w[2])
            bpv.append(float(w[3]))
    segs = js.get("segments") or [{"staticBytes": None}]
    static = sum(s["staticBytes"] for s in segs) if segs[0].get("staticBytes") is not None else None
    streams, arrays = js["geometryStreamBytes"], js.get("arrayBytes", 0)
    return {"bytes": js["bytes"], "segments": len(segs), "static_bytes": static, "stream_bytes": streams,
            "array_bytes": arrays, "rest_bytes": js["bytes"] - (static or 0) - streams - arrays,
            "iframes": types.count("I"), "frame_types": "".join(types), "stored_bpv": bpv,
            "segment_table": js.get("segments")}


def awc_encode(awc, pvd, out, opts, what):
    _, secs = run_quiet([awc, "encode", pvd, out, "-q"] + opts, "awc encode " + what)
    r = awc_info(awc, out)
    r["encode_s"] = secs
    return r


def awc_decode(awc, path, outdir):
    _, secs = run_quiet([awc, "decode", path, outdir, "--name", "dec", "-q"], "awc decode")
    return os.path.join(outdir, "dec.pvd"), secs


def draco_rows(orig, work, quick, skipped):
    enc_exe, dec_exe = shutil.which("draco_encoder"), shutil.which("draco_decoder")
    if not enc_exe or not dec_exe:
        msg = "Draco: draco_encoder/draco_decoder not found (Debian package draco): Draco rows skipped"
        print("  " + msg, flush=True)
        skipped.append(msg)
        return []
    from concurrent.futures import ThreadPoolExecutor
    dw = os.path.join(work, "draco")
    os.makedirs(dw, exist_ok=True)

    def one(f, qp):
        ply, drc, back = (os.path.join(dw, "f%04d%s" % (f, s)) for s in (".ply", ".drc", "d.ply"))
        p = orig.points[f].astype(np.float32)
        peer_codecs.write_ply(ply, p, orig.tris[f])
        t0 = time.perf_counter()
        subprocess.run([enc_exe, "-i", ply, "-o", drc, "-qp", str(qp), "-cl", "7"], check=True,
                       stdout=subprocess.DEVNULL)
        t1 = time.perf_counter()
        subprocess.run([dec_exe, "-i", drc, "-o", back], check=True, stdout=subprocess.DEVNULL)
        t2 = time.perf_counter()
        rec = peer_codecs.match_back(p.astype(np.float64), peer_codecs.read_ply_vertices(back))
        size = os.path.getsize(drc)
        for x in (ply, drc, back):
            os.remove(x)
        return size, rec, t1 - t0, t2 - t1

    cache = {}

    def run(qp):
        if qp not in cache:
            t0 = time.perf_counter()
            with ThreadPoolExecutor(max_workers=2) as ex:
                res = list(ex.map(lambda f: one(f, qp), range(orig.frames)))
            r = {"method": "Draco per frame (-cl 7)", "qp": qp, "bytes": sum(x[0] for x in res),
                 "encode_s": sum(x[2] for x in res), "decode_s": sum(x[3] for x in res),
                 "wall_s": time.perf_counter() - t0}
            r.update(series_metrics(orig, [x[1] for x in res]))
            cache[qp] = r
            print("  Draco -qp %d: %d bytes, RMSE %.3f, max %.3f (%.1f s)" % (
                qp, r["bytes"], r["rmse"], r["max"], r["wall_s"]), flush=True)
        return cache[qp]

    # from Draco's default (-qp 11): up until the RMSE meets the target, or
    # down until it no longer does; the answer is the smallest -qp that meets
    # it, shown with the one below it
    qp = 11
    while 6 < qp < 24:
        ok = run(qp)["rmse"] <= 1.0
        if ok and (qp - 1) in cache:
            break
        if not ok and (qp + 1) in cache:
            qp += 1
            break
        qp += -1 if ok else 1
    meeting = [q for q in cache if cache[q]["rmse"] <= 1.0]
    qp = min(meeting) if meeting else max(cache)
    rows = []
    for q in sorted(cache):
        r = dict(cache[q])
        mark = " (smallest meeting RMSE 1e-4)" if meeting else " (largest tried)"
        r["setting"] = "-qp %d%s" % (q, mark if q == qp else
                                     " (Draco default)" if q == 11 else "")
        r["at_target"] = q == qp
        if q in (qp, qp - 1) or (q == 11 and not quick):
            rows.append(r)
    return rows


def fmt(x, nd=2):
    return report.fmt(x, nd)


def kb(x):
    return "-" if x is None else "{:,}".format(int(x))


# ---------------------------------------------------------------- main ---

def main():
    if len(sys.argv) < 2 or sys.argv[1].startswith("--"):
        sys.exit("usage: segments_benchmark.py OUTDIR [--build DIR] [--pvd PATH] [--quick] "
                 "[--cloth-resolution N] [--keep]")
    t_start = time.time()
    command = " ".join(["/usr/bin/python3", os.path.relpath(os.path.abspath(__file__), ROOT)] + sys.argv[1:])
    outdir = os.path.abspath(sys.argv[1])
    build = os.path.abspath(arg("--build", os.path.join(ROOT, "build")))
    quick = "--quick" in sys.argv
    awc = os.path.join(build, "bin", "awc")
    sim = os.path.join(build, "testing", "simulation", "awc_simulate")
    given = arg("--pvd", None)
    for need in [awc] + ([] if given else [sim]):
        if not os.path.isfile(need):
            sys.exit("%s not found: build the project first (tools/setup.sh)" % need)
    if not shutil.which("pvpython"):
        sys.exit("pvpython not found on PATH")
    os.makedirs(outdir, exist_ok=True)
    work = os.path.join(outdir, "work")
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    skipped, phases = [], {}
    print("$ " + command, flush=True)

    # 1. the series -------------------------------------------------------
    meta = {}
    if given:
        pvd, source = os.path.abspath(given), "given: " + given
    else:
        tear_opts = ["--frames", "80", "--resolution", "24"] if quick else []
        tdir = os.path.join(outdir, "scenes", "tear")
        _, secs = run_quiet([sim, "tear", "--output", tdir, "--quiet"] + tear_opts, "awc_simulate tear")
        pvd = os.path.join(tdir, "tear.pvd")
        meta = json.load(open(os.path.join(tdir, "tear.json")))
        source = "Bullet soft body `awc_simulate tear%s` (%s), simulated in %.1f s" % (
            " " + " ".join(tear_opts) if tear_opts else "", "quick size" if quick else "default size", secs)
    t0 = time.perf_counter()
    if not given:
        phases["simulate tear"] = secs
    pvpython("prepare", pvd, work)
    prep = json.load(open(os.path.join(work, "prepare.json")))
    if not prep["geometry_lossless"]:
        raise RuntimeError("the stripped .vtp series does not read back as the original geometry")
    orig = Series(os.path.join(work, "orig.npz"))
    name = os.path.splitext(os.path.basename(pvd))[0]
    ds = {"series": name, "source": source, "pvd": pvd, "frames": orig.frames,
          "points_first": len(orig.points[0]), "points_last": len(orig.points[-1]),
          "triangles_first": len(orig.tris[0]), "triangles_last": len(orig.tris[-1]),
          "vertex_frames": orig.vertex_frames, "diagonal": orig.diag, "arrays": orig.arrays,
          "runs": [[a, b - a, len(orig.points[a]), len(orig.tris[a])] for a, b in orig.runs],
          "input_vtp_bytes": prep["input_vtp_bytes"]}
    allp = np.concatenate(orig.points)
    ds["bounds_min"], ds["bounds_max"] = allp.min(0).tolist(), allp.max(0).tolist()
    ds["extent"] = (allp.max(0) - allp.min(0)).tolist()
    if meta.get("meshes"):
        ds["simulator_meshes"] = meta["meshes"]
        if [m[0] for m in meta["meshes"]] != [a for a, _ in orig.runs]:
            skipped.append("note: the runs found in the frames (%s) differ from %s.json's meshes (%s)" % (
                [a for a, _ in orig.runs], name, [m[0] for m in meta["meshes"]]))
    print("## %s: %d frames, %d-%d points, %d-%d triangles, %d constant-mesh runs, diagonal %.5g (VTK %.1f s)" % (
        name, orig.frames, len(orig.points[0]), len(orig.points[-1]), len(orig.tris[0]), len(orig.tris[-1]),
        len(orig.runs), orig.diag, time.perf_counter() - t0), flush=True)
    if len(orig.runs) == 1:
        skipped.append("note: the mesh of this series does not change (one constant-mesh run)")
    geo_pvd = os.path.join(work, "geometry", "series.pvd")
    phases["VTK (read, strip, write .vtp)"] = time.perf_counter() - t0

    # 2. geometry only ----------------------------------------------------
    def finish(r):
        r["bpvf"] = r["bytes"] * 8.0 / orig.vertex_frames
        r["vs_vtp"] = prep["geometry_vtp_bytes"] / r["bytes"]
        return r

    geo = [finish({"method": "VTK XML .vtp series (zlib, inline binary)", "setting": "lossless",
                   "bytes": prep["geometry_vtp_bytes"], "rmse": 0.0, "max": 0.0, "kg": 0.0, "normal_deg": 0.0})]
    t0 = time.perf_counter()
    geo += [finish(r) for r in draco_rows(orig, work, quick, skipped)]
    phases["Draco"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    settings = [["--rmse", "1e-4"]] + ([] if quick else [["--bpv", "2"], ["--bpv", "4"], ["--bpv", "8"]])
    dumps, awc_rows = [], []
    for k, opts in enumerate(settings):
        path = os.path.join(work, "geo%d.awc" % k)
        r = awc_encode(awc, geo_pvd, path, opts, " ".join(opts))
        dpvd, r["decode_s"] = awc_decode(awc, path, os.path.join(work, "geo%d" % k))
        r.update({"method": "AWC, one segment per mesh change", "setting": " ".join(opts)})
        dumps += [os.path.join(work, "geo%d.npz" % k), dpvd]
        awc_rows.append(r)
        print("  AWC %-12s %8d bytes in %d segments: static %d, frame streams %d, rest %d (encode %.1f s)" % (
            r["setting"], r["bytes"], r["segments"], r["static_bytes"], r["stream_bytes"], r["rest_bytes"],
            r["encode_s"]), flush=True)
    pvpython("dump", *dumps)
    for k, r in enumerate(awc_rows):
        dec = Series(dumps[2 * k])
        bad = same_mesh(orig, dec)
        if bad:  # AWC keeps points and cells exactly: anything else is a codec bug
            skipped.append("AWC %s: decoded mesh differs from the original (%s); errors not measured" % (
                r["setting"], bad))
            r.update({"rmse": None, "max": None, "kg": None, "normal_deg": None, "mesh_mismatch": bad})
        else:
            r.update(series_metrics(orig, dec.points))
            r["worst_frame_rmse_segment"] = worst_frame_rmse(orig, dec, r["segment_table"])
            r.update(frame_kinds(orig, dec, r))
        geo.append(finish(r))
    for r in awc_rows:
        table = r.pop("segment_table", None) or []
        r["segment_diagonals"] = [sg["diagonal"] for sg in table]
        r["static_per_segment"] = [sg["staticBytes"] for sg in table]
        r["static_bits_per_vertex"] = [8.0 * sg["staticBytes"] / sg["points"] for sg in table]
        r.pop("stored_bpv", None)
    phases["AWC geometry (encode, decode, measure)"] = time.perf_counter() - t0
    t0 = time.perf_counter()

    # 3. with the arrays --------------------------------------------------
    arrays = None
    if orig.arrays:
        r = awc_encode(awc, pvd, os.path.join(work, "full.awc"), [], "defaults")
        r.pop("segment_table", None)
        r.pop("stored_bpv", None)
        arrays = {"vtp_bytes": prep["full_vtp_bytes"], "awc": r,
                  "ratio": prep["full_vtp_bytes"] / r["bytes"],
                  "vtp_bpvf": prep["full_vtp_bytes"] * 8.0 / orig.vertex_frames,
                  "awc_bpvf": r["bytes"] * 8.0 / orig.vertex_frames}
        print("  with arrays: .vtp %d bytes, AWC defaults %d bytes (arrays %d), %.1f:1" % (
            arrays["vtp_bytes"], r["bytes"], r["array_bytes"], arrays["ratio"]), flush=True)
    else:
        skipped.append("with arrays: the series has no arrays")

    phases["AWC with arrays"] = time.perf_counter() - t0
    t0 = time.perf_counter()

    # 4. what a segment costs (fixed mesh) ---------------------------------
    cost = None
    if os.path.isfile(sim):
        res = int(arg("--cloth-resolution", "24" if quick else "64"))
        cframes = 30 if quick else 100
        cdir = os.path.join(outdir, "scenes", "cloth")
        copts = ["--resolution", str(res), "--frames", str(cframes)]
        _, csim = run_quiet([sim, "cloth", "--output", cdir, "--quiet"] + copts, "awc_simulate cloth")
        cpvd = os.path.join(cdir, "cloth.pvd")
        cuts = list(range(10, cframes, 10))
        geo_only = ["--point-arrays", "", "--cell-arrays", ""]
        crates = [["--rmse", "1e-4"]] + ([] if quick else [["--bpv", "4"]])
        crow, cd = [], [os.path.join(work, "cloth.npz"), cpvd]
        for k, opts in enumerate(crates):
            for seg in (False, True):
                extra = ["--segment-at", ",".join(map(str, cuts))] if seg else []
                path = os.path.join(work, "cloth%d%d.awc" % (k, seg))
                r = awc_encode(awc, cpvd, path, opts + geo_only + extra, "cloth")
                dpvd, r["decode_s"] = awc_decode(awc, path, os.path.join(work, "cloth%d%d" % (k, seg)))
                cd += [os.path.join(work, "cloth%d%d.npz" % (k, seg)), dpvd]
                r.update({"setting": " ".join(opts), "segment_at": ",".join(map(str, cuts)) if seg else ""})
                crow.append(r)
        pvpython("dump", *cd)
        corig = Series(cd[0])
        if len(corig.runs) != 1:
            raise RuntimeError("the cloth's mesh changes: it cannot measure a segment's cost")
        V, F = len(corig.points[0]), corig.frames
        for k, r in enumerate(crow):
            dec = Series(cd[2 + 2 * k])
            bad = same_mesh(corig, dec)
            r.update(series_metrics(corig, dec.points) if not bad else {"rmse": None, "max": None})
            r["worst_frame_rmse_segment"] = None if bad else worst_frame_rmse(corig, dec, r["segment_table"])
            if bad:
                skipped.append("cloth %s: decoded mesh differs (%s)" % (r["setting"], bad))
            bpv = r.pop("stored_bpv")
            ti = [b for b, t in zip(bpv, r["frame_types"]) if t == "I"]
            tp = [b for b, t in zip(bpv, r["frame_types"]) if t == "P"]
            r["mean_bpv_I"] = float(np.mean(ti)) if ti else None
            r["mean_bpv_P"] = float(np.mean(tp)) if tp else None
            r["bpvf"] = r["bytes"] * 8.0 / (V * F)
            table = r.pop("segment_table") or []
            r["static_per_segment"] = [sg["staticBytes"] for sg in table]
            r["segment_diagonals"] = [sg["diagonal"] for sg in table]
        pairs = []
        for k in range(len(crates)):
            one, many = crow[2 * k], crow[2 * k + 1]
            n = many["segments"] - one["segments"]
            d = {key: (many[key] - one[key]) / n for key in ("bytes", "static_bytes", "stream_bytes", "rest_bytes")}
            d.update({"setting": one["setting"], "extra_segments": n,
                      "extra_iframes": many["iframes"] - one["iframes"],
                      "bits_per_vertex": d["bytes"] * 8.0 / V,
                      "static_bits_per_vertex": d["static_bytes"] * 8.0 / V,
                      "stream_bits_per_vertex": d["stream_bytes"] * 8.0 / V,
                      "bpvf_increase": (many["bytes"] - one["bytes"]) * 8.0 / (V * F),
                      "first_static_bytes": one["static_bytes"]})
            pairs.append(d)
        cost = {"scene": "cloth %d x %d, %d frames (awc_simulate cloth %s), simulated in %.1f s" % (
            res, res, F, " ".join(copts), csim), "vertices": V, "frames": F, "triangles": len(corig.tris[0]),
                "diagonal": corig.diag, "segment_at": cuts, "files": crow, "per_segment": pairs}
        print("  cloth: " + "; ".join("%s: %.0f bytes per extra segment (%.1f bits per vertex)" % (
            d["setting"], d["bytes"], d["bits_per_vertex"]) for d in pairs), flush=True)
    else:
        skipped.append("segment cost: %s not found" % sim)

    phases["segment cost (cloth)"] = time.perf_counter() - t0

    # 5. report ------------------------------------------------------------
    wall = time.time() - t_start
    summary = []
    at = next((r for r in awc_rows if r["setting"] == "--rmse 1e-4" and r.get("rmse") is not None), None)
    dr = next((r for r in geo if r.get("at_target")), None)
    if at:
        summary = ["At RMSE 1e-4 x diagonal: AWC %.2f bpvf (RMSE %s, %d segments, static parts %.0f %% of the "
                   "file), %s the lossless .vtp series %.1f bpvf (AWC 1/%.0f of it)." % (
                       at["bpvf"], fmt(at["rmse"]), at["segments"], 100.0 * at["static_bytes"] / at["bytes"],
                       "Draco per frame %.2f bpvf at %s (RMSE %s, AWC 1/%.1f of it)," % (
                           dr["bpvf"], dr["setting"].split(" (")[0], fmt(dr["rmse"]), dr["bytes"] / at["bytes"])
                       if dr else "(no Draco row),", geo[0]["bpvf"], geo[0]["bytes"] / at["bytes"]), ""]
    L = ["# AWC on a changing mesh (segments)", "",
         "Command: `%s`; wall time %.0f s (%s)." % (
             command, wall, ", ".join("%s %.0f s" % kv for kv in phases.items())), "",
         "Series: %s: %d frames, %d to %d points, %d to %d triangles, %d constant-mesh runs (AWC: one "
         "segment each), frame 0's diagonal %.5g; %d vertex-frames (sum of V_f)." % (
             source, orig.frames, ds["points_first"], ds["points_last"], ds["triangles_first"],
             ds["triangles_last"], len(orig.runs), orig.diag, orig.vertex_frames), "",
         "Errors in units of 1e-4 x frame 0's bounding-box diagonal, over all vertices of all frames (RMSE) "
         "and the largest (max); KG error and mean vertex-normal angle as in benchmark_report.py; bpvf = bytes "
         "x 8 / sum of V_f; `x .vtp` = the lossless .vtp series' bytes / the row's bytes; AWC's bytes split "
         "into the segments' static parts, the frame streams and index / header / rest (`awc info --json`); "
         "times: wall time of the tools (AWC: awc encode, file I/O included; Draco: per-frame CLI processes, "
         "two at a time).", "",
         "## Geometry only (every array stripped)", ""] + summary + [
         "| method | setting | segments | bytes | bpvf | x .vtp | RMSE | max | KG % | normal deg | "
         "static | frame streams | index, rest | encode s |",
         "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in geo:
        L.append("| %s | %s | %s | %s | %.3f | %.1f | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            r["method"], r["setting"], r.get("segments", "-"), kb(r["bytes"]), r["bpvf"], r["vs_vtp"],
            fmt(r["rmse"]), fmt(r["max"]), fmt(r["kg"], 4), fmt(r["normal_deg"], 3),
            kb(r.get("static_bytes")), kb(r.get("stream_bytes")), kb(r.get("rest_bytes")),
            fmt(r.get("encode_s"), 1)))
    if at and at.get("segment_diagonals"):
        dg = at["segment_diagonals"]
        sb = at["static_bits_per_vertex"]
        L += ["", "The segments' static parts: %s to %s bytes (%.1f to %.1f bits per vertex). Their own diagonals "
              "run from %.4g to %.4g (frame 0's, the unit of `--rmse` in every segment: %.4g); the worst frame of "
              "the `--rmse 1e-4` file has RMSE %.6g x frame 0's diagonal." % (
                  kb(min(at["static_per_segment"])), kb(max(at["static_per_segment"])), min(sb), max(sb),
                  min(dg), max(dg), orig.diag, at["worst_frame_rmse_segment"])]
    kinds = [r for r in awc_rows if r.get("worst_frame")]
    if kinds:
        L += ["", "AWC's frames: mean stored bits per vertex by kind, and the frame with the largest error:", "",
              "| setting | segment's first frame (I) | other I-frames (keyframes) | P-frames | worst frame | kind | "
              "its max | its RMSE |", "|---|---:|---:|---:|---:|---|---:|---:|"]
        for r in kinds:
            w = r["worst_frame"]
            L.append("| %s | %s | %s | %s | %d | %s | %s | %s |" % (
                r["setting"], fmt(r["bpv_start"]), fmt(r["bpv_keyframe"]), fmt(r["bpv_P"]), w["frame"], w["kind"],
                fmt(w["max"]), fmt(w["rmse"])))
    flat = [c for c in range(3) if ds["extent"][c] == 0.0]
    if flat:
        L += ["", "Every point of every frame has %s = %g: the series is planar, so the normal angles say little." % (
            "xyz"[flat[0]], ds["bounds_min"][flat[0]])]
    if arrays:
        a = arrays["awc"]
        L += ["", "## With the arrays (%s)" % ", ".join(x.split(" ", 1)[1] for x in orig.arrays), "",
              "| file | bytes | bpvf | ratio | static | geometry streams | arrays | index, rest | encode s |",
              "|---|---:|---:|---:|---:|---:|---:|---:|---:|",
              "| VTK XML .vtp series (zlib, inline binary), lossless | %s | %.2f | 1 | - | - | - | - | - |" % (
                  kb(arrays["vtp_bytes"]), arrays["vtp_bpvf"]),
              "| AWC defaults (`awc encode`: 4 bpv, arrays rel-max:1e-3; %d segments) | %s | %.2f | %.1f:1 | "
              "%s | %s | %s | %s | %.1f |" % (a["segments"], kb(a["bytes"]), arrays["awc_bpvf"], arrays["ratio"],
                                             kb(a["static_bytes"]), kb(a["stream_bytes"]), kb(a["array_bytes"]),
                                             kb(a["rest_bytes"]), a["encode_s"])]
    if cost:
        L += ["", "## What a segment costs (fixed mesh: %s)" % cost["scene"], "",
              "%d vertices, %d triangles; geometry only; extra segments with `--segment-at %s`." % (
                  cost["vertices"], cost["triangles"], ",".join(map(str, cost["segment_at"]))), "",
              "| setting | --segment-at | segments | I-frames | bytes | bpvf | static | frame streams | "
              "index, rest | mean stored bpv I / P | RMSE | max | encode s |",
              "|---|---|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|---:|"]
        for r in cost["files"]:
            L.append("| %s | %s | %d | %d | %s | %.3f | %s | %s | %s | %s / %s | %s | %s | %.1f |" % (
                r["setting"], "every 10 frames" if r["segment_at"] else "none", r["segments"], r["iframes"],
                kb(r["bytes"]), r["bpvf"], kb(r["static_bytes"]), kb(r["stream_bytes"]), kb(r["rest_bytes"]),
                fmt(r["mean_bpv_I"]), fmt(r["mean_bpv_P"]), fmt(r["rmse"]), fmt(r["max"]), r["encode_s"]))
        many = next(r for r in cost["files"] if r["segment_at"])
        L += ["", "With the extra segments the static parts run from %s to %s bytes (%.1f to %.1f bits per vertex"
              ") and the segments' diagonals from %.4g to "
              "%.4g; the worst frame at `%s` has RMSE %s x frame 0's diagonal." % (
                  kb(min(many["static_per_segment"])), kb(max(many["static_per_segment"])),
                  8.0 * min(many["static_per_segment"]) / cost["vertices"],
                  8.0 * max(many["static_per_segment"]) / cost["vertices"], min(many["segment_diagonals"]),
                  max(many["segment_diagonals"]), many["setting"],
                  "%.6g" % many["worst_frame_rmse_segment"] if many["worst_frame_rmse_segment"] else "-")]
        L += ["", "| setting | per extra segment: bytes | bits per vertex | static part | frame streams "
                  "(extra I-frames) | index, rest | whole file: bpvf more |", "|---|---:|---:|---:|---:|---:|---:|"]
        for d in cost["per_segment"]:
            L.append("| %s | %s | %.1f | %s (%.1f bits/vertex) | %s (%.1f bits/vertex) | %s | +%.3f |" % (
                d["setting"], kb(d["bytes"]), d["bits_per_vertex"], kb(d["static_bytes"]),
                d["static_bits_per_vertex"], kb(d["stream_bytes"]), d["stream_bits_per_vertex"],
                kb(d["rest_bytes"]), d["bpvf_increase"]))
    if skipped:
        L += ["", "Skipped / notes:", ""] + ["- " + s for s in skipped]
    L += ["", "Total run time: %.0f s" % wall]
    md = "\n".join(L) + "\n"
    print("\n" + md)
    with open(os.path.join(outdir, "segments.md"), "w") as f:
        f.write(md)
    with open(os.path.join(outdir, "segments.json"), "w") as f:
        json.dump({"command": command, "wall_s": wall, "phases_s": phases, "quick": quick, "series": ds,
                   "geometry": geo, "arrays": arrays, "segment_cost": cost, "skipped": skipped}, f, indent=1)
    if "--keep" not in sys.argv:
        shutil.rmtree(work, ignore_errors=True)
    print("written: %s/segments.md, segments.json" % outdir)


if __name__ == "__main__":
    main()
