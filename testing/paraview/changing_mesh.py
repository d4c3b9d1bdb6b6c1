# pvbatch changing_mesh.py <AWC plugin path> <awc command line>
#
# A series whose mesh changes -- a cell removed (a tear), a point added (a
# body appears), and the sheet remeshed coarser -- is written through the
# ParaView writer with its default ChangingMesh = New segment and read back
# through the reader: every step has its own points and cells exactly, its
# positions within the error the reader reports, its arrays within their
# bounds; random access equals playback.  SegmentSteps starts a segment on
# an unchanged mesh.  The command line writes the same series, lists its
# segments in `awc info`, decodes every step on its own mesh, and refuses
# it with --refuse-changing-mesh.
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import awc_test_support as support  # noqa: E402

import numpy  # noqa: E402
from paraview import servermanager  # noqa: E402
from paraview.simple import Delete, PVDReader  # noqa: E402

test = support.Test("changing_mesh")
support.load_plugin(test, globals())
if len(sys.argv) < 3:
    test.fail("usage: pvbatch changing_mesh.py <plugin> <awc>")
awc = sys.argv[2]
tmp = support.temp_dir("awc_changing_")

# Steps 0-2 the full sheet; 3-5 with its cell 7 torn out; 6-8 with one more
# point (and a triangle on it); 9-11 the sheet as triangles (remeshed).
times = support.TIMES
full = support.sheet_cells()
torn = full[:7] + full[8:]
grown = torn + [(support.NX * support.NY - 1, support.NX * support.NY - 2, support.NX * support.NY)]


def triangles(cells):
    out = []
    for c in cells:
        out += [(c[0], c[k], c[k + 1]) for k in range(1, len(c) - 1)]
    return out


def step_mesh(k, t):
    if k < 3:
        return support.sheet_step(t, full)
    if k < 6:
        return support.sheet_step(t, torn)
    if k < 9:
        mesh = support.sheet_step(t, torn, extra_point=True)
        # The extra point lies near the sheet's last corner, so it makes a real triangle.
        mesh.GetPoints().SetPoint(support.NX * support.NY, 6.6, 5.3, 0.2 + 0.01 * k)
        mesh.GetPolys().InsertNextCell(3, grown[-1])
        for name in ("Material", "Pressure"):
            mesh.GetCellData().GetArray(name).InsertNextValue(3)
        return mesh
    return support.sheet_step(t, triangles(full))


meshes = [step_mesh(k, t) for k, t in enumerate(times)]
segment_starts = [0, 3, 6, 9]
pvd = support.write_pvd(tmp, "changing", meshes, times)
source = PVDReader(FileName=pvd)


def write(name, **properties):
    path = os.path.join(tmp, name + ".awc")
    writer = servermanager.writers.AWCWriter(Input=source, FileName=path, **properties)
    errors = support.Errors(writer)
    writer.UpdatePipeline()
    Delete(writer)
    test.check(not errors.errors, "%s: the write failed: %s" % (name, errors.text()))
    # The plugin's classes are not Python-wrapped: count through `awc info`.
    info = json.loads(subprocess.run([awc, "info", path, "--json"], capture_output=True, text=True,
                                     check=True).stdout)
    return path, len(info["segments"])


def read_all(path, order, **properties):
    reader = AWCReader(FileName=path, **properties)
    out = {}
    for k in order:
        reader.UpdatePipeline(times[k])
        mesh = servermanager.Fetch(reader)
        out[k] = mesh
    Delete(reader)
    return out


path, segments = write("changing", BitsPerVertex=12, KeyframeInterval=4)
test.check(segments == 4, "the writer reports %d segments, expected 4" % segments)
played = read_all(path, range(len(times)))
ranges = support.running_ranges(meshes)
for k, t in enumerate(times):
    got, want = played[k], meshes[k]
    where = "step %d (t = %g)" % (k, t)
    test.check(got.GetNumberOfPoints() == want.GetNumberOfPoints(),
               "%s: %d points, the input has %d" % (where, got.GetNumberOfPoints(), want.GetNumberOfPoints()))
    for a, b in zip(support.cells_of(got), support.cells_of(want)):
        test.check(numpy.array_equal(a, b), "%s: the cells differ from the input's" % where)
    diagonal = got.GetFieldData().GetArray("AWCDiagonal").GetValue(0)
    bound = got.GetFieldData().GetArray("AWCRelativeMaxErrorBound").GetValue(0)
    error = numpy.abs(support.positions(got) - support.positions(want)).max() / diagonal
    test.check(error <= bound * (1 + 1e-6) and bound < 1e-2,
               "%s: max error %.3g x diagonal, bound %.3g" % (where, error, bound))
    support.same_arrays(test, where, want, got, ranges[k])
