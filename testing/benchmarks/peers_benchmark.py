# /usr/bin/python3 testing/benchmarks/peers_benchmark.py OUTDIR [--data DIR] [--build DIR]
#     [--datasets horse-gallop,chickenCrossing,cloth,flag,ball] [--quick]
#     [--no-reader] [--chicken-step N] [--draco-step N]
#
# The benchmark of AWC against what a ParaView user would pick instead, on
# the two shared sequences (skipped with a message when ../shared/data is
# absent) and the three simulated scenes, which it first simulates with
# build/testing/simulation/awc_simulate at their default sizes.
#
#   peers   the lossless VTK XML series (zlib / lz4 / lzma), float32 xyz +
#           zstd, ZFP fixed accuracy (per frame and whole series), fpzip
#           (lossless and reduced precision), Draco per frame
#           (peer_codecs.py; each in its own process)
#   AWC     awc_series_benchmark: I-only and P-frames x anisotropic and
#           isotropic x 0.5-8 bits per vertex, and an RMSE target of 1e-4,
#           in memory (encode frames/s, decoder initialization, decode
#           ms/frame and M vertices/s)
#   reader  reader_speed.py in pvbatch: a time step through the AWC reader
#           proxy next to the .vtp reader's
#
# Every method's error is measured here from its decoded positions the same
# way (benchmark_report.metrics): RMSE and max in units of 1e-4 x the bbox
# diagonal of frame 0, KG error, mean vertex-normal angle.  Writes
# OUTDIR/benchmark.md, OUTDIR/benchmark.json and OUTDIR/rd-DATASET.png.
# Every point, cell and field array of the simulated scenes (Velocity,
# Acceleration, Stretch, ...) is stripped before anything is measured, so
# every method codes the same points and cells.
#
# Needs: /usr/bin/python3 with numpy and matplotlib (scipy, zfpy, zstandard
# optional), pvpython and pvbatch on PATH, a build with the plugin, and the
# Debian packages draco, zfp, fpzip-utils, python3-zfpy, python3-zstandard
# (a peer whose tool is missing is skipped and listed as such).
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

import benchmark_report as report

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
HELPER = os.path.join(HERE, "peers_vtk_helper.py")
SHARED = ["horse-gallop", "chickenCrossing"]
SCENES = ["cloth", "flag", "ball"]


def arg(name, default):
    return sys.argv[sys.argv.index(name) + 1] if name in sys.argv else default


def run_quiet(cmd, what):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        tail = (p.stderr.strip().splitlines() or ["exit %d" % p.returncode])[-1]
        raise RuntimeError("%s failed: %s" % (what, tail))
    return p


def pvpython(*args):
    run_quiet([shutil.which("pvpython") or "pvpython", HELPER] + list(args), "pvpython " + args[0])


def source_series(name, data, build, scenes_dir):
    """(pvd, description) of a dataset, simulating a scene first."""
    if name in SHARED:
        pvd = os.path.join(data, name, name + ".pvd")
        if not os.path.isfile(pvd):
            raise FileNotFoundError("%s not found (shared data absent)" % pvd)
        return pvd, "shared data"
    sim = os.path.join(build, "testing", "simulation", "awc_simulate")
    if not os.path.isfile(sim):
        raise FileNotFoundError("%s not found (build the project first)" % sim)
    out = os.path.join(scenes_dir, name)
    t0 = time.perf_counter()
    run_quiet([sim, name, "--output", out, "--quiet"], "awc_simulate " + name)
    return os.path.join(out, name + ".pvd"), "Bullet soft body, default size, simulated in %.1f s" % (
        time.perf_counter() - t0)


