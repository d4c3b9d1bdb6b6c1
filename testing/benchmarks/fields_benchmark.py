#!/usr/bin/python3
"""Fields benchmark: AWC's point and cell arrays against error-bounded peers.

    /usr/bin/python3 testing/benchmarks/fields_benchmark.py OUTDIR
        [--datasets cloth,flag,ball,horse,chicken] [--rel 1e-3,1e-4] [--quick]
        [--build BUILD_DIR] [--data SHARED_DATA] [--repeat N] [--awc-repeat N]

    SZ3_DIR=/path/to/sz3-install enables SZ3 (skipped with a message where unset).
    Then: /usr/bin/python3 testing/benchmarks/check_fields_benchmark.py OUTDIR

For every dataset it measures every floating-point point and cell array at
the absolute max-error bounds eps = rel x (max - min of the array over the
whole series), one row per method, scope and rel:

  peers  fields_peers.py (SZ3, ZFP fixed accuracy, fpzip, float32 + zstd;
         per frame and on the whole frames x values series; see its
         docstring), every decoded value compared with the original;
  AWC    awc_field_benchmark (BUILD/testing/benchmarks): one .awc per rel
         with every array at abs-max eps, P-frames ("AWC") and I-frames
         only ("AWC I-only"); bits include the arrays' index entries.

Datasets: the simulated scenes cloth, flag and ball (awc_simulate SCENE
at its default size, into OUTDIR/scenes; arrays Velocity, Acceleration,
Stretch, Pressure (ball), cell AreaRatio; the integer Contact / Pinned
arrays are not compared), and the shared sequences horse (horse-gallop)
and chicken (chickenCrossing), which have no arrays: their velocity by
central differences of the positions over the .pvd timesteps (the frame
index there) is measured, named "Velocity (central differences)" on both
sides.  Shared data: --data, else $AWC_SHARED_DATA, else ../shared/data
next to the repository; skipped with a message when absent.

--quick: the ball alone with 40 frames, the first rel only (ctest
benchmark.fields_quick).  --repeat: timing repeats of the peers (default
1: zstd -19 on the whole series is slow); --awc-repeat: AWC's decode
passes (default 3).  --reuse-peers: keep the scenes and peers-NAME.json of an
earlier run into OUTDIR (same rels, same --quick) and run AWC again only,
e.g. after a codec change; the report lists what was reused and the
peers' step times from that run.

Writes OUTDIR/fields.json ({"rows", "arrays", "summary", "skipped",
"eps_mismatch", "steps", "environment", "command"}; rows in fields_peers'
schema) and OUTDIR/fields.md: the summary (per dataset, array and rel:
AWC's best bits per value, the best SZ3 or ZFP row on the whole series,
the best of all peers, the ratios; 'met' where AWC <= 1/2 of the best
SZ3 / ZFP series row), then per dataset and array the table of every row.
Only rows that meet their bound compete in the summary.  Logs of every
step go to OUTDIR/logs.  Prints how long each step took and what was
skipped.
"""
import argparse
import glob
import json
import os
import platform
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
import fields_peers as fp  # noqa: E402

SCENES = ("cloth", "flag", "ball")
SHARED = {"horse": ("horse-gallop", "horse-gallop/horse-gallop.pvd"),
          "chicken": ("chickenCrossing", "chickenCrossing/*.pvd")}
AWC_VELOCITY = "VelocityFromPositions"  # awc_field_benchmark's name for the derived velocity
QUICK_FRAMES = 40
MAX_MVALS = 1e4  # M values / s: faster is a timing artefact
TARGET = 0.5  # AWC bits <= TARGET x the best SZ3 / ZFP whole-series row


def is_awc(method):
    return method.startswith("AWC")


def is_lossless(method):
    return method.startswith("zstd") or "lossless" in method


def is_bounded(method):
    """Rows whose bound is guaranteed (AWC, SZ3) or verified by a search
    (ZFP tuned, fpzip min precision); 'ZFP tol=eps' is what a user sets,
    its bound not a hard guarantee."""
    return is_awc(method) or method.startswith(("SZ3", "ZFP tuned", "fpzip min precision"))


