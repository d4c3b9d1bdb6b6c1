# python3 gui_session.py PARAVIEW PLUGIN AWC_CLI OUTDIR
#
# The AWC plugin in the real ParaView GUI (the `paraview` binary, not
# pvbatch), under a virtual X server (Xvfb).  ParaView plays a QtTesting
# event file written here: it clicks File > Open (a .pvd series and the .awc
# the `awc` command line made from it), Apply, steps the time toolbar, drags
# the reader's Bits Per Vertex slider below the file's reference budget
# twice, selects both sources in the Pipeline Browser (reader first) and
# picks Filters > AWC Compare, then AWC Hierarchy Levels, and saves the
# reader through File > Save Data.  Between the events ParaView's own Python
# shell runs gui_session_steps.py's functions, which read back what the GUI
# made; this script checks those figures:
#   - File > Open picks the AWC reader; the slider starts at its top, the
#     stored rate rounded up (4 for a 4 bits-per-vertex file);
#   - the Coloring list holds the arrays and the few plotted field arrays,
#     no string array;
#   - below the reference budget the Drift line says "yes", AWCDrift = 1,
#     and ParaView's output shows the drift warning once, not per slider move;
#   - AWC Compare on the two selected sources takes the reader as the
#     decoded mesh (selected first) and its RMSE / max error equal numpy's;
#   - AWC Hierarchy Levels is coloured by AWCBatch on Apply (a saturated view);
#   - the writer's slider spans 0-32 (0: unset, RateMode Automatic); the
#     saved file has every time step.
# Screenshots of the whole screen (xwd, ImageMagick) go to OUTDIR.
#
# Exit codes: 0 pass, 1 fail, 77 skip (no Xvfb, no X server, no paraview).
import html
import json
import os
import select
import shutil
import subprocess
import sys
import tempfile
import time

SKIP = 77
HERE = os.path.dirname(os.path.abspath(__file__))


def log(message):
    print("gui_session: " + message, flush=True)


def skip(message):
    log("SKIP: " + message)
    sys.exit(SKIP)


def fail(message):
    log("FAIL: " + message)
    sys.exit(1)


if len(sys.argv) != 5:
    fail("usage: python3 gui_session.py PARAVIEW PLUGIN AWC_CLI OUTDIR")
paraview, plugin, awc_cli, out = sys.argv[1:]
if not shutil.which(paraview):
    skip("no paraview executable %s" % paraview)
xvfb = shutil.which("Xvfb")
if not xvfb:
    skip("Xvfb is not installed (Debian: xvfb)")
os.makedirs(out, exist_ok=True)
work = tempfile.mkdtemp(prefix="awc_gui_")


