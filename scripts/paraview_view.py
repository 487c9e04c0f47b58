# One-command ParaView view of a demla run (pvpython): the discs as circles of their radius
# coloured by a field, the walls as lines, the contact network only if asked.
#
#   pvpython scripts/paraview_view.py RUN.xmf [--field F] [--time T | --last] [--png FILE]
#            [--pvsm FILE] [--contacts [FIELD]] [--no-walls] [--glyph sphere|circle] [--size W H]
#
# Offscreen: `xvfb-run -a pvpython ...` or `pvpython --force-offscreen-rendering ...` (a build
# with offscreen support). --pvsm writes a ParaView state of the same view, to open in the GUI
# (`paraview --state=FILE`, or File > Load State); it names the .xmf by its absolute path.
#
# Why it extracts the particles block first: the .xmf holds three blocks (particles: points
# with radius_m ...; contacts: 2-node lines over the same points; walls: segments). A Glyph
# on the whole file glyphs every point of every block, and the contacts' and walls' points
# have no radius_m: they get the unscaled glyph, ScaleFactor (2 m) wide, one huge polygon
# over the picture. So: ExtractBlock particles -> Glyph (scale array radius_m, scale factor
# 2 = diameter, all points), ExtractBlock walls -> lines, ExtractBlock contacts -> lines.
#
# --field: any point array of the particles block (radius_m, id, bonds_broken, ...; a vector
# array by its magnitude, NAME:x / NAME:y for a component), or the names
#   speed       |velocity_m_per_s|        force   |force_N|
#   bond_state  the contacts coloured by contact_bond (0 never bonded, 1 intact, 2 broken in
#               tension, 3 in shear), the discs by bonds_broken if the snapshot holds it
# Default radius_m. Exit 2 on a bad option or a field the snapshot does not hold (the message
# lists those it holds).
import argparse
import os
import re
import sys

from paraview.simple import (ColorBy, ExtractBlock, GetActiveViewOrCreate, GetAnimationScene, GetColorTransferFunction,
                             GetScalarBar, Glyph, Render, SaveScreenshot, SaveState, Show, Transform,
                             XDMFReader, _DisableFirstRenderCameraReset)

BAR_PX = 170  # width of the colour bars' column, pixels
ALIASES = {"speed": ("velocity_m_per_s", "Magnitude"), "force": ("force_N", "Magnitude")}


def fail(message):
    print("paraview_view: " + message, file=sys.stderr)
    sys.exit(2)


def parse_args(argv):
    p = argparse.ArgumentParser(prog="paraview_view.py", description=__doc__)
    p.add_argument("xmf")
    p.add_argument("--field", default="radius_m")
    when = p.add_mutually_exclusive_group()
    when.add_argument("--time", type=float, help="the snapshot nearest to this time (s)")
    when.add_argument("--last", action="store_true", help="the last snapshot (default)")
    p.add_argument("--png")
    p.add_argument("--pvsm")
    p.add_argument("--contacts", nargs="?", const="", default=None, metavar="FIELD",
                   help="draw the contact network, coloured by FIELD (contact_fn_N, contact_bond, ...)")
    p.add_argument("--no-walls", action="store_true")
    p.add_argument("--glyph", choices=("sphere", "circle"), default="sphere",
                   help="sphere: a 16-sided flat disc (default); circle: ParaView's 2D circle (8 sides, lighter)")
    p.add_argument("--size", type=int, nargs=2, metavar=("W", "H"), help="PNG size in pixels (default from the bounds)")
    a = p.parse_args(argv)
    if not a.png and not a.pvsm:
        fail("nothing to write: give --png FILE and/or --pvsm FILE")
    if not os.path.isfile(a.xmf):
        fail("no such file: " + a.xmf)
    return a


def block_names(xmf):
    """The top-level grids of the .xmf (particles, contacts, walls): the reader's blocks, or []
    when there is one grid only (the reader then gives a single data set, not a multiblock)."""
    with open(xmf) as f:
        names = re.findall(r'^    <Grid Name="([^"]+)" GridType="Collection"', f.read(), re.M)
    return names if len(names) > 1 else []


def extract(reader, names, name):
    if not names:  # a single data set: the file has only the particles
        return reader if name == "particles" else None
    if name not in names:
        return None
    e = ExtractBlock(Input=reader)
    e.Selectors = ["/Root/" + name]
    return e


def arrays(source, association):
    info = source.GetDataInformation()
    attr = info.GetPointDataInformation() if association == "POINTS" else info.GetCellDataInformation()
    return {attr.GetArrayInformation(k).GetName(): attr.GetArrayInformation(k).GetNumberOfComponents()
            for k in range(attr.GetNumberOfArrays())}


