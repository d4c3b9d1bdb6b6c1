# Measures and reports for peers_benchmark.py: the error metrics every method
# is judged by (computed here, from the original and the decoded positions,
# the same way for all of them), the Markdown tables and the rate-distortion
# plots.  Runs under /usr/bin/python3 (numpy, matplotlib).
import os

import numpy as np


def diag0(pts):
    return float(np.linalg.norm(pts[0].max(0) - pts[0].min(0)))


def vertex_normals(frames, tris):
    """Area-weighted unit vertex normals of every frame (F x V x 3) and where
    they are defined (a vertex with no area has none)."""
    F, V, _ = frames.shape
    a, b, c = frames[:, tris[:, 0]], frames[:, tris[:, 1]], frames[:, tris[:, 2]]
    fn = np.cross(b - a, c - a).reshape(-1, 3)  # (F x T) x 3
    offset = (np.arange(F) * V)[:, None]
    vn = np.zeros((F * V, 3))
    for k in range(3):  # bincount: np.add.at is far slower
        idx = (tris[None, :, k] + offset).ravel()
        for d in range(3):
            vn[:, d] += np.bincount(idx, weights=fn[:, d], minlength=F * V)
    length = np.linalg.norm(vn, axis=1, keepdims=True)
    unit = np.divide(vn, length, out=np.zeros_like(vn), where=length > 0)
    return unit.reshape(F, V, 3), (length[:, 0] > 0).reshape(F, V)


_normals_cache = {}


def metrics(orig, rec, diag, tris):
    """RMSE and max over all vertices of all frames in units of 1e-4 x diag,
    KG error in percent, and the mean angle (degrees) between the original
    and the decoded vertex normals over vertices where both are defined."""
    rec = rec.astype(np.float64)
    d = rec - orig
    e = np.sqrt((d ** 2).sum(-1))
    cen = orig - orig.mean(axis=1, keepdims=True)
    unit = 1e-4 * diag
    # the same frames (same buffer, strides, shape) -> the same normals; the
    # cache holds `orig`, so its buffer cannot be reused by another array
    key = (orig.__array_interface__["data"][0], orig.strides, orig.shape)
    if key not in _normals_cache:
        _normals_cache.clear()
        _normals_cache[key] = (orig, vertex_normals(orig, tris))
    n0, ok0 = _normals_cache[key][1]
    n1, ok1 = vertex_normals(rec, tris)
    ok = ok0 & ok1
    cos = np.clip((n0[ok] * n1[ok]).sum(-1), -1.0, 1.0)
    normal = float(np.degrees(np.arccos(cos)).mean()) if cos.size else 0.0
    return {"rmse": float(np.sqrt(np.mean(e ** 2)) / unit), "max": float(e.max() / unit),
            "kg": float(100 * np.linalg.norm(d) / np.linalg.norm(cen)), "normal_deg": normal}


def fmt(x, nd=2):
    if x is None:
        return "-"
    if x == 0:
        return "0"
    return ("%." + str(nd) + "f") % x if abs(x) >= 0.01 else "%.2g" % x


def awc_at_target(ds):
    return next((r for r in ds["awc"] if r["tag"] == "P_aniso_rmse"), None)


def draco_at_target(ds):
    """Draco's smallest rate whose RMSE meets the target (<= 1e-4 x diag)."""
    ok = [r for r in ds["rows"] if r["method"].startswith("Draco") and r["rmse"] <= 1.0]
    return min(ok, key=lambda r: r["bpv"]) if ok else None


def vtp_zlib(ds):
    return next((r for r in ds["rows"] if r["method"].startswith("VTK XML") and r["setting"] == "zlib"), None)


def summary_table(results):
    lines = ["| dataset | V x F | AWC bpvf at RMSE 1e-4 | Draco bpvf (RMSE) | AWC / Draco | zlib .vtp bpvf | "
             "AWC / .vtp | decode Mv/s (P, 4 bpv) | encode fps (P, 4 bpv) | decoder init ms | "
             "pvbatch step .awc / .vtp (first pass) | pvbatch random step .awc / .vtp (first pass) |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for ds in results:
        a, d, v = awc_at_target(ds), draco_at_target(ds), vtp_zlib(ds)
        p4 = next((r for r in ds["awc"] if r["tag"] == "P_aniso_bpv4"), None)
        # At the headline's RMSE target, with its default structure (format 7: groups of 8).
        rs = next((r for r in ds.get("reader", []) if r["config"].startswith("RMSE 1e-4, groups of 8")), None)
        lines.append("| %s | %d x %d | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            ds["dataset"], ds["vertices"], ds["frames"], fmt(a["bpv"]) if a else "-",
            "%s (%s)" % (fmt(d["bpv"]), fmt(d["rmse"])) if d else "-",
            "1/%.1f" % (d["bpv"] / a["bpv"]) if a and d else "-", fmt(v["bpv"], 1) if v else "-",
            "1/%.0f" % (v["bpv"] / a["bpv"]) if a and v else "-",
            fmt(p4["decode_mvs"], 1) if p4 else "-", fmt(p4["encode_fps"], 0) if p4 else "-",
            fmt(p4["decoder_init_ms"], 1) if p4 else "-",
            "%.2f / %.2f ms (%.1fx)" % (rs["awc_step_ms"], rs["vtp_step_ms"], rs["vtp_step_ms"] / rs["awc_step_ms"])
            if rs else "-",
            "%.2f / %.2f ms (%.1fx)" % (rs["awc_random_ms"], rs["vtp_random_ms"], rs["vtp_random_ms"] / rs["awc_random_ms"])
            if rs else "-"))
    return lines


