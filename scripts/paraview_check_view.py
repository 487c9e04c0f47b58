# Checks the picture scripts/paraview_view.py makes, pixel by pixel, against the run file
# (read independently with h5dump): the discs of the last snapshot must be drawn where and as
# large as the file says, as many separate small circles, with the walls as lines.
#
#   pvpython scripts/paraview_check_view.py RUN.xmf OUT_DIR     (under xvfb-run; exit 1 if not)
#
# Writes OUT_DIR/view.png (paraview_view.py's picture, coloured by radius_m), OUT_DIR/view.pvsm
# (its state) and OUT_DIR/old_recipe.png (README's former recipe: a Glyph on the whole file),
# then measures, inside the discs' bounding box, with the camera's world-to-pixel map:
#   inside   pixels more than 2 px inside a disc that are coloured (not background,
#            not a dark wall line)                                                  >= 98 %
#   gaps     pixels more than 2 px outside every disc: background (or a wall line)  >= 98 %
#   area     coloured fraction / discs' area fraction (sum pi r^2 over the box)      1 +- 10 %
#   walls    points along each wall segment drawn dark                              >= 90 %
# and that the old recipe's picture fails the gaps test (the check can fail), and that
# the .pvsm state loaded in a fresh ParaView session draws the same picture (in a
# subprocess: pvpython scripts/paraview_check_view.py --state FILE.pvsm PNG).
import os
import subprocess
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from paraview_check import h5_attr, h5_snapshots, h5_values  # noqa: E402  (h5dump readers)
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402
from vtkmodules.vtkIOImage import vtkPNGReader  # noqa: E402


def read_png(path):
    """RGB array [rows, cols, 3], row 0 at the bottom (VTK's image order, as the camera's y)."""
    r = vtkPNGReader()
    r.SetFileName(path)
    r.Update()
    img = r.GetOutput()
    w, h, _ = img.GetDimensions()
    a = vtk_to_numpy(img.GetPointData().GetScalars())
    return a.reshape(h, w, -1)[:, :, :3].astype(int)


def camera_line(view, size, t):
    """What the measurement needs of a rendered view: its camera's world-to-pixel map."""
    cam = view.GetActiveCamera()
    fx, fy, _ = cam.GetFocalPoint()
    return "CAMERA %r %r %r %d %d %r" % (fx, fy, cam.GetParallelScale(), size[0], size[1], t)


def pixel_map(line):
    """World (x, y) -> pixel (column, row) for a parallel-projection camera looking down -z."""
    _, fx, fy, scale, w, h, t = line.split()
    fx, fy, scale, w, h = float(fx), float(fy), float(scale), int(w), int(h)
    ppm = h / (2.0 * scale)
    return (lambda x, y: (w / 2.0 + (np.asarray(x) - fx) * ppm, h / 2.0 + (np.asarray(y) - fy) * ppm)), ppm, float(t)


def leave():
    # One view per process, and no teardown: ParaView 5.11 under Xvfb now and then aborts
    # opening a second window in a process (bad X server connection) or in its teardown
    # after LoadState (GLXBadContext); the picture is written by then.
    sys.stdout.flush()
    os._exit(0)


def render(*args):
    """Runs this script in a fresh pvpython with `args` (a --render-* mode); its CAMERA line.
    An abort (SIGABRT: on a loaded machine ParaView 5.11 now and then fails to connect to
    Xvfb, "bad X server connection") is retried, twice at most, and said."""
    for attempt in range(3):
        p = subprocess.run(["pvpython", os.path.abspath(__file__)] + list(args), capture_output=True, text=True)
        if p.returncode not in (-6, 134):
            break
        print("  (pvpython %s aborted, %s; again)" % (args[0], "bad X server connection" if "bad X server" in p.stderr
                                                      else "SIGABRT"), file=sys.stderr)
    if p.returncode != 0:
        raise RuntimeError("pvpython %s failed (exit %d): %s" % (" ".join(args), p.returncode, p.stderr[-2000:]))
    lines = [ln for ln in p.stdout.splitlines() if ln.startswith("CAMERA ")]
    return lines[0] if lines else None


