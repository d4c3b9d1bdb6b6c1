# mpirun -np 2 pvbatch parallel_writer.py <AWC plugin path> <awc command line>
#
# The writer under MPI, as an HPC user drives it (the script runs on rank 0,
# the pipeline on both ranks):
#  1. SaveData offers .awc under mpirun at all, and a series whose data sits
#     on rank 0 writes the same bytes as the serial `awc encode`;
#  2. distributed data with global ids (RedistributeDataSet, then Extract
#     Surface): one file holding the whole mesh, in the user's point and
#     cell order, decoding to the serial file's points, cells and arrays;
#  3. distributed data without ids (the pipeline): the seams are
#     closed (no point twice), every cell once, every point within the
#     file's error bounds of the original point with the same label;
#     with SpatialBlocks=2 as well, read back by blocks (rank 0's block, by
#     its global ids, is the input's cells within the bounds);
#  4. pieces that cannot be one mesh (local ids posing as global ones),
#     input that is not a surface, a mesh that changes under blocks and a
#     point that is not a number: a clear error on every rank, no file,
#     no hang.
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import awc_test_support as support  # noqa: E402

from paraview import servermanager  # noqa: E402
from paraview.simple import (Delete, ExtractSurface, OpenDataFile, ProgrammableFilter,  # noqa: E402
                             PVDReader, RedistributeDataSet, SaveData)

test = support.Test("parallel_writer")
if len(sys.argv) < 3:
    test.fail("usage: mpirun -np 2 pvbatch parallel_writer.py <plugin> <awc>")
support.load_plugin(test, globals())
support.require_ranks(test, 2)

tmp = support.temp_dir("awc_parallel_")
pvd = support.write_sheet_series(tmp)
original = PVDReader(FileName=pvd)
ARRAYS = dict(ChooseArraysToWrite=1, PointDataArrays=["Temperature", "Velocity", "PointLabel"],
              CellDataArrays=["Material", "Pressure"])

# 1. Offered under mpirun; the data on rank 0 alone writes the serial bytes.
whole = os.path.join(tmp, "whole.awc")
SaveData(whole, proxy=original)
test.check(os.path.isfile(whole), "SaveData wrote no .awc under mpirun (is the writer offered in parallel?)")
serial = os.path.join(tmp, "serial.awc")
subprocess.run([sys.argv[2], "encode", pvd, serial], check=True, stdout=subprocess.DEVNULL)
with open(whole, "rb") as a, open(serial, "rb") as b:
    test.check(a.read() == b.read(), "the parallel write of rank 0's series differs from `awc encode`'s file")

# With spatial blocks the ranks encode the blocks (rank 0 cuts, stores the
# seams and assembles): the bytes of the serial `awc encode --blocks 2`, and
# no block stream left beside the file.
whole_blocks = os.path.join(tmp, "whole_blocks.awc")
writer = servermanager.writers.AWCWriter(Input=original, FileName=whole_blocks, SpatialBlocks=2)
writer.UpdatePipeline()
test.check(support.info(writer, "ErrorMessage") == "", "SpatialBlocks=2: %s" % support.info(writer, "ErrorMessage"))
test.check(support.info(writer, "NumberOfBlocksFromOtherRanks") == 1,
           "rank 1 did not encode its block (blocks from other ranks: %r)" %
           support.info(writer, "NumberOfBlocksFromOtherRanks"))
Delete(writer)
serial_blocks = os.path.join(tmp, "serial_blocks.awc")
subprocess.run([sys.argv[2], "encode", pvd, serial_blocks, "--blocks", "2"], check=True, stdout=subprocess.DEVNULL)
test.check(os.path.isfile(whole_blocks), "SaveData with SpatialBlocks=2 under mpirun wrote no file")
with open(whole_blocks, "rb") as a, open(serial_blocks, "rb") as b:
    test.check(a.read() == b.read(),
               "the blocks encoded on the ranks differ from `awc encode --blocks 2`'s file")
left = [f for f in os.listdir(tmp) if ".tmp." in f]
test.check(not left, "block streams left beside the files: %s" % left)