def is_target_peer(row):
    """The peers the target is stated against: SZ3 or ZFP on the whole series."""
    return row["scope"] == "series" and row["method"].startswith(("SZ3", "ZFP"))


class Steps:
    def __init__(self):
        self.steps = []

    def run(self, name, fn):
        print("[%s] ..." % name, flush=True)
        t0 = time.perf_counter()
        try:
            return fn()
        finally:
            dt = time.perf_counter() - t0
            self.steps.append({"step": name, "seconds": round(dt, 2)})
            print("[%s] %.1f s" % (name, dt), flush=True)


def run_logged(cmd, log, stdout_path=None, env=None):
    """Run cmd, stderr (and stdout unless stdout_path) to log; raise with the log's tail on failure."""
    with open(log, "w") as lf:
        lf.write("$ " + " ".join(cmd) + "\n")
        lf.flush()
        out = open(stdout_path, "w") if stdout_path else lf
        try:
            p = subprocess.run(cmd, stdout=out, stderr=lf if stdout_path else subprocess.STDOUT, env=env)
        finally:
            if stdout_path:
                out.close()
    if p.returncode != 0:
        with open(log) as lf:
            tail = "".join(lf.readlines()[-8:]).strip()
        raise RuntimeError("%s exited %d (log %s): %s" % (os.path.basename(cmd[0]), p.returncode, log, tail))


def need_binary(path):
    """The binary, waiting a minute once if it is missing (someone may be relinking it)."""
    if not os.access(path, os.X_OK):
        print("  %s missing; waiting 60 s for a rebuild" % path, flush=True)
        time.sleep(60)
    if not os.access(path, os.X_OK):
        raise FileNotFoundError("%s not found (build the project first: tools/setup.sh)" % path)
    return path


def shared_pvd(data, key):
    name, pattern = SHARED[key]
    hits = sorted(glob.glob(os.path.join(data, pattern)))
    return (name, hits[0]) if hits else (name, None)


def reusable(pj, pvd, rels):
    """The peers' JSON pj when it measured pvd at exactly rels, else None."""
    try:
        with open(pj) as f:
            doc = json.load(f)
    except (OSError, ValueError):
        return None
    if os.path.abspath(doc.get("series", "")) != os.path.abspath(pvd) or \
            sorted({r["rel"] for r in doc["rows"]}) != sorted(float(r) for r in rels):
        return None
    return doc


def merge(peers_rows, awc_rows):
    """All rows, AWC's derived velocity renamed to the peers' name, and the
    (dataset, array, rel) where AWC's eps differs from the peers'."""
    peer_eps = {(r["dataset"], r["array"], r["association"], r["rel"]): r["eps"] for r in peers_rows}
    mismatch = []
    out = list(peers_rows)
    for r in awc_rows:
        r = {k: r.get(k) for k in fp.ROW_KEYS}
        if r["array"] == AWC_VELOCITY:
            r["array"] = fp.VELOCITY_NAME
        if r["encode_mvals"] is not None and not 0 < r["encode_mvals"] < MAX_MVALS:
            # awc_field_benchmark's array encode time is the full encode less a
            # geometry-only one; where that difference is <= 0 (timer noise on a
            # loaded machine) it divides by its 1e-9 s floor
            r["note"] += "; encode speed not measured (%.3g M values/s: the encode with the arrays took no " \
                         "longer than the geometry-only one)" % r["encode_mvals"]
            r["encode_mvals"] = None
        key = (r["dataset"], r["array"], r["association"], r["rel"])
        pe = peer_eps.get(key)
        if pe is not None and r["eps"] is not None and abs(r["eps"] - pe) > 1e-6 * max(abs(pe), 1e-300):
            r["note"] += "; eps = %.4f x the peers' eps" % (r["eps"] / pe)
            if r["method"] == "AWC":
                mismatch.append({"dataset": key[0], "array": key[1], "association": key[2], "rel": key[3],
                                 "awc_eps": r["eps"], "peers_eps": pe, "ratio": r["eps"] / pe})
        out.append(r)
    return out, mismatch


def _best(rows):
    rows = [r for r in rows if r["meets_bound"]]
    return min(rows, key=lambda r: r["bits_per_value"]) if rows else None