def peers(ds, pts, tris, npz, pvd, work, draco_step, quick, skipped):
    """The peers' rows, measured."""
    rows = [{"method": "raw float32 xyz", "setting": "reference", "bytes": pts.size * 4}]
    try:
        xj = os.path.join(work, "xml.json")
        pvpython("xml", pvd, os.path.join(work, "xml"), xj)
        for comp, r in json.load(open(xj)).items():
            if r["max_abs_diff"] != 0:
                raise RuntimeError("VTK XML %s not lossless (%g)" % (comp, r["max_abs_diff"]))
            rows.append({"method": "VTK XML .vtp series (appended binary)", "setting": comp.lower(),
                         "bytes": r["bytes"], "encode_s": r["encode_s"], "decode_s": r["decode_s"], "lossless": 1})
    except Exception as e:  # noqa: BLE001
        skipped.append("%s VTK XML: %s" % (ds, e))
    names = ["zstd", "zfp", "fpzip"] + ([] if quick else ["draco"])
    for name in names:
        out, pw = os.path.join(work, name + ".json"), os.path.join(work, name)
        os.makedirs(pw, exist_ok=True)
        t0 = time.time()
        try:
            run_quiet([sys.executable, os.path.join(HERE, "peer_codecs.py"), name, npz, pw, out,
                       json.dumps({"draco_step": draco_step})], name)
        except RuntimeError as e:
            skipped.append("%s %s: %s" % (ds, name, e))
            print("  %s skipped: %s" % (name, e), flush=True)
            continue
        for r in json.load(open(out)):
            r["recon_array"] = np.load(r.pop("recon"))
            lossless = r["method"].startswith("float32") or r["setting"].startswith("lossless")
            if lossless:  # exact: measured as zero error, not through float rounding in the metrics
                if not np.array_equal(r["recon_array"], pts.astype(np.float32)[:: r.get("frame_step", 1)]):
                    raise RuntimeError("%s %s is not lossless" % (name, r["setting"]))
                r["recon_array"] = None
            rows.append(r)
        print("    (%s: %.1f s)" % (name, time.time() - t0), flush=True)
    return rows


def awc_runs(series_bench, pvd, work, quick):
    aw = os.path.join(work, "awc")
    os.makedirs(aw, exist_ok=True)
    cmd = [series_bench, pvd, aw] + (["--rates", "1,4", "--repeat", "1"] if quick else [])
    run_quiet(cmd, "awc_series_benchmark")
    js = json.load(open(os.path.join(aw, "awc.json")))
    F, V = js["frames"], js["vertices"]
    for r in js["runs"]:
        path = os.path.join(aw, r["positions"])
        r["recon_array"] = np.fromfile(path, np.float32).reshape(F, V, 3)
        os.remove(path)
        r["bpv"] = r["bpvf"]
    return js["runs"]


def reader_rows(plugin, name, pvd, work):
    out = os.path.join(work, "reader.json")
    run_quiet([shutil.which("pvbatch") or "pvbatch", os.path.join(HERE, "reader_speed.py"), plugin,
               "--pvd", "%s=%s" % (name, pvd), "--json", out], "reader_speed.py")
    return json.load(open(out))


