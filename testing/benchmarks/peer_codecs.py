# Peer codecs for peers_benchmark.py, one per process:
#
#   /usr/bin/python3 peer_codecs.py NAME ORIG.npz WORKDIR OUT.json [EXTRA_JSON]
#
# NAME is zstd, zfp, fpzip or draco.  ORIG.npz holds points (F x V x 3
# float32) and triangles; every row the peer produces goes to OUT.json with
# its byte count, encode / decode seconds and the path of its reconstruction
# (an .npy of F x V x 3), which the caller measures.  Each peer runs in a
# process of its own because zfpy crashes inside pvpython (ParaView bundles
# its own zfp) and so that one peer's crash stays its own.
import json
import os
import shutil
import subprocess
import sys
import time

import numpy as np

from benchmark_report import diag0

TARGET = 1e-4  # RMSE target, fraction of the first frame's bbox diagonal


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
    settings = [(chosen, "RMSE target"), (chosen - 2, "target - 2 bits"), (chosen + 2, "target + 2 bits"),
                (11, "Draco default")]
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


def main():
    name, npz, work, out = sys.argv[1:5]
    extra = json.loads(sys.argv[5]) if len(sys.argv) > 5 else {}
    d = np.load(npz)
    pts, tris = d["points"], d["triangles"]
    extra["diag"] = diag0(pts)
    rows = PEERS[name](pts, tris, work, extra)
    with open(out, "w") as f:
        json.dump(rows, f)


if __name__ == "__main__":
    main()
