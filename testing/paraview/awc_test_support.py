# Shared pieces of the AWC pvbatch tests: plugin loading, failing and
# skipping the way ctest expects, catching VTK errors of one proxy, a small
# generated mesh series, and array comparison.  Imported by the test
# scripts, which live next to it.
#
# Exit codes: 0 pass, 1 fail, 77 skip (SKIP_RETURN_CODE in CMakeLists.txt).
import atexit
import math
import os
import shutil
import sys
import tempfile

SKIP = 77


class Test:
    """Messages prefixed with the test's name; fail() and skip() exit."""

    def __init__(self, name):
        self.name = name

    def log(self, message):
        print("%s: %s" % (self.name, message), flush=True)

    def fail(self, message):
        self.log("FAIL: " + message)
        sys.exit(1)

    def skip(self, message):
        self.log("SKIP: " + message)
        sys.exit(SKIP)

    def check(self, condition, message):
        if not condition:
            self.fail(message)

    def done(self):
        self.log("OK")


def load_plugin(test, ns):
    """LoadPlugin(argv[1]) into the caller's namespace."""
    from paraview.simple import LoadPlugin
    if len(sys.argv) < 2:
        test.fail("usage: pvbatch %s <AWC plugin path> [shared data dir]" % test.name)
    LoadPlugin(sys.argv[1], remote=False, ns=ns)
    for proxy in ("AWCReader", "AWCCompare", "AWCHierarchyLevels"):
        if proxy not in ns:
            test.fail("LoadPlugin did not define " + proxy)


def require_ranks(test, wanted):
    """Fails unless this pvbatch runs as `wanted` MPI ranks (mpiexec -n)."""
    from paraview import servermanager
    ranks = servermanager.vtkProcessModule.GetProcessModule().GetNumberOfLocalPartitions()
    test.check(ranks == wanted, "run under mpirun -np %d: this pvbatch has %d rank(s)" % (wanted, ranks))


def shared_pvd(test, sequence, stem):
    """Path of a shared .pvd sequence; skips the test when it is absent.
    $AWC_SHARED_DATA wins over the directory CMake passes as argv[2]."""
    root = os.environ.get("AWC_SHARED_DATA") or (sys.argv[2] if len(sys.argv) > 2 else "")
    path = os.path.join(root, sequence, stem + ".pvd")
    if not root or not os.path.isfile(path):
        test.skip("shared data %s not found (set AWC_SHARED_DATA or provide ../shared/data)" % path)
    return path


class Errors:
    """Collects the ErrorEvent / WarningEvent texts of a proxy's VTK object.
    pvbatch runs the pipeline in-process, so the object is at hand; with an
    observer VTK reports to it instead of printing."""

    def __init__(self, proxy):
        from vtkmodules.util.misc import calldata_type
        from vtkmodules.util.vtkConstants import VTK_STRING
        self.errors = []
        self.warnings = []

        @calldata_type(VTK_STRING)
        def on_error(obj, event, message):
            self.errors.append(message)

        @calldata_type(VTK_STRING)
        def on_warning(obj, event, message):
            self.warnings.append(message)

        self._handlers = (on_error, on_warning)  # keep the callables alive
        vtk_object = proxy.GetClientSideObject()
        vtk_object.AddObserver("ErrorEvent", on_error)
        vtk_object.AddObserver("WarningEvent", on_warning)

    def text(self):
        return "\n".join(self.errors)

    def clear(self):
        del self.errors[:]
        del self.warnings[:]


def temp_dir(prefix):
    """A fresh directory, removed when the test exits (set AWC_KEEP_TEMP=1
    to keep it for a look)."""
    path = tempfile.mkdtemp(prefix=prefix)
    if not os.environ.get("AWC_KEEP_TEMP"):
        atexit.register(shutil.rmtree, path, True)
    return path


# ---------------------------------------------------------------------------
# A generated series: a wavy sheet of quads, triangles and one pentagon, with
# static and time-varying point and cell arrays, at uneven time values.

NX, NY = 14, 11
TIMES = [0.0, 0.25, 0.6, 1.1, 1.7, 2.4, 3.0, 3.9, 4.5, 5.6, 6.0, 7.25]


def sheet_cells():
    """Cells of the sheet: row 0 as triangle pairs, one pentagon over two
    squares of row 3, quads elsewhere.  Returns a list of point-id tuples."""
    def pid(i, j):
        return j * NX + i
    cells = []
    for j in range(NY - 1):
        i = 0
        while i < NX - 1:
            a, b, c, d = pid(i, j), pid(i + 1, j), pid(i + 1, j + 1), pid(i, j + 1)
            if j == 0:
                cells += [(a, b, c), (a, c, d)]
            elif j == 3 and i == 4:
                # Two squares; fanned from its first point no triangle is flat.
                cells.append((pid(6, 4), pid(4, 4), pid(4, 3), pid(5, 3), pid(6, 3)))
                i += 2
                continue
            else:
                cells.append((a, b, c, d))
            i += 1
    return cells


