# python3 vtk_python.py   (PYTHONPATH holding build/python, i.e. awc_vtk)
#
# Plain VTK Python, no ParaView proxies: vtkAWCWriter loops over the time
# steps of a Python time-aware source (VTKPythonAlgorithmBase publishing
# TIME_STEPS) and vtkAWCReader reads them back.  Checked: the properties are
# reachable from Python, time values, cells and arrays exactly, positions
# within the bounds at full budget, and the comparison filter on two inputs.
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import awc_test_support as support  # noqa: E402

from vtkmodules.util.vtkAlgorithm import VTKPythonAlgorithmBase  # noqa: E402
from vtkmodules.vtkCommonDataModel import vtkPolyData  # noqa: E402
from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as sddp  # noqa: E402

test = support.Test("vtk_python")
try:
    from awc_vtk import vtkAWCCompareFilter, vtkAWCReader, vtkAWCWriter
except ImportError as e:
    test.fail("cannot import awc_vtk (is build/python on PYTHONPATH?): %s" % e)


# The proxies' XML defaults are the VTK classes', which come from the
# codec's awc::EncoderOptions{} and awc::Decoder: one set of defaults,
# whichever layer a user starts from (ParaView pushes the XML values onto
# the object).
import xml.etree.ElementTree as ET  # noqa: E402


def check_xml_defaults(xml_name, fresh, least, exempt=()):
    xml_path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "plugin", xml_name)
    checked = 0
    for prop in ET.parse(xml_path).getroot().iter():
        command, default = prop.get("command"), prop.get("default_values")
        if default is None or command is None or not command.startswith("Set") or prop.get("information_only"):
            continue
        if prop.get("name") in exempt:
            continue
        getter = getattr(fresh, "Get" + command[3:], None)
        if getter is None or isinstance(getter(), str) or getter() is None:
            continue
        test.check(float(default) == float(getter()), "%s property %s: XML default %s, %s default %r"
                   % (xml_name, prop.get("name"), default, type(fresh).__name__, getter()))
        checked += 1
    test.check(checked >= least, "only %d %s defaults compared" % (checked, xml_name))


check_xml_defaults("AWCWriter.xml", vtkAWCWriter(), 10)
# The GUI opens a file with the bit-budget slider (BudgetMode 1, at the top
# of the file's range: BitsPerVertex 0 given at creation); the VTK class
# and pvbatch read the full budget (checked below).
check_xml_defaults("AWCReader.xml", vtkAWCReader(), 3, exempt=("BudgetMode", "BitsPerVertex"))


class SheetSource(VTKPythonAlgorithmBase):
    """The generated sheet, one step per requested time."""

    def __init__(self):
        VTKPythonAlgorithmBase.__init__(self, nInputPorts=0, nOutputPorts=1, outputType="vtkPolyData")
        self.requests = []

    def RequestInformation(self, request, inInfo, outInfo):
        info = outInfo.GetInformationObject(0)
        info.Set(sddp.TIME_STEPS(), support.TIMES, len(support.TIMES))
        info.Set(sddp.TIME_RANGE(), [support.TIMES[0], support.TIMES[-1]], 2)
        return 1

    def RequestData(self, request, inInfo, outInfo):
        info = outInfo.GetInformationObject(0)
        t = info.Get(sddp.UPDATE_TIME_STEP()) if info.Has(sddp.UPDATE_TIME_STEP()) else 0.0
        self.requests.append(t)
        output = vtkPolyData.GetData(outInfo)
        output.ShallowCopy(support.sheet_step(t))
        output.GetInformation().Set(output.DATA_TIME_STEP(), t)
        return 1


tmp = support.temp_dir("awc_vtkpy_")
path = os.path.join(tmp, "sheet.awc")
source = SheetSource()
writer = vtkAWCWriter()
writer.SetInputConnection(source.GetOutputPort())
writer.SetFileName(path)
writer.SetBitsPerVertex(20)
writer.SetKeyframeInterval(6)
writer.SetReferenceBitsPerVertex(5)
test.check(writer.GetWriteAllTimeSteps(), "WriteAllTimeSteps is not on by default")
test.check(writer.Write() == 1, "Write() failed")
test.check(source.requests == support.TIMES, "the writer asked for times %s" % source.requests)
test.check(writer.GetNumberOfWrittenFrames() == len(support.TIMES) and
           writer.GetWrittenFileBytes() == os.path.getsize(path), "written frames / bytes are wrong")
