# mpirun -np N pvbatch testing/benchmarks/mpi_writer_speed.py PLUGIN SERIES.pvd OUT.awc [--blocks K] [--bpv B] [--redistribute]
#
# The AWC writer under MPI, as a pvbatch script drives it: the series read
# by ParaView's own reader (under MPI its pieces sit where the reader puts
# them: all on rank 0 for one .vtp per step), or with --redistribute shared
# out between the ranks (RedistributeDataSet, then ExtractSurface; the
# time includes theirs, printed apart), written by the writer proxy with K spatial blocks (default 2) at B
# bits per vertex (default 4, arrays at the writer's default).  Prints the
# ranks, the wall time of the write, seconds per step, the file size and
# how many blocks the other ranks encoded (NumberOfBlocksFromOtherRanks),
# and rank 0's peak resident memory; wrap pvbatch in `/usr/bin/time -v`
# for every rank's (docs/BENCHMARKS.md, "Spatial blocks").
import os
import resource
import sys
import time

from paraview import servermanager
from paraview.simple import Delete, ExtractSurface, LoadPlugin, PVDReader, RedistributeDataSet

LoadPlugin(sys.argv[1], remote=False, ns=globals())
series, target = sys.argv[2], sys.argv[3]


def option(name, default):
    return float(sys.argv[sys.argv.index(name) + 1]) if name in sys.argv else default


blocks = int(option("--blocks", 2))
bpv = option("--bpv", 4)
ranks = servermanager.vtkProcessModule.GetProcessModule().GetNumberOfLocalPartitions()
reader = PVDReader(FileName=series)
times = list(reader.TimestepValues) or [0.0]
steps = len(times)
source = reader
upstream = 0.0
if "--redistribute" in sys.argv:
    source = ExtractSurface(Input=RedistributeDataSet(Input=reader))
    for t in times:  # the pipeline alone, for the time it adds to the write
        t0 = time.perf_counter()
        source.UpdatePipeline(t)
        upstream += time.perf_counter() - t0
    held = source.GetClientSideObject().GetOutputDataObject(0).GetNumberOfPoints()
    print("redistributed: rank 0 holds %d points; the pipeline alone %.1f s for %d steps" % (held, upstream, steps))
writer = servermanager.writers.AWCWriter(Input=source, FileName=target, SpatialBlocks=blocks,
                                         RateMode="Bits per vertex", BitsPerVertex=bpv)
start = time.perf_counter()
writer.UpdatePipeline()
wall = time.perf_counter() - start
writer.UpdatePropertyInformation()
error = writer.GetProperty("ErrorMessage")[0]
if error:
    sys.exit("mpi_writer_speed: the write failed: " + error)
# (A build before the blocks were encoded on the ranks has no such property.)
counted = writer.GetProperty("NumberOfBlocksFromOtherRanks")
others = counted[0] if counted is not None else -1
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0 ** 2
print("ranks %d, %d blocks (%d encoded on other ranks): %d steps in %.1f s, %.2f s a step; %d bytes; "
      "rank 0 peak resident %.2f GB" % (ranks, blocks, others, steps, wall, wall / steps, os.path.getsize(target), peak))
Delete(writer)