def measure(png, to_px, ppm, xy, r, walls):
    img = read_png(png)
    rows, cols = img.shape[:2]
    background = np.all(img >= 235, axis=2)
    dark = np.all(img <= 80, axis=2)
    cx, cy = to_px(xy[:, 0], xy[:, 1])
    R = r * ppm
    c0, c1 = int(np.floor((cx - R).min())) + 2, int(np.ceil((cx + R).max())) - 2
    r0, r1 = int(np.floor((cy - R).min())) + 2, int(np.ceil((cy + R).max())) - 2
    c0, r0, c1, r1 = max(c0, 0), max(r0, 0), min(c1, cols - 1), min(r1, rows - 1)
    yy, xx = np.mgrid[r0:r1 + 1, c0:c1 + 1]
    px, py = xx + 0.5, yy + 0.5  # pixel centres
    edge = np.full(px.shape, np.inf)  # distance to the nearest disc edge, px (< 0 inside)
    for k in range(len(R)):
        edge = np.minimum(edge, np.hypot(px - cx[k], py - cy[k]) - R[k])
    box_bg = background[r0:r1 + 1, c0:c1 + 1]
    box_dark = dark[r0:r1 + 1, c0:c1 + 1]
    inside, gaps = edge < -2.0, edge > 2.0
    m = {
        "inside": float(np.mean(~box_bg[inside] & ~box_dark[inside])) if inside.any() else 0.0,
        # a gap pixel shows the background, or a wall line (dark) at the box's edges
        "gaps": float(np.mean(box_bg[gaps] | box_dark[gaps])) if gaps.any() else 0.0,
        "area": float(np.mean(~box_bg & ~box_dark)) / max(float(np.sum(np.pi * R * R)) / box_bg.size, 1e-300),
        "coloured": float(np.mean(~background)),
        "box_px": "%dx%d" % (c1 - c0 + 1, r1 - r0 + 1),
        "disc_px": "%.1f-%.1f" % (2 * R.min(), 2 * R.max()),
    }
    hits = []
    for (x0, y0, x1, y1) in walls:
        s = np.linspace(0.02, 0.98, 50)
        wx, wy = to_px(x0 + s * (x1 - x0), y0 + s * (y1 - y0))
        ok = [0 <= int(c) < cols and 0 <= int(rw) < rows and dark[int(rw), int(c)] for c, rw in zip(wx, wy)]
        hits.append(float(np.mean(ok)))
    m["walls"] = min(hits) if hits else 1.0
    return m


def passes(m):
    return m["inside"] >= 0.98 and m["gaps"] >= 0.98 and abs(m["area"] - 1.0) <= 0.10 and m["walls"] >= 0.90


def text(m):
    return "inside %.4f, gaps %.4f, area ratio %.3f, walls %.3f, coloured %.3f of the picture (box %s px, discs %s px wide)" % (
        m["inside"], m["gaps"], m["area"], m["walls"], m["coloured"], m["box_px"], m["disc_px"])


def old_recipe(xmf, png, size):
    """README's former recipe: a Glyph (2D circle, radius_m, factor 2) on the whole file."""
    from paraview.simple import (ColorBy, CreateRenderView, Glyph, Render, SaveScreenshot, Show, XDMFReader)
    r = XDMFReader(FileNames=[os.path.abspath(xmf)])
    t = r.TimestepValues[-1]
    g = Glyph(Input=r, GlyphType="2D Glyph")
    g.GlyphType.GlyphType = "Circle"
    g.GlyphType.Filled = 1
    g.OrientationArray = ["POINTS", "No orientation array"]
    g.ScaleArray = ["POINTS", "radius_m"]
    g.ScaleFactor = 2.0
    g.GlyphMode = "All Points"
    v = CreateRenderView()
    if hasattr(v, "UseColorPaletteForBackground"):
        v.UseColorPaletteForBackground = 0
    v.Background = [1.0, 1.0, 1.0]
    v.OrientationAxesVisibility = 0
    v.ViewSize = size
    v.ViewTime = t
    d = Show(g, v)
    ColorBy(d, ("POINTS", "radius_m"))
    v.InteractionMode = "2D"
    v.CameraParallelProjection = 1
    v.ResetCamera()
    Render(v)
    SaveScreenshot(png, v, ImageResolution=size)
    print(camera_line(v, size, t))


