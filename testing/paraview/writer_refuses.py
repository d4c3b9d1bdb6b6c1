# pvbatch writer_refuses.py <AWC plugin path>
#
# What the AWC writer cannot keep it must refuse with an error that says
# why, and leave no file behind:
#  1. connectivity that changes between steps, with ChangingMesh = Refuse
#     (the default starts a new segment: changing_mesh.py): the error names
#     the step;
#  2. a point count that changes (Refuse): likewise;
#  3. an input with lines only (no surface);
#  4. an input that is not vtkPolyData;
#  5. an error target below what the codec's 31-bit coefficients reach,
#     which fails while a step is coded (on the writer's frame thread,
#     one step behind the pipeline): the error names that step, whether
#     the next step or the end of the series brings it back.
# Afterwards the same writer proxy type still writes a good series.
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import awc_test_support as support  # noqa: E402

from paraview import servermanager  # noqa: E402
from paraview.simple import PVDReader, ProgrammableSource, Delete  # noqa: E402

test = support.Test("writer_refuses")
support.load_plugin(test, globals())
tmp = support.temp_dir("awc_refuses_")


def write(name, source, **properties):
    """Writes source through an AWCWriter proxy; returns (errors, path)."""
    path = os.path.join(tmp, name + ".awc")
    writer = servermanager.writers.AWCWriter(Input=source, FileName=path, **properties)
    errors = support.Errors(writer)
    writer.UpdatePipeline()
    Delete(writer)
    return errors, path


def expect_refusal(case, source, *fragments, **properties):
    errors, path = write(case.replace(" ", "_"), source, **properties)
    text = errors.text()
    test.log("%s: %s" % (case, text.strip()))
    test.check(errors.errors, "%s: no error reported" % case)
    for fragment in fragments:
        test.check(fragment in text, "%s: the error does not say '%s'" % (case, fragment))
    test.check(not os.path.exists(path), "%s: a file was left behind" % case)


# 1. Step 3 (t = 1.1) loses its first cell: the later steps differ.
times = support.TIMES[:6]
cells = support.sheet_cells()
meshes = [support.sheet_step(t, cells if k != 3 else cells[1:]) for k, t in enumerate(times)]
changing = PVDReader(FileName=support.write_pvd(tmp, "changing", meshes, times))
expect_refusal("connectivity change", changing, "connectivity changes at time step 3", "t = 1.1",
               "ChangingMesh", ChangingMesh="Refuse")

# 2. Step 2 (t = 0.6) has one more point.
meshes = [support.sheet_step(t, cells, extra_point=(k == 2)) for k, t in enumerate(times)]
growing = PVDReader(FileName=support.write_pvd(tmp, "growing", meshes, times))
expect_refusal("point count change", growing, "time step 2", "points", ChangingMesh="Refuse")

# 3. Lines only.
LINES = """
import vtk
points = vtk.vtkPoints()
for p in ((0, 0, 0), (1, 0, 0), (1, 1, 0)):
    points.InsertNextPoint(p)
lines = vtk.vtkCellArray()
lines.InsertNextCell(3, (0, 1, 2))
output = self.GetPolyDataOutput()
output.SetPoints(points)
output.SetLines(lines)
"""
lines = ProgrammableSource(OutputDataSetType="vtkPolyData", Script=LINES)
expect_refusal("lines only", lines, "no polygons", "1 line")

# 4. An unstructured grid.
GRID = """
import vtk
output = self.GetUnstructuredGridOutput()
points = vtk.vtkPoints()
for p in ((0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)):
    points.InsertNextPoint(p)
output.SetPoints(points)
output.Allocate(1)
output.InsertNextCell(vtk.VTK_TETRA, 4, (0, 1, 2, 3))
"""
grid = ProgrammableSource(OutputDataSetType="vtkUnstructuredGrid", Script=GRID)
expect_refusal("unstructured grid", grid, "vtkUnstructuredGrid", "vtkPolyData")

# 5. An unreachable target: the frame that fails is coded while the next
# step is read, so its error comes back one step later (or at the end).
for count in (len(support.TIMES), 9):
    series = PVDReader(FileName=support.write_sheet_series(tmp, "tiny%d" % count, support.TIMES[:count]))
    errors, path = write("tiny%d" % count, series, RateMode="Relative RMSE", TargetError=1e-13)
    text = errors.text()
    test.log("unreachable target, %d steps: %s" % (count, text.strip()))
    test.check(errors.errors and "31-bit coefficients" in text, "%d steps: no error about the target" % count)
    step = text.split("time step ")[1].split(" ")[0] if "time step " in text else ""
    test.check(step.isdigit() and int(step) < count, "%d steps: the error names no step of the series" % count)
    test.check(not os.path.exists(path), "%d steps: a file was left behind" % count)
    test.check(not [f for f in os.listdir(tmp) if f.startswith("tiny%d.awc" % count)],
               "%d steps: a temporary was left behind" % count)
    Delete(series)

# A refusal leaves nothing behind: a good series still writes.
good = PVDReader(FileName=support.write_sheet_series(tmp, "good", support.TIMES[:4]))
errors, path = write("good", good)
test.check(not errors.errors and os.path.isfile(path), "a good series no longer writes: " + errors.text())
for proxy in (changing, growing, lines, grid, good):
    Delete(proxy)
test.done()
