# pvbatch tear_simulated.py <AWC plugin path> <awc_simulate> <awc>
#
# A mesh that really changes: Bullet's tearing cloth (awc_simulate tear,
# test size) through the ParaView writer at its defaults and back through
# the reader.  Every step comes back on its own points and cells exactly
# (the point count grows at every cut), positions within the reader's
# reported bounds, every solver array within the default guarantee; the
# file has one segment per mesh, and the segments after the first continue
# it (edited cells, inherited parametric frame), so each costs a fraction
# of the first segment's static part.  Random access equals playback.
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import awc_test_support as support  # noqa: E402

import numpy  # noqa: E402
from paraview.simple import Delete, PVDReader, SaveData  # noqa: E402

test = support.Test("tear_simulated")
support.load_plugin(test, globals())
if len(sys.argv) < 4:
    test.fail("usage: pvbatch tear_simulated.py <plugin> <awc_simulate> <awc>")
simulate, awc = sys.argv[2], sys.argv[3]
tmp = support.temp_dir("awc_tear_")
subprocess.run([simulate, "tear", "--resolution", "24", "--frames", "80", "--dt", "0.02", "--output", tmp,
                "--quiet"], check=True)
scene = json.load(open(os.path.join(tmp, "tear.json")))
meshes = scene["meshes"]  # [first frame, points, triangles] per mesh
test.check(len(meshes) >= 3, "the test-size tear changed its mesh only %d times" % (len(meshes) - 1))

series = PVDReader(FileName=os.path.join(tmp, "tear.pvd"))
times = list(series.TimestepValues)
originals = [support.output_at(series, t) for t in times]
path = os.path.join(tmp, "tear.awc")
SaveData(path, proxy=series)
test.check(os.path.isfile(path), "SaveData wrote no file")

info = json.loads(subprocess.run([awc, "info", path, "--json"], capture_output=True, text=True,
                                 check=True).stdout)
segments = info["segments"]
test.check([s["firstFrame"] for s in segments] == [m[0] for m in meshes],
           "segments start at %s, the mesh changes at %s" % ([s["firstFrame"] for s in segments],
                                                             [m[0] for m in meshes]))
first_static = segments[0]["staticBytes"]
for s in segments[1:]:
    # A tear keeps every vertex and edits a few cells: the segment must say
    # so, and cost less than the first (whose cells and frame are coded).
    test.check(s["inheritedParametricFrame"] and s["editedCells"] and s["staticBytes"] < first_static,
               "segment at frame %d: static part %d bytes (inherited frame %s, edited cells %s), the first "
               "segment's %d: it does not continue the previous mesh"
               % (s["firstFrame"], s["staticBytes"], s["inheritedParametricFrame"], s["editedCells"], first_static))
test.log("%d segments; static parts %d bytes, then %s" % (len(segments), first_static,
                                                           [s["staticBytes"] for s in segments[1:]]))

reader = AWCReader(FileName=path)  # noqa: F821 (defined by LoadPlugin)
ranges = support.running_ranges(originals)
played = []
for k, t in enumerate(times):
    got = support.output_at(reader, t)
    want = originals[k]
    where = "step %d (t = %g)" % (k, t)
    test.check(got.GetNumberOfPoints() == want.GetNumberOfPoints(),
               "%s: %d points, the simulation wrote %d" % (where, got.GetNumberOfPoints(), want.GetNumberOfPoints()))
    for a, b in zip(support.cells_of(got), support.cells_of(want)):
        test.check(numpy.array_equal(a, b), "%s: the cells differ from the simulation's" % where)
    support.check_within_bounds(test, where, want, got)
    support.same_arrays(test, where, want, got, ranges[k])
    played.append(support.positions(got))
for k in [len(times) - 1, 0, meshes[2][0], meshes[1][0], meshes[2][0] - 1, meshes[-1][0]]:
    got = support.output_at(reader, times[k])
    test.check(numpy.array_equal(support.positions(got), played[k]), "step %d read out of order differs" % k)
Delete(reader)
Delete(series)
test.done()
