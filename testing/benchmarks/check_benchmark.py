# /usr/bin/python3 testing/benchmarks/check_benchmark.py OUTDIR
#
# Checks what peers_benchmark.py wrote to OUTDIR (the ctest
# benchmark.peers_quick runs it on the simulated ball with --quick): every
# dataset has the lossless peers at zero error, lossy peers and AWC with
# finite, positive errors, AWC's error falling as its rate grows in every
# variant, I+P below I-only at equal rate, the RMSE target met, and a plot.
import json
import math
import os
import sys

out = sys.argv[1]
data = json.load(open(os.path.join(out, "benchmark.json")))
problems = []
if not data["datasets"]:
    problems.append("no dataset measured (skipped: %s)" % data["skipped"])
for ds in data["datasets"]:
    name = ds["dataset"]
    methods = {r["method"] for r in ds["rows"]}
    for need in ("VTK XML .vtp series (appended binary)", "float32 xyz + zstd"):
        if need not in methods:
            problems.append("%s: no %s row" % (name, need))
    for r in ds["rows"]:
        lossless = r.get("lossless") or r["method"].startswith(("raw", "float32")) or r["setting"].startswith("lossless")
        if lossless and (r["rmse"] != 0 or r["max"] != 0):
            problems.append("%s: %s %s should be lossless" % (name, r["method"], r["setting"]))
        if not lossless and not (r["rmse"] > 0 and math.isfinite(r["rmse"]) and r["max"] >= r["rmse"]):
            problems.append("%s: %s %s has errors %s / %s" % (name, r["method"], r["setting"], r["rmse"], r["max"]))
    runs = {(r["mode"], r["weights"], r["rate"]): r for r in ds["awc"] if r["rate"] > 0}
    for (fr, wt, rate), r in runs.items():
        if not (r["bpv"] > 0 and r["decode_mvs"] > 0 and r["decoder_init_ms"] > 0 and 0 <= r["normal_deg"] < 90):
            problems.append("%s: AWC %s %s %g: implausible %s" % (name, fr, wt, rate, r))
        higher = [q for (f2, w2, r2), q in runs.items() if (f2, w2) == (fr, wt) and r2 > rate]
        if any(q["rmse"] >= r["rmse"] for q in higher):
            problems.append("%s: AWC %s %s: RMSE does not fall above rate %g" % (name, fr, wt, rate))
        if fr == "P" and ("I", wt, rate) in runs and r["rmse"] >= runs[("I", wt, rate)]["rmse"]:
            problems.append("%s: AWC P-frames not better than I-only at %s %g" % (name, wt, rate))
    target = [r for r in ds["awc"] if r["tag"] == "P_aniso_rmse"]
    if not target or not target[0]["rmse"] <= 1.0 + 1e-6:
        problems.append("%s: AWC RMSE target 1e-4 missed: %s" % (name, target and target[0]["rmse"]))
    if not os.path.isfile(os.path.join(out, ds["plot"])):
        problems.append("%s: plot %s missing" % (name, ds["plot"]))
if problems:
    sys.exit("benchmark check failed:\n  " + "\n  ".join(problems))
print("benchmark output checked: %d datasets" % len(data["datasets"]))
