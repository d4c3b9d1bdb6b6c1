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
  - exactly the scene's arrays, with their types, in every frame (point:
    Velocity, Acceleration Float32 x 3; Stretch Float32; Pressure Float32
    for the ball; Contact UInt8, the flag Pinned UInt8 instead; cell:
    AreaRatio Float32), listed in the side file too; positions and every
    array finite;
  - "Velocity" is the motion: it agrees with the positions' finite
    differences on average;
  - "Acceleration" is the change of "Velocity" over each frame / DT (to
    Float32 rounding), frame 0's that of frame 1;
  - "AreaRatio" is exactly 1 at frame 0 and each triangle's area / its
    frame-0 area (recomputed from the points) later; no triangle below 0.1
    or above 3, 99.9 % within 0.5 .. 2, the median within 10 % of 1;
  - "Stretch" within 0.5 .. 1.6;
  - "Contact" is 0 or 1, every node with one is within 6 cm of a collider
    surface, and every node within 1 mm of one (or inside) has one.
cloth: it fell (centroid lower by 0.3 m, at g before any contact), it lies
  on the sphere (its top at the sphere's top), it drapes (heights 0.5 m
  apart at the end), it reaches the ground, no node is inside the sphere or
  the ground, and no link stretched past 1.6 times its rest length.
  "Stretch" is 1 at frame 0 and equals the mean length / frame-0 length
  over each node's links (the grid's edges and bending links); no "Contact"
  before t = 0.2 s, the first at 0.18 .. 0.3 s, more than 10 % of the nodes
  at the end, on the sphere and on the ground; before contact every node's
  "Acceleration" is that of Bullet's damped free fall, v <- (v + g h)(1 -
  kDP) per solver step (within 0.05 m/s^2).
flag: frame 0 is the flat flag; the pinned corners (the nodes within 3 cm of
  them) never move, not even by a bit, and have zero velocity and zero
  acceleration; "Pinned" marks exactly them; every other node moves; the
  wind holds the flag out (centroid at least 0.6 m from the pole in every
  frame) and swings it sideways, and it keeps fluttering through the run's
  second half; no link stretched past 1.6 times its rest length; "Stretch"
  as for the cloth.
tear: its mesh changes; check_tear.py lists its checks.
ball: a closed surface with its triangles facing out; the pressure inflated
  it before t = 0 and holds its volume within -25 % / +10 % of that in every
  frame; it falls, touches the ground without going through it, squashes on
  impact, bounces (its centre goes down, then up again by 0.1 m) and stays
  in one piece.  "Pressure" is one positive value per frame, Pressure x
  volume = kPR (Bullet's model) to 1e-4, and it rises on impact (by 3 % at
  least); every "Stretch" > 1 at t = 0 (the rest lengths are the uninflated
  hull's), its mean the cube root of the inflation (volume_at_t0 /
  volume_rest) within 2 %; "Contact" on more than 5 % of the nodes at the
  lowest frame; in flight "AreaRatio" stays within 2 % of 1 and the mean
  "Acceleration" within 0.5 m/s^2 of the damped free fall; on impact the
  mean upward acceleration exceeds g.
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
    # Every point and cell array: name -> (VTK type name, components, values
    # as float64, tuples x components).
    f.point_arrays, f.cell_arrays = {}, {}
    for data, arrays in ((out.GetPointData(), f.point_arrays), (out.GetCellData(), f.cell_arrays)):
        for i in range(data.GetNumberOfArrays()):
            a = data.GetArray(i)
            if a is None:  # not a numeric array
                arrays["(array %d)" % i] = ("?", 0, None)
                continue
            nc = a.GetNumberOfComponents()
            arrays[a.GetName()] = (a.GetDataTypeAsString(), nc,
                                   vtk_to_numpy(a).astype(np.float64).reshape(-1, nc))
    polys = out.GetPolys()
    f.offsets = vtk_to_numpy(polys.GetOffsetsArray()).astype(np.int64)
    f.connectivity = vtk_to_numpy(polys.GetConnectivityArray()).astype(np.int64)
    f.other_cells = out.GetNumberOfVerts() + out.GetNumberOfLines() + out.GetNumberOfStrips()
    return f


def expected_arrays(scene):
    """{name: (VTK type, components)} of the point and of the cell arrays."""
    point = {"Velocity": ("float", 3), "Acceleration": ("float", 3), "Stretch": ("float", 1)}
    if scene == "ball":
        point["Pressure"] = ("float", 1)
    point["Pinned" if scene == "flag" else "Contact"] = ("unsigned char", 1)
    return point, {"AreaRatio": ("float", 1)}


def describe(arrays):
    return ", ".join("%s %s x %s" % (k, v[0], v[1]) for k, v in arrays.items()) or "none"


