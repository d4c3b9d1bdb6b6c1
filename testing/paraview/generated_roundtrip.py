# pvbatch generated_roundtrip.py <AWC plugin path>
#
# A series this test makes itself (quads, triangles, a pentagon; static and
# time-varying point and cell arrays; uneven times) goes through File > Save
# Data's path (SaveData -> AWCWriter) and back through the AWC reader at
# several budgets.  Checked: time values, point counts, cells and every
# array exactly; positions within the error bounds the reader reports; no
# drift at or above the reference budget, drift flagged below it (AWCDrift,
# the Drift information property, one warning for the file however many
# budgets drift); no bound (0 bits) is NaN; the slider's range is the
# stored rate rounded up and its top reads everything; the reader factory
# picks the AWC reader for .awc; the field data is the plotted figures only;
# points come back in the input's precision (float32 or double).
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import awc_test_support as support  # noqa: E402

from paraview.simple import OpenDataFile, PVDReader, SaveData, Delete  # noqa: E402

test = support.Test("generated_roundtrip")
support.load_plugin(test, globals())

tmp = support.temp_dir("awc_generated_")
pvd = support.write_sheet_series(tmp)
original = PVDReader(FileName=pvd)
test.check(list(original.TimestepValues) == support.TIMES, "the .pvd series has the wrong times")

awc = os.path.join(tmp, "sheet.awc")
SaveData(awc, proxy=original, BitsPerVertex=24, ReferenceBitsPerVertex=6, KeyframeInterval=5)
test.check(os.path.isfile(awc), "SaveData wrote no %s" % awc)
test.log("%d bytes for %d steps" % (os.path.getsize(awc), len(support.TIMES)))

# The reader factory must recognise the file (ReaderFactory hint + CanReadFile).
reader = OpenDataFile(awc)
test.check(reader is not None and reader.GetXMLName() == "AWCReader",
           "OpenDataFile did not choose the AWC reader")
test.check(list(reader.TimestepValues) == support.TIMES,
           "reader times %s != %s" % (list(reader.TimestepValues), support.TIMES))
bpv_range = list(reader.GetProperty("BitsPerVertexRangeInfo"))
test.check(bpv_range == [0, 24], "BitsPerVertexRangeInfo %s, expected [0, 24] (24 bpv rounded up)" % bpv_range)
test.check(abs(reader.BitsPerVertex - bpv_range[1]) < 1e-9,
           "the BitsPerVertex slider does not start at the file's maximum")
errors = support.Errors(reader)

originals = [support.output_at(original, t) for t in support.TIMES]
ranges = support.running_ranges(originals)
# The reference budget as Drift writes it (rounded up: 5.98 stored for 6).
reference = reader.GetProperty("ReferenceBitsPerVertexInfo")[0]
test.check(5.9 < reference <= 6, "ReferenceBitsPerVertexInfo %s for 6" % reference)
REFERENCE = "%.3g" % (math.ceil(reference * 100 - 1e-9) / 100)

# What a user plots against time (the rest is in the reader's properties).
FIELD_DATA = ["AWCBitsPerVertex", "AWCDiagonal", "AWCRelativeRMSEBound", "AWCRelativeMaxErrorBound",
              "AWCKGErrorBound", "AWCDrift", "AWCArrayMaxErrorBound", "AWCArrayDrift"]
# A truncation point: the cut two steps of 46341/2^16 below the stored 24
# bits per vertex (FORMAT.md, the truncation series), in bits per vertex
# (12 bpv itself is a byte above it, where the recorded figures are the
# point's: an estimate, which more bytes nearly always but not provably
# improve on).
points = originals[0].GetNumberOfPoints()
cut = (24 * points) // 8
for _ in range(2):
    cut = (cut * 46341) >> 16
TABLE_BPV = (cut + 0.5) * 8.0 / points  # the reader takes floor(bpv x points / 8) bytes
BETWEEN_POINTS = ("3 bpv (drifts)", "2 bpv (drifts)")
budgets = [("Full", {"BudgetMode": "Full"}, False),
           ("12 bpv (table point)", {"BudgetMode": "Bits per vertex", "BitsPerVertex": TABLE_BPV}, False),
           ("6 bpv (reference)", {"BudgetMode": "Bits per vertex", "BitsPerVertex": 6}, False),
           ("RMSE 1e-3", {"BudgetMode": "Relative RMSE", "TargetError": 1e-3}, False),
           ("3 bpv (drifts)", {"BudgetMode": "Bits per vertex", "BitsPerVertex": 3}, True),
           ("2 bpv (drifts)", {"BudgetMode": "Bits per vertex", "BitsPerVertex": 2}, True)]
