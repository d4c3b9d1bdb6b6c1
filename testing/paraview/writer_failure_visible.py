# pvbatch writer_failure_visible.py <AWC plugin path> <pvbatch>
#
# A pvbatch user must be able to tell that a write failed, and read why in
# one line:
#  1. SaveData() of a series the writer refuses prints one error line (no
#     vtkInformation dump of the pipeline request) and the script goes on;
#  2. the documented check -- CreateWriter, UpdatePipeline,
#     UpdatePropertyInformation, the ErrorMessage property -- gives the
#     reason after a failed write and "" after a good one.
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import awc_test_support as support  # noqa: E402

LINES = """
import vtk
points = vtk.vtkPoints()
for p in ((0, 0, 0), (1, 0, 0), (1, 1, 0)):
    points.InsertNextPoint(p)
lines = vtk.vtkCellArray()
lines.InsertNextCell(2)
lines.InsertCellPoint(0)
lines.InsertCellPoint(1)
out = self.GetPolyDataOutput()
out.SetPoints(points)
out.SetLines(lines)
"""

if len(sys.argv) > 2 and sys.argv[2] == "--child":
    # What a user's script does: SaveData and carry on.
    from paraview.simple import LoadPlugin, ProgrammableSource, SaveData
    LoadPlugin(sys.argv[1], remote=False, ns=globals())
    source = ProgrammableSource(OutputDataSetType="vtkPolyData", Script=LINES)
    SaveData(sys.argv[3], proxy=source)
    print("SCRIPT WENT ON")
    sys.exit(0)

test = support.Test("writer_failure_visible")
support.load_plugin(test, globals())
if len(sys.argv) < 3:
    test.fail("usage: pvbatch writer_failure_visible.py <plugin> <pvbatch>")
tmp = support.temp_dir("awc_failure_")

# 1. The output of a failed SaveData.
target = os.path.join(tmp, "lines.awc")
child = subprocess.run([sys.argv[2], os.path.abspath(__file__), sys.argv[1], "--child", target],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=240)
output = child.stdout.decode("utf-8", "replace")
test.log("SaveData output:\n" + output.strip())
test.check(child.returncode == 0 and "SCRIPT WENT ON" in output, "the script did not go on after SaveData")
lines = [line for line in output.splitlines() if "AWC writer:" in line]
test.check(len(lines) == 1, "expected one error line, got %d" % len(lines))
test.check(lines and "time step 0" in lines[0] and target in lines[0], "the error line does not name the file and step")
test.check("vtkInformation" not in output and "returned failure" not in output,
           "the pipeline request was dumped after the error")
test.check(not os.path.exists(target), "a refused write left a file")

# 2. The documented check.
from paraview.simple import CreateWriter, Delete, PVDReader, ProgrammableSource  # noqa: E402


def write(path, source):
    writer = CreateWriter(path, source)
    errors = support.Errors(writer)  # keeps the expected error off the log
    writer.UpdatePipeline()
    writer.UpdatePropertyInformation()
    message = writer.GetPropertyValue("ErrorMessage")
    Delete(writer)
    return message, errors


bad = ProgrammableSource(OutputDataSetType="vtkPolyData", Script=LINES)
message, errors = write(os.path.join(tmp, "bad.awc"), bad)
test.log("ErrorMessage after a refused write: %r" % message)
test.check(message and "time step 0" in message and "\n" not in message,
           "ErrorMessage does not give the reason in one line")

times = support.TIMES[:4]
cells = support.sheet_cells()
good = PVDReader(FileName=support.write_pvd(tmp, "good", [support.sheet_step(t, cells) for t in times], times))
message, errors = write(os.path.join(tmp, "good.awc"), good)
test.check(message == "", "ErrorMessage after a good write: %r" % message)
test.check(os.path.exists(os.path.join(tmp, "good.awc")), "the good write left no file")
test.check(not errors.errors, "errors on a good write: %s" % errors.text())
test.done()
