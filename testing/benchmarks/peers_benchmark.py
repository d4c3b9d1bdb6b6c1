# /usr/bin/python3 testing/benchmarks/peers_benchmark.py OUTDIR [--data DIR]
#     [--awc PATH] [--chicken-step N] [--draco-step N]
#
# Compares AWC with the peers a ParaView user would pick on the shared
# sequences (horse-gallop, chickenCrossing): the lossless VTK XML series
# (zlib / lz4 / lzma), float32 xyz + zstd, ZFP fixed accuracy (per frame and
# whole series), fpzip (lossless and reduced precision), Draco per frame,
# and AWC's command line (--rmse 1e-4, --bpv 2, --bpv 4).
#
# Needs: /usr/bin/python3 with numpy (scipy, zfpy, zstandard optional),
# pvpython on PATH (frames are read with VTK by peers_vtk_helper.py), the
# Debian packages draco, zfp, fpzip-utils, python3-zfpy, python3-zstandard
# (a peer whose tool is missing is skipped and listed as such).
#
# Measures per (dataset, method, setting):
#   bpv      total bytes x 8 / (V x F) (bits per vertex per frame)
#   RMSE     sqrt(mean over all vertices of all frames of |p - p~|^2), and
#   max      max |p - p~|, both in units of 1e-4 x bbox diagonal of frame 0
#   KG       100 ||A - A~||_F / ||A - E(A)||_F, E(A): each frame's centroid
#   enc f/s  frames encoded per second (wall time; CLI tools include process
#            start and file I/O), dec ms/f decode milliseconds per frame.
# Every peer runs in its own process (zfpy crashes inside pvpython; each
# peer's crash stays its own).  Writes OUTDIR/peers.md and OUTDIR/peers.json.
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
HELPER = os.path.join(HERE, "peers_vtk_helper.py")
DATASETS = [("horse-gallop", "horse-gallop"), ("chickenCrossing", "chickenCrossing")]
TARGET = 1e-4  # RMSE target, fraction of the first frame's bbox diagonal


def arg(name, default):
    return sys.argv[sys.argv.index(name) + 1] if name in sys.argv else default


def diag0(pts):
    return float(np.linalg.norm(pts[0].max(0) - pts[0].min(0)))


def rmse_of(a, b):
    return float(np.sqrt(np.mean(np.sum((a.astype(np.float64) - b) ** 2, axis=-1))))


def save_recon(work, name, arr):
    path = os.path.join(work, name + ".npy")
    np.save(path, np.asarray(arr, dtype=np.float32))
    return path


# ---------------------------------------------------------------- peers ---
# Each peer: f(pts, tris, work, extra) -> list of rows
#   {"method", "setting", "bytes", "encode_s", "decode_s", "recon": npy|None,
#    "lossless_checked": bool, "note"}

def peer_zstd(pts, tris, work, extra):
    import zstandard
    rows = []
    F = pts.shape[0]
    for level, per_frame in ((3, False), (19, False), (19, True)):
        t0 = time.perf_counter()
        if per_frame:
            c = zstandard.ZstdCompressor(level=level)
            blobs = [c.compress(np.ascontiguousarray(p).tobytes()) for p in pts]
        else:
            blobs = [zstandard.ZstdCompressor(level=level).compress(pts.tobytes())]
        enc = time.perf_counter() - t0
        t0 = time.perf_counter()
        d = zstandard.ZstdDecompressor()
        back = np.frombuffer(b"".join(d.decompress(b) for b in blobs), np.float32)
        dec = time.perf_counter() - t0
        rows.append({"method": "float32 xyz + zstd",
                     "setting": "level %d, %s" % (level, "per frame" if per_frame else "whole series"),
                     "bytes": sum(len(b) for b in blobs), "encode_s": enc, "decode_s": dec,
                     "recon": save_recon(work, "zstd%d%d" % (level, per_frame), back.reshape(pts.shape))})
    return rows