def state_mode(pvsm, png):
    """Loads a .pvsm in this (fresh) session and saves its view as png."""
    from paraview.simple import GetActiveView, LoadState, Render, SaveScreenshot, _DisableFirstRenderCameraReset
    _DisableFirstRenderCameraReset()  # the state's camera, as the GUI shows it
    LoadState(pvsm)
    v = GetActiveView()
    Render(v)
    SaveScreenshot(png, v, ImageResolution=list(v.ViewSize))


def view_mode(xmf, png, pvsm):
    import paraview_view
    from paraview.simple import SaveScreenshot, SaveState
    a = paraview_view.parse_args([xmf, "--field", "radius_m", "--png", png, "--pvsm", pvsm])
    view, t, times, size = paraview_view.build_view(a)
    SaveScreenshot(png, view, ImageResolution=size)
    SaveState(pvsm)
    print(camera_line(view, size, t))


def main(xmf, out_dir):
    os.makedirs(out_dir, exist_ok=True)
    h5 = os.path.splitext(xmf)[0] + ".h5"
    snap = "/snapshots/" + h5_snapshots(h5)[-1]
    n = int(h5_attr(h5, snap + "/n_particles"))
    xy = np.array(h5_values(h5, snap + "/position_m")).reshape(n, 2)
    r = np.array(h5_values(h5, snap + "/radius_m"))
    try:
        wv = h5_values(h5, snap + "/wall_position_m")
    except subprocess.CalledProcessError:
        wv = []
    walls = [tuple(wv[4 * k:4 * k + 4]) for k in range(len(wv) // 4)]

    png, pvsm = os.path.join(out_dir, "view.png"), os.path.join(out_dir, "view.pvsm")
    to_px, ppm, t = pixel_map(render("--render-view", xmf, png, pvsm))
    good = measure(png, to_px, ppm, xy, r, walls)
    ok = passes(good)
    print("%s: %d discs, %d walls at t = %.9g s, %s: %s" % (png, n, len(walls), t, text(good), "OK" if ok else "FAILED"))

    x = read_png(png)
    old_png = os.path.join(out_dir, "old_recipe.png")
    to_px_old, ppm_old, _ = pixel_map(render("--render-old", xmf, old_png, str(x.shape[1]), str(x.shape[0])))
    bad = measure(old_png, to_px_old, ppm_old, xy, r, [])
    print("%s (Glyph on the whole file): %s: %s" % (old_png, text(bad), "fails, as it must" if not passes(bad) else
                                                    "PASSES (the check cannot tell the broken picture)"))
    ok = ok and not passes(bad)

    again = os.path.join(out_dir, "state.png")
    render("--render-state", pvsm, again)
    y = read_png(again)
    same = float(np.mean(np.all(x == y, axis=2))) if x.shape == y.shape else 0.0
    print("%s (the .pvsm loaded in a fresh session): %s pixels equal to view.png: %.4f: %s" % (
        again, "x".join(map(str, y.shape[1::-1])), same, "OK" if same >= 0.99 else "FAILED"))
    return ok and same >= 0.99


if __name__ == "__main__":
    modes = {"--render-view": (3, lambda a: view_mode(*a)),
             "--render-old": (4, lambda a: old_recipe(a[0], a[1], [int(a[2]), int(a[3])])),
             "--render-state": (2, lambda a: state_mode(*a))}
    if len(sys.argv) > 1 and sys.argv[1] in modes:
        count, run = modes[sys.argv[1]]
        run(sys.argv[2:2 + count])
        leave()
    if len(sys.argv) != 3:
        print("usage: pvpython scripts/paraview_check_view.py RUN.xmf OUT_DIR", file=sys.stderr)
        sys.exit(2)
    sys.exit(0 if main(sys.argv[1], sys.argv[2]) else 1)
