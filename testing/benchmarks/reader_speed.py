# pvbatch testing/benchmarks/reader_speed.py <AWC plugin path> [shared data dir] [--repeat N]
#         [--pvd NAME=PATH ...] [--json OUT] [--busy]
#
# Reader speed: the time ParaView (pvbatch) takes to produce one time step
# from the .awc file versus from the zlib-compressed .vtp it replaces, on
# the shared sequences.  Each step is requested through the reader proxy
# (UpdatePipeline(t)), first in order (playback), then in a shuffled order
# (random access: a chain of P-frames replays from its keyframe, a group of
# B-frames its anchors and at most log2 of the group size B-frames).  Both readers
# are timed warm (files in the page cache, one untimed pass first); the
# figure is the median time per step; speed-up = .vtp time / .awc time
# (above 1: the .awc step is faster).  Prints a Markdown table; --json also
# writes the rows.  --pvd (repeatable) measures the given series instead of
# the shared ones (peers_benchmark.py passes the simulated scenes).
# --busy times everything beside a busy core: a shell loop spinning on one
# CPU for the whole run, as the GUI's render thread, another MPI rank or
# another job would (the decoder's threads must not wait for a thread the
# system has descheduled).
import atexit
import json
import subprocess
import os
import random
import statistics
import sys
import tempfile
import time

from paraview.simple import LoadPlugin, PVDReader, SaveData, Delete

if len(sys.argv) < 2:
    sys.exit("usage: pvbatch reader_speed.py <AWC plugin path> [shared data dir] [--repeat N]")
LoadPlugin(sys.argv[1], remote=False, ns=globals())
here = os.path.dirname(os.path.abspath(__file__))
data = os.environ.get("AWC_SHARED_DATA") or (
    sys.argv[2] if len(sys.argv) > 2 and not sys.argv[2].startswith("--")
    else os.path.join(here, "..", "..", "..", "shared", "data"))
repeat = int(sys.argv[sys.argv.index("--repeat") + 1]) if "--repeat" in sys.argv else 3

SEQUENCES = [(stem, os.path.join(data, stem, stem + ".pvd")) for stem in ("horse-gallop", "chickenCrossing")]
given = [sys.argv[i + 1].split("=", 1) for i, a in enumerate(sys.argv) if a == "--pvd"]
if given:
    SEQUENCES = [(name, path) for name, path in given]
json_out = sys.argv[sys.argv.index("--json") + 1] if "--json" in sys.argv else None
# (label, writer settings, reader settings)
CONFIGS = [
    ("RMSE 1e-4, groups of 8 (the writer's default)", {"RateMode": "Relative RMSE", "TargetError": 1e-4}, {"BudgetMode": "Full"}),
    ("RMSE 1e-4, I/P chain", {"RateMode": "Relative RMSE", "TargetError": 1e-4, "GroupSize": 0},
     {"BudgetMode": "Full"}),
    ("4 bpv, I/P chain (the fixed rate's default)", {"BitsPerVertex": 4}, {"BudgetMode": "Full"}),
    ("4 bpv, groups of 8", {"BitsPerVertex": 4, "GroupSize": 8}, {"BudgetMode": "Full"}),
    ("I-frames 4 bpv, full", {"BitsPerVertex": 4, "FrameMode": "I-frames only"}, {"BudgetMode": "Full"}),
]


def per_step(proxy, times):
    """Median seconds per step over `repeat` passes (after one warm-up)."""
    samples = []
    for p in range(repeat + 1):
        for t in times:
            start = time.perf_counter()
            proxy.UpdatePipeline(t)
            if p > 0:
                samples.append(time.perf_counter() - start)
    return statistics.median(samples)


rows = []
tmp = tempfile.mkdtemp(prefix="awc_speed_")
busy = subprocess.Popen(["/bin/sh", "-c", "while :; do :; done"]) if "--busy" in sys.argv else None
if busy:
    atexit.register(busy.kill)  # never left spinning, whatever happens below
for stem, pvd in SEQUENCES:
    if not os.path.isfile(pvd):
        print("skipping %s: %s not found" % (stem, pvd))
        continue
    vtp = PVDReader(FileName=pvd)
    times = list(vtp.TimestepValues)
    shuffled = times[:]
    random.Random(1).shuffle(shuffled)
    vtp_seq = per_step(vtp, times)
    vtp_rand = per_step(vtp, shuffled)
    folder = os.path.dirname(os.path.abspath(pvd))
    vtp_bytes = sum(os.path.getsize(os.path.join(folder, f)) for f in os.listdir(folder) if f.endswith(".vtp"))
    for label, write, read in CONFIGS:
        path = os.path.join(tmp, stem + ".awc")
        SaveData(path, proxy=vtp, **write)
        reader = AWCReader(FileName=path, **read)  # noqa: F821 (defined by LoadPlugin)
        seq = per_step(reader, times)
        rand = per_step(reader, shuffled)
        rows.append((stem, label, os.path.getsize(path), vtp_bytes, seq, vtp_seq, rand, vtp_rand))
        Delete(reader)
        os.remove(path)
    Delete(vtp)

if busy:
    busy.kill()
    busy.wait()
    print("\nbeside a busy core (one CPU spinning in another process)")
print("\n| sequence | .awc | size .awc / .vtp | step in order: .awc / .vtp | speed-up | random step: .awc / .vtp | speed-up |")
print("|---|---|---|---|---|---|---|")
for stem, label, awc_bytes, vtp_bytes, seq, vtp_seq, rand, vtp_rand in rows:
    print("| %s | %s | %.2f / %.2f MB | %.2f / %.2f ms | %.2fx | %.2f / %.2f ms | %.2fx |"
          % (stem, label, awc_bytes / 1e6, vtp_bytes / 1e6, 1e3 * seq, 1e3 * vtp_seq, vtp_seq / seq,
             1e3 * rand, 1e3 * vtp_rand, vtp_rand / rand))
if json_out:
    with open(json_out, "w") as f:
        json.dump([{"sequence": r[0], "config": r[1], "busy_core": bool(busy), "awc_bytes": r[2], "vtp_bytes": r[3],
                    "awc_step_ms": 1e3 * r[4], "vtp_step_ms": 1e3 * r[5],
                    "awc_random_ms": 1e3 * r[6], "vtp_random_ms": 1e3 * r[7]} for r in rows], f, indent=1)
