# pvbatch testing/benchmarks/reader_speed.py <AWC plugin path> [shared data dir] [--repeat N]
#         [--pvd NAME=PATH ...] [--json OUT] [--busy]
#
# Reader speed: the time ParaView (pvbatch) takes to produce one time step
# from the .awc file versus from the zlib-compressed .vtp it replaces, on
# the shared sequences.  Each step is requested through the reader proxy
# (UpdatePipeline(t)), first in order (playback), then in a shuffled order
# (random access).  The files are in the page cache (one untimed pass of
# the .vtp series first); every figure is a median time per step; speed-up
# = .vtp time / .awc time (above 1: the .awc step is faster).  The .vtp
# reader reads every step anew; the AWC reader keeps decoded references
# (ReferenceMemoryMB, 64 MB by default), so the .awc is timed:
#   first pass   a reader just opened, each step once (its first step, which
#                also reads the static part, left out): in order, the
#                decoding speed; shuffled, a jump into a chain of P-frames
#                replays from its keyframe, into a group of B-frames its
#                anchors and at most log2 of the group size B-frames, less
#                what the pass has already decoded;
#   again        further passes of that reader (a looped animation, a
#                slider scrubbed back and forth): a step whose references
#                are kept decodes its own stream only;
#   memory 0     shuffled passes of a reader with ReferenceMemoryMB = 0,
#                which keeps only playback's few references: every jump
#                replays, as a jump into a part of a long run that nothing
#                has decoded yet.
# Prints a Markdown table; --json also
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


def first_pass(path, read, times):
    """Median seconds per step of one pass of a reader just opened (its first step, which also reads
    the static part, left out)."""
    reader = AWCReader(FileName=path, **read)  # noqa: F821 (defined by LoadPlugin)
    samples = []
    for t in times:
        start = time.perf_counter()
        reader.UpdatePipeline(t)
        samples.append(time.perf_counter() - start)
    Delete(reader)
    return statistics.median(samples[1:])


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
        first_seq = first_pass(path, read, times)
        first_rand = first_pass(path, read, shuffled)
        reader = AWCReader(FileName=path, **read)  # noqa: F821 (defined by LoadPlugin)
        seq = per_step(reader, times)
        rand = per_step(reader, shuffled)
        Delete(reader)
        reader = AWCReader(FileName=path, ReferenceMemoryMB=0, **read)  # noqa: F821
        replay = per_step(reader, shuffled)
        Delete(reader)
        rows.append((stem, label, os.path.getsize(path), vtp_bytes, vtp_seq, vtp_rand,
                     first_seq, seq, first_rand, rand, replay))
        os.remove(path)
    Delete(vtp)

if busy:
    busy.kill()
    busy.wait()
    print("\nbeside a busy core (one CPU spinning in another process)")
print("\n| sequence | .awc | size .awc / .vtp | .vtp step: in order, shuffled | in order, first pass | again "
      "| shuffled, first pass | again | memory 0 |")
print("|---|---|---|---|---|---|---|---|---|")
for stem, label, awc_bytes, vtp_bytes, vtp_seq, vtp_rand, first_seq, seq, first_rand, rand, replay in rows:
    print("| %s | %s | %.2f / %.2f MB | %.2f, %.2f ms | %.2f ms (%.1fx) | %.2f ms (%.1fx) | %.2f ms (%.1fx) "
          "| %.2f ms (%.1fx) | %.2f ms (%.1fx) |"
          % (stem, label, awc_bytes / 1e6, vtp_bytes / 1e6, 1e3 * vtp_seq, 1e3 * vtp_rand,
             1e3 * first_seq, vtp_seq / first_seq, 1e3 * seq, vtp_seq / seq,
             1e3 * first_rand, vtp_rand / first_rand, 1e3 * rand, vtp_rand / rand, 1e3 * replay, vtp_rand / replay))
if json_out:
    keys = ("vtp_step_ms", "vtp_random_ms", "awc_step_ms", "awc_step_again_ms", "awc_random_ms",
            "awc_random_again_ms", "awc_random_replay_ms")
    with open(json_out, "w") as f:
        json.dump([dict({"sequence": r[0], "config": r[1], "busy_core": bool(busy), "awc_bytes": r[2],
                         "vtp_bytes": r[3]}, **{k: 1e3 * v for k, v in zip(keys, r[4:])}) for r in rows],
                  f, indent=1)