def zfp_encode(arrs, tol):
    import zfpy
    return [zfpy.compress_numpy(a, tolerance=tol) for a in arrs]


def zfp_decode(blobs):
    import zfpy
    return [zfpy.decompress_numpy(b) for b in blobs]


def zfp_split(pts, whole):
    """Planar x, y, z streams: whole: three F x V arrays; per frame: 3F arrays of V."""
    if whole:
        return [np.ascontiguousarray(pts[:, :, c]) for c in range(3)]
    return [np.ascontiguousarray(pts[f, :, c]) for f in range(pts.shape[0]) for c in range(3)]


def zfp_join(parts, shape, whole):
    F, V, _ = shape
    if whole:
        return np.stack(parts, axis=-1)
    return np.stack(parts).reshape(F, 3, V).transpose(0, 2, 1)


def peer_zfp(pts, tris, work, extra):
    rows = []
    target = TARGET * extra["diag"]
    for whole in (False, True):
        # tolerance search on a sample (every 8th frame per frame; the whole
        # array for the whole-series mode): largest tolerance with RMSE <= target
        sample = pts if whole else pts[::8]
        lo, hi = target * 0.05, target * 20
        best = lo
        for _ in range(14):
            mid = np.sqrt(lo * hi)
            rec = zfp_join(zfp_decode(zfp_encode(zfp_split(sample, whole), mid)), sample.shape, whole)
            if rmse_of(sample, rec) <= target:
                best, lo = mid, mid
            else:
                hi = mid
        # zfp rounds the tolerance down to a power of two: 2 x is the next step
        for tol, label in ((best, "RMSE target"), (best * 2, "2 x tolerance, next zfp step")):
            t0 = time.perf_counter()
            blobs = zfp_encode(zfp_split(pts, whole), tol)
            enc = time.perf_counter() - t0
            t0 = time.perf_counter()
            rec = zfp_join(zfp_decode(blobs), pts.shape, whole)
            dec = time.perf_counter() - t0
            rows.append({"method": "ZFP fixed accuracy, " + ("whole F x V series (x,y,z planes)" if whole
                                                            else "per frame (x,y,z 1-D)"),
                         "setting": "tol %.3g x diag (%s)" % (tol / extra["diag"], label),
                         "bytes": sum(len(b) for b in blobs), "encode_s": enc, "decode_s": dec,
                         "recon": save_recon(work, "zfp%d_%d" % (whole, tol == best), rec)})
    return rows


def peer_fpzip(pts, tris, work, extra):
    exe = shutil.which("fpzip")
    if not exe:
        raise RuntimeError("fpzip CLI not found (Debian package fpzip-utils)")
    F, V, _ = pts.shape
    planar = np.ascontiguousarray(pts.transpose(2, 0, 1))  # 3 x F x V
    raw = os.path.join(work, "planar.f32")
    planar.tofile(raw)
    rows = []
    for prec in (32, 24, 20, 16):
        comp = os.path.join(work, "fp%d.fpz" % prec)
        back = os.path.join(work, "fp%d.f32" % prec)
        t0 = time.perf_counter()
        subprocess.run([exe, "-q", "-t", "float", "-p", str(prec), "-3", str(V), str(F), "3",
                        "-i", raw, "-o", comp], check=True)
        enc = time.perf_counter() - t0
        t0 = time.perf_counter()
        subprocess.run([exe, "-q", "-d", "-t", "float", "-p", str(prec), "-3", str(V), str(F), "3",
                        "-i", comp, "-o", back], check=True)
        dec = time.perf_counter() - t0
        rec = np.fromfile(back, np.float32).reshape(3, F, V).transpose(1, 2, 0)
        rows.append({"method": "fpzip, whole series (x,y,z planes of F x V)",
                     "setting": "lossless (32 bits)" if prec == 32 else "%d bits" % prec,
                     "bytes": os.path.getsize(comp), "encode_s": enc, "decode_s": dec,
                     "recon": save_recon(work, "fpzip%d" % prec, rec)})
    return rows


