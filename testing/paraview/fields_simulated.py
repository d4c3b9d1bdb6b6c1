# pvbatch fields_simulated.py <AWC plugin path> <awc_simulate> <awc>
#
# Real solver fields (Bullet's soft ball: Velocity, Acceleration, Stretch,
# Pressure, Contact, AreaRatio) through the ParaView writer and reader:
#  - at the writer's defaults every value of every floating-point array of
#    every step is within 1e-3 x the array's range over the steps so far,
#    and the integer array is bit-exact; AWCArrayMaxErrorBound names each
#    array and bounds its measured error;
#  - LosslessArrays keeps everything bit-exact; ArrayCodings overrides one
#    array (absolute bound) and keeps another lossless;
#  - PointArrayStatus / CellArrayStatus leave unselected arrays out;
#    FieldBitsPerValue reads less and says the bound is void;
#  - `awc info` lists every array with its coding and bound;
#  - `awc encode` writes the same bytes on one codec thread and on three
#    (the encoder codes a frame's arrays and its geometry side by side).
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import awc_test_support as support  # noqa: E402

import numpy  # noqa: E402
from paraview.simple import PVDReader, SaveData, Delete  # noqa: E402

test = support.Test("fields_simulated")
support.load_plugin(test, globals())
if len(sys.argv) < 4:
    test.fail("usage: pvbatch fields_simulated.py <plugin> <awc_simulate> <awc>")
simulate, awc = sys.argv[2], sys.argv[3]
tmp = support.temp_dir("awc_fields_")
subprocess.run([simulate, "ball", "--frames", "40", "--output", tmp, "--quiet"], check=True)
series = PVDReader(FileName=os.path.join(tmp, "ball.pvd"))
times = list(series.TimestepValues)
originals = [support.output_at(series, t) for t in times]
FLOATS = [("Point", "Velocity"), ("Point", "Acceleration"), ("Point", "Stretch"), ("Point", "Pressure"),
          ("Cell", "AreaRatio")]


def values(mesh, kind, name):
    array = getattr(mesh, "Get%sData" % kind)().GetArray(name)
    return None if array is None else numpy.asarray(support.numpy_of(array), dtype=numpy.float64)


ranges = support.running_ranges(originals)


def running_range(kind, name, k):
    return ranges[k][(kind, name)]


def read_all(path, **properties):
    reader = AWCReader(FileName=path, BudgetMode="Full", **properties)  # noqa: F821 (LoadPlugin)
    steps = [support.output_at(reader, t) for t in times]
    Delete(reader)
    return steps


def field_components(mesh, name):
    """{array name: value} of a per-array field data array."""
    a = mesh.GetFieldData().GetArray(name)
    if a is None:
        return {}
    return {a.GetComponentName(c): a.GetComponent(0, c) for c in range(a.GetNumberOfComponents())}


# Defaults: the guaranteed bound on every value of every step.
default = os.path.join(tmp, "default.awc")
SaveData(default, proxy=series)
decoded = read_all(default)
worst = {}
for k, (want, got) in enumerate(zip(originals, decoded)):
    bounds = field_components(got, "AWCArrayMaxErrorBound")
    for kind, name in FLOATS:
        x, y = values(want, kind, name), values(got, kind, name)
        test.check(y is not None and x.shape == y.shape, "step %d: %s missing or reshaped" % (k, name))
        err = float(numpy.max(numpy.abs(x - y)))
        bound = 1e-3 * running_range(kind, name, k)
        test.check(err <= bound, "step %d: %s off by %g, bound %g" % (k, name, err, bound))
        test.check(name in bounds and err <= bounds[name] <= bound * (1 + 2.5e-7),
                   "step %d: %s reported bound %s, measured %g, promised %g" % (k, name, bounds.get(name), err, bound))
        worst[name] = max(worst.get(name, 0.0), err / bound if bound > 0 else 0.0)
    test.check(numpy.array_equal(values(want, "Point", "Contact"), values(got, "Point", "Contact")),
               "step %d: Contact differs" % k)
    test.check(bounds.get("Contact") == 0.0, "step %d: Contact's bound is %s" % (k, bounds.get("Contact")))
