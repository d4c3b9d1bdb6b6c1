# pvbatch writer_options.py <AWC plugin path>
#
# The AWC writer's properties, set through SaveData, reach the file:
#  - WriteAllTimeSteps = 0 writes only the current step, at its time;
#  - ChooseArraysToWrite with PointDataArrays / CellDataArrays keeps only those;
#  - FrameMode / KeyframeInterval give the expected I/P pattern;
#  - RateMode "Relative max error" meets TargetError at every step;
#  - RateMode "Automatic" (the default): an RMSE target of TargetError
#    unless BitsPerVertex is set; BitsPerVertex alone gives that fixed
#    rate, "Bits per vertex" alone 4;
#  - triangle strips become triangles whose cell data follows them, vertex
#    and line cells are left out, with warnings saying so.
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import awc_test_support as support  # noqa: E402

import numpy  # noqa: E402
from paraview import servermanager  # noqa: E402
from paraview.simple import (PVDReader, ProgrammableSource, SaveData, CreateWriter,  # noqa: E402
                             Delete)

test = support.Test("writer_options")
support.load_plugin(test, globals())
tmp = support.temp_dir("awc_options_")
series = PVDReader(FileName=support.write_sheet_series(tmp))


def read(path):
    reader = AWCReader(FileName=path, BudgetMode="Full")  # noqa: F821 (defined by LoadPlugin)
    times = reader.TimestepValues
    times = list(times) if isinstance(times, (list, tuple)) or hasattr(times, "__len__") else [times]
    steps = [support.output_at(reader, t) for t in times]
    Delete(reader)
    return times, steps


# WriteAllTimeSteps off: the step the writer is updated at (what File > Save
# Data does with the current time; pvbatch's SaveData passes no time).
one = os.path.join(tmp, "one.awc")
writer = CreateWriter(one, series, WriteAllTimeSteps=0, BitsPerVertex=24)
writer.UpdatePipeline(time=support.TIMES[3])
del writer
times, steps = read(one)
test.check(times == [support.TIMES[3]], "WriteAllTimeSteps=0 wrote times %s" % times)
x = support.positions(support.output_at(series, support.TIMES[3]))
test.check(numpy.abs(support.positions(steps[0]) - x).max() < 0.01, "WriteAllTimeSteps=0 wrote another step")

# Array selection.
chosen = os.path.join(tmp, "chosen.awc")
SaveData(chosen, proxy=series, ChooseArraysToWrite=1, PointDataArrays=["Temperature"],
         CellDataArrays=["Material"])
times, steps = read(chosen)
pd, cd = steps[0].GetPointData(), steps[0].GetCellData()
names = ([pd.GetArrayName(i) for i in range(pd.GetNumberOfArrays())],
         [cd.GetArrayName(i) for i in range(cd.GetNumberOfArrays())])
test.check(names == (["Temperature"], ["Material"]), "array selection wrote %s" % (names,))

# Frame pattern.
# Groups of B-frames (the default 8, cut short by the keyframe interval),
# the I/P chain (GroupSize 0), groups of 2.
for mode, interval, group, expected in (("I-frames only", 32, 8, "I" * 12), ("P-frames", 5, 0, "IPPPPIPPPPIP"),
                                        ("P-frames", 5, 8, "IBBBBIBBBBIP"), ("P-frames", 32, 2, "IBPBPBPBPBPP")):
    path = os.path.join(tmp, "frames.awc")
    SaveData(path, proxy=series, FrameMode=mode, KeyframeInterval=interval, GroupSize=group)
    reader = AWCReader(FileName=path)  # noqa: F821
    pattern = ""
    for t in support.TIMES:
        reader.UpdatePipeline(t)
        pattern += support.info(reader, "FrameTypeInfo")
    Delete(reader)
    test.check(pattern == expected, "%s / %d / groups of %d: frames %s, expected %s"
               % (mode, interval, group, pattern, expected))

# An error target in the writer: every step meets it at full budget.
target = 2e-3
path = os.path.join(tmp, "target.awc")
SaveData(path, proxy=series, RateMode="Relative max error", TargetError=target)
times, steps = read(path)
for k, t in enumerate(times):
    x = support.positions(support.output_at(series, t))
    y = support.positions(steps[k])
    diagonal = support.field_value(steps[k], "AWCDiagonal")
    worst = float(numpy.max(numpy.linalg.norm(x - y, axis=1)))
    test.check(worst <= target * diagonal * (1 + 1e-9), "step %d: max error %.3g > target %.3g"
               % (k, worst / diagonal, target))

