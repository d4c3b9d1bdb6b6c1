#!/usr/bin/python3
"""Checks what fields_benchmark.py wrote to OUTDIR.

    /usr/bin/python3 testing/benchmarks/check_fields_benchmark.py OUTDIR [--corruption-test]

Properties checked (exit status 1 and one line per problem when any fails):

  - OUTDIR/fields.json parses, has rows, arrays and a summary; OUTDIR/fields.md
    exists and holds the summary table;
  - every row has exactly fields_peers' keys, a finite non-negative size and
    errors, speeds (where measured) positive and below 1e4 M values/s, eps = rel x (max - min) of its array (AWC: at most that, see
    fields_benchmark's eps_mismatch), meets_bound = (max_error <= eps);
  - every bounded row (AWC, SZ3, ZFP tuned, fpzip min precision) meets its
    bound; every lossless peer (zstd, fpzip lossless) has max_error 0;
  - rows "AWC" and "AWC I-only" for every floating-point array and rel, and
    none for the integer arrays (Contact, Pinned);
  - AWC's bits per value fall from the smaller rel to the larger one, for
    each array and frame mode, where both were run and eps > 0;
  - the summary is what the rows give (AWC's best, the best SZ3 / ZFP
    series row, ratio and 'met').

--corruption-test: checks OUTDIR as above, then copies of it corrupted in
one way each (a bounded row over its bound, a lossless row with an error,
AWC rows of an array removed, AWC bits rising with rel, a summary ratio
changed, an absurd speed, a NaN size, an unreadable fields.json, fields.md
missing) and fails unless every corrupted copy is rejected.
"""
import copy
import json
import math
import os
import shutil
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import fields_benchmark as fb  # noqa: E402
import fields_peers as fp  # noqa: E402

INTEGER_ARRAYS = ("Contact", "Pinned")