def summarize(rows, arrays):
    """Per dataset, array and rel: AWC's best, the best SZ3 / ZFP series row, the best peer row."""
    out = []
    for a in arrays:
        rs = [r for r in rows if (r["dataset"], r["array"], r["association"]) ==
              (a["dataset"], a["array"], a["association"])]
        for rel in sorted({r["rel"] for r in rs}, reverse=True):
            rr = [r for r in rs if r["rel"] == rel]
            awc = _best([r for r in rr if is_awc(r["method"])])
            tgt = _best([r for r in rr if not is_awc(r["method"]) and is_target_peer(r)])
            allp = _best([r for r in rr if not is_awc(r["method"])])
            s = {"dataset": a["dataset"], "array": a["array"], "association": a["association"], "rel": rel,
                 "eps": rr[0]["eps"],
                 "awc_bits": awc and awc["bits_per_value"], "awc_method": awc and awc["method"],
                 "awc_p_bits": next((r["bits_per_value"] for r in rr if r["method"] == "AWC"), None),
                 "awc_i_bits": next((r["bits_per_value"] for r in rr if r["method"] == "AWC I-only"), None),
                 "sz3zfp_bits": tgt and tgt["bits_per_value"], "sz3zfp_method": tgt and tgt["method"],
                 "peer_bits": allp and allp["bits_per_value"], "peer_method": allp and allp["method"],
                 "peer_scope": allp and allp["scope"]}
            s["ratio"] = s["awc_bits"] / s["sz3zfp_bits"] if awc and tgt and tgt["bits_per_value"] > 0 else None
            s["ratio_all"] = s["awc_bits"] / s["peer_bits"] if awc and allp and allp["bits_per_value"] > 0 else None
            s["met"] = s["ratio"] is not None and s["ratio"] <= TARGET
            out.append(s)
    return out


# ------------------------------------------------------------- report ----

def _f(x, fmt):
    return "-" if x is None else fmt % x


def _ratio(x):
    if x is None:
        return "-"
    return "1/%.2f" % (1 / x) if x < 1 else "%.2f" % x


def summary_table(summary):
    out = ["| dataset | array | rel | AWC bits/value | best SZ3 / ZFP, series | AWC / it | met (<= 1/2) "
           "| best of all peers | AWC / it |",
           "|---|---|---:|---:|---|---:|---|---|---:|"]
    for s in summary:
        out.append("| %s | %s%s | %g | %s%s | %s | %s | %s | %s | %s |" % (
            s["dataset"], s["array"], " (cell)" if s["association"] == "cell" else "", s["rel"],
            _f(s["awc_bits"], "%.3f"), " (I-only)" if s["awc_method"] == "AWC I-only" else "",
            "%.3f %s" % (s["sz3zfp_bits"], s["sz3zfp_method"]) if s["sz3zfp_bits"] is not None else "-",
            _ratio(s["ratio"]), "met" if s["met"] else "**no**",
            "%.3f %s, %s" % (s["peer_bits"], s["peer_method"], s["peer_scope"]) if s["peer_bits"] is not None else "-",
            _ratio(s["ratio_all"])))
    return out


