"""Checks an awc_simulate series: the files, and that the physics happened.

    pvbatch check_scene.py SCENE SERIES.pvd --resolution N --frames F --dt DT

Exit status 0 when every check passes, 1 (with the failed checks listed)
otherwise.  The expected counts and times come from the command line, i.e.
from what the test asked awc_simulate for, not from the files themselves.

Every scene:
  - the .pvd lists F datasets, in order, with timestep k * DT;
  - every .vtp reads back with vtkXMLPolyDataReader without an error;
  - the point count is the expected one and the same in every frame;
  - the cells are triangles, every point is in one, none is degenerate,
    they are consistently oriented, and the connectivity is identical in
    every frame;
  - positions and the 3-component Float32 "Velocity" array are finite;
  - "Velocity" is the motion: it agrees with the positions' finite
    differences on average.
cloth: it fell (centroid lower by 0.3 m, at g before any contact), it lies
  on the sphere (its top at the sphere's top), it drapes (heights 0.5 m
  apart at the end), it reaches the ground, no node is inside the sphere or
  the ground, and no link stretched past 1.6 times its rest length.
flag: frame 0 is the flat flag; the pinned corners (the nodes within 3 cm of
  them) never move, not even by a bit, and have zero velocity; every other
  node moves; the wind holds the flag out (centroid at least 0.6 m from the
  pole in every frame) and swings it sideways, and it keeps fluttering
  through the run's second half; no link stretched past 1.6 times its rest
  length.
ball: a closed surface with its triangles facing out; the pressure inflated
  it before t = 0 and holds its volume within -25 % / +10 % of that in every
  frame; it falls, touches the ground without going through it, squashes on
  impact, bounces (its centre goes down, then up again by 0.1 m) and stays
  in one piece.
"""

import argparse
import json
import math
import os
import sys
import xml.etree.ElementTree as ET

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader

failures = []


def check(ok, message):
    if not ok:
        failures.append(message)
    print(("  ok    " if ok else "  FAIL  ") + message)
    return ok


def read_pvd(path):
    root = ET.parse(path).getroot()
    if root.tag != "VTKFile" or root.get("type") != "Collection":
        raise RuntimeError("%s is not a VTK Collection file" % path)
    sets = root.findall("./Collection/DataSet")
    return [(float(d.get("timestep")), d.get("file"), d.get("part")) for d in sets]


class Frame:
    pass


def read_vtp(path):
    errors = []
    reader = vtkXMLPolyDataReader()
    reader.AddObserver("ErrorEvent", lambda obj, ev: errors.append(ev))
    reader.AddObserver("WarningEvent", lambda obj, ev: errors.append(ev))
    reader.SetFileName(path)
    reader.Update()
    out = reader.GetOutput()
    f = Frame()
    f.errors = errors
    f.points = None
    if out is None or out.GetPoints() is None:
        return f
    f.points = vtk_to_numpy(out.GetPoints().GetData()).astype(np.float64).reshape(-1, 3)
    f.points_type = out.GetPoints().GetData().GetDataTypeAsString()
    vel = out.GetPointData().GetArray("Velocity")
    f.velocity = None
    if vel is not None:
        f.velocity_type = vel.GetDataTypeAsString()
        f.velocity_components = vel.GetNumberOfComponents()
        f.velocity = vtk_to_numpy(vel).astype(np.float64).reshape(-1, vel.GetNumberOfComponents())
    polys = out.GetPolys()
    f.offsets = vtk_to_numpy(polys.GetOffsetsArray()).astype(np.int64)
    f.connectivity = vtk_to_numpy(polys.GetConnectivityArray()).astype(np.int64)
    f.other_cells = out.GetNumberOfVerts() + out.GetNumberOfLines() + out.GetNumberOfStrips()
    return f


def enclosed_volume(p, tris):
    a, b, c = p[tris[:, 0]], p[tris[:, 1]], p[tris[:, 2]]
    return abs(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)


