# pvbatch reader_bad_files.py <AWC plugin path>
#
# Damaged .awc files must give the reader an error (with the codec's
# reason), never a crash or a silently wrong mesh: files truncated at many
# lengths, files with one byte flipped at many places (header, static part,
# frames, index, trailer), and a file that is not .awc at all.  The reader
# factory must not offer the AWC reader for the last one.  Afterwards a
# reader on the intact file still reads every step.
import os
import random
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import awc_test_support as support  # noqa: E402

from paraview import servermanager  # noqa: E402
from paraview.simple import PVDReader, SaveData, Delete  # noqa: E402

test = support.Test("reader_bad_files")
support.load_plugin(test, globals())

tmp = support.temp_dir("awc_bad_")
source = PVDReader(FileName=support.write_sheet_series(tmp, times=support.TIMES[:6]))
good = os.path.join(tmp, "good.awc")
SaveData(good, proxy=source, BitsPerVertex=8, KeyframeInterval=3)
with open(good, "rb") as f:
    data = f.read()
times = support.TIMES[:6]


def read_all(path):
    """Reads every step of path with a fresh reader; returns (errors, number
    of steps that produced a mesh)."""
    reader = servermanager.sources.AWCReader()  # no update before the observer is in place
    errors = support.Errors(reader)
    reader.FileName = path
    reader.UpdatePipelineInformation()
    meshes = 0
    for t in times:
        reader.UpdatePipeline(t)
        out = reader.GetClientSideObject().GetOutputDataObject(0)
        if out.GetNumberOfPoints() > 0:
            test.check(out.GetNumberOfPoints() == 154 and out.GetNumberOfCells() > 0,
                       "%s: a mesh of the wrong size came out" % os.path.basename(path))
            meshes += 1
    Delete(reader)
    return errors, meshes


def damaged(name, content):
    path = os.path.join(tmp, name + ".awc")
    with open(path, "wb") as f:
        f.write(content)
    errors, meshes = read_all(path)
    test.check(errors.errors, "%s: no error reported (%d steps read)" % (name, meshes))
    test.check(all("AWC reader" in e or "Algorithm" in e for e in errors.errors),
               "%s: unexpected error: %s" % (name, errors.text()))
    return errors.errors[0].split("AWC reader: ")[-1].strip()


reasons = set()
for length in sorted({0, 7, 16, 40, len(data) // 3, len(data) // 2, len(data) - 17, len(data) - 1}):
    reasons.add(damaged("truncated_%d" % length, data[:length]).split(":")[-1].strip())

rng = random.Random(7)
# The header (magic, version, flags), then spread over the sections.
places = [0, 3, 8, 12] + sorted(rng.sample(range(16, len(data)), 24)) + [len(data) - 4]
for place in places:
    flipped = bytearray(data)
    flipped[place] ^= 0x5A
    reasons.add(damaged("flipped_%d" % place, bytes(flipped)).split(":")[-1].strip())
test.log("%d damaged files, reasons given: %s" % (8 + len(places), "; ".join(sorted(reasons))))

text = os.path.join(tmp, "text.awc")
with open(text, "w") as f:
    f.write("this is not an AWC file\n" * 10)
# CanReadFile checks the signature, so the reader factory has no reader for it.
factory = servermanager.vtkSMProxyManager.GetProxyManager().GetReaderFactory()
test.check(not factory.CanReadFile(text, servermanager.ActiveConnection.Session),
           "the reader factory offers a reader for a text file named .awc")
test.check(factory.CanReadFile(good, servermanager.ActiveConnection.Session) and
           factory.GetReaderName() == "AWCReader", "the reader factory does not offer AWCReader for .awc")
damaged("text", open(text, "rb").read())

errors, meshes = read_all(good)
test.check(not errors.errors and meshes == len(times), "the intact file no longer reads: " + errors.text())
Delete(source)
test.done()