def markdown(doc):
    out = ["# Fields: AWC against error-bounded compressors", ""]
    env = doc["environment"]
    out.append("Command: `%s`  " % doc["command"])
    out.append("Machine: %s, %s cores, load average %s at the start, %s at the end; %s.  " % (
        env.get("cpu", "?"), env.get("cpus"), env.get("load_start"), env.get("load_end"), env.get("git", "?")))
    sz3 = env.get("sz3")
    out.append("SZ3: %s.  " % ("%s (%s)" % (sz3["version"], sz3["path"]) if sz3 else "not run"))
    out.append("Bound: eps = rel x (max - min over all values of the array in the whole series); "
               "bits/value = compressed bits / (frames x values); speeds in M values/s.")
    out.append("")
    out.append("## Summary")
    out.append("")
    out.append("AWC: the better of P-frames and I-only (bits include its index entries).  Only rows meeting "
               "their bound compete.  Target: AWC <= 1/2 of the best SZ3 / ZFP row on the whole series.")
    out.append("")
    out += summary_table(doc["summary"])
    met = [s for s in doc["summary"] if s["met"]]
    out.append("")
    out.append("Target met on %d of %d (dataset, array, rel)." % (len(met), len(doc["summary"])))
    out.append("")
    out.append("## Steps")
    out.append("")
    out.append("| step | seconds |")
    out.append("|---|---:|")
    out += ["| %s | %.1f |" % (s["step"], s["seconds"]) for s in doc["steps"]]
    out.append("")
    if doc["skipped"]:
        out.append("## Skipped")
        out.append("")
        out += ["- " + s for s in doc["skipped"]]
        out.append("")
    if doc.get("notes"):
        out.append("## Reused")
        out.append("")
        out += ["- " + s for s in doc["notes"]]
        out.append("")
    if doc["eps_mismatch"]:
        out.append("## Bound differs between AWC and the peers")
        out.append("")
        out.append("awc_field_benchmark takes the largest per-component range, the peers the range over all "
                   "values: AWC ran at the tighter bound here (its ratios are conservative).")
        out.append("")
        out.append("| dataset | array | rel | AWC eps | peers' eps | AWC / peers |")
        out.append("|---|---|---:|---:|---:|---:|")
        out += ["| %s | %s | %g | %.6g | %.6g | %.4f |" % (m["dataset"], m["array"], m["rel"], m["awc_eps"],
                                                       m["peers_eps"], m["ratio"]) for m in doc["eps_mismatch"]]
        out.append("")
    for a in doc["arrays"]:
        rs = [r for r in doc["rows"] if (r["dataset"], r["array"], r["association"]) ==
              (a["dataset"], a["array"], a["association"])]
        out.append("## %s: %s (%s, %d component%s, %d tuples x %d frames, range [%.6g, %.6g])" % (
            a["dataset"], a["array"], a["association"], a["components"], "" if a["components"] == 1 else "s",
            a["tuples"], a["frames"], a["min"], a["max"]))
        out.append("")
        for rel in sorted({r["rel"] for r in rs}, reverse=True):
            rr = [r for r in rs if r["rel"] == rel]
            out.append("rel %g, eps %.6g" % (rel, rr[0]["eps"]))
            out.append("")
            out.append("| method | scope | bits/value | max error / eps | RMSE | meets | encode Mval/s "
                       "| decode Mval/s | note |")
            out.append("|---|---|---:|---:|---:|---|---:|---:|---|")
            for r in sorted(rr, key=lambda r: (not is_awc(r["method"]), r["scope"], r["bits_per_value"])):
                out.append("| %s | %s | %.3f | %.3f | %.4g | %s | %s | %s | %s |" % (
                    "**%s**" % r["method"] if is_awc(r["method"]) else r["method"], r["scope"],
                    r["bits_per_value"], r["max_error"] / r["eps"] if r["eps"] else 0.0, r["rmse"],
                    "yes" if r["meets_bound"] else "**NO**", _f(r["encode_mvals"], "%.1f"),
                    _f(r["decode_mvals"], "%.1f"), r["note"]))
            out.append("")
    return "\n".join(out) + "\n"


def machine():
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        git = subprocess.run(["git", "-C", ROOT, "describe", "--always", "--dirty"], stdout=subprocess.PIPE,
                             stderr=subprocess.DEVNULL, text=True).stdout.strip()
        git = "source " + git if git else "source: not a git checkout"
    except OSError:
        git = "source: git absent"
    return {"cpu": cpu, "cpus": os.cpu_count(), "load_start": _load(), "git": git}


def _mtime(path):
    return os.path.getmtime(path) if os.path.isfile(path) else None


def _load():
    try:
        return "%.2f" % os.getloadavg()[0]
    except OSError:
        return "?"


# --------------------------------------------------------------- main ----