# The rate the defaults choose.  Automatic without BitsPerVertex: every
# step within the RMSE target (the stored rates differ from step to step);
# with BitsPerVertex only: that fixed rate; "Bits per vertex" only: 4.
for name, settings, check in (
        ("defaults", {}, "rmse"),
        ("TargetError only", {"TargetError": 5e-3}, "rmse"),
        ("BitsPerVertex only", {"BitsPerVertex": 9}, 9.0),
        ("Bits per vertex mode only", {"RateMode": "Bits per vertex"}, 4.0)):
    path = os.path.join(tmp, "auto.awc")
    SaveData(path, proxy=series, **settings)
    reader = AWCReader(FileName=path, BudgetMode="Full")  # noqa: F821
    reader.UpdatePipelineInformation()
    top = reader.GetProperty("BitsPerVertexRangeInfo")[1]
    rates = []
    for k, t in enumerate(support.TIMES):
        step = support.output_at(reader, t)
        rates.append(support.field_value(step, "AWCBitsPerVertex"))
        if check == "rmse":
            x = support.positions(support.output_at(series, t))
            y = support.positions(step)
            rmse = float(numpy.sqrt(numpy.mean(numpy.sum((x - y) ** 2, axis=1))))
            target = settings.get("TargetError", 1e-4)
            test.check(rmse <= target * support.field_value(step, "AWCDiagonal") * (1 + 1e-6),
                       "%s: step %d RMSE %.3g above the target %g" % (name, k, rmse, target))
    if check == "rmse":
        test.check(len(set(round(r, 6) for r in rates)) > 1, "%s: every step at the same rate %s" % (name, rates))
    else:
        test.check(abs(top - check) < 0.05 and max(rates) <= check,
                   "%s: stored rates %s (slider top %s), expected a fixed %g" % (name, rates, top, check))
    Delete(reader)

# Strips, lines and vertices.  VTK numbers cells verts, lines, polys, strips:
# here 0-1 vertices, 2 a line, 3-4 quads, 5 a strip of four triangles.
MIXED = """
import vtk
points = vtk.vtkPoints()
for i in range(3):
    for j in range(2):
        points.InsertNextPoint(i, j, 0)
for i in range(3):
    for j in range(2):
        points.InsertNextPoint(i, j, 2)
output = self.GetPolyDataOutput()
output.SetPoints(points)
verts, lines, polys, strips = vtk.vtkCellArray(), vtk.vtkCellArray(), vtk.vtkCellArray(), vtk.vtkCellArray()
verts.InsertNextCell(1, (0,))
verts.InsertNextCell(1, (1,))
lines.InsertNextCell(2, (0, 1))
polys.InsertNextCell(4, (0, 2, 3, 1))
polys.InsertNextCell(4, (2, 4, 5, 3))
strips.InsertNextCell(6, (6, 7, 8, 9, 10, 11))
output.SetVerts(verts)
output.SetLines(lines)
output.SetPolys(polys)
output.SetStrips(strips)
tag = vtk.vtkIntArray()
tag.SetName("CellTag")
for c in range(6):
    tag.InsertNextValue(c)
output.GetCellData().AddArray(tag)
"""
mixed = ProgrammableSource(OutputDataSetType="vtkPolyData", Script=MIXED)
path = os.path.join(tmp, "mixed.awc")
writer = servermanager.writers.AWCWriter(Input=mixed, FileName=path)
errors = support.Errors(writer)
writer.UpdatePipeline()
test.check(not errors.errors, "mixed cells: " + errors.text())
warnings = " ".join(errors.warnings)
test.check("strip" in warnings and "line cells" in warnings, "no warning about strips / lines: " + warnings)
times, steps = read(path)
out = steps[0]
offsets, connectivity = support.cells_of(out)
sizes = list(numpy.diff(offsets))
test.check(sizes == [4, 4, 3, 3, 3, 3], "kept cells have sizes %s" % sizes)
test.check(connectivity[8:].tolist() == [6, 7, 8, 8, 7, 9, 8, 9, 10, 10, 9, 11],
           "strip triangles %s" % connectivity[8:].tolist())
tags = support.numpy_of(out.GetCellData().GetArray("CellTag")).tolist()
test.check(tags == [3, 4, 5, 5, 5, 5], "cell data does not follow the kept cells: %s" % tags)
test.log("strip warning: " + errors.warnings[0].split("AWC writer: ")[-1].strip())
del writer
for proxy in (mixed, series):
    Delete(proxy)
test.done()
