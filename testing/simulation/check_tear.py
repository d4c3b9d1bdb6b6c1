"""The checks of the tear scene, whose mesh changes (check_scene.py calls run()).

Every frame (each distinct mesh once):
  - triangles only, point ids in range, none repeating a point or without
    area; every point in a triangle; no directed edge twice (consistently
    oriented, and so every edge in at most two triangles); one piece;
  - exactly the arrays Velocity, Acceleration (Float32 x 3), Stretch
    (Float32), Pinned (UInt8), AreaRatio (Float32); everything finite.
The series:
  - frame 0 is the flat N x N cloth (x 0..1 m, y = 0, z bottom_z .. +1 m)
    in CreatePatch's order, then the slit's points;
  - the mesh changes at 2 frames or more, the side file's "meshes" list
    names exactly those; it only grows: the frame before's points are the
    first ones (moved by no more than the fastest node would), the new
    points lie on the torn edges, near a point of the frame before, and
    there are more triangles;
  - it keeps still in between: more than half the frames after the first
    change have the mesh of the frame before, and some run of 3 or more lies
    between two changes;
  - the tear runs up from the slit: the new points stay near the middle
    (x within 0.15 m of the slit) and below the rod, the last change's
    highest new point above the first's;
  - "Pinned" is 1 on the side file's pinned nodes, 0 elsewhere; the rod's
    nodes never move (bit for bit), with zero velocity and acceleration;
    the grips move apart at their speed (positions), their "Velocity" that
    speed less Bullet's damping (kDP), their "Acceleration" zero after frame
    1; the free nodes move (all of the lower half by 1 cm or more);
  - "Velocity" matches the points' motion (finite differences, over the
    points two frames share, not at a change and the frame after, where a
    cut's recoil is faster than a frame), "Acceleration" is the change of "Velocity"
    over dt on those points (Float32 rounding), frame 0's that of frame 1;
  - "Stretch" within 0.5 .. 2.0, 1 at frame 0, and at every node whose
    edges are all frame 0's, the mean length / frame-0 length over them;
  - "AreaRatio" exactly 1 at frame 0, area / frame-0 area for every
    triangle of frame 0 still there, within 0 .. 4 (a slit's sides fold
    and crush a few), 95 % within 0.5 .. 2, the median within 10 % of 1.
"""

import numpy as np

POINT = {"Velocity": ("float", 3), "Acceleration": ("float", 3), "Stretch": ("float", 1),
         "Pinned": ("unsigned char", 1)}
CELL = {"AreaRatio": ("float", 1)}


def areas(p, tris):
    a, b, c = p[tris[:, 0]], p[tris[:, 1]], p[tris[:, 2]]
    return 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)


def pieces(npts, tris):
    """Number of connected pieces (through the triangles' points)."""
    parent = np.arange(npts)

    def root(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i
    for a, b, c in tris.tolist():
        ra, rb, rc = root(a), root(b), root(c)
        parent[rb] = ra
        parent[rc] = ra
    return len({root(i) for i in range(npts)})


def edges_of(tris):
    """Undirected edges, (lower id, higher id), one row each."""
    e = np.sort(np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]]), axis=1)
    return np.unique(e, axis=0)


def node_stretch(p, e, rest, npts):
    ratio = np.linalg.norm(p[e[:, 1]] - p[e[:, 0]], axis=1) / rest
    total = np.bincount(e[:, 0], ratio, npts) + np.bincount(e[:, 1], ratio, npts)
    return total / (np.bincount(e[:, 0], minlength=npts) + np.bincount(e[:, 1], minlength=npts))


