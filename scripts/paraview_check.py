# Opens a demla run's .xmf in ParaView's XDMF reader (pvpython) and checks what ParaView sees
# against the HDF5 file, read independently with h5dump: one time step per snapshot, the
# disc count, positions, radii and ids of each snapshot, the contact count, the walls'
# segments (count and end points).
# Usage: pvpython scripts/paraview_check.py RUN.xmf [RUN.xmf ...]   (exit 1 on a mismatch)
import os
import re
import subprocess
import sys

from paraview import servermanager as sm
from paraview.simple import XDMFReader
from vtkmodules.util.numpy_support import vtk_to_numpy


def h5_values(h5, path):
    out = subprocess.run(["h5dump", "-y", "-w", "0", "-m", "%.17g", "-d", path, "-o", "/dev/stdout", h5],
                         check=True, capture_output=True, text=True).stdout
    # h5dump -o writes the bare values first, then (to stdout as well) the header: keep the numbers before "HDF5".
    raw = out.split('HDF5 "', 1)[0]
    return [float(v) for v in re.split(r"[,\s]+", raw.strip()) if v]


def h5_attr(h5, path):
    out = subprocess.run(["h5dump", "-m", "%.17g", "-a", path, h5], check=True, capture_output=True, text=True).stdout
    return float(re.search(r"\(0\): ([-0-9.eE+]+)", out).group(1))


def h5_snapshots(h5):
    out = subprocess.run(["h5dump", "-n", h5], check=True, capture_output=True, text=True).stdout
    return sorted(set(re.findall(r"group\s+/snapshots/(\d+)\s*$", out, re.M)))


def grids(data):
    """name -> grid; a file whose snapshots hold no contacts gives ParaView a single grid."""
    if not data.IsA("vtkMultiBlockDataSet"):
        return {"particles": data}
    return {data.GetMetaData(b).Get(data.NAME()): data.GetBlock(b) for b in range(data.GetNumberOfBlocks())}


def check(xmf):
    h5 = os.path.splitext(xmf)[0] + ".h5"
    problems = []
    snaps = h5_snapshots(h5)
    reader = XDMFReader(FileNames=[xmf])
    times = list(reader.TimestepValues or [])
    if len(times) != len(snaps):
        problems.append("%d time steps in ParaView, %d snapshots in the file" % (len(times), len(snaps)))
    counts = []
    for t, snap in zip(times, snaps):
        base = "/snapshots/" + snap
        reader.UpdatePipeline(t)
        data = sm.Fetch(reader)
        blocks = grids(data)
        particles = blocks.get("particles")
        n = int(h5_attr(h5, base + "/n_particles"))
        counts.append(n)
        if particles is None or particles.GetNumberOfPoints() != n:
            problems.append("%s: %s discs in ParaView, %d in the file" % (snap, particles and particles.GetNumberOfPoints(), n))
            continue
        if abs(h5_attr(h5, base + "/time_s") - t) > 1e-12 * max(1.0, abs(t)):
            problems.append("%s: ParaView time %r differs from time_s" % (snap, t))
        pts = vtk_to_numpy(particles.GetPoints().GetData())
        xy = h5_values(h5, base + "/position_m")
        worst = max(max(abs(pts[k][0] - xy[2 * k]), abs(pts[k][1] - xy[2 * k + 1])) for k in range(n))
        if worst > 0.0:
            problems.append("%s: positions differ by up to %g m" % (snap, worst))
        pd = particles.GetPointData()
        for name in ("radius_m", "id"):
            arr = pd.GetArray(name)
            if arr is None:
                continue
            got = vtk_to_numpy(arr)
            want = h5_values(h5, base + "/" + name)
            if len(got) != len(want) or any(float(a) != b for a, b in zip(got, want)):
                problems.append("%s: %s differs" % (snap, name))
        walls = blocks.get("walls")
        if walls is not None:  # one segment per wall, at the snapshot's wall positions
            wxy = h5_values(h5, base + "/wall_position_m")
            wpts = vtk_to_numpy(walls.GetPoints().GetData())
            if walls.GetNumberOfCells() != len(wxy) // 4 or len(wpts) != len(wxy) // 2:
                problems.append("%s: %d wall segments in ParaView, %d in the file" % (snap, walls.GetNumberOfCells(), len(wxy) // 4))
            elif max(max(abs(wpts[k][0] - wxy[2 * k]), abs(wpts[k][1] - wxy[2 * k + 1])) for k in range(len(wpts))) > 0.0:
                problems.append("%s: wall positions differ from wall_position_m" % snap)
        contacts = blocks.get("contacts")
        if contacts is not None:
            nc = int(h5_attr(h5, base + "/n_contacts"))
            if contacts.GetNumberOfCells() != nc:
                problems.append("%s: %d contact lines in ParaView, %d in the file" % (snap, contacts.GetNumberOfCells(), nc))
    arrays = []
    if times:
        reader.UpdatePipeline(times[-1])
        for name, blk in grids(sm.Fetch(reader)).items():
            for attr in (blk.GetPointData(), blk.GetCellData()):
                arrays += ["%s.%s" % (name, attr.GetArrayName(i)) for i in range(attr.GetNumberOfArrays())]
    print("%s: %d time steps, discs per snapshot %s, arrays %s: %s" % (
        xmf, len(times), counts if len(set(counts)) > 1 else "%d (all)" % counts[0] if counts else "-",
        ", ".join(arrays), "OK" if not problems else "MISMATCH"))
    for p in problems:
        print("  " + p)
    return not problems


if __name__ == "__main__":
    ok = all([check(x) for x in sys.argv[1:]])
    sys.exit(0 if ok else 1)
