# pvbatch reader_random_access.py <AWC plugin path>
#
# The reader keeps one decoder (and its reference chain) between requests.
# Whatever order the steps are asked in -- backwards, at random, the same
# step twice, with budget changes in between -- every step must come out
# exactly (bit for bit) as in plain forward playback at the same budget.
# P-frames with a short keyframe interval make the chain matter; one budget
# is below the reference budget, so the drifting chain is covered too.
import os
import random
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import awc_test_support as support  # noqa: E402

from paraview.simple import PVDReader, SaveData, Delete  # noqa: E402

test = support.Test("reader_random_access")
support.load_plugin(test, globals())

tmp = support.temp_dir("awc_random_")
source = PVDReader(FileName=support.write_sheet_series(tmp))
awc = os.path.join(tmp, "sheet.awc")
SaveData(awc, proxy=source, BitsPerVertex=16, ReferenceBitsPerVertex=8, KeyframeInterval=4)
times = support.TIMES

BUDGETS = {"full": {"BudgetMode": "Full"},
           "10 bpv": {"BudgetMode": "Bits per vertex", "BitsPerVertex": 10},
           "3 bpv (drifts)": {"BudgetMode": "Bits per vertex", "BitsPerVertex": 3},
           "KG 0.5%": {"BudgetMode": "KG error", "TargetError": 0.5}}


def apply(reader, budget):
    for key, value in BUDGETS[budget].items():
        setattr(reader, key, value)


def frame(reader, k):
    got = support.output_at(reader, times[k])
    test.check(got.GetInformation().Get(got.DATA_TIME_STEP()) == times[k], "asked for step %d, got another" % k)
    return support.positions(got), support.field_value(got, "AWCDrift")


# Forward playback with a fresh reader per budget is the reference.
expected = {}
for budget in BUDGETS:
    reader = AWCReader(FileName=awc)  # noqa: F821 (defined by LoadPlugin)
    apply(reader, budget)
    expected[budget] = [frame(reader, k) for k in range(len(times))]
    Delete(reader)
test.check(any(d for _, d in expected["3 bpv (drifts)"]), "the low budget did not drift; test is void")

reader = AWCReader(FileName=awc)  # noqa: F821
errors = support.Errors(reader)
rng = random.Random(4)
orders = {"backwards": list(reversed(range(len(times)))),
          "random": [rng.randrange(len(times)) for _ in range(3 * len(times))],
          "repeats": [5, 5, 6, 6, 2, 2, 11, 0, 0]}
checked = 0
for budget in BUDGETS:
    for name, order in orders.items():
        apply(reader, budget)
        for k in order:
            positions, drift = frame(reader, k)
            want, want_drift = expected[budget][k]
            test.check((positions == want).all() and drift == want_drift,
                       "%s, %s order: step %d differs from forward playback" % (budget, name, k))
            checked += 1
# Budget changes between single steps.
for _ in range(40):
    budget = rng.choice(list(BUDGETS))
    k = rng.randrange(len(times))
    apply(reader, budget)
    positions, drift = frame(reader, k)
    test.check((positions == expected[budget][k][0]).all(),
               "after a budget change to %s: step %d differs" % (budget, k))
    checked += 1

test.check(not errors.errors, "reader errors: " + errors.text())
test.log("%d out-of-order requests matched forward playback" % checked)
Delete(reader)
Delete(source)
test.done()
