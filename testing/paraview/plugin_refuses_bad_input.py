# pvbatch plugin_refuses_bad_input.py <path of AWC plugin>
#
# Meshes the codec cannot take must come back as a reported error (with the
# codec's reason in it) and an output without AWCBatch, never as a crash:
#  1. three triangles sharing one edge (non-manifold edge), refused by the codec;
#  2. triangle strips, refused by the VTK adapter before the codec.
# Afterwards the plugin must still work on a good mesh.
import sys

from paraview.simple import LoadPlugin, ProgrammableSource, Sphere, Delete
from paraview import servermanager
from vtkmodules.util.misc import calldata_type
from vtkmodules.util.vtkConstants import VTK_STRING


def fail(message):
    print("plugin_refuses_bad_input: FAIL: " + message)
    sys.exit(1)


if len(sys.argv) < 2:
    fail("usage: pvbatch plugin_refuses_bad_input.py <AWC plugin path>")

LoadPlugin(sys.argv[1], remote=False, ns=globals())

# Edge 0-1 is shared by the triangles towards points 2, 3 and 4.
NON_MANIFOLD = """
import vtk
points = vtk.vtkPoints()
for p in ((0, 0, 0), (1, 0, 0), (0.5, 1, 0), (0.5, -1, 0), (0.5, 0, 1)):
    points.InsertNextPoint(p)
polys = vtk.vtkCellArray()
for tri in ((0, 1, 2), (1, 0, 3), (0, 1, 4)):
    polys.InsertNextCell(3, tri)
output = self.GetPolyDataOutput()
output.SetPoints(points)
output.SetPolys(polys)
"""

# A 2 x 1 grid of quads as one triangle strip.
STRIP = """
import vtk
points = vtk.vtkPoints()
for p in ((0, 0, 0), (0, 1, 0), (1, 0, 0), (1, 1, 0), (2, 0, 0), (2, 1, 0)):
    points.InsertNextPoint(p)
strips = vtk.vtkCellArray()
strips.InsertNextCell(6, (0, 1, 2, 3, 4, 5))
output = self.GetPolyDataOutput()
output.SetPoints(points)
output.SetStrips(strips)
"""


def expect_refusal(case, script, reason):
    source = ProgrammableSource(OutputDataSetType="vtkPolyData", Script=script)
    levels = AWCHierarchyLevels(Input=source)  # noqa: F821 (defined by LoadPlugin)

    # pvbatch runs the pipeline in this process, so the VTK filter itself is
    # at hand; an ErrorEvent observer sees exactly what vtkErrorMacro reports.
    errors = []

    @calldata_type(VTK_STRING)
    def on_error(obj, event, message):
        errors.append(message)

    levels.GetClientSideObject().AddObserver("ErrorEvent", on_error)
    result = servermanager.Fetch(levels)

    text = "\n".join(errors)
    print("plugin_refuses_bad_input: %s reported: %s" % (case, text.strip()))
    if not errors:
        fail("%s: no error reported" % case)
    # "mesh refused:" is what the filter writes in front of an awc::Error's
    # text; the reason shows that text (naming the problem) came through.
    if "mesh refused:" not in text:
        fail("%s: the error is not an awc::Error refusal" % case)
    if reason not in text.lower():
        fail("%s: the error does not mention '%s'" % (case, reason))
    if result is not None and result.GetPointData().GetArray("AWCBatch") is not None:
        fail("%s: refused input still produced AWCBatch" % case)
    Delete(levels)
    Delete(source)


expect_refusal("non-manifold edge", NON_MANIFOLD, "edge")
expect_refusal("triangle strip", STRIP, "strip")

# Refusals leave nothing behind: a good mesh still gets its hierarchy.
levels = AWCHierarchyLevels(Input=Sphere())  # noqa: F821
result = servermanager.Fetch(levels)
batch = result.GetPointData().GetArray("AWCBatch")
if batch is None or batch.GetNumberOfTuples() != result.GetNumberOfPoints():
    fail("the filter no longer works on a good mesh after a refusal")

print("plugin_refuses_bad_input: OK")