def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("outdir")
    ap.add_argument("--datasets", default=",".join(SCENES + tuple(SHARED)))
    ap.add_argument("--rel", default="1e-3,1e-4")
    ap.add_argument("--quick", action="store_true",
                    help="ball only, %d frames, the first rel only" % QUICK_FRAMES)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--data", default=os.environ.get("AWC_SHARED_DATA") or os.path.join(ROOT, "..", "shared", "data"))
    ap.add_argument("--repeat", type=int, default=1, help="timing repeats of the peers")
    ap.add_argument("--awc-repeat", type=int, default=3, help="AWC decode passes")
    ap.add_argument("--reuse-peers", action="store_true",
                    help="keep OUTDIR's scenes and peers-NAME.json from an earlier run with the same rels "
                         "(AWC again only, e.g. after a codec change)")
    a = ap.parse_args(argv)

    t_all = time.perf_counter()
    outdir = os.path.abspath(a.outdir)
    logs, scenes = os.path.join(outdir, "logs"), os.path.join(outdir, "scenes")
    os.makedirs(logs, exist_ok=True)
    build = os.path.abspath(a.build)
    sim = os.path.join(build, "testing", "simulation", "awc_simulate")
    awc_bench = os.path.join(build, "testing", "benchmarks", "awc_field_benchmark")
    rels = [r for r in a.rel.split(",") if r]
    names = [n for n in a.datasets.split(",") if n]
    if a.quick:
        names, rels = ["ball"], rels[:1]
    skipped = []
    for n in names:
        if n not in SCENES and n not in SHARED:
            ap.error("unknown dataset %s (have %s)" % (n, ",".join(SCENES + tuple(SHARED))))
    if not os.environ.get("SZ3_DIR"):
        skipped.append("SZ3: SZ3_DIR unset; SZ3 skipped")
    elif not fp.find_sz3():
        skipped.append("SZ3: no sz3 binary under SZ3_DIR=%s; SZ3 skipped" % os.environ["SZ3_DIR"])
    for s in skipped:
        print(s, flush=True)
    env = machine()
    built = {b: _mtime(b) for b in (sim, awc_bench)}
    steps = Steps()
    notes = []  # what was reused, for the report
    try:
        with open(os.path.join(outdir, "fields.json")) as f:
            previous = json.load(f)
    except (OSError, ValueError):
        previous = {}
    # an earlier run's scenes and peers, when asked for and made in the same mode
    reuse = a.reuse_peers and previous.get("quick") == a.quick
    if a.reuse_peers and not reuse:
        print("--reuse-peers: no earlier run in this mode in %s; measuring the peers" % outdir, flush=True)
    peers_rows, awc_rows, arrays, peer_env = [], [], [], None

    for n in names:
        if n in SCENES:
            dataset, pvd = n, os.path.join(scenes, n, n + ".pvd")
            cmd = [need_binary(sim), n, "--output", os.path.join(scenes, n), "--quiet"]
            if a.quick:
                cmd += ["--frames", str(QUICK_FRAMES)]
            try:
                if reuse and os.path.isfile(pvd) and os.path.isfile(os.path.join(outdir, "peers-%s.json" % n)):
                    notes.append("%s: scene kept from the previous run (--reuse-peers)" % n)
                    print(notes[-1], flush=True)
                else:
                    shutil.rmtree(os.path.join(scenes, n), ignore_errors=True)
                    steps.run("simulate %s" % n, lambda: run_logged(cmd, os.path.join(logs, "simulate-%s.log" % n)))
            except (RuntimeError, OSError) as e:
                skipped.append("%s: simulation failed: %s" % (n, e))
                print("  skipped: " + skipped[-1], flush=True)
                continue
            derived = []
        else:
            dataset, pvd = shared_pvd(a.data, n)
            if pvd is None:
                skipped.append("%s: %s not found under %s (shared data absent); skipped"
                               % (dataset, SHARED[n][1], os.path.abspath(a.data)))
                print(skipped[-1], flush=True)
                continue
            derived = ["--velocity-from-positions"]

        pj = os.path.join(outdir, "peers-%s.json" % dataset)
        cmd = [sys.executable, os.path.join(HERE, "fields_peers.py"), pvd, "--dataset", dataset,
               "--rel", ",".join(rels), "--repeats", str(a.repeat), "--json", pj] + derived
        try:
            doc = reusable(pj, pvd, rels) if reuse else None
            if doc is None:
                steps.run("peers %s" % dataset, lambda: run_logged(cmd, os.path.join(logs, "peers-%s.log" % dataset)))
                doc = json.load(open(pj))
            else:
                notes.append("%s: peers' rows reused from %s, written %s (--reuse-peers)" % (
                    dataset, pj, time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(os.path.getmtime(pj)))))
                print(notes[-1], flush=True)
                old = [s for s in previous.get("steps", []) if s["step"] in (
                    "peers %s" % dataset, "peers %s (previous run, reused)" % dataset)]
                if old:
                    steps.steps.append({"step": "peers %s (previous run, reused)" % dataset,
                                        "seconds": old[0]["seconds"]})
            peers_rows += doc["rows"]
            arrays += doc["arrays"]
            peer_env = peer_env or doc["environment"]
            skipped += ["%s: %s" % (dataset, s) for s in doc["skipped"] if not s.startswith("SZ3: binary not found")]
        except (RuntimeError, OSError, ValueError) as e:
            skipped.append("%s: peers failed: %s" % (dataset, e))
            print("  skipped: " + skipped[-1], flush=True)

        aj = os.path.join(outdir, "awc-%s.json" % dataset)
        cmd = [awc_bench, pvd, "--dataset", dataset, "--rel", ",".join(rels), "--repeat", str(a.awc_repeat)] + derived
        try:
            need_binary(awc_bench)
            steps.run("AWC %s" % dataset,
                      lambda: run_logged(cmd, os.path.join(logs, "awc-%s.log" % dataset), stdout_path=aj))
            awc_rows += json.load(open(aj))["rows"]
        except (RuntimeError, OSError, ValueError) as e:
            skipped.append("%s: AWC failed: %s" % (dataset, e))
            print("  skipped: " + skipped[-1], flush=True)

    rows, mismatch = merge(peers_rows, awc_rows)
    env["load_end"] = _load()
    env.update({k: v for k, v in (peer_env or {}).items() if k not in env})
    if env.get("sz3") is None and os.environ.get("SZ3_DIR") and fp.find_sz3():
        env["sz3"] = {"path": fp.find_sz3(), "version": fp.sz3_version(fp.find_sz3())}
    for b, t in built.items():
        env.setdefault("binaries", {})[os.path.basename(b)] = t and time.strftime("%Y-%m-%d %H:%M:%S",
                                                                                 time.localtime(t))
        if t != _mtime(b):
            skipped.append("%s was rebuilt during the run: its rows may come from two builds; run again"
                           % os.path.basename(b))
            print("warning: " + skipped[-1], flush=True)
    summary = summarize(rows, arrays)
    steps.steps.append({"step": "total", "seconds": round(time.perf_counter() - t_all, 2)})
    doc = {"command": " ".join(["fields_benchmark.py"] + (argv if argv is not None else sys.argv[1:])),
           "datasets": names, "rels": [float(r) for r in rels], "quick": a.quick, "target": TARGET,
           "rows": rows, "arrays": arrays, "summary": summary, "skipped": skipped, "notes": notes, "eps_mismatch": mismatch,
           "steps": steps.steps, "environment": env}
    with open(os.path.join(outdir, "fields.json"), "w") as f:
        json.dump(doc, f, indent=1)
    with open(os.path.join(outdir, "fields.md"), "w") as f:
        f.write(markdown(doc))

    print()
    print("\n".join(summary_table(summary)))
    print()
    print("target met on %d of %d (dataset, array, rel)" % (sum(s["met"] for s in summary), len(summary)))
    for m in mismatch:
        print("note: %s %s rel %g: AWC eps = %.4f x the peers' eps" % (m["dataset"], m["array"], m["rel"], m["ratio"]))
    print("steps: " + ", ".join("%s %.1f s" % (s["step"], s["seconds"]) for s in steps.steps))
    print("skipped: " + ("; ".join(skipped) if skipped else "nothing"))
    for s in notes:
        print("reused: " + s)
    print("wrote %s and %s" % (os.path.join(outdir, "fields.json"), os.path.join(outdir, "fields.md")))
    return 0 if rows else 1


if __name__ == "__main__":
    sys.exit(main())
