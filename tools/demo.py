# pvbatch tools/demo.py BUILD_DIR DEMO_DIR
#
# The README demo, after awc_simulate has written DEMO_DIR/cloth/cloth.pvd:
# compress the series, every solver array included, to .awc through the
# ParaView writer at its defaults (arrays: every value within 1e-3 of the
# array's range), read it back through the reader at two budgets, and report
# sizes against the lossless .vtp series with the same arrays, each array's
# measured max error, rates, geometry errors and step times; write a
# side-by-side picture (original and decoded coloured by their Velocity, the
# geometry error) and a rate-distortion plot.  Run under an X server
# (xvfb-run) for the picture.
import glob
import json
import math
import os
import subprocess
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


def arrays_of(proxy, t):
    """{(association, name): float64 values} of every point and cell array."""
    proxy.UpdatePipeline(t)
    data = servermanager.Fetch(proxy)
    out = {}
    for kind, fields in (('point', data.GetPointData()), ('cell', data.GetCellData())):
        for i in range(fields.GetNumberOfArrays()):
            a = fields.GetArray(i)
            if a is not None:
                out[(kind, a.GetName())] = np.array(dsa.vtkDataArrayToVTKArray(a), dtype=np.float64)
    return out


def value_range(v):
    v = v.reshape(len(v), -1)
    return float(max(np.ptp(c) for c in v.T))


# The originals, once, and how long a .vtp step takes to read.
vtp_step = []
originals, original_arrays = [], []
for t in times:
    begin = time.time()
    source.UpdatePipeline(t)
    vtp_step.append(time.time() - begin)
    originals.append(points(source, t))
    original_arrays.append(arrays_of(source, t))
V, F = originals[0].shape[0], len(times)
diagonal = float(np.linalg.norm(originals[0].max(axis=0) - originals[0].min(axis=0)))

awc_path = os.path.join(out, 'cloth.awc')
start = time.time()
# Every array the solver wrote, at the writer's default coding.
SaveData(awc_path, proxy=source, BitsPerVertex=RATE, ReferenceBitsPerVertex=REFERENCE)
write_seconds = time.time() - start
info = json.loads(subprocess.run([os.path.join(build, 'bin', 'awc'), 'info', awc_path, '--json'], check=True,
                                 capture_output=True, text=True).stdout)
vtp_bytes = sum(os.path.getsize(f) for f in glob.glob(os.path.join(series_dir, '*.vtp')))
awc_bytes = os.path.getsize(awc_path)


def read_back(budget, **properties):
    """Errors over the whole sequence and the median decode time per step."""
    reader = AWCReader(FileName=awc_path, BudgetMode='Bits per vertex', BitsPerVertex=budget, **properties)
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
velocity_only = read_back(RATE, PointArrayStatus=['Velocity'], CellArrayStatus=[])
curve = [read_back(b, PointArrayStatus=[], CellArrayStatus=[]) for b in (1.0, 1.5, 2.0, 3.0, 4.0)]

# Every value of every array of every step, decoded at the stored quality,
# against the original: the largest error relative to the array's range
# over the steps so far (what the writer's default guarantees).
reader = AWCReader(FileName=awc_path, BudgetMode='Full')
array_error, running = {}, {}
for t, want in zip(times, original_arrays):
    got = arrays_of(reader, t)
    for key, x in want.items():
        running[key] = max(running.get(key, 0.0), value_range(x))
        err = float(np.max(np.abs(got[key] - x)))
        relative = err / running[key] if running[key] > 0 else (0.0 if err == 0 else math.inf)
        array_error[key] = max(array_error.get(key, (0.0, 0.0)), (relative, err))
Delete(reader)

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
    # Original and decoded coloured by their own Velocity through one colour
    # map: the decoded field should look the same.
    original_display = Show(source, view)
    ColorBy(original_display, ('POINTS', 'Velocity', 'Magnitude'))
    shifted = []
    for k, proxy in enumerate((low, compare)):
        moved = Transform(Input=proxy)
        moved.Transform.Translate = [(k + 1) * width, 0, 0]
        display = Show(moved, view)
        shifted.append(display)
    ColorBy(shifted[0], ('POINTS', 'Velocity', 'Magnitude'))
    velocity_lut = GetColorTransferFunction('Velocity')
    velocity_lut.ApplyPreset('Viridis (matplotlib)', True)
    original_display.RescaleTransferFunctionToDataRange(False, True)
    original_display.SetScalarBarVisibility(view, True)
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
    plt.semilogy([c['budget'] for c in curve], [c['rmse'] for c in curve], 'o-', label='AWC geometry, I+P, anisotropic')
    plt.xlabel('bits per vertex per frame read')
    plt.ylabel('RMSE (x 1e-4 of the diagonal)')
    plt.title('Simulated cloth, %d vertices, %d frames' % (V, F))
    plt.grid(True, which='both', alpha=0.3)
    plt.legend()
    plt.tight_layout()
    plt.savefig(plot, dpi=110)
except Exception as error:
    plot = 'not written (%s)' % error

names = ', '.join(sorted(name for _, name in original_arrays[0]))
lines = [
    '# AWC demo: simulated cloth (%d vertices, %d frames, t = %.2f .. %.2f s)' % (V, F, times[0], times[-1]),
    '',
    '| | bytes | bits per vertex per frame | ratio |',
    '|---|---|---|---|',
    '| lossless .vtp series (zlib; points, cells, %s) | %d | %.1f | 1 |' % (names, vtp_bytes, 8.0 * vtp_bytes / (V * F)),
    '| .awc: geometry at %g bpv, every array at the writer\'s default | %d | %.2f | %.1f:1 |' % (
        RATE, awc_bytes, 8.0 * awc_bytes / (V * F), vtp_bytes / awc_bytes),
    '',
    'Written through the ParaView writer in %.1f s (reading the .vtp series included).' % write_seconds,
    '',
    '| array | coding | bytes in the .awc | bits per value | max error (absolute) | max error / range so far |',
    '|---|---|---|---|---|---|',
]
for a in info['arrays']:
    relative, err = array_error[(a['association'], a['name'])]
    lines.append('| %s (%s) | %s | %d | %.2f | %.4g | %.3g |' % (a['name'], a['association'], a['coding'], a['bytes'],
                                                                 a['bitsPerValue'], err, relative))
lines += [
    '',
    'Geometry streams: %d bytes; the rest is the static part (cells, parametric frame, hierarchy) and the index.'
    % info['geometryStreamBytes'],
    '',
    '| read at | RMSE x1e-4 diag | max x1e-4 diag | KG error % | step ms (all arrays) |',
    '|---|---|---|---|---|',
]
for r in results:
    lines.append('| %g bpv | %.2f | %.1f | %.4f | %.2f |' % (r['budget'], r['rmse'], r['max'], r['kg'], r['decode_ms']))
vtp_ms = 1e3 * sorted(vtp_step)[len(vtp_step) // 2]
lines += ['', 'A step through the pvbatch reader (median): the .vtp series %.1f ms; the .awc at %g bpv with every '
          'array %.1f ms, with Velocity only %.1f ms.' % (vtp_ms, RATE, results[0]['decode_ms'], velocity_only['decode_ms'])]
lines += ['', 'Files: %s (series), %s, %s (picture), %s (rate-distortion plot).' % (series_dir, awc_path, picture, plot)]
report = '\n'.join(lines) + '\n'
with open(os.path.join(out, 'report.md'), 'w') as f:
    f.write(report)
print(report)
print('Report written to %s' % os.path.join(out, 'report.md'))