def sheet_step(t, cells=None, extra_point=False, double_points=False):
    """vtkPolyData of the sheet at time t, with its arrays (float32 points
    unless double_points)."""
    import vtk
    cells = cells or sheet_cells()
    points = vtk.vtkPoints()
    if double_points:
        points.SetDataTypeToDouble()
    else:
        points.SetDataTypeToFloat()
    temperature = vtk.vtkFloatArray()
    temperature.SetName("Temperature")
    velocity = vtk.vtkDoubleArray()
    velocity.SetName("Velocity")
    velocity.SetNumberOfComponents(3)
    ids = vtk.vtkIntArray()
    ids.SetName("PointLabel")
    for j in range(NY):
        for i in range(NX):
            x, y = 0.5 * i, 0.5 * j
            z = 0.4 * math.sin(0.7 * x + 1.3 * t) * math.cos(0.5 * y - 0.4 * t)
            points.InsertNextPoint(x + 0.05 * math.sin(t + y), y, z)
            temperature.InsertNextValue(20.0 + z * 10.0 + t)
            velocity.InsertNextTuple3(0.0, 0.1 * t, 1.3 * z)
            ids.InsertNextValue(1000 + j * NX + i)
    if extra_point:
        points.InsertNextPoint(0, 0, 5)
        temperature.InsertNextValue(0)
        velocity.InsertNextTuple3(0, 0, 0)
        ids.InsertNextValue(0)
    polys = vtk.vtkCellArray()
    material = vtk.vtkUnsignedCharArray()
    material.SetName("Material")
    pressure = vtk.vtkFloatArray()
    pressure.SetName("Pressure")
    for c, cell in enumerate(cells):
        polys.InsertNextCell(len(cell), cell)
        material.InsertNextValue(len(cell))
        pressure.InsertNextValue(math.cos(0.1 * c + t))
    mesh = vtk.vtkPolyData()
    mesh.SetPoints(points)
    mesh.SetPolys(polys)
    for a in (temperature, velocity, ids):
        mesh.GetPointData().AddArray(a)
    for a in (material, pressure):
        mesh.GetCellData().AddArray(a)
    return mesh


def write_pvd(directory, stem, meshes, times):
    """Writes meshes as stem_NNNN.vtp (inline binary: Debian's XML reader
    fails on raw appended data) plus stem.pvd; returns the .pvd path."""
    import vtk
    os.makedirs(directory, exist_ok=True)
    entries = []
    for k, (mesh, t) in enumerate(zip(meshes, times)):
        name = "%s_%04d.vtp" % (stem, k)
        writer = vtk.vtkXMLPolyDataWriter()
        writer.SetFileName(os.path.join(directory, name))
        writer.SetInputData(mesh)
        writer.SetDataModeToBinary()
        writer.Write()
        entries.append('    <DataSet timestep="%r" group="" part="0" file="%s"/>' % (t, name))
    pvd = os.path.join(directory, stem + ".pvd")
    with open(pvd, "w") as f:
        f.write('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n'
                "  <Collection>\n%s\n  </Collection>\n</VTKFile>\n" % "\n".join(entries))
    return pvd


def write_sheet_series(directory, stem="sheet", times=TIMES, double_points=False):
    return write_pvd(directory, stem, [sheet_step(t, double_points=double_points) for t in times], times)


# ---------------------------------------------------------------------------
# Comparisons.

def numpy_of(array):
    from vtkmodules.util.numpy_support import vtk_to_numpy
    return vtk_to_numpy(array)


def positions(mesh):
    import numpy
    return numpy.asarray(numpy_of(mesh.GetPoints().GetData()), dtype=numpy.float64)


def cells_of(mesh):
    """(offsets, connectivity) of the polys, as numpy arrays."""
    polys = mesh.GetPolys()
    return (numpy_of(polys.GetOffsetsArray()).astype("int64"),
            numpy_of(polys.GetConnectivityArray()).astype("int64"))


def value_range(values):
    """The codec's range of one step's array: the largest max - min of any
    component (finite values)."""
    import numpy
    v = numpy.asarray(values, dtype=numpy.float64).reshape(len(values), -1)
    return float(max((numpy.nanmax(c) - numpy.nanmin(c)) if numpy.isfinite(c).any() else 0.0 for c in v.T))


