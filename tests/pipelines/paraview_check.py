# SPDX-License-Identifier: GPL-3.0-or-later
"""ParaView (pvpython, under xvfb-run) opens what wetshear writes for it (issue 20): the XDMF
sidecar of /fields with gammadot on the right axes (each point's value compared with the
HDF5 array at that point's (r, z)), the .pvd series with particles and the contact network,
and the revolved view.

Usage: xvfb-run -a pvpython paraview_check.py SOURCE_DIR BIN_DIR SCRATCH [--render IMG_DIR RUN.h5]
With --render, also draws the two pictures of docs/run-file.md from RUN.h5 (which must have a
.xmf and a .pvd with contacts): gammadot in the (r, z) plane and the contact network."""
import os
import subprocess
import sys

import h5py
import numpy as np
from paraview import servermanager as sm
from paraview.simple import (ColorBy, GetActiveViewOrCreate, GetColorTransferFunction, Hide, OpenDataFile,
                             ResetCamera, SaveScreenshot, Show, Text)

src, bindir, scratch = sys.argv[1:4]
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def blocks(data):
    if not data.IsA("vtkCompositeDataSet"):
        return [data]
    out, it = [], data.NewIterator()
    it.InitTraversal()
    while not it.IsDoneWithTraversal():
        out.append(it.GetCurrentDataObject())
        it.GoToNextItem()
    return out


def array(ds, name, cells=False):
    from vtkmodules.util.numpy_support import vtk_to_numpy
    a = (ds.GetCellData() if cells else ds.GetPointData()).GetArray(name)
    return None if a is None else vtk_to_numpy(a)


def points(ds):
    from vtkmodules.util.numpy_support import vtk_to_numpy
    return vtk_to_numpy(ds.GetPoints().GetData())


def check_run(run):
    name = os.path.basename(run)
    reader = OpenDataFile(run + ".xmf")
    check(reader is not None, f"{name}.xmf: ParaView finds a reader ({type(reader).__name__})")
    reader.UpdatePipeline()
    (grid,) = blocks(sm.Fetch(reader))
    with h5py.File(run) as f:
        r, z, g = f["fields/r"][:], f["fields/z"][:], f["fields/gammadot"][:]
    xyz, vals = points(grid), array(grid, "gammadot")
    check(vals is not None and len(vals) == g.size, f"{name}.xmf: gammadot at all {g.size} nodes")
    a = np.abs(xyz[:, 0][:, None] - r[None, :]).argmin(axis=1)
    b = np.abs(xyz[:, 1][:, None] - z[None, :]).argmin(axis=1)
    check(np.allclose(xyz[:, 0], r[a], rtol=1e-8) and np.allclose(xyz[:, 1], z[b], atol=1e-12),
          f"{name}.xmf: every point sits on an (r, z) node, x = r, y = z")
    check(np.array_equal(vals, g[a, b]), f"{name}.xmf: gammadot at (x, y) is the HDF5 value at (r, z) = (x, y)")
    return reader


run = f"{scratch}/tiny.h5"
os.makedirs(scratch, exist_ok=True)
if not os.path.exists(run):
    subprocess.run([f"{bindir}/wetshear-dem", "run", "--config", f"{src}/pipelines/scenes/tiny.toml", "--quiet",
                    "--out", run, "--no-resume", "--set", "output.snapshot_interval=0.15",
                    "--set", "output.snapshot_contacts=true"], check=True)
subprocess.run([f"{bindir}/wetshear-dem", "xdmf", run, "--revolve", "6"], check=True)
check_run(run)

series = OpenDataFile(run + ".pvd")
check(len(series.TimestepValues) == 4 and series.TimestepValues[0] == 0.0,
      f".pvd: times {list(series.TimestepValues)} (0, 0.15, 0.3, t_end)")
series.UpdatePipeline(series.TimestepValues[-1])
kinds = {b.GetClassName(): b for b in blocks(sm.Fetch(series))}
grid, net = kinds.get("vtkUnstructuredGrid"), kinds.get("vtkPolyData")
with h5py.File(run) as f:
    n, final = f["final/pos"].shape[0], f["final/pos"][:]
check(grid is not None and grid.GetNumberOfPoints() == n, f".pvd: particles at t_end ({n})")
check(grid is not None and np.array_equal(points(grid), final), ".pvd: particle positions at t_end = /final/pos")
check(net is not None and net.GetNumberOfLines() > 0 and array(net, "normal_force", True) is not None
      and array(net, "bridge", True) is not None, ".pvd: contact network lines with normal_force and bridge")

rev = OpenDataFile(run + ".revolved.vts")
rev.UpdatePipeline()
(rg,) = blocks(sm.Fetch(rev))
with h5py.File(run) as f:
    nr, nz = f["fields/r"].shape[0], f["fields/z"].shape[0]
check(rg.GetNumberOfPoints() == 6 * nr * nz and array(rg, "gammadot") is not None, "revolved .vts: 6 x nr x nz points")

if "--render" in sys.argv:
    img_dir, pic_run = sys.argv[sys.argv.index("--render") + 1:sys.argv.index("--render") + 3]
    os.makedirs(img_dir, exist_ok=True)
    view = GetActiveViewOrCreate("RenderView")
    view.ViewSize = [1200, 520]
    view.OrientationAxesVisibility = 1
    fields = check_run(pic_run)
    d = Show(fields, view)
    ColorBy(d, ("POINTS", "gammadot"))
    d.SetScalarBarVisibility(view, True)
    GetColorTransferFunction("gammadot").ApplyPreset("Viridis (matplotlib)", True)
    label = Text(Text="gammadot [1/s] in the (r, z) plane: x = r [m] to the right, y = z [m] up")
    Show(label, view).FontSize = 14
    view.CameraPosition, view.CameraFocalPoint, view.CameraViewUp = [0, 0, 1], [0, 0, 0], [0, 1, 0]
    ResetCamera(view)
    d.DataAxesGrid.GridAxesVisibility = 1
    d.DataAxesGrid.XTitle, d.DataAxesGrid.YTitle = "r [m]", "z [m]"
    SaveScreenshot(f"{img_dir}/gammadot_rz.png", view, ImageResolution=[1200, 520])
    d.SetScalarBarVisibility(view, False)
    Hide(fields, view)
    Hide(label, view)
    pvd = OpenDataFile(pic_run + ".pvd")
    view.ViewTime = pvd.TimestepValues[-1]
    view.ViewSize = [1000, 800]
    shown = Show(pvd, view)
    ColorBy(shown, ("CELLS", "normal_force"))
    lut = GetColorTransferFunction("normal_force")
    lut.ApplyPreset("Inferno (matplotlib)", True)
    shown.LineWidth = 2.0
    shown.SetScalarBarVisibility(view, True)
    t2 = Show(Text(Text="contact network at t_end, coloured by normal force [N] (negative: bridge pulling)"), view)
    t2.FontSize = 14
    view.CameraPosition, view.CameraFocalPoint, view.CameraViewUp = [0.35, -0.6, 0.35], [0.05, 0.02, 0.01], [0, 0, 1]
    ResetCamera(view)
    SaveScreenshot(f"{img_dir}/force_chains.png", view, ImageResolution=[1000, 800])
    print(f"wrote {img_dir}/gammadot_rz.png and {img_dir}/force_chains.png")

print(f"{len(failures)} failed" if failures else "paraview_check: all checks passed")
sys.exit(1 if failures else 0)
