# pvbatch shared_roundtrip.py <AWC plugin path> <shared data dir> <sequence> <stem>
#
# A shared reference sequence (e.g. horse-gallop) with point and cell arrays
# added (static ids, a time-varying height and cell area) is written through
# SaveData and read back at several budgets.  Checked for every step: time
# values, point counts, cells and arrays exactly, positions within the error
# bounds the reader reports; then backwards playback gives the same
# positions as forward playback.  Skips (77) when the data is absent.
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import awc_test_support as support  # noqa: E402

from paraview.simple import (PVDReader, GenerateIds, Calculator, CellSize, SaveData,  # noqa: E402
                             Delete)

sequence, stem = sys.argv[3], sys.argv[4]
test = support.Test("shared_roundtrip[%s]" % stem)
support.load_plugin(test, globals())
pvd = support.shared_pvd(test, sequence, stem)

source = PVDReader(FileName=pvd)
times = list(source.TimestepValues)
ids = GenerateIds(Input=source)
height = Calculator(Input=ids, ResultArrayName="Height", Function="coordsZ")
area = CellSize(Input=height, ComputeArea=1, ComputeLength=0, ComputeVertexCount=0, ComputeVolume=0)

tmp = support.temp_dir("awc_shared_")
awc = os.path.join(tmp, stem + ".awc")
start = time.time()
SaveData(awc, proxy=area, BitsPerVertex=10, ReferenceBitsPerVertex=5)
test.log("wrote %d steps in %.1f s, %d bytes" % (len(times), time.time() - start, os.path.getsize(awc)))

reader = AWCReader(FileName=awc)  # noqa: F821 (defined by LoadPlugin)
errors = support.Errors(reader)
test.check(list(reader.TimestepValues) == times, "the reader's times differ from the series'")

originals = [support.output_at(area, t) for t in times]
ranges = support.running_ranges(originals)
test.check(originals[0].GetCellData().GetArray("Area") is not None, "no Area cell array to test with")
# Budgets on the encoder's truncation points (full, the stored 10 bpv, the
# reference 5 bpv, error targets) must meet the recorded bounds.  A bit
# budget between two points (8 bpv) is reported with the bound of the point
# below it: the codec does not promise that more bits never raise the error,
# so its ratio is logged, not checked.
for label, settings, bounded in (
        ("Full", {"BudgetMode": "Full"}, True),
        ("10 bpv (stored)", {"BudgetMode": "Bits per vertex", "BitsPerVertex": 10}, True),
        ("5 bpv (reference)", {"BudgetMode": "Bits per vertex", "BitsPerVertex": 5}, True),
        ("RMSE 2e-4", {"BudgetMode": "Relative RMSE", "TargetError": 2e-4}, True),
        ("max error 1e-3", {"BudgetMode": "Relative max error", "TargetError": 1e-3}, True),
        ("8 bpv (between)", {"BudgetMode": "Bits per vertex", "BitsPerVertex": 8}, False)):
    for key, value in settings.items():
        setattr(reader, key, value)
    worst = [0.0, 0.0]
    forward = []
    for k, t in enumerate(times):
        where = "%s, step %d" % (label, k)
        got = support.output_at(reader, t)
        expected = originals[k]
        test.check(got.GetNumberOfPoints() == expected.GetNumberOfPoints(), where + ": point count differs")
        test.check(got.GetNumberOfCells() == expected.GetNumberOfCells(), where + ": cell count differs")
        eo, ec = support.cells_of(expected)
        go, gc = support.cells_of(got)
        test.check((eo == go).all() and (ec == gc).all(), where + ": cells differ")
        support.same_arrays(test, where, expected, got, ranges[k])
        test.check(support.field_value(got, "AWCDrift") == 0, where + ": drift at or above the reference budget")
        ratios = support.check_within_bounds(test, where, expected, got, slack=1e-3 if bounded else 1e9)
        worst = [max(worst[0], ratios[0]), max(worst[1], ratios[1])]
        forward.append(support.positions(got))
    # Backwards: every step from the far end must match forward playback.
    for k in reversed(range(len(times))):
        back = support.positions(support.output_at(reader, times[k]))
        test.check((back == forward[k]).all(), "%s: step %d backwards differs from forwards" % (label, k))
    test.log("%-18s worst error / recorded bound: RMSE %.3f, max %.3f%s"
             % (label, worst[0], worst[1], "" if bounded else " (not checked)"))

test.check(not errors.errors, "reader errors: " + errors.text())
for proxy in (reader, area, height, ids, source):
    Delete(proxy)
test.done()
