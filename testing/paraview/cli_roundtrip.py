# pvbatch cli_roundtrip.py <AWC plugin path> <awc program>
#
# The `awc` command line: --help documents every option it accepts; encode
# -> info -> decode round-trips a generated series (the decoded .pvd has the
# original times, cells and arrays, and the same positions as the AWC reader
# at that budget); bad input fails with status 1 and a message, bad usage
# with status 2.  Also checks that the writer properties Anisotropic and
# ParametricBits, set through SaveData, reach the file (awc info shows them).
import os
import re
import json
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import awc_test_support as support  # noqa: E402

import numpy  # noqa: E402
from paraview.simple import PVDReader, SaveData, Delete  # noqa: E402

test = support.Test("cli_roundtrip")
support.load_plugin(test, globals())
test.check(len(sys.argv) > 2 and os.access(sys.argv[2], os.X_OK), "usage: ... <awc program>")
awc = sys.argv[2]


def run(*args, status=0):
    done = subprocess.run([awc] + list(args), capture_output=True, text=True)
    test.check(done.returncode == status, "awc %s: status %d, expected %d\n%s%s"
               % (" ".join(args), done.returncode, status, done.stdout, done.stderr))
    return done.stdout + done.stderr


# --help: every option a command parses is documented (the parser's option
# names are the quoted "--..." strings of its source file, checked here
# against the help text).
source_dir = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools", "awc")
run("--help")
for command, source in (("encode", "EncodeCommand.cxx"), ("decode", "DecodeCommand.cxx"),
                        ("info", "InfoCommand.cxx")):
    text = run(command, "--help")
    with open(os.path.join(source_dir, source)) as f:
        parsed = set(re.findall(r'a == "(--?[a-z-]+)"', f.read()))
    test.check(parsed, "found no options in " + source)
    missing = [o for o in parsed if o not in text]
    test.check(not missing, "awc %s --help does not document %s" % (command, missing))
run(status=2)
run("frobnicate", status=2)
run("encode", "only-one-argument", status=2)
run("decode", "x.awc", "out", "--bpv", "many", status=2)

tmp = support.temp_dir("awc_cli_")
pvd = support.write_sheet_series(tmp)
out = os.path.join(tmp, "sheet.awc")
text = run("encode", pvd, out, "--bpv", "12", "--keyframe-interval", "4", "--reference-bpv", "6")
test.check("12 frames" in text, "encode summary: " + text)
# The summary's static part: its pieces within it, and the STAT sections
# that awc info reads from the file (an independent count).
pieces = re.search(r"(\d+) bytes\n\s+static part (\d+) bytes: cells (\d+), parametric frame (\d+), hierarchy (\d+)", text)
test.check(pieces, "encode summary has no static part line:\n" + text)
if pieces:
    file_bytes, static, cells, frame, hierarchy = (int(g) for g in pieces.groups())
    test.check(file_bytes == os.path.getsize(out), "summary %d bytes, file %d" % (file_bytes, os.path.getsize(out)))
    test.check(0 < cells and 0 < frame and 0 < hierarchy and cells + frame + hierarchy < static < file_bytes,
               "static part pieces: " + text)
    as_json = json.loads(run("info", out, "--json"))
    test.check(static == sum(s["staticBytes"] for s in as_json["segments"]),
               "summary static part %d, awc info's STATs %s" % (static, [s["staticBytes"] for s in as_json["segments"]]))
    # The pieces as awc info reads them from the file's length prefixes.
    parts = [sum(s[k] for s in as_json["segments"])
             for k in ("connectivityBytes", "parametricGeometryBytes", "hierarchyBytes")]
    test.check(parts == [cells, frame, hierarchy], "awc info's static pieces %s, the summary's %s"
               % (parts, [cells, frame, hierarchy]))
    layout = re.search(r"layout +static part (\d+) bytes .*index (\d+) .*geometry streams (\d+) .*arrays (\d+) "
                       r".*the rest (\d+)", run("info", out, "--no-frames"))
    # The rest is the headers, HEAD and the sections' tags and CRCs: 16
    # bytes a section (12 frames, HEAD, STAT, INDX), the file's header and
    # trailer, HEAD's options and field table.
    test.check(layout and int(layout.group(1)) == static and sum(int(g) for g in layout.groups()) == file_bytes
               and int(layout.group(5)) < 16 * 15 + 1024,
               "awc info's layout line does not add up to the file: %s" % (layout.group(0) if layout else None))
info = run("info", out, "--bounds")
for fragment in ("frames         12", "points         154", "12 bits per vertex", "keyframe interval 4",
                 "Temperature", "Material"):
    test.check(fragment in info, "awc info lacks '%s':\n%s" % (fragment, info))
test.check(len([line for line in info.splitlines() if re.match(r"\s+\d+\s+\S+\s+[IPB]\s", line)]) == 12,
           "awc info has no 12-row frame table:\n" + info)

decoded_dir = os.path.join(tmp, "decoded")
run("decode", out, decoded_dir, "--bpv", "8")
decoded = PVDReader(FileName=os.path.join(decoded_dir, "sheet.pvd"))
test.check(list(decoded.TimestepValues) == support.TIMES, "decoded .pvd times %s" % list(decoded.TimestepValues))
original = PVDReader(FileName=pvd)
reader = AWCReader(FileName=out, BudgetMode="Bits per vertex", BitsPerVertex=8)  # noqa: F821
ranges = support.running_ranges([support.output_at(original, u) for u in support.TIMES])
for k, t in enumerate(support.TIMES):
    where = "decoded step %d" % k
    got, want = support.output_at(decoded, t), support.output_at(original, t)
    eo, ec = support.cells_of(want)
    go, gc = support.cells_of(got)
    test.check((eo == go).all() and (ec == gc).all(), where + ": cells differ")
    support.same_arrays(test, where, want, got, ranges[k])
    # The sheet's points are float32: `awc decode` writes float32 too.
    test.check(got.GetPoints().GetDataType() == want.GetPoints().GetDataType() == 10,
               where + ": points decoded as VTK type %d, input %d (10: float)"
               % (got.GetPoints().GetDataType(), want.GetPoints().GetDataType()))
    test.check(numpy.array_equal(support.positions(got), support.positions(support.output_at(reader, t))),
               where + ": positions differ from the AWC reader's at 8 bpv")
