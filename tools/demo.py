# pvbatch tools/demo.py BUILD_DIR DEMO_DIR
#
# The README demo, after awc_simulate has written DEMO_DIR/cloth/cloth.pvd:
# compress the series to .awc through the ParaView writer, read it back
# through the reader at two budgets, and report sizes, rates, errors and
# times; write a side-by-side picture (original, decoded, error) and a
# rate-distortion plot.  Run under an X server (xvfb-run) for the picture.
import glob
import math
import os
import sys
import time

import numpy as np
from paraview import servermanager
from paraview.simple import *  # noqa: F401,F403 (LoadPlugin adds AWCReader, AWCCompare)
from vtk.numpy_interface import dataset_adapter as dsa

RATE = 4.0        # bits per vertex per frame the file is written at
REFERENCE = 1.0   # reference budget: every budget from here up decodes without drift
LOW = 1.0         # the second read-back budget

build, out = sys.argv[1], sys.argv[2]
LoadPlugin(os.path.join(build, 'lib', 'paraview-5.11', 'plugins', 'AWC', 'AWC.so'), remote=False, ns=globals())
series_dir = os.path.join(out, 'cloth')
pvd = os.path.join(series_dir, 'cloth.pvd')
source = PVDReader(FileName=pvd)
times = list(source.TimestepValues)


def points(proxy, t):
    proxy.UpdatePipeline(t)
    return np.array(dsa.WrapDataObject(servermanager.Fetch(proxy)).Points, dtype=np.float64)


# The originals, once.
originals = [points(source, t) for t in times]
V, F = originals[0].shape[0], len(times)
diagonal = float(np.linalg.norm(originals[0].max(axis=0) - originals[0].min(axis=0)))

awc_path = os.path.join(out, 'cloth.awc')
start = time.time()
# Geometry only: the solver's Velocity array would travel losslessly and
# dominate the file (the codec compresses geometry).
SaveData(awc_path, proxy=source, BitsPerVertex=RATE, ReferenceBitsPerVertex=REFERENCE, ChooseArraysToWrite=1,
         PointDataArrays=[], CellDataArrays=[])
write_seconds = time.time() - start
vtp_bytes = sum(os.path.getsize(f) for f in glob.glob(os.path.join(series_dir, '*.vtp')))
awc_bytes = os.path.getsize(awc_path)


def read_back(budget):
    """Errors over the whole sequence and the median decode time per step."""
    reader = AWCReader(FileName=awc_path, BudgetMode='Bits per vertex', BitsPerVertex=budget)
    se, spread, worst, decode = 0.0, 0.0, 0.0, []
    for t, original in zip(times, originals):
        begin = time.time()
        reader.UpdatePipeline(t)
        decode.append(time.time() - begin)
        decoded = np.array(dsa.WrapDataObject(servermanager.Fetch(reader)).Points, dtype=np.float64)
        d2 = ((decoded - original) ** 2).sum(axis=1)
        se += d2.sum()
        worst = max(worst, math.sqrt(d2.max()))
        spread += ((original - original.mean(axis=0)) ** 2).sum()
    Delete(reader)
    return {'budget': budget, 'rmse': math.sqrt(se / (V * F)) / diagonal * 1e4, 'max': worst / diagonal * 1e4,
            'kg': 100 * math.sqrt(se / spread), 'decode_ms': 1e3 * sorted(decode)[len(decode) // 2]}


results = [read_back(RATE), read_back(LOW)]
curve = [read_back(b) for b in (1.0, 1.5, 2.0, 3.0, 4.0)]

# Side by side: original, decoded at the low budget, its error in colour.
picture = os.path.join(out, 'cloth-compare.png')
try:
    t = times[len(times) // 2]
    low = AWCReader(FileName=awc_path, BudgetMode='Bits per vertex', BitsPerVertex=LOW)
    compare = AWCCompare(Input=source, Decoded=low)
    view = CreateView('RenderView')
    view.ViewSize = [1500, 520]
    view.ViewTime = t
    view.OrientationAxesVisibility = 0
    width = float(np.ptp(originals[0][:, 0])) * 1.2
    Show(source, view)
    shifted = []
    for k, proxy in enumerate((low, compare)):
        moved = Transform(Input=proxy)
        moved.Transform.Translate = [(k + 1) * width, 0, 0]
        display = Show(moved, view)
        shifted.append(display)
    ColorBy(shifted[1], ('POINTS', 'ErrorMagnitude'))
    shifted[1].SetScalarBarVisibility(view, True)
    GetColorTransferFunction('ErrorMagnitude').ApplyPreset('Inferno (matplotlib)', True)
    centre = originals[0].mean(axis=0)
    view.CameraFocalPoint = [centre[0] + width, centre[1], centre[2]]
    view.CameraPosition = [centre[0] + width, centre[1] - 3.0 * width, centre[2] + 1.5 * width]
    view.CameraViewUp = [0, 0, 1]
    view.ResetCamera()
    SetActiveView(view)
    GetActiveCamera().Dolly(2.2)
    SaveScreenshot(picture, view, ImageResolution=[1500, 520])
except Exception as error:  # no X server: report, keep the numbers
    picture = 'not written (%s)' % error

plot = os.path.join(out, 'cloth-rate-distortion.png')
try:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    plt.figure(figsize=(5, 3.5))
    plt.semilogy([c['budget'] for c in curve], [c['rmse'] for c in curve], 'o-', label='AWC, I+P, anisotropic')
    plt.xlabel('bits per vertex per frame read')
    plt.ylabel('RMSE (x 1e-4 of the diagonal)')
    plt.title('Simulated cloth, %d vertices, %d frames' % (V, F))
    plt.grid(True, which='both', alpha=0.3)
    plt.legend()
    plt.tight_layout()
    plt.savefig(plot, dpi=110)
except Exception as error:
    plot = 'not written (%s)' % error

lines = [
    '# AWC demo: simulated cloth (%d vertices, %d frames, t = %.2f .. %.2f s)' % (V, F, times[0], times[-1]),
    '',
    '| | bytes | bits per vertex per frame | ratio |',
    '|---|---|---|---|',
    '| lossless .vtp series (zlib; points, cells and Velocity) | %d | %.1f | 1 |' % (vtp_bytes, 8.0 * vtp_bytes / (V * F)),
    '| raw float32 xyz, all frames | %d | 96.0 | %.1f:1 |' % (12 * V * F, vtp_bytes / (12.0 * V * F)),
    '| .awc at %g bpv (geometry and cells; Velocity not kept) | %d | %.2f | %.0f:1 |' % (
        RATE, awc_bytes, 8.0 * awc_bytes / (V * F), vtp_bytes / awc_bytes),
    '',
    'Written through the ParaView writer in %.1f s (reading the .vtp series included).' % write_seconds,
    '',
    '| read at | RMSE x1e-4 diag | max x1e-4 diag | KG error % | decode ms/step |',
    '|---|---|---|---|---|',
]
for r in results:
    lines.append('| %g bpv | %.2f | %.1f | %.4f | %.2f |' % (r['budget'], r['rmse'], r['max'], r['kg'], r['decode_ms']))
lines += ['', 'Files: %s (series), %s, %s (picture), %s (rate-distortion plot).' % (series_dir, awc_path, picture, plot)]
report = '\n'.join(lines) + '\n'
with open(os.path.join(out, 'report.md'), 'w') as f:
    f.write(report)
print(report)
print('Report written to %s' % os.path.join(out, 'report.md'))