test.log("4 segments; every step on its own mesh, within its bounds")

# Random access, backwards and across the mesh changes, gives the playback's result.
jumped = read_all(path, [11, 2, 6, 5, 9, 0, 8, 3, 10, 4])
for k, mesh in jumped.items():
    test.check(numpy.array_equal(support.positions(mesh), support.positions(played[k])),
               "step %d read out of order differs from playback" % k)

# SegmentSteps: a segment where the user asks for one, on an unchanged mesh.
path2, segments = write("asked", SegmentSteps=[1, 4])
test.check(segments == 6, "SegmentSteps [1, 4]: %d segments, expected 6" % segments)

# The command line: same segments, listed by `awc info`, decoded per step.
out = os.path.join(tmp, "cli.awc")
run = subprocess.run([awc, "encode", pvd, out, "--bpv", "12", "--progress"], capture_output=True, text=True)
test.check(run.returncode == 0 and "in 4 segments" in run.stdout, "awc encode: %s %s" % (run.stdout, run.stderr))
# --progress: one line per frame on stderr when it is not a terminal, the last one complete.
lines = run.stderr.strip().splitlines()
test.check(len(lines) == len(times) and lines[-1].startswith("awc encode: %d of %d frames" % (len(times), len(times))),
           "awc encode --progress wrote:\n" + run.stderr)
info = json.loads(subprocess.run([awc, "info", out, "--json"], capture_output=True, text=True, check=True).stdout)
test.check([s["firstFrame"] for s in info["segments"]] == segment_starts,
           "awc info --json segments: %s" % info["segments"])
test.check([s["points"] for s in info["segments"]] == [meshes[k].GetNumberOfPoints() for k in segment_starts],
           "awc info --json segment points: %s" % info["segments"])
text = subprocess.run([awc, "info", out], capture_output=True, text=True, check=True).stdout
test.check("segments       4" in text, "awc info does not list the segments:\n" + text)
decoded = os.path.join(tmp, "decoded")
run = subprocess.run([awc, "decode", out, decoded, "--progress"], capture_output=True, text=True)
# --progress: each segment's start-up stages (the reader's progress text),
# then one line per frame, the last one complete.
lines = run.stderr.strip().splitlines()
test.check(run.returncode == 0 and sum(l.endswith("AWC start-up: mesh") for l in lines) == 4 and
           sum(l.endswith("AWC start-up: wavelet model") for l in lines) == 4 and
           lines[-1].startswith("awc decode: %d of %d frames" % (len(times), len(times))),
           "awc decode --progress wrote:\n" + run.stderr)
back = PVDReader(FileName=os.path.join(decoded, "cli.pvd"))
for k, t in enumerate(times):
    back.UpdatePipeline(t)
    mesh = servermanager.Fetch(back)
    test.check(mesh.GetNumberOfPoints() == meshes[k].GetNumberOfPoints() and
               mesh.GetNumberOfCells() == meshes[k].GetNumberOfCells(),
               "awc decode, step %d: %d points %d cells" % (k, mesh.GetNumberOfPoints(), mesh.GetNumberOfCells()))
Delete(back)
refused = subprocess.run([awc, "encode", pvd, os.path.join(tmp, "no.awc"), "--refuse-changing-mesh"],
                         capture_output=True, text=True)
test.check(refused.returncode != 0 and "time step 3" in refused.stderr and
           not os.path.exists(os.path.join(tmp, "no.awc")),
           "--refuse-changing-mesh: exit %d, %s" % (refused.returncode, refused.stderr))
Delete(source)
test.done()
