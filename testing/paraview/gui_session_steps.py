# Runs inside the real ParaView GUI, step by step, for gui_session.py: the
# driver plays Qt events (menus, the file dialog, the Apply button, the
# budget slider, Pipeline Browser clicks, the time toolbar) and, between
# them, has ParaView's Python shell run one of the functions below.  Each
# function reads back what the GUI made and records it in a JSON file the
# driver checks; an exception is recorded too, never raised into the shell.
#
# Needs CONFIG (a dict: plugin, awc_cli, work, out, support) set before this
# file is executed in the shell.
import json
import os
import subprocess
import sys
import time
import traceback

from paraview import servermanager
from paraview.simple import (GetActiveSource, GetActiveView, GetAnimationScene, GetDisplayProperties,
                             GetSources, LoadPlugin, SaveScreenshot)

RESULTS = os.path.join(CONFIG["work"], "results.json")  # noqa: F821 (set by the driver)
results = {"steps": []}
START = time.time()


def record(**values):
    results.update(values)
    with open(RESULTS, "w") as f:
        json.dump(results, f, indent=1, default=str)


def run(name):
    """Runs step `name`, recording that it ran and what went wrong."""
    results["steps"].append(name)
    begin = time.time()
    try:
        globals()[name]()
    except Exception:
        results.setdefault("errors", []).append("%s: %s" % (name, traceback.format_exc()))
    results.setdefault("seconds", {})[name] = [round(begin - START, 2), round(time.time() - begin, 2)]
    record()


def source(xml_name):
    found = [p for p in GetSources().values() if p.GetXMLName() == xml_name]
    return found[-1] if found else None


def window_shot(name):
    """The whole screen, as a user sees it (xwd and ImageMagick's convert)."""
    path = os.path.join(CONFIG["out"], name + ".png")  # noqa: F821
    try:
        subprocess.run("xwd -root -silent | convert xwd:- '%s'" % path, shell=True, check=True,
                       stderr=subprocess.PIPE, timeout=30)
        results.setdefault("shots", []).append(path)
    except (subprocess.SubprocessError, OSError) as e:
        results.setdefault("notes", []).append("no window screenshot %s: %s" % (name, e))


def client_output(proxy):
    """The data the GUI shows (builtin session: the pipeline is local)."""
    return proxy.GetClientSideObject().GetOutputDataObject(0)


def field(mesh, name):
    array = mesh.GetFieldData().GetArray(name)
    return None if array is None else array.GetValue(0)


# ---------------------------------------------------------------------------
# The steps, in the order the driver plays them.

def setup():
    sys.path.insert(0, CONFIG["support"])  # noqa: F821
    import awc_test_support as support
    LoadPlugin(CONFIG["plugin"], remote=False, ns=globals())  # noqa: F821
    pvd = support.write_sheet_series(CONFIG["work"])  # noqa: F821
    awc = os.path.join(CONFIG["work"], "sheet.awc")  # noqa: F821
    # P-frames at 4 bits per vertex, references at 3: below 3 they drift.
    subprocess.run([CONFIG["awc_cli"], "encode", pvd, awc, "--bpv", "4", "--reference-bpv", "3", "-q"],  # noqa: F821
                   check=True, capture_output=True, timeout=60)
    record(pvd=pvd, awc=awc, times=support.TIMES)


def opened():
    reader = source("AWCReader")
    record(reader_opened=reader is not None, pvd_opened=source("PVDReader") is not None)
    reader.UpdatePropertyInformation()
    domain = GetDisplayProperties(reader).GetProperty("ColorArrayName").SMProperty.FindDomain("vtkSMArrayListDomain")
    mesh = client_output(reader)
    fd = mesh.GetFieldData()
    record(start_bpv=reader.BitsPerVertex, bpv_range=list(reader.GetProperty("BitsPerVertexRangeInfo")[:]),
           reference=reader.GetProperty("ReferenceBitsPerVertexInfo")[0],
           drift_at_start=reader.GetProperty("DriftInfo")[0],
           coloring_list=[domain.GetString(i) for i in range(domain.GetNumberOfStrings())],
           field_arrays=[fd.GetArrayName(i) for i in range(fd.GetNumberOfArrays())],
           string_field_arrays=[fd.GetAbstractArray(i).GetName() for i in range(fd.GetNumberOfArrays())
                                if not fd.GetAbstractArray(i).IsNumeric()])