def run(frames, times, n, dt, meta, check):
    nf = len(frames)
    meshes = [f.connectivity.reshape(-1, 3) for f in frames]
    npts = [f.points.shape[0] for f in frames]
    changed = [k for k in range(1, nf) if not (npts[k] == npts[k - 1] and
                                              np.array_equal(meshes[k], meshes[k - 1]))]

    # --- each mesh -------------------------------------------------------------
    bad = []
    for k, f in enumerate(frames):
        if k > 0 and k not in changed:
            continue
        t, m = f.points.shape[0], meshes[k]
        ok = (f.other_cells == 0 and len(m) > 0 and np.all(np.diff(f.offsets) == 3) and
              m.min() >= 0 and m.max() < t and
              np.all((m[:, 0] != m[:, 1]) & (m[:, 1] != m[:, 2]) & (m[:, 0] != m[:, 2])) and
              np.unique(m).size == t)
        directed = np.concatenate([m[:, [0, 1]], m[:, [1, 2]], m[:, [2, 0]]])
        ok = ok and len(np.unique(directed, axis=0)) == len(directed) and pieces(t, m) == 1
        if not ok:
            bad.append(k)
    check(not bad, "every frame's mesh is triangles, every point in one, none repeating a point, "
          "consistently oriented (no directed edge twice, so no edge in three), one piece "
          "(%d distinct meshes%s)" % (len(changed) + 1, "; not frames %s" % bad[:5] if bad else ""))
    flat = [k for k in range(nf) if areas(frames[k].points, meshes[k]).min() <= 0]
    check(not flat, "no triangle without area in any frame%s" % (" (frames %s)" % flat[:5] if flat else ""))
    check(all(f.points_type == "float" for f in frames), "points are Float32")

    def layout(arrays, tuples):
        return {k: (t, nc) if v is not None and len(v) == tuples else (t, nc, "wrong length")
                for k, (t, nc, v) in arrays.items()}
    check(all(layout(f.point_arrays, npts[k]) == POINT and layout(f.cell_arrays, len(meshes[k])) == CELL
              for k, f in enumerate(frames)),
          "the arrays Velocity, Acceleration, Stretch, Pinned and AreaRatio, with their types, in every frame")
    finite = all(np.isfinite(f.points).all() and
                 all(np.isfinite(v[2]).all() for v in list(f.point_arrays.values()) + list(f.cell_arrays.values()))
                 for f in frames)
    check(finite, "positions and every array finite")
    if bad or flat or not finite or not all(layout(f.point_arrays, npts[k]) == POINT for k, f in enumerate(frames)):
        return

    # --- frame 0, and how the mesh changes -----------------------------------------
    P = [f.points for f in frames]
    V = [f.point_arrays["Velocity"][2] for f in frames]
    A = [f.point_arrays["Acceleration"][2] for f in frames]
    S = [f.point_arrays["Stretch"][2][:, 0] for f in frames]
    AR = [f.cell_arrays["AreaRatio"][2][:, 0] for f in frames]
    pin = [f.point_arrays["Pinned"][2][:, 0] for f in frames]
    bottom = meta.get("bottom_z", 0.5)
    ix, iz = np.meshgrid(np.arange(n), np.arange(n))
    grid = np.stack([ix.ravel() / (n - 1.0), np.zeros(n * n), bottom + iz.ravel() / (n - 1.0)], axis=1)
    check(npts[0] > n * n and np.abs(P[0][: n * n] - grid).max() < 1e-5,
          "frame 0: the flat %d x %d cloth, then %d points of the slit" % (n, n, npts[0] - n * n))
    listed = [m[0] for m in meta.get("meshes", [])[1:]]
    check(len(changed) >= 2 and listed == changed,
          "the mesh changes at %d frames (%s), as the side file says" % (len(changed), changed[:20]))
    check(meta.get("meshes", [[0, -1]])[0][1:] == [npts[0], len(meshes[0])] and
          all(m[1:] == [npts[m[0]], len(meshes[m[0]])] for m in meta.get("meshes", [])[1:] if m[0] < nf),
          "the side file's point and triangle counts agree")
    if len(changed) < 2:
        return
    grows = all(npts[k] > npts[k - 1] and len(meshes[k]) > len(meshes[k - 1]) for k in changed)
    check(grows, "at each change points and triangles are added")
    speed = max(np.linalg.norm(v, axis=1).max() for v in V)
    moved = max(np.linalg.norm(P[k][: npts[k - 1]] - P[k - 1], axis=1).max() for k in range(1, nf))
    check(moved < 2.0 * speed * dt + 1e-6,
          "the earlier points keep their ids: none jumps (at most %.4f m per frame, fastest node %.2f m/s)"
          % (moved, speed))
    spacing = 1.0 / (n - 1)
    near = max((np.linalg.norm(P[k][npts[k - 1]:, None, :] - P[k - 1][None, :, :], axis=2).min(axis=1).max()
                for k in changed), default=0)
    check(near < 2 * spacing, "new points appear next to the frame before's (within %.4f m; grid %.4f m)"
          % (near, spacing))
    still = [k for k in range(changed[0] + 1, nf) if k not in changed]
    runs = np.diff(changed) - 1
    check(len(still) > 0.5 * (nf - changed[0] - 1) and runs.max() >= 3,
          "the mesh keeps still between changes: %d of the %d frames after the first change, runs of "
          "up to %d frames between changes" % (len(still), nf - changed[0] - 1, runs.max()))

    # The tear: the points made during the run, where they appear.
    new = np.concatenate([P[k][npts[k - 1]:] for k in changed])
    slit_x = (meta.get("slit_column", n // 2 - 1) + 0.5) * spacing
    check(len(new) > 0 and np.abs(new[:, 0] - slit_x).max() < 0.15 and new[:, 2].max() < bottom + 1.0,
          "the tear stays in the middle, below the rod (new points at x %.3f .. %.3f m, z up to %.3f m)"
          % (new[:, 0].min(), new[:, 0].max(), new[:, 2].max()))
    rise = P[changed[-1]][npts[changed[-1] - 1]:, 2].max() - P[changed[0]][npts[changed[0] - 1]:, 2].max()
    check(rise > 0.5 * spacing * (len(changed) - 1),
          "the tear runs up: its top rises by %.3f m from the first change to the last" % rise)

    # --- pins: the rod and the grips ------------------------------------------------
    pinned = np.array(meta.get("pinned_nodes", []), dtype=np.int64)
    expect = [np.isin(np.arange(t), pinned).astype(float) for t in npts]
    check(all(np.array_equal(p, e) for p, e in zip(pin, expect)),
          "\"Pinned\" is 1 on the %d pinned nodes, 0 elsewhere, in every frame" % len(pinned))
    rod = pinned[P[0][pinned, 2] > bottom + 1.0 - 1e-6]
    check(len(rod) == n and all(np.array_equal(p[rod], P[0][rod]) for p in P) and
          all(np.abs(v[rod]).max() == 0 and np.abs(a[rod]).max() == 0 for v, a in zip(V, A)),
          "the rod's %d nodes never move, zero velocity and acceleration" % len(rod))
    grips = meta.get("grip_nodes", [[], []])
    gv = meta.get("grip_velocity", [[0, 0, 0], [0, 0, 0]])
    off = vel = acc = 0.0
    for nodes, v in zip(grips, gv):
        nodes, v = np.array(nodes, dtype=np.int64), np.array(v)
        for k in range(nf):
            off = max(off, np.abs(P[k][nodes] - (P[0][nodes] + v * times[k])).max())
            if k > 0:
                vel = max(vel, np.abs(V[k][nodes] - v * (1 - meta.get("damping", 0))).max())
            if k > 1:  # frames 0 and 1: the grips start from rest
                acc = max(acc, np.abs(A[k][nodes]).max())
    check(len(grips[0]) > 0 and len(grips[1]) > 0 and off < 1e-5 and vel < 1e-3 and acc < 0.05,
          "the grips (%d + %d nodes) move apart at %s m/s (off by %.1g m), \"Velocity\" that less "
          "the damping (off by %.1g m/s), no acceleration after frame 1 (%.2g m/s^2)"
          % (len(grips[0]), len(grips[1]), gv[1][0], off, vel, acc))
    # Near the rod the cloth hardly moves (0.1 mm a row below it), the legs
    # go with the grips.
    free = np.setdiff1d(np.arange(npts[0]), pinned)
    travel = np.linalg.norm(P[-1][free] - P[0][free], axis=1)
    low = P[0][free, 2] < bottom + 0.5
    check(travel[low].min() > 0.01 and np.median(travel) > 0.02,
          "the free nodes move: all in the lower half by %.3f m or more, the median by %.3f m"
          % (travel[low].min(), np.median(travel)))

    # --- Velocity, Acceleration over the points two frames share --------------------
    # Not over a change and the frame after: a cut's recoil, a snap of a few
    # milliseconds, makes the frame's end velocity no measure of its motion.
    calm = [k for k in range(1, nf) if k not in changed and k - 1 not in changed]
    fd = np.concatenate([(P[k][: npts[k - 1]] - P[k - 1]) / dt for k in calm])
    mid = np.concatenate([0.5 * (V[k][: npts[k - 1]] + V[k - 1]) for k in calm])
    rel = np.linalg.norm(fd - mid, axis=1).sum() / max(np.linalg.norm(fd, axis=1).sum(), 1e-12)
    cos = (fd * mid).sum() / max(np.linalg.norm(fd) * np.linalg.norm(mid), 1e-12)
    check(rel < 0.35 and cos > 0.9, "\"Velocity\" matches the motion over the %d frames not at or right "
          "after a change (mean |dx/dt - v| / |dx/dt| = %.3f, cosine %.3f)" % (len(calm), rel, cos))
    dev = max(np.abs(A[k][: npts[k - 1]] - (V[k][: npts[k - 1]] - V[k - 1]) / dt).max() /
              max(1.0, np.abs((V[k][: npts[k - 1]] - V[k - 1]) / dt).max()) for k in range(1, nf))
    check(dev < 1e-6, "\"Acceleration\" is the change of \"Velocity\" over dt (relative deviation %.2g)" % dev)
    check(np.array_equal(A[0], A[1][: npts[0]]), "frame 0's \"Acceleration\" is frame 1's")

    # --- Stretch and AreaRatio --------------------------------------------------------
    lo, hi = min(s.min() for s in S), max(s.max() for s in S)
    check(lo > 0.5 and hi < 2.0, "\"Stretch\" within 0.5 .. 2.0 (%.3f .. %.3f)" % (lo, hi))
    check(np.abs(S[0] - 1).max() < 1e-5, "\"Stretch\" is 1 at frame 0")
    # The nodes whose edges are those they had at frame 0: their Stretch is
    # the mean over those edges of the length now / at frame 0.
    e0 = edges_of(meshes[0])
    rest0 = np.linalg.norm(P[0][e0[:, 1]] - P[0][e0[:, 0]], axis=1)
    big = npts[-1]
    key0 = e0[:, 0] * big + e0[:, 1]
    worst, count = 0.0, 0
    for k in range(nf):
        ek = edges_of(meshes[k])
        keyk = ek[:, 0] * big + ek[:, 1]
        changed_edges = np.concatenate([ek[~np.isin(keyk, key0)], e0[~np.isin(key0, keyk)]])
        same = np.setdiff1d(np.arange(npts[0]), changed_edges.ravel())
        s = node_stretch(P[k][: npts[0]], e0, rest0, npts[0])
        worst = max(worst, np.abs(s[same] - S[k][same]).max())
        count += len(same)
    check(worst < 1e-5, "\"Stretch\" is each node's mean edge length / frame-0 length where its edges are "
          "frame 0's (%d node-frames, worst deviation %.2g)" % (count, worst))
    a0 = areas(P[0], meshes[0])
    check(np.all(AR[0] == 1.0), "\"AreaRatio\" is exactly 1 at frame 0")
    key0 = {tuple(t): i for i, t in enumerate(meshes[0].tolist())}
    worst = 0.0
    for k in range(1, nf):
        idx = [(j, key0[tuple(t)]) for j, t in enumerate(meshes[k].tolist()) if tuple(t) in key0]
        j, i = np.array(idx).T
        ratio = areas(P[k], meshes[k][j]) / a0[i]
        worst = max(worst, (np.abs(AR[k][j] - ratio) / ratio).max())
    check(worst < 1e-5, "\"AreaRatio\" is area / frame-0 area for frame 0's triangles (worst %.2g)" % worst)
    lo, hi = min(a.min() for a in AR), max(a.max() for a in AR)
    within = min(np.mean((a > 0.5) & (a < 2.0)) for a in AR)
    med = np.array([np.median(a) for a in AR])
    check(lo > 0 and hi < 4.0 and within > 0.95 and np.abs(med - 1).max() < 0.1,
          "\"AreaRatio\" %.4f .. %.3f, at least %.1f %% within 0.5 .. 2, median %.3f .. %.3f"
          % (lo, hi, 100 * within, med.min(), med.max()))