def running_ranges(steps):
    """Per step, {(kind, name): the array's range so far} -- the largest
    value_range of the array over this and the earlier steps, the reference
    of the writer's relative bounds."""
    out, so_far = [], {}
    for mesh in steps:
        for kind in ("Point", "Cell"):
            data = getattr(mesh, "Get%sData" % kind)()
            for i in range(data.GetNumberOfArrays()):
                key = (kind, data.GetArrayName(i))
                so_far[key] = max(so_far.get(key, 0.0), value_range(numpy_of(data.GetArray(i))))
        out.append(dict(so_far))
    return out


def same_arrays(test, where, expected, got, ranges, relative_max=1e-3):
    """Every point and cell array of `expected` is in `got` with the same
    shape and type; integer arrays bit-exact, floating-point arrays with
    every value within relative_max x the array's range so far (`ranges`:
    this step's entry of running_ranges(originals); the writer's default
    guarantee; relative_max 0: bit-exact)."""
    import numpy
    for kind in ("Point", "Cell"):
        a = getattr(expected, "Get%sData" % kind)()
        b = getattr(got, "Get%sData" % kind)()
        for i in range(a.GetNumberOfArrays()):
            name = a.GetArrayName(i)
            x, y = a.GetArray(i), b.GetArray(name)
            test.check(y is not None, "%s: %s array %s missing" % (where, kind.lower(), name))
            if y is None:
                continue
            test.check(x.GetNumberOfComponents() == y.GetNumberOfComponents() and
                       x.GetNumberOfTuples() == y.GetNumberOfTuples() and
                       x.GetDataType() == y.GetDataType(),
                       "%s: %s array %s has another shape or type" % (where, kind.lower(), name))
            xv, yv = numpy_of(x), numpy_of(y)
            if relative_max == 0 or xv.dtype.kind not in "f":
                test.check(numpy.array_equal(xv, yv, equal_nan=xv.dtype.kind == "f"),
                           "%s: %s array %s differs" % (where, kind.lower(), name))
                continue
            bound = relative_max * ranges[(kind, name)]
            err = float(numpy.max(numpy.abs(xv.astype(numpy.float64) - yv.astype(numpy.float64)))) if xv.size else 0.0
            test.check(err <= bound, "%s: %s array %s off by %g, bound %g" % (where, kind.lower(), name, err, bound))


def field_value(mesh, name):
    array = mesh.GetFieldData().GetAbstractArray(name)
    if array is None:
        return None
    return array.GetVariantValue(0).ToDouble() if array.IsNumeric() else array.GetValue(0)


def field_names(mesh):
    fd = mesh.GetFieldData()
    return [fd.GetArrayName(i) for i in range(fd.GetNumberOfArrays())]


def info(proxy, name):
    """The value of an information property after the last update (one
    element: the value itself)."""
    proxy.UpdatePropertyInformation()
    values = proxy.GetProperty(name)[:]
    return values[0] if len(values) == 1 else values


def output_at(proxy, t):
    """A copy of proxy's output at time t (pvbatch: the pipeline is local)."""
    proxy.UpdatePipeline(t)
    data = proxy.GetClientSideObject().GetOutputDataObject(0)
    copy = data.NewInstance()
    copy.DeepCopy(data)
    return copy


def check_within_bounds(test, where, original, decoded, slack=1e-3):
    """Positions of `decoded` are within the error bounds its field data
    records (relative to AWCDiagonal), up to a relative `slack`; returns the
    measured (rmse, max) over the bounds.  The encoder measures the errors
    at its truncation points, so at an error-target or full budget they are
    exact; a bit budget between two points gets the lower point's figures,
    which more bits nearly always, but not provably, improve on."""
    import numpy
    x, y = positions(original), positions(decoded)
    test.check(x.shape == y.shape, "%s: %s points, expected %s" % (where, y.shape, x.shape))
    d = numpy.linalg.norm(x - y, axis=1)
    rmse, worst = math.sqrt(float(numpy.mean(d * d))), float(numpy.max(d))
    diagonal = field_value(decoded, "AWCDiagonal")
    rmse_bound = field_value(decoded, "AWCRelativeRMSEBound") * diagonal
    max_bound = field_value(decoded, "AWCRelativeMaxErrorBound") * diagonal
    # The bounds are stored as float32: allow for their rounding.
    tiny = 1e-9 * diagonal
    test.check(rmse <= rmse_bound * (1 + slack) + tiny,
               "%s: RMSE %.6g above the recorded bound %.6g" % (where, rmse, rmse_bound))
    test.check(worst <= max_bound * (1 + slack) + tiny,
               "%s: max error %.6g above the recorded bound %.6g" % (where, worst, max_bound))
    return rmse / rmse_bound if rmse_bound > 0 else 0.0, worst / max_bound if max_bound > 0 else 0.0