def grid_stretch(p, nx, ny, rest_x, rest_y):
    g = p.reshape(ny, nx, 3)
    ex = np.linalg.norm(g[:, 1:] - g[:, :-1], axis=2) / rest_x
    ey = np.linalg.norm(g[1:] - g[:-1], axis=2) / rest_y
    return max(ex.max(), ey.max())


def main(argv):
    ap = argparse.ArgumentParser()
    ap.add_argument("scene", choices=["cloth", "flag", "ball"])
    ap.add_argument("pvd")
    ap.add_argument("--resolution", type=int, required=True)
    ap.add_argument("--frames", type=int, required=True)
    ap.add_argument("--dt", type=float, required=True)
    args = ap.parse_args(argv)
    scene, n, nframes, dt = args.scene, args.resolution, args.frames, args.dt
    folder = os.path.dirname(os.path.abspath(args.pvd))
    print("check_scene.py %s %s (resolution %d, %d frames, dt %g s)" % (scene, args.pvd, n, nframes, dt))

    # --- files ------------------------------------------------------------------
    entries = read_pvd(args.pvd)
    check(len(entries) == nframes, "the .pvd lists %d datasets (expected %d)" % (len(entries), nframes))
    times = np.array([e[0] for e in entries])
    expected_times = np.arange(len(entries)) * dt
    check(len(entries) > 0 and np.allclose(times, expected_times, rtol=0, atol=1e-9 * max(1.0, nframes * dt)),
          "timesteps are k * dt (max error %.3g s)"
          % (np.abs(times - expected_times).max() if len(entries) else float("nan")))
    check(all(e[2] == "0" for e in entries), "one part per timestep")

    frames = []
    for t, name, _ in entries:
        f = read_vtp(os.path.join(folder, name))
        if f.points is None or f.errors:
            check(False, "%s reads back without an error" % name)
            return report()
        frames.append(f)
    check(True, "all %d .vtp files read back without an error" % len(frames))
    if len(frames) < 3:
        check(False, "at least 3 frames to check the physics")
        return report()

    counts = sorted(set(f.points.shape[0] for f in frames))
    if scene == "ball":
        # CreateEllipsoid's convex hull merges a few of the N points it is
        # given (1024 -> 991) and saturates near 1150.
        lo = min(int(0.9 * n), 1100)
        check(len(counts) == 1 and lo <= counts[0] <= n,
              "point count %s in every frame (expected %d .. %d)" % (counts, lo, n))
    else:
        expected_points = {"cloth": n * n, "flag": n * max(3, int(round(n * 1.0 / 1.5)))}[scene]
        check(counts == [expected_points],
              "point count %s in every frame (expected %d)" % (counts, expected_points))
    f0 = frames[0]
    check(all(f.points_type == "float" for f in frames), "points are Float32")
    check(all(f.velocity is not None and f.velocity_type == "float" and f.velocity_components == 3
              for f in frames), "a 3-component Float32 point array \"Velocity\" in every frame")
    if failures:
        return report()

    sizes = np.diff(f0.offsets)
    check(f0.other_cells == 0 and len(sizes) > 0 and np.all(sizes == 3), "all cells are triangles")
    tris = f0.connectivity.reshape(-1, 3)
    npts = f0.points.shape[0]
    check(tris.min() >= 0 and tris.max() < npts, "cell point ids in range")
    check(np.all((tris[:, 0] != tris[:, 1]) & (tris[:, 1] != tris[:, 2]) & (tris[:, 0] != tris[:, 2])),
          "no triangle repeats a point")
    check(np.unique(tris).size == npts, "every point is in a triangle")
    # Consistently oriented manifold: no directed edge twice.
    edges = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    directed = {tuple(e) for e in edges.tolist()}
    check(len(directed) == len(edges), "consistently oriented triangles (no directed edge twice)")
    same = all(np.array_equal(f.offsets, f0.offsets) and np.array_equal(f.connectivity, f0.connectivity)
               for f in frames)
    check(same, "connectivity identical in all %d frames" % len(frames))
    P = np.stack([f.points for f in frames])   # frames x points x 3
    V = np.stack([f.velocity for f in frames])
    check(np.isfinite(P).all() and np.isfinite(V).all(), "positions and velocities finite")
    if failures:
        return report()

    # Velocity against finite differences: Bullet's positions advance by the
    # node velocity of each solver step, so the frame-to-frame displacement
    # over dt is close to the mean of the velocities at its two ends, except
    # at impacts.  Compared over the whole run, weighted by speed.
    fd = (P[1:] - P[:-1]) / dt
    mid = 0.5 * (V[1:] + V[:-1])
    moving = np.linalg.norm(fd, axis=2).sum()
    rel = np.linalg.norm(fd - mid, axis=2).sum() / max(moving, 1e-12)
    check(moving > 0 and rel < 0.35,
          "\"Velocity\" matches the motion (mean |dx/dt - v| / |dx/dt| = %.3f)" % rel)
    cos = (fd * mid).sum() / max(np.linalg.norm(fd) * np.linalg.norm(mid), 1e-12)
    check(cos > 0.9, "\"Velocity\" points the way the nodes move (cosine %.3f)" % cos)

    meta_path = os.path.splitext(os.path.abspath(args.pvd))[0] + ".json"
    meta = {}
    if check(os.path.exists(meta_path), "side file %s exists" % os.path.basename(meta_path)):
        with open(meta_path) as fh:
            meta = json.load(fh)
        check(meta.get("points") == npts and meta.get("frames") == nframes, "side file counts agree")

    z = P[:, :, 2]
    centroid = P.mean(axis=1)
    if scene == "cloth":
        c, r = np.array([0.0, 0.0, 0.5]), 0.5
        check(centroid[-1, 2] < centroid[0, 2] - 0.3,
              "the cloth fell: centroid z %.3f -> %.3f m" % (centroid[0, 2], centroid[-1, 2]))
        check(np.all(np.diff(centroid[: min(10, len(P)), 2]) < 0), "falling during the first frames")
        # Free fall before anything is hit (the first 0.24 m take 0.22 s):
        # v_z = -g t, up to the damping (kDP, 10 % at most here).
        k_free = [k for k in range(1, len(P)) if times[k] < 0.2]
        if k_free:
            vz = V[k_free, :, 2].mean(axis=1)
            g_est = -(vz / times[k_free])
            check(np.all(np.abs(g_est - 9.81) < 1.0),
                  "free fall at g before contact (estimated %.2f m/s^2)" % g_est.mean())
        top = z[-1].max()
        check(abs(top - 1.0) < 0.06, "the cloth lies over the sphere (its top at z = %.3f m)" % top)
        spread = z[-1].max() - z[-1].min()
        check(spread > 0.5, "the cloth drapes: heights at the end span %.3f m" % spread)
        check(z[-1].min() < 0.1, "the cloth reaches the ground (lowest z %.3f m)" % z[-1].min())
        inside = (np.linalg.norm(P - c, axis=2) - r).min()
        check(inside > -0.03, "no node inside the sphere (deepest %.3f m)" % inside)
        check(z.min() > -0.03, "no node below the ground (lowest %.3f m)" % z.min())
        rest = 2.0 / (n - 1)
        worst = max(grid_stretch(p, n, n, rest, rest) for p in P)
        check(worst < 1.6, "no link stretched past 1.6x rest (worst %.2f)" % worst)
    elif scene == "flag":
        nx, nz = n, max(3, int(round(n * 1.0 / 1.5)))
        # Pinned: the nodes within 3 cm of the two pole-side corners of the
        # initial grid (x along the flag, z up; the pole at x = 0, z 2..3 m).
        ix, iz = np.meshgrid(np.arange(nx), np.arange(nz))
        gx, gz = 1.5 * ix.ravel() / (nx - 1), 1.0 * iz.ravel() / (nz - 1)
        pins = np.flatnonzero((np.hypot(gx, gz) <= 0.03 + 1e-9) | (np.hypot(gx, 1.0 - gz) <= 0.03 + 1e-9))
        check(0 in pins and (nz - 1) * nx in pins, "the corner nodes are among the %d pinned" % len(pins))
        if meta:
            check(meta.get("pinned_nodes") == pins.tolist(), "side file names the same pinned nodes")
        grid = np.stack([gx, np.zeros_like(gx), 2.0 + gz], axis=1)
        check(np.abs(P[0] - grid).max() < 1e-5, "frame 0 is the flat initial flag")
        check(all(np.array_equal(p[pins], P[0, pins]) for p in P),
              "the pinned nodes' positions are bit-identical in every frame")
        drift = np.abs(P[:, pins, :] - grid[pins]).max()
        check(drift < 1e-6, "the pinned corners stay at the pole (max drift %.2g m)" % drift)
        check(np.abs(V[:, pins, :]).max() == 0, "the pinned corners have zero velocity")
        free = np.setdiff1d(np.arange(npts), pins)
        moved = np.linalg.norm(P[:, free] - P[0, free], axis=2).max(axis=0)
        check(moved.min() > 0.001 and np.median(moved) > 0.1,
              "every free node moves (displacement: least %.4f m, median %.3f m)"
              % (moved.min(), np.median(moved)))
        out = centroid[:, 0].min()
        check(out > 0.6, "the wind holds the flag out: centroid x >= %.3f m from the pole" % out)
        lateral = np.abs(centroid[:, 1]).max()
        check(lateral > 0.05, "the flag swings sideways with the wind (|centroid y| up to %.3f m)" % lateral)
        half = len(P) // 2
        speed = np.linalg.norm(V[half:], axis=2).mean(axis=1)
        check(speed.min() > 0.1,
              "it keeps fluttering: mean node speed >= %.2f m/s in the second half" % speed.min())
        rest_x, rest_z = 1.5 / (nx - 1), 1.0 / (nz - 1)
        worst = max(grid_stretch(p, nx, nz, rest_x, rest_z) for p in P)
        check(worst < 1.6, "no link stretched past 1.6x rest (worst %.2f)" % worst)
    elif scene == "ball":
        r0 = 0.4
        closed = all((b, a) in directed for a, b in directed)
        check(closed, "a closed surface: every edge in two triangles")
        signed = np.einsum("ij,ij->i", P[0][tris[:, 0]], np.cross(P[0][tris[:, 1]], P[0][tris[:, 2]])).sum()
        check(signed > 0, "triangles face outwards")
        vols = np.array([enclosed_volume(p, tris) for p in P])
        v_sphere = 4.0 / 3.0 * math.pi * r0 ** 3
        check(vols[0] > 1.02 * v_sphere,
              "inflated at t = 0: volume %.4f m^3 vs %.4f uninflated" % (vols[0], v_sphere))
        ratio = vols / vols[0]
        check(ratio.min() > 0.75 and ratio.max() < 1.10,
              "pressure holds the volume: %.3f .. %.3f of the t = 0 volume" % (ratio.min(), ratio.max()))
        cz = centroid[:, 2]
        k_low = int(np.argmin(cz[: len(cz)]))
        check(cz[0] - cz[k_low] > 0.3, "the ball falls: centre z %.3f -> %.3f m" % (cz[0], cz[k_low]))
        check(k_low < len(cz) - 1 and cz[k_low:].max() - cz[k_low] > 0.1,
              "it bounces: centre back up by %.3f m after frame %d"
              % ((cz[k_low:].max() - cz[k_low]), k_low))
        check(z.min() < 0.05, "it touches the ground (lowest z %.3f m)" % z.min())
        check(z.min() > -0.03, "it does not go through the ground (lowest z %.3f m)" % z.min())
        height = z.max(axis=1) - z.min(axis=1)
        check(height[k_low] < 0.9 * height[0],
              "it squashes on impact: height %.3f m vs %.3f m" % (height[k_low], height[0]))
        spread = np.linalg.norm(P - centroid[:, None, :], axis=2)
        check(spread.max() < 2.5 * r0, "it stays in one piece (farthest node %.3f m from the centre)" % spread.max())
    return report()


def report():
    if failures:
        print("check_scene.py: %d check(s) failed" % len(failures))
        for f in failures:
            print("  - " + f)
        return 1
    print("check_scene.py: all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
