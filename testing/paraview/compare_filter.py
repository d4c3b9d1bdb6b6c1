# pvbatch compare_filter.py <AWC plugin path>
#
# AWC Compare on (original series, AWC reader of it): the per-point
# ErrorMagnitude array and the per-step RMSE / MaxError / KGError field
# arrays agree with an independent numpy computation, and the plot-over-time
# filters give one row per time step with those figures ("Plot Global
# Variables Over Time": the field arrays; "Plot Data Over Time": statistics
# of ErrorMagnitude), so error against time can be plotted.  The GUI's way
# (both sources selected: both on Input, in either order) gives the same
# figures; one input, or the same data twice, is an error that says so.
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import awc_test_support as support  # noqa: E402

import numpy  # noqa: E402
from paraview import servermanager  # noqa: E402
from paraview.simple import (PVDReader, SaveData, PlotDataOverTime,  # noqa: E402
                             PlotGlobalVariablesOverTime, Delete)

test = support.Test("compare_filter")
support.load_plugin(test, globals())

tmp = support.temp_dir("awc_compare_")
source = PVDReader(FileName=support.write_sheet_series(tmp))
awc = os.path.join(tmp, "sheet.awc")
SaveData(awc, proxy=source, BitsPerVertex=6, FrameMode="I-frames only")
reader = AWCReader(FileName=awc)  # noqa: F821 (defined by LoadPlugin)
compare = AWCCompare(Input=source, Decoded=reader)  # noqa: F821
errors = support.Errors(compare)

rmse_by_step, max_by_step = [], []
for k, t in enumerate(support.TIMES):
    where = "step %d" % k
    out = support.output_at(compare, t)
    x = support.positions(support.output_at(source, t))
    y = support.positions(support.output_at(reader, t))
    test.check(numpy.array_equal(support.positions(out), y), where + ": output is not the decoded mesh")
    d = numpy.linalg.norm(x - y, axis=1)
    magnitude = support.numpy_of(out.GetPointData().GetArray("ErrorMagnitude"))
    test.check(numpy.allclose(magnitude, d, rtol=1e-12, atol=0), where + ": ErrorMagnitude is wrong")
    rmse = math.sqrt(float(numpy.mean(d * d)))
    spread = numpy.linalg.norm(x - x.mean(axis=0))
    kg = 100.0 * numpy.linalg.norm(x - y) / spread
    for name, want in (("RMSE", rmse), ("MaxError", float(d.max())), ("KGError", kg)):
        got = support.field_value(out, name)
        test.check(got is not None and abs(got - want) <= 1e-9 * max(1.0, abs(want)),
                   "%s: %s = %s, numpy says %s" % (where, name, got, want))
    # The reader's own field data travels along.
    test.check(support.field_value(out, "AWCRelativeRMSEBound") is not None, where + ": reader field data lost")
    rmse_by_step.append(rmse)
    max_by_step.append(float(d.max()))
test.check(max(rmse_by_step) > 0, "no error at 6 bpv: the test compares nothing")

# Both sources on Input, as ParaView connects two selected sources: the AWC
# reader's output is the decoded one whatever the order.
for order in ((source, reader), (reader, source)):
    both = AWCCompare(Input=list(order))  # noqa: F821
    both_errors = support.Errors(both)
    names = "Input=[%s]" % ", ".join(p.GetXMLName() for p in order)
    for k in (0, 5):
        out = support.output_at(both, support.TIMES[k])
        test.check(numpy.array_equal(support.positions(out), support.positions(support.output_at(reader, support.TIMES[k]))),
                   names + ": the output is not the decoded mesh")
        got = support.field_value(out, "RMSE")
        test.check(got is not None and abs(got - rmse_by_step[k]) <= 1e-12 * rmse_by_step[k],
                   "%s step %d: RMSE %s, with Input and Decoded %s" % (names, k, got, rmse_by_step[k]))
    test.check(not both_errors.errors, names + ": " + both_errors.text())
    Delete(both)

# What cannot be compared says why (and gives no figures).
for what, proxy in (("one input", AWCCompare(Input=source)),  # noqa: F821
                    ("the reader with itself", AWCCompare(Input=reader, Decoded=reader))):  # noqa: F821
    caught = support.Errors(proxy)
    out = support.output_at(proxy, support.TIMES[1])
    test.check(caught.errors and ("same data" in caught.text() or "needs the original and the decoded" in caught.text()),
               "%s: no error saying so (%s)" % (what, caught.text()))
    test.check(support.field_value(out, "RMSE") is None, what + ": figures computed anyway")
    Delete(proxy)



def over_time(proxy):
    """The table a plot-over-time filter makes (one row per step)."""
    table = servermanager.Fetch(proxy)
    if table is not None and table.IsA("vtkMultiBlockDataSet"):
        table = table.GetBlock(0)
    test.check(table is not None and table.GetNumberOfRows() == len(support.TIMES),
               "%s gave %s rows for %d steps" % (proxy.GetXMLName(),
                                               None if table is None else table.GetNumberOfRows(),
                                               len(support.TIMES)))
    return table


def check_column(table, name, expected):
    column, times = table.GetColumnByName(name), table.GetColumnByName("Time")
    test.check(column is not None and times is not None, "no %s / Time column over time" % name)
    for k, want in enumerate(expected):
        test.check(abs(times.GetValue(k) - support.TIMES[k]) < 1e-12, "%s row %d: wrong time" % (name, k))
        test.check(abs(column.GetValue(k) - want) <= 1e-9 * max(1.0, want),
                   "%s row %d: %s over time differs from the step's" % (name, k, column.GetValue(k)))


# Leave both sources at another step than the first: a plot filter whose
# first request has no time must still compare matching steps.
source.UpdatePipeline(support.TIMES[-1])
reader.UpdatePipeline(support.TIMES[0])

# ParaView 5.11: "Plot Global Variables Over Time" draws field data against
# time (its Plot Data Over Time offers no Field Data association) ...
global_plot = PlotGlobalVariablesOverTime(Input=compare)
check_column(over_time(global_plot), "RMSE", rmse_by_step)
check_column(over_time(global_plot), "MaxError", max_by_step)
# ... and "Plot Data Over Time" gives statistics of ErrorMagnitude per step.
data_plot = PlotDataOverTime(Input=compare, OnlyReportSelectionStatistics=1)
check_column(over_time(data_plot), "max(ErrorMagnitude)", max_by_step)
test.check(not errors.errors, "compare errors: " + errors.text())
test.log("RMSE over time: " + " ".join("%.3g" % r for r in rmse_by_step))
for proxy in (data_plot, global_plot, compare, reader, source):
    Delete(proxy)
test.done()