def dataset_tables(ds):
    out = ["## %s (%d vertices x %d frames%s, %d triangles; %s)" % (
        ds["dataset"], ds["vertices"], ds["frames"],
        ", every %d-th frame" % ds["frame_step"] if ds["frame_step"] > 1 else "", ds["triangles"], ds["source"]), "",
        "### Peers", "",
        "| method | setting | bpvf | ratio | RMSE | max | KG % | normal deg | enc frames/s | dec ms/frame |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in ds["rows"]:
        out.append("| %s | %s | %.3f | %.1f:1 | %s | %s | %s | %s | %s | %s |" % (
            r["method"], r["setting"], r["bpv"], 96.0 / r["bpv"], fmt(r["rmse"]), fmt(r["max"]),
            fmt(r["kg"], 4), fmt(r["normal_deg"], 3), fmt(r["encode_fps"], 1), fmt(r["decode_ms_per_frame"], 3)))
    out += ["", "### AWC (in memory: awc::Encoder / awc::Decoder, full stored budget)", "",
            "| frames | predictor | setting | bpvf | ratio | RMSE | max | KG % | normal deg | enc frames/s | "
            "decoder init ms | dec ms/frame | dec Mv/s |",
            "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in ds["awc"]:
        out.append("| %s | %s | %s | %.3f | %.1f:1 | %s | %s | %s | %s | %.1f | %.1f | %.3f | %.1f |" % (
            "I only" if r["mode"] == "I" else "I+P", r["weights"], r["setting"], r["bpv"], 96.0 / r["bpv"],
            fmt(r["rmse"]), fmt(r["max"]), fmt(r["kg"], 4), fmt(r["normal_deg"], 3), r["encode_fps"],
            r["decoder_init_ms"], r["decode_ms"], r["decode_mvs"]))
    if ds.get("reader"):
        # reader_speed.py says what each column is: first pass, the same
        # reader again (decoded references kept), ReferenceMemoryMB = 0.
        def cell(ms, vtp):
            return "%.2f ms (%.1fx)" % (ms, vtp / ms)
        out += ["", "### ParaView reader (pvbatch, one step through the reader proxy, median; speed-up against the "
                ".vtp step)", "",
                "| .awc | size .awc / .vtp | .vtp step: in order, shuffled | in order, first pass | again | "
                "shuffled, first pass | again | shuffled, memory 0 |", "|---|---|---|---:|---:|---:|---:|---:|"]
        for r in ds["reader"]:
            out.append("| %s | %.2f / %.2f MB | %.2f, %.2f ms | %s | %s | %s | %s | %s |" % (
                r["config"], r["awc_bytes"] / 1e6, r["vtp_bytes"] / 1e6, r["vtp_step_ms"], r["vtp_random_ms"],
                cell(r["awc_step_ms"], r["vtp_step_ms"]), cell(r["awc_step_again_ms"], r["vtp_step_ms"]),
                cell(r["awc_random_ms"], r["vtp_random_ms"]), cell(r["awc_random_again_ms"], r["vtp_random_ms"]),
                cell(r["awc_random_replay_ms"], r["vtp_random_ms"])))
    if ds.get("plot"):
        out += ["", "![rate-distortion, %s](%s)" % (ds["dataset"], ds["plot"])]
    return out + [""]


def short_name(method):
    for prefix, name in (("ZFP fixed accuracy, per frame", "ZFP per frame"), ("ZFP fixed accuracy, whole", "ZFP whole series"),
                         ("fpzip", "fpzip whole series"), ("Draco", "Draco per frame")):
        if method.startswith(prefix):
            return name
    return method[:30]


def plot_rd(ds, path):
    """bpvf against RMSE (both log) for AWC's four variants and the lossy
    peers; lossless methods are vertical lines (their RMSE is 0)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7.5, 5))
    styles = {("P", "aniso"): ("C0", "-", "o"), ("P", "iso"): ("C0", "--", "s"),
              ("I", "aniso"): ("C1", "-", "o"), ("I", "iso"): ("C1", "--", "s")}
    for (fr, wt), (col, ls, mk) in styles.items():
        pts = sorted((r["bpv"], r["rmse"]) for r in ds["awc"]
                     if r["mode"] == fr and r["weights"] == wt and r["rate"] > 0 and r["rmse"] > 0)
        if pts:
            ax.plot(*zip(*pts), ls=ls, marker=mk, color=col,
                    label="AWC %s, %s" % ("I+P" if fr == "P" else "I only", wt))
    t = awc_at_target(ds)
    if t:
        ax.plot([t["bpv"]], [t["rmse"]], marker="*", ms=14, color="C0", ls="none", label="AWC --rmse 1e-4")
    groups = {}
    for r in ds["rows"]:
        if r["rmse"] > 0:
            groups.setdefault(r["method"], []).append((r["bpv"], r["rmse"]))
    for k, (m, pts) in enumerate(sorted(groups.items())):
        ax.plot(*zip(*sorted(pts)), marker="^v<>Dph"[k % 7], ls=":", color="C%d" % (k + 2), label=short_name(m))
    for r in ds["rows"]:
        if r["rmse"] == 0 and r["method"].startswith("VTK XML") and r["setting"] == "zlib":
            ax.axvline(r["bpv"], color="grey", ls="-.", lw=1)
            ax.text(r["bpv"], 1.0, " zlib .vtp (lossless)", rotation=90, va="bottom", fontsize=8, color="grey")
    ax.axhline(1.0, color="k", lw=0.8, ls=":")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("bits per vertex per frame (whole file)")
    ax.set_ylabel("RMSE (1e-4 x bbox diagonal)")
    ax.set_title("%s: %d vertices x %d frames" % (ds["dataset"], ds["vertices"], ds["frames"]))
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return os.path.basename(path)