def main():
    if len(sys.argv) < 2 or sys.argv[1].startswith("--"):
        sys.exit("usage: peers_benchmark.py OUTDIR [--data DIR] [--build DIR] [--datasets A,B] [--quick] "
                 "[--no-reader] [--chicken-step N] [--draco-step N]")
    outdir = os.path.abspath(sys.argv[1])
    os.makedirs(outdir, exist_ok=True)
    data = arg("--data", os.environ.get("AWC_SHARED_DATA") or os.path.join(ROOT, "..", "shared", "data"))
    build = os.path.abspath(arg("--build", os.path.join(ROOT, "build")))
    names = arg("--datasets", ",".join(SHARED + SCENES)).split(",")
    quick, with_reader = "--quick" in sys.argv, "--no-reader" not in sys.argv
    chicken_step, draco_step = int(arg("--chicken-step", "1")), int(arg("--draco-step", "1"))
    series_bench = os.path.join(build, "testing", "benchmarks", "awc_series_benchmark")
    plugin = os.path.join(build, "lib", "paraview-5.11", "plugins", "AWC", "AWC.so")
    for need in (series_bench,) + ((plugin,) if with_reader else ()):
        if not os.path.isfile(need):
            sys.exit("%s not found: build the project first (tools/setup.sh)" % need)
    t_start = time.time()
    results, skipped = [], []
    scenes_dir = os.path.join(outdir, "scenes")
    for name in names:
        try:
            pvd, source = source_series(name, data, build, scenes_dir)
        except (FileNotFoundError, RuntimeError) as e:
            skipped.append("%s: %s" % (name, e))
            print("skipping %s: %s" % (name, e), flush=True)
            continue
        step = chicken_step if name == "chickenCrossing" else 1
        work = tempfile.mkdtemp(prefix="awc_bench_")
        npz = os.path.join(work, "orig.npz")
        pvpython("dump", pvd, npz, "--step", str(step))
        d = np.load(npz)
        if int(d["arrays"]) > 0 or step > 1:  # geometry only, and only the frames measured
            pvpython("strip", pvd, os.path.join(work, "series"), name, "--step", str(step))
            pvd = os.path.join(work, "series", name + ".pvd")
        pts, tris = d["points"].astype(np.float64), d["triangles"]
        F, V, _ = pts.shape
        diag = report.diag0(pts)
        ds = {"dataset": name, "source": source, "frames": F, "frame_step": step, "vertices": V,
              "triangles": int(len(tris)), "diagonal": diag}
        print("## %s: %d vertices x %d frames, diagonal %.5g (%s)" % (name, V, F, diag, source), flush=True)

        def measure(r):
            n = r.get("frames", F)  # Draco may measure every k-th frame only
            sel = pts[:: r.get("frame_step", 1)]
            rec = r.pop("recon_array", None)
            if rec is None:  # lossless (checked) or the raw reference
                r.update({"rmse": 0.0, "max": 0.0, "kg": 0.0, "normal_deg": 0.0})
            else:
                r.update(report.metrics(sel, rec, diag, tris))
            r.setdefault("bpv", r["bytes"] * 8.0 / (V * n))
            if "encode_s" in r or "decode_s" in r:
                r["encode_fps"] = n / r["encode_s"] if r.get("encode_s") else None
                r["decode_ms_per_frame"] = 1e3 * r["decode_s"] / n if r.get("decode_s") else None
            r.setdefault("encode_fps", None)
            r.setdefault("decode_ms_per_frame", None)
            print("  %-45s %-28s %8.3f bpvf  RMSE %8s  normal %7s deg" % (
                r.get("method", "AWC " + r.get("tag", ""))[:45], r["setting"][:28], r["bpv"],
                report.fmt(r["rmse"]), report.fmt(r["normal_deg"], 3)), flush=True)
            return r

        ds["rows"] = [measure(r) for r in peers(name, pts, tris, npz, pvd, work, draco_step, quick, skipped)]
        ds["awc"] = [measure(r) for r in awc_runs(series_bench, pvd, work, quick)]
        if with_reader:
            try:
                ds["reader"] = reader_rows(plugin, name, pvd, work)
            except RuntimeError as e:
                skipped.append("%s reader: %s" % (name, e))
        ds["plot"] = report.plot_rd(ds, os.path.join(outdir, "rd-%s.png" % name))
        shutil.rmtree(work, ignore_errors=True)
        results.append(ds)

    lines = ["# AWC versus peers", "",
             "Errors in units of 1e-4 x bounding-box diagonal of frame 0 (RMSE over all vertices of all "
             "frames; max over all); KG = 100 ||A - A~||_F / ||A - E(A)||_F (E: per-frame centroid); normal "
             "= mean angle between original and decoded area-weighted vertex normals; bpvf = bytes x 8 / "
             "(V x F).  Peers' times are wall times of their tools (CLI tools: whole process incl. file "
             "I/O); AWC's are in memory.", "", "## Summary", ""] + report.summary_table(results) + [""]
    for ds in results:
        lines += report.dataset_tables(ds)
    if skipped:
        lines += ["Skipped:", ""] + ["- " + s for s in skipped] + [""]
    lines += ["Notes: VTK XML sizes are whole .vtp files (connectivity repeated in every frame); Draco also "
              "stores connectivity per frame; AWC stores it once; zstd/ZFP/fpzip are geometry only.  Draco's "
              "decoded vertices are matched back to the originals by nearest neighbour.  ZFP/Draco settings "
              "are searched so RMSE is near the 1e-4 target.", "",
              "Total run time: %.0f s" % (time.time() - t_start)]
    md = "\n".join(lines) + "\n"
    print("\n" + md)
    with open(os.path.join(outdir, "benchmark.md"), "w") as f:
        f.write(md)
    with open(os.path.join(outdir, "benchmark.json"), "w") as f:
        json.dump({"datasets": results, "skipped": skipped}, f, indent=1)
    print("written: %s/benchmark.md, benchmark.json, rd-*.png" % outdir)


if __name__ == "__main__":
    main()