Delete(reader)

# Failures: a missing file, a changing mesh with --refuse-changing-mesh
# (by default it starts a segment: changing_mesh.py).
text = run("info", os.path.join(tmp, "missing.awc"), status=1)
test.check("missing.awc" in text, "no file name in: " + text)
times = support.TIMES[:5]
cells = support.sheet_cells()
bad = support.write_pvd(tmp, "bad", [support.sheet_step(t, cells if k < 3 else cells[2:])
                                     for k, t in enumerate(times)], times)
text = run("encode", bad, os.path.join(tmp, "bad.awc"), "--refuse-changing-mesh", status=1)
test.check("connectivity changes at time step 3" in text, "encode of a changing mesh said: " + text)
test.check(not os.path.exists(os.path.join(tmp, "bad.awc")), "a refused encode left a file")

# Inputs that are not regular files are refused by name at once (a FIFO
# used to block info and decode forever), as is a directory.
fifo = os.path.join(tmp, "pipe.awc")
os.mkfifo(fifo)
for command in (["info", fifo], ["decode", fifo, os.path.join(tmp, "from_fifo")]):
    try:
        done = subprocess.run([awc] + command, capture_output=True, text=True, timeout=60)
    except subprocess.TimeoutExpired:
        test.fail("awc %s blocked on a FIFO" % command[0])
    test.check(done.returncode == 1 and "a FIFO" in done.stderr, "awc %s on a FIFO said: %s" % (command[0], done.stderr))
text = run("info", tmp, status=1)
test.check("a directory" in text, "awc info on a directory said: " + text)

# Numbers out of range are refused with the value, never wrapped.
text = run("encode", pvd, os.path.join(tmp, "wrap.awc"), "--keyframe-interval", "4294967297", status=2)
test.check("4294967297" in text and "out of range" in text, "--keyframe-interval 4294967297 said: " + text)
test.check(not os.path.exists(os.path.join(tmp, "wrap.awc")), "a refused encode left a file")
text = run("encode", pvd, os.path.join(tmp, "wrap.awc"), "--scale-exponent", "0", status=2)
test.check("--scale-exponent needs a number in (0, 1], got 0" in text, "--scale-exponent 0 said: " + text)
test.check(not os.path.exists(os.path.join(tmp, "wrap.awc")), "a refused encode left a file")
# A huge budget reads everything (it used to overflow to 0 bits per vertex).
huge_dir = os.path.join(tmp, "huge")
run("decode", out, huge_dir, "--bpv", "2e16", "-q")
full_dir = os.path.join(tmp, "full")
run("decode", out, full_dir, "-q")


def points_of(path):
    import vtk
    from vtk.util.numpy_support import vtk_to_numpy
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    return vtk_to_numpy(r.GetOutput().GetPoints().GetData())


frames = [n for n in sorted(os.listdir(full_dir)) if n.endswith(".vtp")]
test.check(frames, "no frames decoded")
for name in frames:
    test.check((points_of(os.path.join(full_dir, name)) == points_of(os.path.join(huge_dir, name))).all(),
               name + ": --bpv 2e16 does not decode everything")

# A killed decode's staging folder (its process is gone) is removed by the
# next decode; a live one's is left alone.
child = subprocess.Popen(["true"])
child.wait()
stale = os.path.join(tmp, "staged.partial.%d" % child.pid)
live = os.path.join(tmp, "staged.partial.1")
for folder in (stale, live):
    os.makedirs(folder)
    open(os.path.join(folder, "x_0000.vtp"), "w").close()
run("decode", out, os.path.join(tmp, "staged"), "-q")
test.check(not os.path.exists(stale), "a killed decode's staging folder was left")
test.check(os.path.exists(live), "a live decode's staging folder was removed")

# A series whose .pvd names a missing .vtp: reported as missing.
gappy = support.write_pvd(tmp, "gappy", [support.sheet_step(t, cells) for t in times], times)
os.remove(os.path.join(tmp, "gappy_0002.vtp"))
text = run("encode", gappy, os.path.join(tmp, "gappy.awc"), status=1)
test.check("gappy_0002.vtp is missing" in text and "data set 2" in text, "a missing .vtp was reported as: " + text)

# Writer properties through SaveData, read back by awc info.
iso = os.path.join(tmp, "iso.awc")
SaveData(iso, proxy=original, Anisotropic=0, ParametricBits=12, FrameMode="I-frames only", DetailScaleExponent=0.5)
info = run("info", iso, "--no-frames")
test.check("isotropic, parametric bits 12, detail scale (area ratio)^0.5" in info and "I-frames only" in info,
           "SaveData options not in the file:\n" + info)
# The command line's exponent reaches the file too.
run("encode", pvd, os.path.join(tmp, "exponent.awc"), "--scale-exponent", "0.6", "-q")
info = run("info", os.path.join(tmp, "exponent.awc"), "--no-frames")
test.check("detail scale (area ratio)^0.6" in info, "--scale-exponent 0.6 not in the file:\n" + info)
for proxy in (decoded, original):
    Delete(proxy)
test.done()
