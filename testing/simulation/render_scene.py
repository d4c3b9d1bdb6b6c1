"""Renders one frame of an awc_simulate series to a PNG.

    pvbatch --force-offscreen-rendering render_scene.py SERIES.pvd OUT.png
            [--frame K] [--size W H] [--velocity] [--edges]

--frame K picks frame K (negative counts from the end; default: the last
frame).  --velocity colours the surface by the magnitude of the "Velocity"
array instead of a plain cloth colour; --edges draws the triangles' edges.  When the SCENE.json side file that
awc_simulate writes next to the .pvd is there, the scene's rigid parts are
drawn too (ground, sphere, flag pole, the tear scene's rod) and the camera is set for the scene.

Debian's ParaView renders through GLX even offscreen, so it needs an X
server; on a machine without a display run it under Xvfb:

    xvfb-run -a -s "-screen 0 1280x1024x24" \
        pvbatch --force-offscreen-rendering render_scene.py cloth/cloth.pvd cloth.png
"""

import argparse
import json
import os
import sys

from paraview import simple as pv


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("pvd")
    p.add_argument("png")
    p.add_argument("--frame", type=int, default=-1)
    p.add_argument("--size", type=int, nargs=2, default=[800, 600], metavar=("W", "H"))
    p.add_argument("--velocity", action="store_true")
    p.add_argument("--edges", action="store_true")
    return p.parse_args(argv)


def main(argv):
    args = parse_args(argv)
    pvd = os.path.abspath(args.pvd)
    meta = {}
    side = os.path.splitext(pvd)[0] + ".json"
    if os.path.exists(side):
        with open(side) as f:
            meta = json.load(f)
    scene = meta.get("scene", "")

    reader = pv.PVDReader(FileName=pvd)
    reader.UpdatePipelineInformation()
    times = list(reader.TimestepValues) if reader.TimestepValues else [0.0]
    if not isinstance(times, list):
        times = [times]
    k = args.frame if args.frame >= 0 else len(times) + args.frame
    if not 0 <= k < len(times):
        sys.exit("render_scene.py: frame %d out of range (%d frames)" % (args.frame, len(times)))
    t = times[k]

    view = pv.CreateView("RenderView")
    view.ViewSize = args.size
    view.OrientationAxesVisibility = 0
    view.Background = [1.0, 1.0, 1.0]
    try:
        view.UseColorPaletteForBackground = 0
    except AttributeError:
        pass
    view.ViewTime = t

    normals = pv.GenerateSurfaceNormals(Input=reader)
    normals.FeatureAngle = 180.0  # smooth everywhere: cloth has no creases
    normals.Splitting = 0
    normals.UpdatePipeline(t)
    disp = pv.Show(normals, view)
    disp.Representation = "Surface With Edges" if args.edges else "Surface"
    disp.Interpolation = "Gouraud"
    disp.Specular = 0.15
    colours = {"cloth": [0.80, 0.25, 0.20], "flag": [0.15, 0.35, 0.80], "ball": [0.95, 0.70, 0.15],
               "tear": [0.20, 0.55, 0.35]}
    if args.velocity:
        pv.ColorBy(disp, ("POINTS", "Velocity", "Magnitude"))
        disp.RescaleTransferFunctionToDataRange(False, True)
        disp.SetScalarBarVisibility(view, True)
    else:
        disp.ColorArrayName = ["POINTS", ""]
        disp.DiffuseColor = colours.get(scene, [0.7, 0.7, 0.7])
        disp.AmbientColor = disp.DiffuseColor
    if args.edges:
        disp.EdgeColor = [0.5 * c for c in colours.get(scene, [0.7, 0.7, 0.7])]
    disp.Ambient = 0.15
    disp.Diffuse = 0.85

    bounds = normals.GetDataInformation().GetBounds()  # at time t

    # Rigid scene parts, from the side file.
    grey = [0.82, 0.82, 0.80]
    if "ground_z" in meta:
        g = meta["ground_z"]
        plane = pv.Plane(Origin=[-2, -2, g], Point1=[2, -2, g], Point2=[-2, 2, g],
                         XResolution=8, YResolution=8)
        pd = pv.Show(plane, view)
        pd.ColorArrayName = ["POINTS", ""]
        pd.DiffuseColor = grey
        pd.AmbientColor = grey
        pd.Representation = "Surface With Edges"
        pd.EdgeColor = [0.65, 0.65, 0.63]
    if "sphere_center" in meta:
        c, r = meta["sphere_center"], meta["sphere_radius"]
        sph = pv.Sphere(Center=c, Radius=r * 0.985, ThetaResolution=64, PhiResolution=32)
        sd = pv.Show(sph, view)
        sd.ColorArrayName = ["POINTS", ""]
        sd.DiffuseColor = [0.55, 0.6, 0.65]
    if "pole_z" in meta:
        _, z1 = meta["pole_z"]
        height = z1 + 0.3
        pole = pv.Cylinder(Center=[0, 0, 0], Height=height, Radius=0.02, Resolution=24)
        # vtkCylinderSource is along y: stand it up (rotation first, then the shift).
        tr = pv.Transform(Input=pole)
        tr.Transform = "Transform"
        tr.Transform.Rotate = [90, 0, 0]
        tr.Transform.Translate = [meta.get("pole_x", 0.0) - 0.02, 0, height / 2.0]
        pld = pv.Show(tr, view)
        pld.ColorArrayName = ["POINTS", ""]
        pld.DiffuseColor = [0.45, 0.35, 0.25]
    if scene == "tear":
        # The rod the cloth hangs from, along its top edge (along x).
        w, h = meta["size"]
        z = meta["bottom_z"] + h + 0.015
        rod = pv.Cylinder(Center=[0, 0, 0], Height=w + 0.2, Radius=0.015, Resolution=24)
        tr = pv.Transform(Input=rod)
        tr.Transform = "Transform"
        tr.Transform.Rotate = [0, 0, 90]
        tr.Transform.Translate = [w / 2.0, 0, z]
        rd = pv.Show(tr, view)
        rd.ColorArrayName = ["POINTS", ""]
        rd.DiffuseColor = [0.45, 0.35, 0.25]

    # A first render (paraview.simple resets the camera on it), then the
    # scene's own camera.
    pv.Render(view)
    view.CameraViewUp = [0, 0, 1]
    view.CameraViewAngle = 30
    if scene == "cloth":
        view.CameraFocalPoint = [0, 0, 0.4]
        view.CameraPosition = [3.1, -4.0, 2.6]
    elif scene == "flag":
        view.CameraFocalPoint = [0.7, 0, 1.85]
        view.CameraPosition = [2.6, -6.0, 2.9]
    elif scene == "ball":
        cx = 0.5 * (bounds[0] + bounds[1])
        cy = 0.5 * (bounds[2] + bounds[3])
        view.CameraFocalPoint = [cx, cy, 0.5]
        view.CameraPosition = [cx + 1.8, cy - 3.6, 1.6]
    elif scene == "tear":
        view.CameraFocalPoint = [0.5, 0, 0.95]
        view.CameraPosition = [1.2, -3.0, 1.45]
    pv.Render(view)
    pv.SaveScreenshot(os.path.abspath(args.png), view, ImageResolution=args.size,
                      TransparentBackground=0)
    print("render_scene.py: %s frame %d (t = %.4g s) -> %s" % (os.path.basename(pvd), k, t, args.png))


if __name__ == "__main__":
    main(sys.argv[1:])
