# mpirun -np N pvbatch testing/benchmarks/mpi_reader_speed.py PLUGIN FILE.awc [--repeat R]
#
# The AWC reader under MPI, as a pvbatch script sees it: the first step
# (opening, the static part) and then every step in playback order, R times,
# each a collective UpdatePipeline of the reader alone; prints the ranks,
# the points each rank holds and the median ms per step.  Compare runs at
# np 1 and np 2 on one file (docs/BENCHMARKS.md, "Spatial blocks").
import statistics
import sys
import time

from paraview import servermanager
from paraview.simple import LoadPlugin, OpenDataFile, ProgrammableFilter

LoadPlugin(sys.argv[1], remote=False, ns=globals())
path = sys.argv[2]
repeat = int(sys.argv[sys.argv.index("--repeat") + 1]) if "--repeat" in sys.argv else 3
ranks = servermanager.vtkProcessModule.GetProcessModule().GetNumberOfLocalPartitions()

start = time.perf_counter()
reader = OpenDataFile(path)
times = list(reader.TimestepValues) or [0.0]
reader.UpdatePipeline(times[0])
first = time.perf_counter() - start
steps = []
for _ in range(repeat):
    for t in times[1:] + times[:1]:
        t0 = time.perf_counter()
        reader.UpdatePipeline(t)
        steps.append(time.perf_counter() - t0)
held = reader.GetClientSideObject().GetOutputDataObject(0).GetNumberOfPoints()
total = reader.GetDataInformation().GetNumberOfPoints()
print("ranks %d: %d points in all, rank 0 holds %d; first step %.2f s; a step %.1f ms (median of %d)"
      % (ranks, total, held, first, 1000 * statistics.median(steps), len(steps)))