def _num(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def check_doc(doc, md_text):
    """Problems (list of str) of a fields.json document and the fields.md text (None: missing)."""
    p = []
    if md_text is None:
        p.append("fields.md missing")
    elif "## Summary" not in md_text or "| dataset | array | rel |" not in md_text:
        p.append("fields.md has no summary table")
    for k in ("rows", "arrays", "summary", "skipped", "steps"):
        if k not in doc:
            p.append("fields.json has no %r" % k)
    if p and any(k not in doc for k in ("rows", "arrays", "summary")):
        return p
    rows, arrays = doc["rows"], doc["arrays"]
    if not rows or not arrays:
        p.append("no rows or no arrays measured (skipped: %s)" % doc.get("skipped"))
    info = {(a["dataset"], a["array"], a["association"]): a for a in arrays}
    for i, r in enumerate(rows):
        if tuple(r) != fp.ROW_KEYS:
            p.append("row %d: keys %s, not fields_peers' schema" % (i, list(r)))
            continue
        what = "%s %s rel %g %s %s" % (r["dataset"], r["array"], r["rel"], r["method"], r["scope"])
        if not all(_num(r[k]) and r[k] >= 0 for k in ("bits_per_value", "max_error", "rmse", "eps")):
            p.append("%s: non-finite or negative size / error %s" % (what, [r[k] for k in (
                "bits_per_value", "max_error", "rmse", "eps")]))
            continue
        for k in ("encode_mvals", "decode_mvals"):
            if r[k] is not None and not (_num(r[k]) and 0 < r[k] < fb.MAX_MVALS):
                p.append("%s: implausible %s %s" % (what, k, r[k]))
        a = info.get((r["dataset"], r["array"], r["association"]))
        if a is None:
            p.append("%s: array not in the arrays list" % what)
        else:
            want = r["rel"] * (a["max"] - a["min"])
            tol = 1e-6 * max(abs(want), 1e-300)
            if fb.is_awc(r["method"]) and r["eps"] > want + tol:
                p.append("%s: AWC eps %.6g above the peers' rel x range %.6g" % (what, r["eps"], want))
            elif not fb.is_awc(r["method"]) and abs(r["eps"] - want) > tol:
                p.append("%s: eps %.6g is not rel x range %.6g" % (what, r["eps"], want))
        if r["meets_bound"] != (r["max_error"] <= r["eps"]):
            p.append("%s: meets_bound %s but max_error %.6g, eps %.6g" % (what, r["meets_bound"], r["max_error"],
                                                                         r["eps"]))
        if fb.is_bounded(r["method"]) and not r["meets_bound"]:
            p.append("%s: bounded method misses its bound (max error %.4g x eps)" % (what, r["max_error"] / r["eps"]
                                                                                    if r["eps"] else math.inf))
        if fb.is_lossless(r["method"]) and r["max_error"] != 0:
            p.append("%s: lossless peer with max error %.6g" % (what, r["max_error"]))
        if r["array"] in INTEGER_ARRAYS:
            p.append("%s: integer array measured" % what)
    rels = sorted(set(doc.get("rels") or {r["rel"] for r in rows}))
    for key, a in info.items():
        for m in ("AWC", "AWC I-only"):
            bits = {}
            for rel in rels:
                got = [r for r in rows if (r["dataset"], r["array"], r["association"]) == key
                       and r["method"] == m and r["rel"] == rel and tuple(r) == fp.ROW_KEYS]
                if len(got) != 1:
                    p.append("%s %s rel %g: %d %s rows, want 1" % (key[0], key[1], rel, len(got), m))
                else:
                    bits[rel] = got[0]
            for lo, hi in zip(rels, rels[1:]):  # lo < hi: the looser bound must cost fewer bits
                if lo in bits and hi in bits and bits[hi]["eps"] > 0 and \
                        not bits[hi]["bits_per_value"] < bits[lo]["bits_per_value"]:
                    p.append("%s %s %s: %.4f bits at rel %g, not below %.4f at rel %g" % (
                        key[0], key[1], m, bits[hi]["bits_per_value"], hi, bits[lo]["bits_per_value"], lo))
    good = [r for r in rows if tuple(r) == fp.ROW_KEYS]
    want = {(s["dataset"], s["array"], s["association"], s["rel"]): s for s in fb.summarize(good, arrays)}
    have = {(s.get("dataset"), s.get("array"), s.get("association"), s.get("rel")): s for s in doc["summary"]}
    if set(want) != set(have):
        p.append("summary covers %d (dataset, array, rel), the rows %d" % (len(have), len(want)))
    for k in set(want) & set(have):
        for f in ("awc_bits", "sz3zfp_bits", "peer_bits", "ratio", "ratio_all", "met"):
            x, y = want[k][f], have[k].get(f)
            if (x is None) != (y is None) or (isinstance(x, bool) and x != y) or \
                    (_num(x) and not (_num(y) and abs(x - y) <= 1e-9 * max(abs(x), 1e-300))):
                p.append("summary %s %s rel %g: %s %s, the rows give %s" % (k[0], k[1], k[3], f, y, x))
    return p


def check_dir(outdir):
    try:
        with open(os.path.join(outdir, "fields.json")) as f:
            doc = json.load(f)
    except (OSError, ValueError) as e:
        return ["fields.json unreadable: %s" % e]
    md = os.path.join(outdir, "fields.md")
    md_text = open(md).read() if os.path.isfile(md) else None
    try:
        return check_doc(doc, md_text)
    except (KeyError, TypeError, AttributeError, ZeroDivisionError) as e:
        return ["fields.json malformed: %s: %s" % (type(e).__name__, e)]


def corruptions(doc):
    """(name, corrupted doc or None to write an unreadable file, keep fields.md)."""
    rows = doc["rows"]

    def first(pred):
        return next(i for i, r in enumerate(rows) if pred(r))

    def with_row(i, **kw):
        d = copy.deepcopy(doc)
        d["rows"][i].update(kw)
        return d
    out = []
    i = first(lambda r: fb.is_awc(r["method"]) and r["eps"] > 0)
    out.append(("AWC row over its bound, meets_bound left true", with_row(i, max_error=2 * rows[i]["eps"])))
    out.append(("AWC row with meets_bound false", with_row(i, max_error=2 * rows[i]["eps"], meets_bound=False)))
    j = first(lambda r: fb.is_bounded(r["method"]) and not fb.is_awc(r["method"]) and r["eps"] > 0)
    out.append(("%s row over its bound" % rows[j]["method"],
                with_row(j, max_error=1.5 * rows[j]["eps"], meets_bound=False)))
    k = first(lambda r: fb.is_lossless(r["method"]))
    out.append(("lossless row with an error", with_row(k, max_error=1e-7 + rows[k]["eps"] * 1e-3)))
    d = copy.deepcopy(doc)
    gone = (rows[i]["dataset"], rows[i]["array"])
    d["rows"] = [r for r in rows if not (fb.is_awc(r["method"]) and (r["dataset"], r["array"]) == gone)]
    d["summary"] = fb.summarize(d["rows"], d["arrays"])
    out.append(("AWC rows of %s %s removed" % gone, d))
    rels = sorted({r["rel"] for r in rows})
    if len(rels) > 1:
        d = copy.deepcopy(doc)
        for r in d["rows"]:
            if r["method"] == "AWC" and r["rel"] == rels[-1]:
                r["bits_per_value"] *= 100.0
        d["summary"] = fb.summarize(d["rows"], d["arrays"])
        out.append(("AWC bits rising with rel", d))
    d = copy.deepcopy(doc)
    d["summary"][0]["ratio"] = (d["summary"][0]["ratio"] or 1.0) * 0.5
    out.append(("summary ratio changed", d))
    out.append(("AWC encode speed of 1e9 M values/s", with_row(i, encode_mvals=1.2e9)))
    d = copy.deepcopy(doc)
    d["rows"][0]["bits_per_value"] = float("nan")
    out.append(("NaN bits per value", d))
    out.append(("fields.json truncated", None))
    out.append(("fields.md missing", doc))
    return out


def corruption_test(outdir):
    src = json.load(open(os.path.join(outdir, "fields.json")))
    md = open(os.path.join(outdir, "fields.md")).read()
    failures = []
    work = tempfile.mkdtemp(prefix="check_fields_")
    try:
        for name, d in corruptions(src):
            shutil.rmtree(work, ignore_errors=True)
            os.makedirs(work)
            with open(os.path.join(work, "fields.json"), "w") as f:
                if d is None:
                    f.write(json.dumps(src)[: len(json.dumps(src)) // 2])
                else:
                    json.dump(d, f)
            if name != "fields.md missing":
                with open(os.path.join(work, "fields.md"), "w") as f:
                    f.write(md)
            got = check_dir(work)
            print("%s %-48s %s" % ("rejected" if got else "ACCEPTED", name, got[0] if got else ""))
            if not got:
                failures.append(name)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return failures


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    if len(args) != 1:
        sys.exit(__doc__.split("\n\n")[1])
    outdir = args[0]
    problems = check_dir(outdir)
    if problems:
        print("fields benchmark check failed:\n  " + "\n  ".join(problems))
        return 1
    doc = json.load(open(os.path.join(outdir, "fields.json")))
    print("fields benchmark output checked: %d rows, %d arrays, %d summary lines (target met on %d)"
          % (len(doc["rows"]), len(doc["arrays"]), len(doc["summary"]), sum(s["met"] for s in doc["summary"])))
    if "--corruption-test" in sys.argv:
        bad = corruption_test(outdir)
        if bad:
            print("corrupted output accepted: " + "; ".join(bad))
            return 1
        print("every corrupted copy rejected")
    return 0


if __name__ == "__main__":
    sys.exit(main())