test.log("defaults: worst error / bound " + ", ".join("%s %.3f" % kv for kv in sorted(worst.items())))
sizes = os.path.getsize(default)

# Everything lossless, and per-array choices.
lossless = os.path.join(tmp, "lossless.awc")
SaveData(lossless, proxy=series, LosslessArrays=1)
test.check(os.path.getsize(lossless) > 2 * sizes, "lossless arrays are not larger (%d vs %d bytes)"
           % (os.path.getsize(lossless), sizes))
for k, (want, got) in enumerate(zip(originals, read_all(lossless))):
    support.same_arrays(test, "lossless step %d" % k, want, got, ranges[k], relative_max=0)
chosen = os.path.join(tmp, "chosen.awc")
SaveData(chosen, proxy=series, ArrayCodings="Velocity=abs-max:0.01; Stretch=lossless")
for k, (want, got) in enumerate(zip(originals, read_all(chosen))):
    err = float(numpy.max(numpy.abs(values(want, "Point", "Velocity") - values(got, "Point", "Velocity"))))
    test.check(err <= 0.01, "step %d: Velocity off by %g with abs-max:0.01" % (k, err))
    test.check(numpy.array_equal(values(want, "Point", "Stretch"), values(got, "Point", "Stretch")),
               "step %d: Stretch not lossless" % k)

# Selection: unselected arrays are not in the output.
some = read_all(default, PointArrayStatus=["Stretch"], CellArrayStatus=[])
for k, got in enumerate(some):
    names = [got.GetPointData().GetArrayName(i) for i in range(got.GetPointData().GetNumberOfArrays())]
    test.check(names == ["Stretch"] and got.GetCellData().GetNumberOfArrays() == 0,
               "step %d: selection gave point arrays %s" % (k, names))

# A lower field budget: coarser, finite, the bound void.
coarse = read_all(default, FieldBitsPerValue=0.5)
for k, got in enumerate(coarse[1:], start=1):
    bounds = field_components(got, "AWCArrayMaxErrorBound")
    test.check(numpy.isnan(bounds["Velocity"]), "step %d: Velocity bound %s at 0.5 bits per value" % (k, bounds))
    test.check(numpy.isfinite(values(got, "Point", "Velocity")).all(), "step %d: non-finite Velocity" % k)
    test.check(bounds["AreaRatio"] <= 1e-3 * running_range("Cell", "AreaRatio", k) * (1 + 2.5e-7),
               "step %d: the cell array is read whole whatever the budget" % k)

# awc info lists the arrays with their coding and bounds.
info = subprocess.run([awc, "info", default, "--no-frames"], check=True, capture_output=True, text=True).stdout
for name in ("Velocity", "Acceleration", "Stretch", "Pressure", "Contact", "AreaRatio"):
    test.check(name in info, "awc info does not list %s:\n%s" % (name, info))
test.check("rel-max:0.001" in info and "lossless" in info, "awc info lacks the codings:\n" + info)

# The same bytes on any thread count: a fixed rate (the I/P chain, the
# geometry beside every frame's arrays) and an error target (groups of 8,
# the geometry of a group beside its anchor's arrays).
for options in (["--bpv", "4"], ["--rmse", "1e-4"]):
    written = []
    for threads in ("1", "3"):
        out = os.path.join(tmp, "threads%s.awc" % threads)
        env = dict(os.environ, AWC_NUM_THREADS=threads)
        subprocess.run([awc, "encode", os.path.join(tmp, "ball.pvd"), out] + options, check=True, env=env,
                       stdout=subprocess.DEVNULL)
        with open(out, "rb") as f:
            written.append(f.read())
    test.check(written[0] == written[1], "awc encode %s: %d bytes on one thread, %d on three, or different bytes"
               % (" ".join(options), len(written[0]), len(written[1])))

Delete(series)
test.done()