def colour_spec(field, available):
    """(array, component) for a --field value against the arrays {name: components}."""
    name, comp = ALIASES.get(field, (field, None))
    if ":" in name:
        name, c = name.split(":", 1)
        comp = {"x": "X", "y": "Y", "0": "X", "1": "Y"}.get(c.lower())
        if comp is None:
            fail("component '%s' of %s: use x or y" % (c, name))
    if name not in available:
        fail("field '%s': the snapshot holds %s (and the names speed, force, bond_state)" %
             (field, ", ".join(sorted(available)) or "no arrays"))
    if comp is None and available[name] > 1:
        comp = "Magnitude"
    return name, comp


def colour(display, view, association, spec, title):
    name, comp = spec
    ColorBy(display, (association, name) if comp is None else (association, name, comp))
    display.RescaleTransferFunctionToDataRange(True, False)
    display.SetScalarBarVisibility(view, True)
    bar = GetScalarBar(GetColorTransferFunction(name), view)
    bar.Title = title
    bar.ComponentTitle = "" if comp in (None, "Magnitude") else comp
    bar.TitleColor = bar.LabelColor = [0.0, 0.0, 0.0]


def lifted(source, dz):
    """`source` moved by dz towards the camera: lines drawn over the discs' glyphs (a Sphere
    glyph reaches z = r), not hidden inside them."""
    t = Transform(Input=source)
    t.Transform = "Transform"
    t.Transform.Translate = [0.0, 0.0, dz]
    return t


def categorical_bonds(view, name):
    """contact_bond as its four states, not a continuous scale."""
    lut = GetColorTransferFunction(name)
    lut.InterpretValuesAsCategories = 1
    lut.Annotations = ["0", "never bonded", "1", "intact", "2", "broken (tension)", "3", "broken (shear)"]
    lut.IndexedColors = [0.6, 0.6, 0.6, 0.1, 0.3, 0.9, 0.9, 0.1, 0.1, 1.0, 0.6, 0.0]