# Global ids the way a user's solver writes them: the serial point and cell indices.
GLOBAL_IDS = """
import vtk
inp = self.GetInput()
out = self.GetOutput()
out.ShallowCopy(inp)
points, cells = vtk.vtkIdTypeArray(), vtk.vtkIdTypeArray()
points.SetName("GlobalIds")
cells.SetName("GlobalCellIds")
for i in range(inp.GetNumberOfPoints()):
    points.InsertNextValue(%s)
for i in range(inp.GetNumberOfCells()):
    cells.InsertNextValue(i)
out.GetPointData().SetGlobalIds(points)
out.GetCellData().SetGlobalIds(cells)
"""


def distributed(upstream):
    """upstream's cells shared out between the ranks, as a surface."""
    return ExtractSurface(Input=RedistributeDataSet(Input=upstream))


def steps_of(path):
    reader = OpenDataFile(path)
    reader.BudgetMode = "Full"
    out = [support.output_at(reader, t) for t in support.TIMES]
    Delete(reader)
    return out


def cell_list(mesh):
    offsets, connectivity = support.cells_of(mesh)
    return [tuple(int(v) for v in connectivity[offsets[c]:offsets[c + 1]]) for c in range(len(offsets) - 1)]


def labels(mesh):
    return support.numpy_of(mesh.GetPointData().GetArray("PointLabel"))


ids = ProgrammableFilter(Input=original, Script=GLOBAL_IDS % "i")
spread = distributed(ids)
# Each rank holds part of the mesh (else the test would not test merging).
spread.UpdatePipeline(support.TIMES[0])
held = spread.GetClientSideObject().GetOutputDataObject(0).GetNumberOfPoints()
total = original.GetDataInformation().GetNumberOfPoints()
test.check(0 < held < total, "rank 0 holds %d of %d points: the data is not distributed" % (held, total))

# 2. With global ids: the serial mesh back, in the user's order.
by_ids = os.path.join(tmp, "by_ids.awc")
SaveData(by_ids, proxy=spread, **ARRAYS)
test.check(os.path.isfile(by_ids), "the distributed write with global ids wrote no file")
import numpy  # noqa: E402
for t, a, b in zip(support.TIMES, steps_of(by_ids), steps_of(whole)):
    where = "t = %g" % t
    # RedistributeDataSet makes the points double; the serial file keeps float.
    test.check(numpy.array_equal(support.positions(a).astype(numpy.float32), support.positions(b)),
               "%s: the distributed write's points differ from the serial file's" % where)
    test.check(cell_list(a) == cell_list(b), "%s: cells differ from the serial file's" % where)
    for data in ("GetPointData", "GetCellData"):
        fa, fb = getattr(a, data)(), getattr(b, data)()
        for k in range(fb.GetNumberOfArrays()):
            name = fb.GetArrayName(k)
            test.check(fa.GetArray(name) is not None and
                       numpy.array_equal(support.numpy_of(fa.GetArray(name)), support.numpy_of(fb.GetArray(name))),
                       "%s: array %s differs from the serial file's" % (where, name))

# With spatial blocks too: rank 0 cuts the merged mesh into blocks; read
# serially, the same cells, and the points within the file's bounds.
blocked_ids = os.path.join(tmp, "by_ids_blocks.awc")
SaveData(blocked_ids, proxy=spread, SpatialBlocks=2, **ARRAYS)
info = subprocess.run([sys.argv[2], "info", blocked_ids, "--json", "--no-frames"], check=True,
                      stdout=subprocess.PIPE).stdout.decode()
test.check('"blocks": 2' in info, "SpatialBlocks=2 under mpirun did not write two blocks: %s" % info[:300])
# Read under MPI, rank 0 holds its block: by their global ids, its cells
# are the input's and its points within the bounds of the input's.
for t, a, b in zip(support.TIMES, steps_of(blocked_ids), [support.output_at(original, t) for t in support.TIMES]):
    gids = support.numpy_of(a.GetPointData().GetGlobalIds())
    cids = support.numpy_of(a.GetCellData().GetGlobalIds())
    test.check(0 < len(gids) < b.GetNumberOfPoints(), "t = %g: rank 0 holds %d of %d points of the blocked file" %
               (t, len(gids), b.GetNumberOfPoints()))
    serial = cell_list(b)
    test.check([tuple(int(gids[v]) for v in c) for c in cell_list(a)] == [serial[c] for c in cids],
               "t = %g: the blocked file's cells differ from the input's" % t)
    import vtk  # noqa: E402
    from vtkmodules.util.numpy_support import numpy_to_vtk  # noqa: E402
    moved = vtk.vtkPolyData()  # the input's points in the piece's order
    moved.SetPoints(vtk.vtkPoints())
    moved.GetPoints().SetData(numpy_to_vtk(support.positions(b)[gids], deep=True))
    support.check_within_bounds(test, "blocked, t = %g" % t, moved, a)

