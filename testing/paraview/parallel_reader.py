# mpirun -np 2 pvbatch parallel_reader.py <AWC plugin path> <awc command line>
#
# The reader under MPI on a file of spatial blocks (`awc encode --blocks 2`):
#  1. each rank returns its own block, about half the points, with the
#     user's point and cell indices as GlobalIds / GlobalCellIds;
#  2. the ranks' pieces are the whole mesh: every point and every cell,
#     each cell once, the cells in the user's order by their ids;
#  3. the serial read and no cracks: at the full budget every point is
#     where `awc decode` (serial) puts it; a seam point has the same
#     position on both ranks, at a low and the full budget, and it is the
#     input's exact position; every point lies within the file's error
#     bound of the input's;
#  4. with one and two ghost levels asked for: exactly the other rank's
#     cells within that many point rings, flagged, the unflagged cells
#     every cell once;
#  5. a file of one block still reads whole on rank 0 (rank 1 empty).
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import awc_test_support as support  # noqa: E402

from paraview.simple import Delete, OpenDataFile, ProgrammableFilter, PVDReader  # noqa: E402

test = support.Test("parallel_reader")
if len(sys.argv) < 3:
    test.fail("usage: mpirun -np 2 pvbatch parallel_reader.py <plugin> <awc>")
support.load_plugin(test, globals())
support.require_ranks(test, 2)

import numpy  # noqa: E402

tmp = support.temp_dir("awc_parallel_reader_")
pvd = support.write_sheet_series(tmp)
BLOCKED_FILE = os.path.join(tmp, "BLOCKED_FILE.awc")
SINGLE_FILE = os.path.join(tmp, "SINGLE_FILE.awc")
# I-frames: a low budget does not drift, so the error bounds hold at it too.
subprocess.run([sys.argv[2], "encode", pvd, BLOCKED_FILE, "--blocks", "2", "--bpv", "12", "--iframes"], check=True,
               stdout=subprocess.DEVNULL)
subprocess.run([sys.argv[2], "encode", pvd, SINGLE_FILE, "--bpv", "12"], check=True, stdout=subprocess.DEVNULL)
# The serial read of the blocked file, as `awc decode` writes it (full budget).
SERIAL_DIR = os.path.join(tmp, "serial")
subprocess.run([sys.argv[2], "decode", BLOCKED_FILE, SERIAL_DIR, "--name", "serial", "-q"], check=True)


def serial_positions(step):
    import vtk
    from vtkmodules.util.numpy_support import vtk_to_numpy
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(os.path.join(SERIAL_DIR, "serial_%04d.vtp" % step))
    r.Update()
    return vtk_to_numpy(r.GetOutput().GetPoints().GetData()).astype(float)

original = PVDReader(FileName=pvd)

# Each rank writes what it holds; rank 0's script reads both after the
# collective data-information pass (rank 1 has finished its part by then).
DUMP = """
import json
import vtk
from vtkmodules.util.numpy_support import vtk_to_numpy
inp = self.GetInput()
self.GetOutput().ShallowCopy(inp)
rank = vtk.vtkMultiProcessController.GetGlobalController().GetLocalProcessId()
out = {"points": inp.GetNumberOfPoints(), "cells": inp.GetNumberOfCells()}
if inp.GetNumberOfPoints() > 0:
    gids = inp.GetPointData().GetGlobalIds()
    cids = inp.GetCellData().GetGlobalIds()
    out["gids"] = vtk_to_numpy(gids).tolist() if gids is not None else None
    out["cids"] = vtk_to_numpy(cids).tolist() if cids is not None else None
    out["xyz"] = vtk_to_numpy(inp.GetPoints().GetData()).astype(float).tolist()
    polys = inp.GetPolys()
    out["offsets"] = vtk_to_numpy(polys.GetOffsetsArray()).tolist()
    out["connectivity"] = vtk_to_numpy(polys.GetConnectivityArray()).tolist()
    out["maxBound"] = inp.GetFieldData().GetArray("AWCRelativeMaxErrorBound").GetValue(0)
    ghosts = inp.GetCellData().GetArray("vtkGhostType")
    out["ghostCells"] = vtk_to_numpy(ghosts).tolist() if ghosts is not None else None
    out["diagonal"] = inp.GetFieldData().GetArray("AWCDiagonal").GetValue(0)
with open("%s/rank%%d.json" %% rank, "w") as f:
    json.dump(out, f)
""" % tmp


# Asks its input for ghost levels, as filters that need neighbours do.
GHOSTS = """
import vtk
self.GetExecutive().GetInputInformation(0, 0).Set(vtk.vtkStreamingDemandDrivenPipeline.UPDATE_NUMBER_OF_GHOST_LEVELS(), %d)
"""


def pieces(path, t, budget, ghosts=0):
    reader = OpenDataFile(path)
    for k, v in budget.items():
        setattr(reader, k, v)
    dump = ProgrammableFilter(Input=reader, Script=DUMP)
    if ghosts:
        dump.RequestUpdateExtentScript = GHOSTS % ghosts
    for r in range(2):
        if os.path.exists(os.path.join(tmp, "rank%d.json" % r)):
            os.remove(os.path.join(tmp, "rank%d.json" % r))
    dump.UpdatePipeline(t)
    dump.GetDataInformation().GetNumberOfPoints()  # collective: both ranks are done
    out = []
    for r in range(2):
        with open(os.path.join(tmp, "rank%d.json" % r)) as f:
            out.append(json.load(f))
    Delete(dump)
    Delete(reader)
    return out