def build_view(a):
    """Builds the view of parse_args' options `a`; returns (view, t, times, size). Writes nothing."""
    _DisableFirstRenderCameraReset()  # else the first Render() replaces our camera
    reader = XDMFReader(FileNames=[os.path.abspath(a.xmf)])
    times = list(reader.TimestepValues or [])
    if a.time is not None and times:
        t = min(times, key=lambda v: abs(v - a.time))
    else:
        t = times[-1] if times else 0.0
    reader.UpdatePipeline(t)
    names = block_names(a.xmf)

    # The time as the animation scene's (a .pvsm records that, not the view's time).
    animation = GetAnimationScene()
    animation.UpdateAnimationUsingDataTimeSteps()
    animation.AnimationTime = t
    view = GetActiveViewOrCreate("RenderView")
    view.ViewTime = t
    if hasattr(view, "UseColorPaletteForBackground"):
        view.UseColorPaletteForBackground = 0
    view.Background = [1.0, 1.0, 1.0]
    view.OrientationAxesVisibility = 0

    # Discs: the particles block only, glyphed at their diameter.
    particles = extract(reader, names, "particles")
    if particles is None:
        fail("%s has no particles block (blocks: %s)" % (a.xmf, ", ".join(names)))
    particles.UpdatePipeline(t)
    point_arrays = arrays(particles, "POINTS")
    if "radius_m" not in point_arrays:
        fail("the snapshots hold no radius_m (add it to [output] snapshot_fields): the discs cannot be drawn")
    glyph = Glyph(Input=particles, GlyphType="Sphere" if a.glyph == "sphere" else "2D Glyph")
    if a.glyph == "sphere":
        glyph.GlyphType.ThetaResolution = 16
        glyph.GlyphType.PhiResolution = 8
    else:
        glyph.GlyphType.GlyphType = "Circle"
        glyph.GlyphType.Filled = 1
    glyph.OrientationArray = ["POINTS", "No orientation array"]
    glyph.ScaleArray = ["POINTS", "radius_m"]
    glyph.ScaleFactor = 2.0  # unit glyph (diameter 1) times 2 r
    glyph.GlyphMode = "All Points"
    discs = Show(glyph, view)
    discs.Ambient, discs.Diffuse, discs.Specular = 1.0, 0.0, 0.0  # flat: a sphere seen from +z is a disc
    field = a.field
    if field == "bond_state":
        if a.contacts is None:
            a.contacts = "contact_bond"
        field = "bonds_broken" if "bonds_broken" in point_arrays else None
    if field is not None:
        colour(discs, view, "POINTS", colour_spec(field, point_arrays), field if field not in ALIASES else a.field)
    else:
        discs.ColorArrayName = ["POINTS", ""]  # solid colour
        discs.AmbientColor = discs.DiffuseColor = [0.75, 0.75, 0.75]

    # Lines over the discs: above the largest radius.
    glyph.UpdatePipeline(t)
    r_range = particles.GetDataInformation().GetPointDataInformation().GetArrayInformation("radius_m").GetComponentRange(0)
    dz = 2.0 * max(abs(r_range[1]), 1e-12)

    # Walls: segments, black.
    walls = None if a.no_walls else extract(reader, names, "walls")
    if walls is not None:
        walls.UpdatePipeline(t)
        wd = Show(lifted(walls, dz), view)
        wd.ColorArrayName = ["POINTS", ""]  # solid colour
        wd.SetRepresentationType("Wireframe")
        wd.AmbientColor = wd.DiffuseColor = [0.0, 0.0, 0.0]
        wd.LineWidth = 3.0

    # Contacts: lines, only if asked.
    if a.contacts is not None:
        contacts = extract(reader, names, "contacts")
        if contacts is None:
            fail("%s has no contacts block (add contact_ij to [output] snapshot_fields)" % a.xmf)
        contacts.UpdatePipeline(t)
        cd = Show(lifted(contacts, dz), view)
        cd.SetRepresentationType("Wireframe")
        cd.LineWidth = 1.5
        if a.contacts:
            colour(cd, view, "CELLS", colour_spec(a.contacts, arrays(contacts, "CELLS")), a.contacts)
            if a.contacts == "contact_bond":
                categorical_bonds(view, "contact_bond")
            else:  # another colour map than the discs'
                GetColorTransferFunction(colour_spec(a.contacts, arrays(contacts, "CELLS"))[0]).ApplyPreset(
                    "Viridis (matplotlib)", True)
        else:
            cd.ColorArrayName = ["POINTS", ""]  # solid colour
            cd.AmbientColor = cd.DiffuseColor = [0.1, 0.1, 0.1]

    # A 2D view of what is shown (the discs' glyphs and the walls).
    x0, x1, y0, y1, _, _ = glyph.GetDataInformation().GetBounds()
    if walls is not None:
        w0, w1, v0, v1, _, _ = walls.GetDataInformation().GetBounds()
        x0, x1, y0, y1 = min(x0, w0), max(x1, w1), min(y0, v0), max(y1, v1)
    if a.size:  # the whole picture, colour bars' column included
        size = [max(a.size[0] - BAR_PX, 50), a.size[1]]
    else:
        aspect = (y1 - y0) / max(x1 - x0, 1e-300)  # the longer side 1200 pixels, the other >= 300
        size = [1200, max(300, int(1200 * aspect))] if aspect <= 1 else [max(300, int(1200 / aspect)), 1200]
    # A column on the right for the colour bars (BAR_PX), outside the picture of the run.
    scale = 0.515 * max(y1 - y0, (x1 - x0) * size[1] / size[0])  # half height, 3 % margin
    shift = 0.5 * BAR_PX * (2.0 * scale / size[1])  # metres the column takes, halved
    size = [size[0] + BAR_PX, size[1]]
    view.ViewSize = size
    view.InteractionMode = "2D"
    view.CameraParallelProjection = 1
    cx, cy = (x0 + x1) / 2 + shift, (y0 + y1) / 2
    view.CameraPosition = [cx, cy, 10.0 * max(x1 - x0, y1 - y0, dz)]
    view.CameraFocalPoint = [cx, cy, 0.0]
    view.CameraViewUp = [0.0, 1.0, 0.0]
    # No ResetCamera (it fits the bounding sphere, a loose frame); the clipping range follows
    # at each render.
    view.CameraParallelScale = scale
    Render(view)
    return view, t, times, size


def main(argv):
    a = parse_args(argv)
    view, t, times, size = build_view(a)
    if a.png:
        SaveScreenshot(a.png, view, ImageResolution=size)
        print("paraview_view: wrote %s (%dx%d, t = %.9g s, %d snapshots, field %s)" %
              (a.png, size[0], size[1], t, len(times), a.field))
    if a.pvsm:
        SaveState(a.pvsm)
        print("paraview_view: wrote %s (open with: paraview --state=%s)" % (a.pvsm, a.pvsm))


if __name__ == "__main__":
    main(sys.argv[1:])
