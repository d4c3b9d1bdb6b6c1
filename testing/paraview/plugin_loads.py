# pvbatch plugin_loads.py <path of AWC plugin>
#
# The plugin loads into pvbatch, its "AWC Hierarchy Levels" proxy runs on a
# closed sphere and annotates every point with a plausible hierarchy batch,
# the active scalars (what ParaView colours a new representation by).
import sys

from paraview.simple import LoadPlugin, Sphere
from paraview import servermanager


def fail(message):
    print("plugin_loads: FAIL: " + message)
    sys.exit(1)


if len(sys.argv) < 2:
    fail("usage: pvbatch plugin_loads.py <AWC plugin path>")

LoadPlugin(sys.argv[1], remote=False, ns=globals())
if "AWCHierarchyLevels" not in globals():
    fail("LoadPlugin did not define AWCHierarchyLevels")

# A closed manifold of ~4000 points: large enough for several batches and a
# base mesh far smaller than the input.
sphere = Sphere(ThetaResolution=64, PhiResolution=64)
levels = AWCHierarchyLevels(Input=sphere)  # noqa: F821 (defined by LoadPlugin)
result = servermanager.Fetch(levels)

points = result.GetNumberOfPoints()
if points == 0:
    fail("the filter produced no points")
batch = result.GetPointData().GetArray("AWCBatch")
if batch is None:
    fail("no AWCBatch point array")
if batch.GetNumberOfComponents() != 1 or batch.GetNumberOfTuples() != points:
    fail("AWCBatch has %d x %d values for %d points"
         % (batch.GetNumberOfTuples(), batch.GetNumberOfComponents(), points))

scalars = result.GetPointData().GetScalars()
if scalars is None or scalars.GetName() != "AWCBatch":
    fail("AWCBatch is not the active scalars (they are %s)" % (scalars.GetName() if scalars else None))

values = [int(batch.GetValue(i)) for i in range(points)]
base = values.count(-1)
batches = max(values) + 1
print("plugin_loads: %d points, %d base vertices, %d batches" % (points, base, batches))
if min(values) < -1:
    fail("AWCBatch holds values below -1")
if base >= 0.1 * points:
    fail("%d base vertices is not fewer than 10%% of %d points" % (base, points))
if batches < 3:
    fail("only %d batches" % batches)

# The field arrays must agree with the per-point array.
field = result.GetFieldData()
for name, expected in (("AWCNumBatches", batches), ("AWCNumBase", base)):
    array = field.GetArray(name)
    if array is None or array.GetNumberOfTuples() != 1:
        fail("field array %s missing or not one value" % name)
    if int(array.GetValue(0)) != expected:
        fail("%s = %d, AWCBatch says %d" % (name, array.GetValue(0), expected))

print("plugin_loads: OK")