def start_xvfb():
    """Xvfb on a display it picks itself (-displayfd), or None."""
    read_end, write_end = os.pipe()
    try:
        server = subprocess.Popen([xvfb, "-displayfd", str(write_end), "-screen", "0", "1600x1000x24",
                                   "-nolisten", "tcp", "-noreset"],
                                  pass_fds=(write_end,), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    except OSError as e:
        log("Xvfb did not start: %s" % e)
        return None, None
    os.close(write_end)
    number = b""
    deadline = time.time() + 20
    while not number.endswith(b"\n") and time.time() < deadline and server.poll() is None:
        ready, _, _ = select.select([read_end], [], [], 0.5)
        if ready:
            chunk = os.read(read_end, 16)
            if not chunk:
                break
            number += chunk
    os.close(read_end)
    if not number.strip().isdigit():
        server.kill()
        log("Xvfb gave no display: %s" % server.communicate()[1].decode(errors="replace")[-500:])
        return None, None
    return server, ":" + number.decode().strip()


# The events.  Object names are Qt object paths of ParaView 5.11's main
# window; "py" runs a line in its Python shell.
SHELL = "pqClientMainWindow/pythonShellDock/pythonShell/consoleWidget"
PANEL = "pqClientMainWindow/propertiesDock/propertiesPanel"
APPLY = (PANEL + "/Accept", "activate", "")
SLIDER = (PANEL + "/scrollArea/qt_scrollarea_viewport/scrollAreaWidgetContents/PropertiesFrame/ProxyPanel/"
          "BitsPerVertex/DoubleRangeWidget/Slider")
BROWSER = "pqClientMainWindow/pipelineBrowserDock/pipelineBrowser"
CTRL = 0x04000000  # Qt::ControlModifier
PVD_ROW, AWC_ROW, COMPARE_ROW = "/0:0/0:0", "/0:0/1:0", "/0:0/1:0/0:0"


def click(row, modifiers=0):
    return [(BROWSER, "mousePress", "1,1,%d,60,10,%s" % (modifiers, row)),
            (BROWSER, "mouseRelease", "1,0,%d,60,10,%s" % (modifiers, row))]


def open_file(path):
    return [("pqClientMainWindow/menubar/menu_File", "activate", "actionFileOpen"),
            ("pqClientMainWindow/FileOpenDialog", "filesSelected", path), APPLY]


def pause(ms):
    return [("pqClientMainWindow", "process_events", str(ms))]


def py(step):
    return [(SHELL, "executeCommand", "run(%r)" % step)]


config = {"plugin": plugin, "awc_cli": awc_cli, "work": work, "out": out, "support": HERE}
init = "CONFIG = %r; exec(open(%r).read()); run('setup')" % (config, os.path.join(HERE, "gui_session_steps.py"))
NEXT = ("pqClientMainWindow/VCRToolbar/actionVCRNextFrame", "activate", "")
events = ([(SHELL, "executeCommand", init)]
          + open_file(os.path.join(work, "sheet.pvd")) + open_file(os.path.join(work, "sheet.awc"))
          + pause(100) + py("opened")
          + [NEXT, NEXT]
          # The slider runs 0-100 over the file's range, 0-4 bits per vertex.
          + [(SLIDER, "set_int", "50"), APPLY, (SLIDER, "set_int", "25"), APPLY]
          + pause(100) + py("budget_changed")
          # The reader first, then the original: either order must work.
          + click(PVD_ROW) + click(AWC_ROW) + click(PVD_ROW, CTRL)
          + [("pqClientMainWindow/menubar/menuFilters/Alphabetical", "activate", "AWCCompareFilter"), APPLY]
          + pause(100) + py("compared")
          + click(AWC_ROW) + pause(100) + py("docs_shot")
          + click(COMPARE_ROW)
          + [("pqClientMainWindow/menubar/menuFilters/Alphabetical", "activate", "AWCHierarchyFilter"), APPLY]
          + pause(100) + py("hierarchy")
          + click(AWC_ROW)
          + [("pqClientMainWindow/menubar/menu_File", "activate", "actionFileSaveData"),
             ("pqClientMainWindow/FileSaveDialog", "filesSelected", os.path.join(work, "saved.awc"))]
          + pause(100) + py("writer_dialog")
          + [("pqClientMainWindow/WriterSettingsDialog/widget/OKButton", "activate", "")]
          + pause(100) + py("saved") + py("finish"))
xml = os.path.join(work, "events.xml")
with open(xml, "w") as f:
    f.write('<?xml version="1.0" ?>\n<pqevents>\n')
    for obj, command, arguments in events:
        f.write('  <pqevent object="%s" command="%s" arguments="%s" />\n'
                % tuple(html.escape(v, quote=True) for v in (obj, command, arguments)))
    f.write("</pqevents>\n")

server, display = start_xvfb()
if server is None:
    skip("no X server could be started")
try:
    env = dict(os.environ, DISPLAY=display, XDG_RUNTIME_DIR=work)
    begin = time.time()
    try:
        gui = subprocess.run([paraview, "--dr", "-geometry", "1600x1000+0+0", "--test-script=" + xml, "--exit"],
                             env=env, capture_output=True, text=True, timeout=150)
    except subprocess.TimeoutExpired as e:
        fail("paraview did not finish in 150 s; its output:\n%s" % ((e.stdout or b"")[-3000:]))
    seconds = time.time() - begin
finally:
    server.terminate()
    server.wait(timeout=10)
output = gui.stdout + gui.stderr
with open(os.path.join(out, "paraview.log"), "w") as f:
    f.write(output)
log("paraview ran %.1f s, exit status %d; its output is in %s, its files in %s"
    % (seconds, gui.returncode, out, work))

results = {}
if os.path.isfile(os.path.join(work, "results.json")):
    with open(os.path.join(work, "results.json")) as f:
        results = json.load(f)
log("steps run (start and length, seconds after the first): %s" % " ".join(
    "%s %s" % (name, results.get("seconds", {}).get(name)) for name in results.get("steps", [])))
for note in results.get("notes", []):
    log(note)
if results.get("errors"):
    fail("a step failed inside the GUI:\n" + "\n".join(results["errors"]))
if not results.get("finished"):
    fail("the session stopped before its end (a Qt event found no widget?):\n" + output[-4000:])
if gui.returncode != 0 or "Success =  true" not in output:
    fail("the event playback failed:\n" + output[-4000:])


def check(condition, message):
    if not condition:
        fail("%s\n(results: %s)" % (message, json.dumps(results, indent=1, default=str)[:6000]))


r = results
times = r["times"]
check(r["reader_opened"] and r["pvd_opened"], "File > Open did not make an AWC reader and a .pvd reader")
check(r["bpv_range"] == [0, 4] and r["start_bpv"] == 4,
      "slider range %s, start %s: expected 0-4 starting at 4 (the stored rate rounded up)"
      % (r["bpv_range"], r["start_bpv"]))
check(2.9 < r["reference"] <= 3, "reference budget %s for --reference-bpv 3" % r["reference"])
check(r["drift_at_start"].startswith("no (drifts below 2.9") or r["drift_at_start"] == "no (drifts below 3 bpv)",
      "Drift at the start reads %r" % r["drift_at_start"])
plotted = {"AWCBitsPerVertex", "AWCDiagonal", "AWCRelativeRMSEBound", "AWCRelativeMaxErrorBound", "AWCKGErrorBound",
           "AWCDrift", "AWCArrayMaxErrorBound", "AWCArrayDrift"}
check(set(r["field_arrays"]) == plotted and not r["string_field_arrays"],
      "the reader's field arrays are %s, expected %s" % (r["field_arrays"], sorted(plotted)))
awc_colours = [name for name in r["coloring_list"] if name.startswith("AWC")]
check(set(awc_colours) == plotted and {"Temperature", "Velocity", "Pressure"} <= set(r["coloring_list"]),
      "the Coloring list offers %s" % r["coloring_list"])

check(r["time_after_steps"] == times[2] and r["data_time"] == times[2],
      "two Next Frame clicks went to t = %s (data t = %s), expected %s"
      % (r["time_after_steps"], r["data_time"], times[2]))
check(r["low_bpv"] == 1.0, "the slider at 25 of 100 set BitsPerVertex %s, expected 1" % r["low_bpv"])
check(r["drift_low"].startswith("yes (below "), "Drift reads %r at 1 bit per vertex" % r["drift_low"])
check(r["awcdrift_low"] == 1 and 0 < r["bits_read_low"] <= 1.0,
      "at 1 bit per vertex: AWCDrift %s, %s bits read" % (r["awcdrift_low"], r["bits_read_low"]))
warnings = [line for line in output.splitlines() if "below the file's reference budget" in line]
check(len(warnings) == 1, "%d drift warnings for two drifting budgets, expected 1 per file:\n%s"
      % (len(warnings), "\n".join(warnings)))

check(r["compare_proxy"] == "AWCCompareFilter" and sorted(r["compare_inputs"]) == ["AWCReader", "PVDReader"],
      "Filters > AWC Compare on the two selected sources made %s with inputs %s"
      % (r["compare_proxy"], r["compare_inputs"]))
check(r["compare_output_is_decoded"], "AWC Compare's output is not the decoded mesh")
check(r["compare_rmse"] > 0 and abs(r["compare_rmse"] - r["numpy_rmse"]) <= 1e-12 * r["numpy_rmse"] and
      abs(r["compare_max"] - r["numpy_max"]) <= 1e-12 * r["numpy_max"],
      "AWC Compare: RMSE %s, max %s; numpy on the two sources: %s, %s"
      % (r["compare_rmse"], r["compare_max"], r["numpy_rmse"], r["numpy_max"]))
check(r["compare_color"][-1] == "ErrorMagnitude", "AWC Compare is coloured by %s" % r["compare_color"])

check(r["hierarchy_proxy"] == "AWCHierarchyFilter" and r["hierarchy_color"][-1] == "AWCBatch" and
      r["hierarchy_active_scalars"] == "AWCBatch",
      "AWC Hierarchy Levels after Apply: coloured by %s, active scalars %s"
      % (r["hierarchy_color"], r["hierarchy_active_scalars"]))
check(r["hierarchy_coloured_fraction"] > 0.1,
      "AWC Hierarchy Levels' view is not colour-mapped (%.3f of its pixels saturated)"
      % r["hierarchy_coloured_fraction"])

check(r["writer_bpv_slider"] == [0, 32], "the writer's slider spans %s" % r["writer_bpv_slider"])
check(r["saved_exists"] and r["saved_times"] == times,
      "File > Save Data wrote %s with times %s" % (r["saved_exists"], r.get("saved_times")))
log("screenshots: %s" % " ".join(results.get("shots", [])))
log("OK")
if not os.environ.get("AWC_KEEP_TEMP"):
    shutil.rmtree(work, ignore_errors=True)