def write_ply(path, p, tris):
    with open(path, "wb") as f:
        f.write(("ply\nformat binary_little_endian 1.0\nelement vertex %d\n"
                 "property float x\nproperty float y\nproperty float z\n"
                 "element face %d\nproperty list uchar int vertex_indices\nend_header\n"
                 % (len(p), len(tris))).encode())
        f.write(np.ascontiguousarray(p, "<f4").tobytes())
        face = np.zeros(len(tris), dtype=[("n", "u1"), ("i", "<i4", 3)])
        face["n"] = 3
        face["i"] = tris
        f.write(face.tobytes())


def read_ply_vertices(path):
    """Vertex x, y, z of a PLY file (ascii or binary little endian)."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header") + len(b"end_header")
    end = data.index(b"\n", end) + 1
    header = data[:end].decode().split("\n")
    fmt = header[1].split()[1]
    n, props, inv = 0, [], False
    for line in header:
        w = line.split()
        if w[:2] == ["element", "vertex"]:
            n, inv = int(w[2]), True
        elif w and w[0] == "element":
            inv = False
        elif inv and w and w[0] == "property":
            props.append((w[2], w[1]))
    tmap = {"float": "<f4", "float32": "<f4", "double": "<f8", "float64": "<f8",
            "uchar": "u1", "uint8": "u1", "int": "<i4", "int32": "<i4", "uint": "<u4"}
    if fmt == "ascii":
        vals = np.array(data[end:].split()[: n * len(props)], dtype=np.float64).reshape(n, len(props))
        names = [p[0] for p in props]
        return vals[:, [names.index(c) for c in "xyz"]]
    dt = np.dtype([(nm, tmap[t]) for nm, t in props])
    v = np.frombuffer(data, dtype=dt, count=n, offset=end)
    return np.stack([v["x"], v["y"], v["z"]], axis=1).astype(np.float64)


def match_back(orig, decoded):
    """Decoded vertex nearest each original vertex (Draco reorders vertices)."""
    try:
        from scipy.spatial import cKDTree
        _, idx = cKDTree(decoded).query(orig)
        return decoded[idx]
    except ImportError:  # brute force in chunks
        out = np.empty_like(orig)
        for s in range(0, len(orig), 512):
            d = ((orig[s:s + 512, None, :] - decoded[None]) ** 2).sum(-1)
            out[s:s + 512] = decoded[d.argmin(1)]
        return out


def peer_draco(pts, tris, work, extra):
    enc_exe, dec_exe = shutil.which("draco_encoder"), shutil.which("draco_decoder")
    if not enc_exe or not dec_exe:
        raise RuntimeError("draco_encoder/draco_decoder not found (Debian package draco)")
    step = extra.get("draco_step", 1)
    sel = pts[::step]
    target = TARGET * extra["diag"]

    def run(frames, qp):
        total, enc, dec, rec = 0, 0.0, 0.0, []
        for i, p in enumerate(frames):
            ply, drc, out = (os.path.join(work, "f.ply"), os.path.join(work, "f.drc"),
                             os.path.join(work, "d.ply"))
            write_ply(ply, p, tris)
            t0 = time.perf_counter()
            subprocess.run([enc_exe, "-i", ply, "-o", drc, "-qp", str(qp), "-cl", "7"],
                           check=True, stdout=subprocess.DEVNULL)
            enc += time.perf_counter() - t0
            total += os.path.getsize(drc)
            t0 = time.perf_counter()
            subprocess.run([dec_exe, "-i", drc, "-o", out], check=True, stdout=subprocess.DEVNULL)
            dec += time.perf_counter() - t0
            rec.append(match_back(p.astype(np.float64), read_ply_vertices(out)))
        return total, enc, dec, np.stack(rec)

    # smallest qp with RMSE <= target on a sample of frames
    sample = pts[:: max(1, len(pts) // 6)]
    chosen = 20
    for qp in range(8, 21):
        if rmse_of(sample, run(sample, qp)[3]) <= target:
            chosen = qp
            break
    rows = []
    settings = [(chosen, "RMSE target"), (chosen - 2, "target - 2 bits"), (11, "Draco default")]
    seen = set()
    for qp, label in settings:
        if qp in seen:
            continue
        seen.add(qp)
        total, enc, dec, rec = run(sel, qp)
        rows.append({"method": "Draco per frame (-cl 7)", "setting": "-qp %d (%s)" % (qp, label),
                     "bytes": total, "encode_s": enc, "decode_s": dec, "frames": len(sel),
                     "frame_step": step, "recon": save_recon(work, "draco%d" % qp, rec),
                     "note": "CLI per frame (process start + .ply I/O in the times); "
                             "decoded vertices matched back by nearest neighbour"})
    return rows


PEERS = {"zstd": peer_zstd, "zfp": peer_zfp, "fpzip": peer_fpzip, "draco": peer_draco}


def peer_main():
    name, npz, work, out = sys.argv[2:6]
    extra = json.loads(sys.argv[6]) if len(sys.argv) > 6 else {}
    d = np.load(npz)
    pts, tris = d["points"], d["triangles"]
    extra["diag"] = diag0(pts)
    rows = PEERS[name](pts, tris, work, extra)
    with open(out, "w") as f:
        json.dump(rows, f)


# ----------------------------------------------------------------- main ---

def metrics(orig, rec, diag):
    d = rec.astype(np.float64) - orig
    e = np.sqrt((d ** 2).sum(-1))
    cen = orig - orig.mean(axis=1, keepdims=True)
    unit = 1e-4 * diag
    return {"rmse": float(np.sqrt(np.mean(e ** 2)) / unit), "max": float(e.max() / unit),
            "kg": float(100 * np.linalg.norm(d) / np.linalg.norm(cen))}


def pvpython(*args):
    exe = shutil.which("pvpython") or "pvpython"
    subprocess.run([exe, HELPER] + list(args), check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


def awc_rows(awc, pvd_files, times, work, pts, step):
    # a .pvd of the selected frames (absolute paths), so a subsample is encoded
    sub = os.path.join(work, "in.pvd")
    with open(sub, "w") as f:
        f.write('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n<Collection>\n')
        for t, p in zip(times, pvd_files):
            f.write('<DataSet timestep="%r" group="" part="0" file="%s"/>\n' % (float(t), p))
        f.write("</Collection>\n</VTKFile>\n")
    rows = []
    for opts in (["--rmse", "1e-4"], ["--bpv", "2"], ["--bpv", "4"]):
        out = os.path.join(work, "a.awc")
        t0 = time.perf_counter()
        subprocess.run([awc, "encode", sub, out, "-q"] + opts, check=True)
        enc = time.perf_counter() - t0
        dec_dir = os.path.join(work, "awcdec")
        shutil.rmtree(dec_dir, ignore_errors=True)
        t0 = time.perf_counter()
        subprocess.run([awc, "decode", out, dec_dir, "--name", "d", "-q"], check=True)
        dec = time.perf_counter() - t0
        npz = os.path.join(work, "awcdec.npz")
        pvpython("dump", os.path.join(dec_dir, "d.pvd"), npz)
        rec = np.load(npz)["points"]
        rows.append({"method": "AWC (awc CLI, P-frames)", "setting": " ".join(opts),
                     "bytes": os.path.getsize(out), "encode_s": enc, "decode_s": dec,
                     "recon_array": rec,
                     "note": "times: whole CLI run; encode reads the .vtp series, "
                             "decode writes zlib .vtp files"})
        shutil.rmtree(dec_dir, ignore_errors=True)
    return rows


def fmt(x, nd=2):
    if x is None:
        return "-"
    if x == 0:
        return "0"
    return ("%." + str(nd) + "f") % x if abs(x) >= 0.01 else "%.2g" % x


def main():
    if len(sys.argv) < 2 or sys.argv[1].startswith("--"):
        sys.exit(__doc__ if __doc__ else "usage: peers_benchmark.py OUTDIR [options]")
    outdir = sys.argv[1]
    os.makedirs(outdir, exist_ok=True)
    data = arg("--data", os.path.join(HERE, "..", "..", "..", "shared", "data"))
    awc = arg("--awc", os.path.join(HERE, "..", "..", "build", "bin", "awc"))
    chicken_step = int(arg("--chicken-step", "1"))
    draco_step = int(arg("--draco-step", "1"))
    t_start = time.time()
    results, skipped, notes = [], [], []
    for folder, stem in DATASETS:
        pvd = os.path.join(data, folder, stem + ".pvd")
        if not os.path.isfile(pvd):
            skipped.append("%s: %s not found" % (stem, pvd))
            continue
        step = chicken_step if stem == "chickenCrossing" else 1
        work = tempfile.mkdtemp(prefix="awc_peers_")
        npz = os.path.join(work, "orig.npz")
        pvpython("dump", pvd, npz, "--step", str(step))
        d = np.load(npz)
        pts = d["points"].astype(np.float64)
        F, V, _ = pts.shape
        diag = diag0(pts)
        ds = {"dataset": stem, "frames": F, "frame_step": step, "vertices": V,
              "triangles": int(len(d["triangles"])), "diagonal": diag, "rows": []}
        print("## %s: %d vertices x %d frames%s, diagonal %.5g" %
              (stem, V, F, " (every %d-th frame)" % step if step > 1 else "", diag), flush=True)

        def add(row, rec=None, lossless_checked=False):
            n = row.get("frames", F)
            sel = pts[:: row.get("frame_step", 1)]
            if lossless_checked:
                m = {"rmse": 0.0, "max": 0.0, "kg": 0.0}
            else:
                m = metrics(sel, rec, diag)
            row.update(m)
            row["bpv"] = row["bytes"] * 8.0 / (V * n)
            row["encode_fps"] = n / row["encode_s"] if row.get("encode_s") else None
            row["decode_ms_per_frame"] = 1000 * row["decode_s"] / n if row.get("decode_s") else None
            row.pop("recon", None)
            row.pop("recon_array", None)
            ds["rows"].append(row)
            print("  %-45s %-32s %8.3f bpv  RMSE %8s  max %8s  KG %8s" %
                  (row["method"][:45], row["setting"][:32], row["bpv"], fmt(m["rmse"]),
                   fmt(m["max"]), fmt(m["kg"], 4)), flush=True)

        ds["rows"].append({"method": "raw float32 xyz", "setting": "reference", "bytes": F * V * 12,
                           "bpv": 96.0, "rmse": 0.0, "max": 0.0, "kg": 0.0,
                           "encode_fps": None, "decode_ms_per_frame": None})
        # VTK XML series (pvpython)
        try:
            xj = os.path.join(work, "xml.json")
            pvpython("xml", pvd, os.path.join(work, "xml"), xj, "--step", str(step))
            for comp, r in json.load(open(xj)).items():
                if r["max_abs_diff"] != 0:
                    raise RuntimeError("VTK XML %s not lossless (%g)" % (comp, r["max_abs_diff"]))
                add({"method": "VTK XML .vtp series (appended binary)", "setting": comp.lower(),
                     "bytes": r["bytes"], "encode_s": r["encode_s"], "decode_s": r["decode_s"],
                     "note": "whole .vtp files incl. Int64 connectivity every frame; "
                             "decode = vtkXMLPolyDataReader, warm cache"},
                    lossless_checked=True)
        except Exception as e:  # noqa: BLE001
            skipped.append("%s VTK XML: %s" % (stem, e))
        # the other peers, one process each
        extra = {"draco_step": draco_step}
        for name in ("zstd", "zfp", "fpzip", "draco"):
            out = os.path.join(work, name + ".json")
            pw = os.path.join(work, name)
            os.makedirs(pw, exist_ok=True)
            t0 = time.time()
            p = subprocess.run([sys.executable, os.path.abspath(__file__), "--peer", name, npz, pw, out,
                                json.dumps(extra)], stderr=subprocess.PIPE, text=True)
            if p.returncode != 0:
                msg = (p.stderr.strip().splitlines() or ["exit %d" % p.returncode])[-1]
                skipped.append("%s %s: %s" % (stem, name, msg))
                print("  %s skipped: %s" % (name, msg), flush=True)
                continue
            for row in json.load(open(out)):
                add(row, np.load(row["recon"]))
            shutil.rmtree(pw, ignore_errors=True)
            print("    (%s: %.1f s)" % (name, time.time() - t0), flush=True)
        # AWC
        if os.path.isfile(awc):
            for row in awc_rows(awc, [str(f) for f in d["files"]], d["times"], work, pts, step):
                add(row, row["recon_array"])
        else:
            skipped.append("%s AWC: %s not found" % (stem, awc))
        shutil.rmtree(work, ignore_errors=True)
        results.append(ds)

    # --------------------------------------------------------- report ---
    lines = ["# AWC versus peers", "",
             "Errors in units of 1e-4 x bounding-box diagonal of frame 0 (RMSE over all "
             "vertices of all frames; max over all); KG = 100 ||A - A~||_F / ||A - E(A)||_F "
             "(E: per-frame centroid); bpv = bytes x 8 / (V x F).  Encode frames/s and decode "
             "ms/frame are wall times on this machine (CLI tools: whole process incl. file I/O).", ""]
    for ds in results:
        lines += ["## %s (%d vertices x %d frames%s, %d triangles)" %
                  (ds["dataset"], ds["vertices"], ds["frames"],
                   ", every %d-th frame of the series" % ds["frame_step"] if ds["frame_step"] > 1 else "",
                   ds["triangles"]), "",
                  "| method | setting | bpv | ratio | RMSE | max | KG % | enc frames/s | dec ms/frame |",
                  "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
        for r in ds["rows"]:
            step = r.get("frame_step", 1)
            setting = r["setting"] + (" (every %d-th frame)" % step if step > 1 else "")
            lines.append("| %s | %s | %.3f | %.1f:1 | %s | %s | %s | %s | %s |" % (
                r["method"], setting, r["bpv"], 96.0 / r["bpv"], fmt(r["rmse"]), fmt(r["max"]),
                fmt(r["kg"], 4), fmt(r["encode_fps"], 1), fmt(r["decode_ms_per_frame"], 3)))
        lines.append("")
    if skipped:
        lines += ["Skipped:", ""] + ["- " + s for s in skipped] + [""]
    lines += ["Notes: VTK XML sizes are whole .vtp files (Int64 connectivity repeated in every frame); "
              "Draco also stores connectivity per frame; AWC stores it once; zstd/ZFP/fpzip are "
              "geometry only.  Draco's decoded vertices are matched back to the originals by "
              "nearest neighbour.  ZFP/Draco settings are searched so RMSE is near the 1e-4 target.",
              "", "Total run time: %.0f s" % (time.time() - t_start)]
    md = "\n".join(lines) + "\n"
    print()
    print(md)
    with open(os.path.join(outdir, "peers.md"), "w") as f:
        f.write(md)
    with open(os.path.join(outdir, "peers.json"), "w") as f:
        json.dump({"datasets": results, "skipped": skipped}, f, indent=1)


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--peer":
        peer_main()
    else:
        main()