# In a function: a programmable filter's script runs in this module's
# namespace under pvbatch and would overwrite its globals.
def check_pieces():
    for t in (support.TIMES[0], support.TIMES[5]):
        source = support.output_at(original, t)
        xyz = support.positions(source)
        offsets, connectivity = support.cells_of(source)
        serial_cells = [tuple(connectivity[offsets[c]:offsets[c + 1]]) for c in range(len(offsets) - 1)]
        total = len(xyz)
        serial = serial_positions(support.TIMES.index(t))
        for name, budget in [("2 bpv", {"BudgetMode": "Bits per vertex", "BitsPerVertex": 2}), ("full", {"BudgetMode": "Full"})]:
            where = "t = %g, %s" % (t, name)
            got = pieces(BLOCKED_FILE, t, budget)
            position = {}
            cells = []
            for r, p in enumerate(got):
                test.check(p.get("gids") is not None and p.get("cids") is not None, "%s: rank %d has no GlobalIds" % (where, r))
                # Ghost cells (should ParaView ask for them) are checked below:
                # here each rank's own cells and their points.
                o, c = p["offsets"], p["connectivity"]
                flags = p.get("ghostCells") or [0] * len(p["cids"])
                own = [k for k in range(len(p["cids"])) if not flags[k]]
                used = sorted({v for k in own for v in c[o[k]:o[k + 1]]})
                test.check(0.25 * total < len(used) < 0.8 * total,
                           "%s: rank %d holds %d of %d points, not about half" % (where, r, len(used), total))
                bound = p["maxBound"] * p["diagonal"] * (1 + 1e-3) + 1e-9
                for local in used:
                    gid, x = p["gids"][local], p["xyz"][local]
                    if gid in position:
                        test.check(position[gid] == x, "%s: seam point %d is at %s on one rank, %s on the other (a crack)" %
                                   (where, gid, position[gid], x))
                        test.check(numpy.allclose(x, xyz[gid].astype(numpy.float32), rtol=0, atol=0),
                                   "%s: seam point %d is not the input's exact position" % (where, gid))
                    position[gid] = x
                    if name == "full":
                        test.check(numpy.array_equal(numpy.array(x), serial[gid]),
                                   "%s: point %d differs from the serial read's" % (where, gid))
                    test.check(float(numpy.linalg.norm(numpy.array(x) - xyz[gid])) <= bound,
                               "%s: point %d lies outside the file's error bound" % (where, gid))
                for k in own:
                    cells.append((p["cids"][k], tuple(p["gids"][v] for v in c[o[k]:o[k + 1]])))
            test.check(sorted(position) == list(range(total)), "%s: the pieces do not hold every point" % where)
            cells.sort()
            test.check([cid for cid, _ in cells] == list(range(len(serial_cells))),
                       "%s: the pieces do not hold every cell exactly once" % where)
            test.check([tuple(int(v) for v in corners) for _, corners in cells] == [tuple(int(v) for v in c) for c in serial_cells],
                       "%s: the pieces' cells, by their ids, are not the user's cells" % where)
        test.log("t = %g: rank 0 %d points, rank 1 %d points (%d in the mesh)" % (t, got[0]["points"], got[1]["points"], total))



check_pieces()

# 4. Ghost levels (1: the blocks' halos; 2: a second ring, from the other
# rank's block): each rank's own cells plus exactly the cells within that
# many point rings of them, flagged; the unflagged cells of both ranks are
# every cell once, and a ghost copy of a point is where the other rank has it.
def check_ghosts(levels):
    source = support.output_at(original, support.TIMES[3])
    offsets, connectivity = support.cells_of(source)
    cells_of_point = {}
    for c in range(len(offsets) - 1):
        for v in connectivity[offsets[c]:offsets[c + 1]]:
            cells_of_point.setdefault(int(v), []).append(c)
    got = pieces(BLOCKED_FILE, support.TIMES[3], {"BudgetMode": "Full"}, ghosts=levels)
    own = []
    where = {}
    for r, p in enumerate(got):
        flags = p.get("ghostCells")
        test.check(flags is not None, "rank %d: %d ghost levels asked for, no vtkGhostType" % (r, levels))
        mine = [cid for cid, g in zip(p["cids"], flags or []) if not g]
        ghosts = set(cid for cid, g in zip(p["cids"], flags or []) if g)
        # The rings around this rank's own cells, searched on the input mesh.
        inside, ring, frontier = set(mine), set(), list(mine)
        for _ in range(levels):
            nxt = []
            for c in frontier:
                for v in connectivity[offsets[c]:offsets[c + 1]]:
                    for n in cells_of_point[int(v)]:
                        if n not in inside:
                            inside.add(n)
                            ring.add(n)
                            nxt.append(n)
            frontier = nxt
        test.check(len(ring) > 0 and ghosts == ring,
                   "rank %d, %d ghost levels: %d ghost cells, the rings around its cells hold %d (%d in common)" %
                   (r, levels, len(ghosts), len(ring), len(ghosts & ring)))
        own += mine
        for gid, x in zip(p["gids"], p["xyz"]):
            test.check(where.setdefault(gid, x) == x, "rank %d: point %d is not where the other rank has it" % (r, gid))
    test.check(sorted(own) == list(range(len(own))) and len(own) == len(set(own)),
               "%d ghost levels: the ranks' own (unflagged) cells are not every cell once" % levels)


check_ghosts(1)
check_ghosts(2)

# 5. One block: rank 0 reads it all.
def check_single():
    one = pieces(SINGLE_FILE, support.TIMES[0], {"BudgetMode": "Full"})
    test.check(one[0]["points"] == len(support.positions(support.output_at(original, support.TIMES[0]))) and
               one[1]["points"] == 0, "a file of one block: rank 0 %d points, rank 1 %d" % (one[0]["points"], one[1]["points"]))


check_single()

test.done()