def budget_changed():
    # No UpdatePropertyInformation here: the values are what the panel shows.
    reader = source("AWCReader")
    mesh = client_output(reader)
    record(time_after_steps=GetAnimationScene().AnimationTime, low_bpv=reader.BitsPerVertex,
           drift_low=reader.GetProperty("DriftInfo")[0], awcdrift_low=field(mesh, "AWCDrift"),
           bits_read_low=field(mesh, "AWCBitsPerVertex"),
           data_time=mesh.GetInformation().Get(mesh.DATA_TIME_STEP()))


def compared():
    import numpy
    from vtkmodules.util.numpy_support import vtk_to_numpy
    compare = GetActiveSource()
    inputs = compare.GetProperty("Input")
    out = servermanager.Fetch(compare)
    x = vtk_to_numpy(client_output(source("PVDReader")).GetPoints().GetData()).astype(numpy.float64)
    y = vtk_to_numpy(client_output(source("AWCReader")).GetPoints().GetData()).astype(numpy.float64)
    z = vtk_to_numpy(out.GetPoints().GetData()).astype(numpy.float64)
    d = numpy.linalg.norm(x - y, axis=1)
    record(compare_proxy=compare.GetXMLName(),
           compare_inputs=[inputs[i].GetXMLName() for i in range(len(inputs))],
           compare_color=list(GetDisplayProperties(compare).ColorArrayName),
           compare_rmse=field(out, "RMSE"), compare_max=field(out, "MaxError"),
           numpy_rmse=float(numpy.sqrt(numpy.mean(d * d))), numpy_max=float(d.max()),
           compare_output_is_decoded=bool(numpy.array_equal(z, y)),
           compare_time=out.GetInformation().Get(out.DATA_TIME_STEP()))


def docs_shot():
    window_shot("gui-session")


def pixels_coloured(view):
    """Fraction of the view's pixels in a saturated colour (the cool-warm
    map's blues and reds; ParaView's background and a solid-colour mesh are
    greys)."""
    import numpy
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOImage import vtkPNGReader
    path = os.path.join(CONFIG["work"], "view.png")  # noqa: F821
    SaveScreenshot(path, view, ImageResolution=[400, 300])
    png = vtkPNGReader()
    png.SetFileName(path)
    png.Update()
    rgb = vtk_to_numpy(png.GetOutput().GetPointData().GetScalars())[:, :3].astype(int)
    return float(numpy.mean(rgb.max(axis=1) - rgb.min(axis=1) > 80))


def hierarchy():
    levels = GetActiveSource()
    mesh = client_output(levels)
    scalars = mesh.GetPointData().GetScalars()
    record(hierarchy_proxy=levels.GetXMLName(), hierarchy_color=list(GetDisplayProperties(levels).ColorArrayName),
           hierarchy_active_scalars=scalars.GetName() if scalars else None,
           hierarchy_coloured_fraction=pixels_coloured(GetActiveView()))
    window_shot("hierarchy")


def writer_dialog():
    window_shot("writer-dialog")
    writer = servermanager.ProxyManager().SMProxyManager.GetPrototypeProxy("writers", "AWCWriter")
    domain = writer.GetProperty("BitsPerVertex").FindDomain("vtkSMDoubleRangeDomain")
    record(writer_bpv_slider=[domain.GetMinimum(0), domain.GetMaximum(0)])


def saved():
    path = os.path.join(CONFIG["work"], "saved.awc")  # noqa: F821
    record(saved_exists=os.path.isfile(path))
    check = servermanager.sources.AWCReader(FileName=path)  # not in the Pipeline Browser
    check.UpdatePipelineInformation()
    record(saved_times=list(check.TimestepValues))


def finish():
    window_shot("final")
    record(finished=True)