def triangle_areas(p, tris):
    a, b, c = p[tris[:, 0]], p[tris[:, 1]], p[tris[:, 2]]
    return 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)


def node_stretch(p, links, rest, npts):
    """Per node: mean over its links of length / rest length."""
    ratio = np.linalg.norm(p[links[:, 1]] - p[links[:, 0]], axis=1) / rest
    total = np.bincount(links[:, 0], ratio, npts) + np.bincount(links[:, 1], ratio, npts)
    return total / (np.bincount(links[:, 0], minlength=npts) + np.bincount(links[:, 1], minlength=npts))


def grid_links(tris, nx, ny):
    """The links of a CreatePatch grid with shear diagonals and awc_simulate's
    bending links: every mesh edge (rows, columns and the one diagonal per
    quad) and the links to the nodes two rows and two columns away."""
    e = np.sort(np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]]), axis=1)
    e = np.unique(e, axis=0)
    ix, iy = np.meshgrid(np.arange(nx), np.arange(ny))
    ids = iy * nx + ix
    bend = np.concatenate([np.stack([ids[:, :-2].ravel(), ids[:, 2:].ravel()], axis=1),
                           np.stack([ids[:-2].ravel(), ids[2:].ravel()], axis=1)])
    return np.concatenate([e, bend])


