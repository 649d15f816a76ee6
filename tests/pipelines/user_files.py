#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""What a user opens, read with clients wetshear did not write (issue 20): h5py on a run
file and on a `wetshear-dem cg` output (strings compare as str, integers and booleans
typed, dimension scales attached), their XDMF sidecars against the HDF5 (dataset paths,
shapes, axis order), the binary VTU/VTP snapshots against the run file's /final state,
and the revolved view.

Usage: user_files.py SOURCE_DIR BIN_DIR SCRATCH"""
import os
import subprocess
import sys

import h5py
import numpy as np

from checks import check, finish, fresh
from vtk_files import provenance_comment, read_pvd, read_vtk_xml, read_xdmf

src, bindir, scratch = sys.argv[1:4]
fresh(scratch)
dem = f"{bindir}/wetshear-dem"
run = f"{scratch}/run.h5"
subprocess.run([dem, "run", "--config", f"{src}/pipelines/scenes/tiny.toml", "--quiet", "--out", run,
                "--set", "output.snapshot_interval=0.15", "--set", "output.snapshot_contacts=true",
                "--set", "output.keep_snapshots=true"], check=True)
cg = f"{scratch}/run.cg-w1.5.h5"
subprocess.run([dem, "cg", run, "--width", "1.5", "--window", "0.2,0.4"], check=True)

# --- h5py: types and dimension scales ---------------------------------------------------------
for path in (run, cg):
    name = os.path.basename(path)
    with h5py.File(path) as f:
        par = f["parameters"].attrs
        check(f["timeseries/t"].attrs["unit"] == "s", f"{name}: timeseries/t unit == 's' as str, no decode")
        check(f["fields/P"].attrs["unit"] == "Pa", f"{name}: fields/P unit == 'Pa'")
        check(par["contact.model"] == "liquid" and isinstance(par["contact.model"], str), f"{name}: contact.model is str")
        check(f.attrs["scene"] == "split-bottom", f"{name}: root attribute scene is str")
        check(np.issubdtype(np.asarray(par["run.seed"]).dtype, np.integer) and par["run.seed"] == 1,
              f"{name}: run.seed is an integer (1)")
        check(np.issubdtype(np.asarray(f.attrs["threads"]).dtype, np.integer), f"{name}: threads is an integer")
        check(isinstance(f.attrs["deterministic"], np.bool_) and bool(f.attrs["deterministic"]),
              f"{name}: deterministic is a boolean True")
        check(isinstance(par["output.keep_snapshots"], np.bool_) and bool(par["output.keep_snapshots"]),
              f"{name}: output.keep_snapshots is a boolean True")
        check(isinstance(par["settle_hit_cap"], np.bool_), f"{name}: settle_hit_cap is a boolean")
        check(np.issubdtype(np.asarray(par["n_free"]).dtype, np.integer) and par["n_free_unit"] == "1",
              f"{name}: n_free integer with unit '1'")
        check(par["geometry.R_o_unit"] == "m" and abs(par["geometry.R_o"] - 0.040) < 1e-15, f"{name}: R_o = 0.040 m")
        check(len(f.attrs["git_hash"]) in (40, 7) or f.attrs["git_hash"] == "unknown", f"{name}: git_hash present")
        fields = f["fields"]
        nr, nz = fields["r"].shape[0], fields["z"].shape[0]
        two_d = [k for k in fields if fields[k].ndim == 2]
        check(len(two_d) >= 30, f"{name}: {len(two_d)} 2-D fields")
        bad = [k for k in two_d if fields[k].shape != (nr, nz) or list(fields[k].dims[0].keys()) != ["r"]
               or list(fields[k].dims[1].keys()) != ["z"]]
        check(not bad, f"{name}: every field (nr, nz) = ({nr}, {nz}) with dims r, z attached" + (f" (not: {bad})" if bad else ""))
        check(np.array_equal(fields["gammadot"].dims[0][0][:], fields["r"][:]), f"{name}: dims[0] of gammadot is r's values")
        ts = f["timeseries"]
        cols = [k for k in ts if k != "t"]
        bad = [k for k in cols if list(ts[k].dims[0].keys()) != ["t"]]
        check(len(cols) >= 8 and not bad, f"{name}: every time series has dims[0] = t" + (f" (not: {bad})" if bad else ""))

        # --- XDMF sidecar against this HDF5 -------------------------------------------------
        xmf = path + ".xmf"
        check(os.path.exists(xmf), f"{name}: sidecar {os.path.basename(xmf)} written")
        x = read_xdmf(xmf)
        check(x["topology"] == "2DSMesh" and x["dims"] == (nr, nz), f"{name}.xmf: structured mesh dims (nr, nz)")
        pts = x["points"].reshape(nr, nz, 3)
        r, z = fields["r"][:], fields["z"][:]
        check(np.allclose(pts[:, :, 0], r[:, None], rtol=1e-8, atol=0) and np.allclose(pts[:, :, 1], z[None, :], rtol=1e-8, atol=1e-12),
              f"{name}.xmf: point [a][b] at x = r_a, y = z_b (axes not swapped)")
        check(set(x["attributes"]) == set(two_d), f"{name}.xmf: lists exactly the 2-D fields")
        bad = [k for k, (file, ds, dims) in x["attributes"].items()
               if file != os.path.basename(path) or ds != f"/fields/{k}" or ds.lstrip("/") not in f or f[ds].shape != dims]
        check(not bad, f"{name}.xmf: every attribute names an existing dataset with its shape" + (f" (not: {bad})" if bad else ""))
        check(x["info"].get("written_by", "").startswith("wetshear "), f"{name}.xmf: provenance")

# --- VTU / VTP / PVD ------------------------------------------------------------------------------
pvd = run + ".pvd"
series = read_pvd(pvd)
times = sorted({t for t, _, _ in series})
with h5py.File(run) as f:
    t_end, final_pos, final_id = f["final"].attrs["t"], f["final/pos"][:], f["final/id"][:]
    final_omega, final_force = f["final/omega"][:], f["final/force"][:]
check(times[0] == 0.0, "pvd: a snapshot at t = 0")
check(abs(times[-1] - t_end) < 1e-6, f"pvd: a snapshot at t_end = {t_end:.6g} s (last {times[-1]:.6g})")
check(len(times) == 4, f"pvd: t = 0, 0.15, 0.30 and t_end ({len(times)} times)")
check(all(sum(1 for t, p, _ in series if t == tt and p == part) == 1 for tt in times for part in (0, 1)),
      "pvd: particles (part 0) and contacts (part 1) at every time")
check(provenance_comment(pvd) is not None, "pvd: provenance comment")
last_vtu = next(fl for t, p, fl in series if t == times[-1] and p == 0)
a, root = read_vtk_xml(os.path.join(scratch, last_vtu))
check(a["Points"].shape == final_pos.shape, "vtu: one point per particle")
check(np.array_equal(a["id"], final_id), "vtu: id in the order of /final/id")
check(np.array_equal(a["Points"], final_pos), "vtu at t_end: positions bitwise /final/pos (binary, not rounded)")
check(np.array_equal(a["angular_velocity"], final_omega), "vtu at t_end: angular_velocity = /final/omega")
check(np.array_equal(a["force"], final_force), "vtu at t_end: force = /final/force")
check(abs(a["TimeValue"][0] - t_end) < 1e-12, "vtu: TimeValue field = t_end")
last_vtp = next(fl for t, p, fl in series if t == times[-1] and p == 1)
c, _ = read_vtk_xml(os.path.join(scratch, last_vtp))
m = c["normal_force"].shape[0]
pa, pb = c["Points"][0::2], c["Points"][1::2]
pos_of = {int(i): p for i, p in zip(final_id, final_pos)}
check(m > 50 and c["Points"].shape == (2 * m, 3), f"vtp: {m} contact lines, two points each")
check(np.allclose(pa, np.array([pos_of[int(i)] for i in c["id_a"]]), rtol=0, atol=0), "vtp: line starts at particle id_a")
# the far end is b or its image across the seam: the same distance from the axis and height
pb_true = np.array([pos_of[int(i)] for i in c["id_b"]])
check(np.allclose(np.hypot(pb[:, 0], pb[:, 1]), np.hypot(pb_true[:, 0], pb_true[:, 1]), rtol=1e-12) and
      np.allclose(pb[:, 2], pb_true[:, 2], rtol=1e-12), "vtp: line ends at id_b (or its periodic image)")
span = np.linalg.norm(pb - pa, axis=1)
check(span.max() < 3e-3 * 1.5, f"vtp: line lengths below the interaction range ({span.max() * 1e3:.3g} mm)")
check(set(np.unique(c["bridge"])) <= {0, 1} and c["bridge"].sum() > 0, f"vtp: bridge flags 0/1, {c['bridge'].sum()} bridges")
touch = c["touching"] == 1
check(touch.any() and (c["normal_force"][touch] > 0).mean() > 0.5 and (c["overlap"][touch] >= 0).all(),
      "vtp: touching pairs overlap and mostly push (normal_force > 0)")
check((c["tangential_force"] >= 0).all() and c["tangential_force"].max() > 0, "vtp: tangential force magnitudes")

# --- revolved view -----------------------------------------------------------------------------
subprocess.run([dem, "xdmf", run, "--revolve", "5"], check=True)
v, vroot = read_vtk_xml(run + ".revolved.vts")
with h5py.File(run) as f:
    r, z, g = f["fields/r"][:], f["fields/z"][:], f["fields/gammadot"][:]
    phi_w = f["parameters"].attrs["Phi"]
P = v["Points"].reshape(5, len(r), len(z), 3)
check(np.allclose(np.hypot(P[..., 0], P[..., 1]), r[None, :, None], rtol=1e-8), "revolved: radius of node (k, a, b) is r_a")
check(np.allclose(P[..., 2], z[None, None, :], atol=1e-12), "revolved: height of node (k, a, b) is z_b")
check(np.allclose(np.arctan2(P[-1, :, 0, 1], P[-1, :, 0, 0]), phi_w, rtol=1e-8), "revolved: last angular node at the wedge angle")
check(np.array_equal(v["gammadot"].reshape(5, len(r), len(z))[3], g), "revolved: gammadot swept unchanged")
finish("user_files")