full_steps = []
# The Drift line follows the budget (B the reference rounded up).
STATUS = {"Full": "no (full budget)", "12 bpv (table point)": "no (drifts below %s bpv)" % REFERENCE,
          "6 bpv (reference)": "no (drifts below %s bpv)" % REFERENCE, "RMSE 1e-3": "per step (AWCDrift)",
          "3 bpv (drifts)": "yes (below %s bpv)" % REFERENCE, "2 bpv (drifts)": "yes (below %s bpv)" % REFERENCE}
for label, settings, drifts in budgets:
    for key, value in settings.items():
        setattr(reader, key, value)
    worst = [0.0, 0.0]
    any_drift = False
    for k, t in enumerate(support.TIMES):
        where = "%s, step %d" % (label, k)
        got = support.output_at(reader, t)
        expected = originals[k]
        test.check(got.GetInformation().Get(got.DATA_TIME_STEP()) == t, where + ": DATA_TIME_STEP not stamped")
        test.check(sorted(support.field_names(got)) == sorted(FIELD_DATA),
                   where + ": field data %s, expected %s" % (support.field_names(got), FIELD_DATA))
        test.check(got.GetNumberOfPoints() == expected.GetNumberOfPoints(), where + ": point count differs")
        eo, ec = support.cells_of(expected)
        go, gc = support.cells_of(got)
        test.check((eo == go).all() and (ec == gc).all(), where + ": cells differ")
        support.same_arrays(test, where, expected, got, ranges[k])
        drift = support.field_value(got, "AWCDrift") == 1
        status = support.info(reader, "DriftInfo")
        test.check(status == STATUS[label], where + ": Drift says %r, expected %r" % (status, STATUS[label]))
        any_drift |= drift
        if not drift:
            # Exact where the figures are a truncation point's own (the full
            # budget, a table point, the reference cut, an error target);
            # between two points they are the lower point's, an estimate
            # (docs/DESIGN.md, "Reported error bounds": up to 1.25x in max
            # error on such small cloths).
            exact = label not in BETWEEN_POINTS
            ratios = support.check_within_bounds(test, where, expected, got, slack=1e-3 if exact else 0.3)
            worst = [max(worst[0], ratios[0]), max(worst[1], ratios[1])]
        if label == "Full":
            full_steps.append(got)
    test.check(any_drift == drifts, "%s: drift %s, expected %s" % (label, any_drift, drifts))
    test.log("%-18s worst error / recorded bound: RMSE %.3f, max %.3f (drift: %s)"
             % (label, worst[0], worst[1], any_drift))

# The slider's top (its start) reads everything stored.
reader.BudgetMode = "Bits per vertex"
reader.BitsPerVertex = bpv_range[1]
for k, t in enumerate(support.TIMES):
    got = support.output_at(reader, t)
    test.check((support.positions(got) == support.positions(full_steps[k])).all() and
               support.field_value(got, "AWCBitsPerVertex") == support.field_value(full_steps[k], "AWCBitsPerVertex"),
               "step %d: the slider's top %g reads less than Full" % (k, bpv_range[1]))

# 0 bits: no geometry read, no bound (NaN, not infinity: ParaView shows a
# lone infinity as the range [1e+299, inf]).
reader.BitsPerVertex = 0
got = support.output_at(reader, support.TIMES[0])
for name in ("AWCRelativeRMSEBound", "AWCRelativeMaxErrorBound", "AWCKGErrorBound"):
    test.check(math.isnan(support.field_value(got, name)), "0 bpv: %s = %s, expected NaN"
               % (name, support.field_value(got, name)))

test.check(not errors.errors, "reader errors: " + errors.text())
drift_warnings = [w for w in errors.warnings if "drift" in w]
test.check(len(drift_warnings) == 1, "%d drift warnings for two drifting budgets (and 0 bpv), expected one per file:\n%s"
           % (len(drift_warnings), "\n".join(drift_warnings)))
# Points in the input's precision: the sheet's are float32; a double series
# stays double.
test.check(support.output_at(reader, support.TIMES[0]).GetPoints().GetDataType() == 10,
           "float32 input read back as VTK type %d" % support.output_at(reader, support.TIMES[0]).GetPoints().GetDataType())
double_pvd = support.write_sheet_series(os.path.join(tmp, "double"), double_points=True)
double_series = PVDReader(FileName=double_pvd)
double_awc = os.path.join(tmp, "double.awc")
SaveData(double_awc, proxy=double_series)
double_reader = OpenDataFile(double_awc)
kind = support.output_at(double_reader, support.TIMES[0]).GetPoints().GetDataType()
test.check(kind == 11, "double input read back as VTK type %d" % kind)
Delete(double_reader)
Delete(double_series)

Delete(reader)
Delete(original)
test.done()