def damped_free_fall(v0, frames, dt, substeps, h, damping, g=9.81):
    """Frame-by-frame acceleration of a node in free fall under Bullet's
    integrator: per solver step v <- (v + g h) (1 - kDP)."""
    v, out = np.array(v0, dtype=np.float64), []
    for _ in range(frames):
        start = v.copy()
        for _ in range(substeps):
            v = (v + np.array([0.0, 0.0, -g]) * h) * (1.0 - damping)
        out.append((v - start) / dt)
    return np.array(out)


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
    ap.add_argument("scene", choices=["cloth", "flag", "ball", "tear"])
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
    if scene == "tear":
        # Its own checks: a mesh per frame, none of the fixed-mesh ones below.
        meta_path = os.path.splitext(os.path.abspath(args.pvd))[0] + ".json"
        meta = {}
        if check(os.path.exists(meta_path), "side file %s exists" % os.path.basename(meta_path)):
            with open(meta_path) as fh:
                meta = json.load(fh)
            check(meta.get("frames") == nframes and meta.get("resolution") == n and
                  meta.get("points") == frames[0].points.shape[0], "side file counts agree")
            check(meta.get("point_arrays") == list(frames[0].point_arrays) and
                  meta.get("cell_arrays") == list(frames[0].cell_arrays), "side file lists the same arrays")
        sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
        import check_tear
        check_tear.run(frames, times, n, dt, meta, check)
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

    sizes = np.diff(f0.offsets)
    check(f0.other_cells == 0 and len(sizes) > 0 and np.all(sizes == 3), "all cells are triangles")
    tris = f0.connectivity.reshape(-1, 3)
    npts, ntris = f0.points.shape[0], len(tris)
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

    # The arrays: exactly these, with these types, in every frame.
    want_point, want_cell = expected_arrays(scene)
    def layout(arrays, tuples):
        return {k: (t, nc) if v is not None and len(v) == tuples else (t, nc, "wrong length")
                for k, (t, nc, v) in arrays.items()}
    check(all(layout(f.point_arrays, npts) == want_point for f in frames),
          "point arrays %s in every frame (found %s in frame 0)"
          % (describe(want_point), describe(layout(f0.point_arrays, npts))))
    check(all(layout(f.cell_arrays, ntris) == want_cell for f in frames),
          "cell arrays %s in every frame (found %s in frame 0)"
          % (describe(want_cell), describe(layout(f0.cell_arrays, ntris))))
    if failures:
        return report()
    P = np.stack([f.points for f in frames])   # frames x points x 3
    X = {k: np.stack([f.point_arrays[k][2] for f in frames]) for k in want_point}  # frames x points x nc
    Xc = {k: np.stack([f.cell_arrays[k][2] for f in frames]) for k in want_cell}   # frames x cells x nc
    bad = [k for k, v in list(X.items()) + list(Xc.items()) if not np.isfinite(v).all()]
    check(np.isfinite(P).all() and not bad, "positions and every array finite%s"
          % (" (not: %s)" % ", ".join(bad) if bad else ""))
    if failures:
        return report()
    V, A = X["Velocity"], X["Acceleration"]
    S, AR = X["Stretch"][:, :, 0], Xc["AreaRatio"][:, :, 0]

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
        check(meta.get("point_arrays") == list(f0.point_arrays) and
              meta.get("cell_arrays") == list(f0.cell_arrays), "side file lists the same arrays")

    z = P[:, :, 2]
    centroid = P.mean(axis=1)

    # Acceleration: the solver's velocity change over each frame / dt, as
    # awc_simulate computes it from the same Float32 velocities; frame 0 has
    # frame 1's (the change over the first frame).
    dv = (V[1:] - V[:-1]) / dt
    worst = np.abs(A[1:] - dv).max()
    check(np.all(np.abs(A[1:] - dv) <= 1e-6 * np.abs(dv) + 1e-9),
          "\"Acceleration\" is the change of \"Velocity\" over each frame / dt (worst deviation %.2g m/s^2)"
          % worst)
    check(np.array_equal(A[0], A[1]), "frame 0's \"Acceleration\" is frame 1's")

    # AreaRatio: each triangle's area over its frame-0 area.
    area0 = triangle_areas(P[0], tris)
    check(np.all(AR[0] == 1.0), "\"AreaRatio\" is exactly 1 at frame 0")
    ar = np.stack([triangle_areas(p, tris) for p in P]) / area0
    worst = (np.abs(AR - ar) / ar).max()
    check(worst < 1e-6, "\"AreaRatio\" is the area / frame-0 area of each triangle (worst deviation %.2g)" % worst)
    # Position-based links hold the triangles near their size; a fold can
    # crush one now and then (the default cloth: one to 0.18 for a frame).
    check(AR.min() > 0.1 and AR.max() < 3.0,
          "no triangle collapses below 0.1 or grows past 3 times its area (%.3f .. %.3f)" % (AR.min(), AR.max()))
    within = np.mean((AR > 0.5) & (AR < 2.0))
    check(within > 0.999, "%.4f %% of the triangle areas within 0.5 .. 2 times their frame-0 area" % (100 * within))
    med = np.median(AR, axis=1)
    check(np.abs(med - 1).max() < 0.1,
          "the median triangle keeps its area within 10 %% (%.3f .. %.3f)" % (med.min(), med.max()))

    # Stretch: per node, mean over its links of length / Bullet's rest length.
    check(S.min() > 0.5 and S.max() < 1.6,
          "\"Stretch\" within 0.5 .. 1.6 (%.3f .. %.3f)" % (S.min(), S.max()))
    if scene in ("cloth", "flag"):
        # The rest lengths are the initial grid's: 1 at frame 0, and the
        # same value recomputed from the positions and the grid's links.
        nx, ny = (n, n) if scene == "cloth" else (n, max(3, int(round(n * 1.0 / 1.5))))
        links = grid_links(tris, nx, ny)
        rest = np.linalg.norm(P[0][links[:, 1]] - P[0][links[:, 0]], axis=1)
        check(np.abs(S[0] - 1).max() < 1e-5, "\"Stretch\" is 1 at frame 0 (max |S - 1| %.2g)" % np.abs(S[0] - 1).max())
        worst = max(np.abs(node_stretch(p, links, rest, npts) - s).max() for p, s in zip(P, S))
        check(worst < 1e-5, "\"Stretch\" is each node's mean link length / rest length "
              "(%d links: mesh edges and bending links; worst deviation %.2g)" % (len(links), worst))

    # Contact: the nodes with a rigid contact in the last solver step.  Each
    # is at most a few cm from a collider surface (Bullet finds contacts at
    # the predicted positions, within the collision margins), and no node
    # touching or inside a collider lacks one.
    if "Contact" in X:
        C = X["Contact"][:, :, 0]
        check(np.all((C == 0) | (C == 1)), "\"Contact\" is 0 or 1")
        if scene == "cloth":
            dist = np.minimum(np.linalg.norm(P - np.array([0.0, 0.0, 0.5]), axis=2) - 0.5, z)
        else:
            dist = z
        flagged = C > 0
        check(flagged.any() and dist[flagged].max() < 0.06,
              "every node in \"Contact\" is within 6 cm of a collider (farthest %.3f m)"
              % (dist[flagged].max() if flagged.any() else float("nan")))
        touching = dist < 0.001
        check(not np.any(touching & ~flagged),
              "every node touching a collider (within 1 mm, or inside) is in \"Contact\" (%d of %d not)"
              % (np.count_nonzero(touching & ~flagged), np.count_nonzero(touching)))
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
            # Before contact every node falls alike, so each node's
            # Acceleration is that of Bullet's damped integrator exactly.
            C = X["Contact"][:, :, 0]
            check(not C[: k_free[-1] + 1].any(),
                  "no \"Contact\" before the cloth can reach the sphere (t < 0.2 s)")
            if meta:
                pred = damped_free_fall(V[0].mean(axis=0), k_free[-1], dt, meta["substeps"],
                                        meta["solver_step"], meta["damping"])
                dev = np.abs(A[1: k_free[-1] + 1] - pred[:, None, :]).max()
                check(dev < 0.05, "\"Acceleration\" in free fall: (v + g h)(1 - kDP) per solver step, "
                      "a_z %.3f .. %.3f m/s^2 (worst node off by %.3f)"
                      % (pred[:, 2].min(), pred[:, 2].max(), dev))
        C = X["Contact"][:, :, 0]
        hit = np.flatnonzero(C.any(axis=1))
        check(len(hit) > 0 and 0.18 < times[hit[0]] < 0.3,
              "\"Contact\" from when the cloth hits the sphere (t = %.3f s)"
              % (times[hit[0]] if len(hit) else float("nan")))
        check(C[-1].mean() > 0.1, "%.0f %% of the nodes in \"Contact\" at the end" % (100 * C[-1].mean()))
        d_sphere = np.abs(np.linalg.norm(P - np.array([0.0, 0.0, 0.5]), axis=2) - 0.5)
        on_sphere = (C > 0) & (d_sphere < 0.06) & (z > 0.1)
        check(on_sphere[-1].any() and ((C > 0) & (z < 0.06)).any(-1)[-1],
              "at the end, nodes in \"Contact\" both on the sphere (%d) and on the ground (%d)"
              % (on_sphere[-1].sum(), ((C[-1] > 0) & (z[-1] < 0.06)).sum()))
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
        check(np.abs(A[:, pins, :]).max() == 0, "the pinned corners have zero acceleration")
        pinned = X["Pinned"][:, :, 0]
        expect = np.zeros(npts)
        expect[pins] = 1
        check(np.all(pinned == expect), "\"Pinned\" is 1 on the %d pinned nodes, 0 elsewhere, in every frame"
              % len(pins))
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

        # Pressure: Bullet's model, kPR / volume, one value over the body.
        Pr = X["Pressure"][:, :, 0]
        check(np.all(Pr == Pr[:, :1]) and Pr.min() > 0,
              "\"Pressure\" is one positive value over the body in each frame (%.1f .. %.1f Pa)"
              % (Pr.min(), Pr.max()))
        if meta:
            pv = Pr[:, 0] * vols / meta["pressure_coefficient"]
            check(np.abs(pv - 1).max() < 1e-4,
                  "\"Pressure\" x volume = kPR in every frame (Bullet's kPR / V; ratio %.6f .. %.6f)"
                  % (pv.min(), pv.max()))
        check(Pr[k_low, 0] > 1.03 * Pr[0, 0],
              "squashing raises the pressure: %.1f Pa at the lowest frame, %.1f Pa at t = 0"
              % (Pr[k_low, 0], Pr[0, 0]))

        # Stretch: the rest lengths are the uninflated hull's, so at t = 0
        # every link is longer, on average by about the cube root of the
        # inflation.
        check(S[0].min() > 1.0, "inflated: every node's \"Stretch\" > 1 at t = 0 (least %.4f)" % S[0].min())
        if meta and "volume_rest" in meta:
            check(abs(vols[0] / meta["volume_at_t0"] - 1) < 1e-3, "side file's volume at t = 0 agrees")
            lin = (meta["volume_at_t0"] / meta["volume_rest"]) ** (1.0 / 3.0)
            check(abs(S[0].mean() / lin - 1) < 0.02,
                  "mean \"Stretch\" %.4f at t = 0, the cube root of the inflation %.4f"
                  % (S[0].mean(), lin))

        C = X["Contact"][:, :, 0]
        hit = np.flatnonzero(C.any(axis=1))
        check(len(hit) > 0 and hit[0] <= k_low and C[k_low].mean() > 0.05,
              "\"Contact\" on landing: %.0f %% of the nodes at the lowest frame" % (100 * C[k_low].mean()))
        if len(hit) > 0 and hit[0] > 1:
            flight = np.arange(1, hit[0])  # frames whose velocity change saw no contact
            dev = np.abs(AR[: hit[0]] - 1).max()
            check(dev < 0.02, "in flight the ball keeps its shape: \"AreaRatio\" within 1 +- %.3f" % dev)
            if meta:
                pred = damped_free_fall(V[0].mean(axis=0), hit[0] - 1, dt, meta["substeps"],
                                        meta["solver_step"], meta["damping"])
                dev = np.abs(A[flight].mean(axis=1) - pred).max()
                check(dev < 0.5, "\"Acceleration\" in flight: mean a_z %.2f .. %.2f m/s^2, "
                      "off the damped free fall by %.3f at most"
                      % (A[flight, :, 2].mean(axis=1).min(), A[flight, :, 2].mean(axis=1).max(), dev))
        az = A[:, :, 2].mean(axis=1)
        check(az.max() > 9.81, "the ground stops the ball: mean a_z up to %.1f m/s^2 on impact" % az.max())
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