# 3. Without ids: seams closed, every cell once, every point where its label was.
no_ids = os.path.join(tmp, "no_ids.awc")
SaveData(no_ids, proxy=distributed(original))
test.check(os.path.isfile(no_ids), "the distributed write without ids wrote no file")
originals = [support.output_at(original, t) for t in support.TIMES]
for t, got, want in zip(support.TIMES, steps_of(no_ids), originals):
    where = "t = %g" % t
    test.check(got.GetNumberOfPoints() == want.GetNumberOfPoints(),
               "%s: %d points for %d: a seam between the ranks' pieces is open" %
               (where, got.GetNumberOfPoints(), want.GetNumberOfPoints()))
    order = numpy.argsort(labels(got))
    test.check(numpy.array_equal(labels(got)[order], labels(want)), "%s: the points' labels differ" % where)
    lg, lw = labels(got), labels(want)
    cells_got = sorted(tuple(int(lg[v]) for v in c) for c in cell_list(got))
    cells_want = sorted(tuple(int(lw[v]) for v in c) for c in cell_list(want))
    test.check(cells_got == cells_want, "%s: the cells differ from the original's" % where)
    # The original's points in the written order (PointLabel is 1000 + the
    # serial index): within the file's bounds.
    import vtk  # noqa: E402
    from vtkmodules.util.numpy_support import numpy_to_vtk  # noqa: E402
    moved = vtk.vtkPolyData()
    moved.SetPoints(vtk.vtkPoints())
    moved.GetPoints().SetData(numpy_to_vtk(support.positions(want)[lg - 1000], deep=True))
    support.check_within_bounds(test, where, moved, got)

# 4. Refusals reach the user on every rank, and leave no file.
changing = support.write_pvd(os.path.join(tmp, "changing"), "changing",
                             [support.sheet_step(t, extra_point=(k >= 2)) for k, t in enumerate(support.TIMES)],
                             support.TIMES)
# A point that is not a number at step 2, on the block rank 1 encodes: named
# by the user's point index (rank 0 checks the whole frame before it cuts it).
nan_steps = [support.sheet_step(t) for t in support.TIMES]
last = nan_steps[2].GetNumberOfPoints() - 1
x, y, _ = nan_steps[2].GetPoints().GetPoint(last)
nan_steps[2].GetPoints().SetPoint(last, x, y, float("nan"))
nan_pvd = support.write_pvd(os.path.join(tmp, "nan"), "nan", nan_steps, support.TIMES)
for name, source, expect, options in [
    # Ids that restart on each rank, put on after the data was shared out.
    ("local ids", ProgrammableFilter(Input=distributed(original), Script=GLOBAL_IDS % "i"),
     "point ids are not global", {}),
    ("unstructured grid", RedistributeDataSet(Input=original), "MPI rank 0: the input is vtkUnstructuredGrid", {}),
    # A mesh that changes, once the ranks encode blocks: refused at its step.
    ("blocks, changing mesh", PVDReader(FileName=changing), "spatial blocks: the mesh changes at time step 2",
     dict(SpatialBlocks=2)),
    ("blocks, a point not a number", distributed(PVDReader(FileName=nan_pvd)),
     "time step 2 (t = %s): vertex %d has a non-finite coordinate" % (support.TIMES[2], last), dict(SpatialBlocks=2)),
]:
    target = os.path.join(tmp, "refused.awc")
    writer = servermanager.writers.AWCWriter(Input=source, FileName=target, **options)
    writer.UpdatePipeline()
    message = support.info(writer, "ErrorMessage")
    test.check(expect in message, "%s: the error does not say what is wrong: %r" % (name, message))
    test.check(not os.path.exists(target), "%s: a refused write left %s" % (name, target))
    left = [f for f in os.listdir(tmp) if ".tmp." in f]
    test.check(not left, "%s: a refused write left %s" % (name, left))
    test.log("%s refused: %s" % (name, message))
    Delete(writer)

test.done()