pieces = (writer.GetWrittenCellBytes(), writer.GetWrittenParametricFrameBytes(), writer.GetWrittenHierarchyBytes())
test.check(min(pieces) > 0 and sum(pieces) < writer.GetWrittenStaticBytes() < writer.GetWrittenFileBytes(),
           "static part %d bytes, pieces %s" % (writer.GetWrittenStaticBytes(), pieces))

reader = vtkAWCReader()
test.check(reader.CanReadFile(path) == 1, "CanReadFile refuses the file")
reader.SetFileName(path)
reader.UpdateInformation()
times = reader.GetOutputInformation(0).Get(sddp.TIME_STEPS())
test.check(list(times) == support.TIMES, "TIME_STEPS %s" % (times,))
test.check(reader.GetNumberOfTimeSteps() == len(support.TIMES), "NumberOfTimeSteps")
test.check(abs(reader.GetBitsPerVertexRange()[1] - 20) < 0.1, "range %s" % (reader.GetBitsPerVertexRange(),))
test.check(abs(reader.GetReferenceBitsPerVertex() - 5) < 0.1, "reference %s" % reader.GetReferenceBitsPerVertex())
test.check(reader.GetBudgetMode() == vtkAWCReader.FULL, "the VTK class does not default to the full budget")

# The first step builds the static part: ParaView's progress bar follows
# its stages (more than VTK's own 0 and 1), in order, with their names.
fresh = vtkAWCReader()
fresh.SetFileName(path)
progress = []
fresh.AddObserver("ProgressEvent", lambda obj, event: progress.append((obj.GetProgress(), obj.GetProgressText())))
fresh.UpdateTimeStep(support.TIMES[0])
inner = [p for p, _ in progress if 0.0 < p < 1.0]
test.check(len(inner) >= 3, "the first step reported progress %s" % (progress,))
test.check(all(a[0] <= b[0] for a, b in zip(progress, progress[1:])), "progress went backwards: %s" % (progress,))
test.check(any(t and t.startswith("AWC start-up: ") for _, t in progress), "no stage named: %s" % (progress,))
progress.clear()
fresh.UpdateTimeStep(support.TIMES[1])
test.check(not [p for p, _ in progress if 0.0 < p < 1.0], "a later step reported a start-up: %s" % (progress,))

compare = vtkAWCCompareFilter()
compare.SetInputConnection(0, source.GetOutputPort())
compare.SetInputConnection(1, reader.GetOutputPort())
ranges = support.running_ranges([support.sheet_step(u) for u in support.TIMES])
for k in reversed(range(len(support.TIMES))):
    t = support.TIMES[k]
    compare.UpdateTimeStep(t)
    got = reader.GetOutput()
    expected = support.sheet_step(t)
    test.check(got.GetInformation().Get(got.DATA_TIME_STEP()) == t, "step %d: DATA_TIME_STEP" % k)
    eo, ec = support.cells_of(expected)
    go, gc = support.cells_of(got)
    test.check((eo == go).all() and (ec == gc).all(), "step %d: cells differ" % k)
    support.same_arrays(test, "step %d" % k, expected, got, ranges[k])
    support.check_within_bounds(test, "step %d" % k, expected, got)
    rmse = compare.GetOutput().GetFieldData().GetArray("RMSE").GetValue(0)
    bound = support.field_value(got, "AWCRelativeRMSEBound") * support.field_value(got, "AWCDiagonal")
    test.check(rmse <= bound * 1.001, "step %d: compare RMSE %g above the bound %g" % (k, rmse, bound))

# Times outside the run clamp to its ends (-inf used to give the last
# step); NaN is an error that names the file, never a step.
for requested, k in ((float("-inf"), 0), (-1e300, 0), (float("inf"), -1), (1e300, -1)):
    reader.UpdateTimeStep(requested)
    got = reader.GetOutput().GetInformation().Get(vtkPolyData.DATA_TIME_STEP())
    test.check(got == support.TIMES[k], "time %r gave step time %r, expected %r" % (requested, got, support.TIMES[k]))
nan_errors = []
observer = reader.AddObserver("ErrorEvent", lambda obj, event: nan_errors.append(event))
test.check(not reader.UpdateTimeStep(float("nan")), "a NaN time was accepted")
test.check(nan_errors, "a NaN time gave no error")
reader.RemoveObserver(observer)

reader.SetBudgetMode(vtkAWCReader.BITS_PER_VERTEX)
reader.SetBitsPerVertex(5)
reader.UpdateTimeStep(support.TIMES[7])
test.check(support.field_value(reader.GetOutput(), "AWCDrift") == 0, "drift at the reference budget")
test.done()
