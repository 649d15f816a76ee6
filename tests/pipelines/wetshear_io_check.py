#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Data that load in one line (issue 33) on the tiny sweep's results (pipeline_smoke_tiny):
runs.csv written by the pipeline, one row per run, against the per-run calibrations and run
files; pipelines/wetshear_io.py's run Dataset (coordinates, units) against h5py; its laws
table against laws.json; and the worked example docs/examples/load_and_plot.py runs.

Usage: wetshear_io_check.py SOURCE_DIR RESULTS SCRATCH"""
import json
import math
import os
import subprocess
import sys

import h5py
import numpy as np

import wetshear_io as wio
from checks import check, finish, fresh

src, res, scratch = sys.argv[1], sys.argv[2], sys.argv[3]

fresh(scratch)
man = json.load(open(os.path.join(res, "manifest.json")))

# runs.csv: the pipeline's, one row per run, the numbers of the calibrations and run files.
check(os.path.exists(os.path.join(res, "runs.csv")), "the pipeline wrote runs.csv beside laws.json")
runs = wio.load_runs(res)
check(list(runs.index) == [r["name"] for r in man["runs"]], f"one row per run, in the manifest's order ({len(runs)})")
for r in man["runs"]:
    base = os.path.join(res, "runs", r["name"])
    c = json.load(open(base + ".ct.json"))
    row = runs.loc[r["name"]]
    check(row.mu == c["yield"]["mu"]["value"] and row.c_star == c["yield"]["c_star"]["value"]
          and row.c_T_star == c["torque_cohesion"]["c_T_star"]["value"],
          f"{r['name']}: μ, c*, c_T* as calibrated (to the last bit)")
    check(row.torque_net_N_m == c["torque"]["mean_N_m"] and row.torque_outer_N_m == c["torque"]["outer"]["mean_N_m"],
          f"{r['name']}: net and outer torque [N m] as calibrated")
    check(row.gamma_N_m == r["gamma"] and row.vb_nl == r["vb_nl"] and row.seed == r["seed"], f"{r['name']}: parameters")
    with h5py.File(base + ".h5") as f:
        t = f["timeseries/t"][:]
        steady = t >= c["torque"]["t_steady_s"]
        nb = f["timeseries/n_bridges"][:][steady].mean()
        check(row.n_contacts_mean == f["timeseries/n_contacts"][:][steady].mean() and row.n_bridges_mean == nb,
              f"{r['name']}: contacts and bridges, steady-state means ({row.n_contacts_mean:.0f}, {nb:.0f})")
        check(row.wall_time_s == f.attrs["wall_time"] and row.cpu_time_s == f.attrs["cpu_time"], f"{r['name']}: cost")
    check((nb > 0) == (r["vb_nl"] > 0) or r["vb_nl"] == 0, f"{r['name']}: bridges where V_b > 0")
    check(math.isfinite(row.band_centre_m) and 0 < row.band_width_m, f"{r['name']}: the band's centre and width")
header = open(os.path.join(res, "runs.csv")).readline()
check(header.startswith("# wetshear runs table"), "runs.csv states what it is and its units in # lines")

# open_run: fields on (r, z), timeseries on t, units, as h5py reads them.
name = man["runs"][-1]["name"]
ds = wio.open_run(os.path.join(res, "runs", name + ".h5"))
with h5py.File(os.path.join(res, "runs", name + ".h5")) as f:
    check(ds.tau.dims == ("r", "z") and np.array_equal(ds.tau.values, f["fields/tau"][:]), "fields/tau on (r, z)")
    check(np.array_equal(ds.r.values, f["fields/r"][:]) and np.array_equal(ds.t.values, f["timeseries/t"][:]),
          "r, z, t are the run file's dimension scales")
    check(ds.torque_net.dims == ("t",) and np.array_equal(ds.torque_net.values, f["timeseries/torque_net"][:]),
          "timeseries/torque_net on t")
    check(ds.attrs["parameters/d_p"] == f["parameters"].attrs["d_p"], "scene parameters as attributes")
    fin = f["final"]
    undescribed = [k for k, d in fin.items() if not d.attrs.get("description")]
    check(len(fin) >= 12 and not undescribed and "unit" in fin["pos"].attrs,
          f"every /final dataset has a description and a unit (undescribed: {undescribed})")
check(ds.tau.attrs["units"] == "Pa" and ds.torque_net.attrs["units"] == "N m" and ds.r.attrs["units"] == "m",
      "units: Pa, N m, m")
check(ds.sel(r=ds.r[3], z=ds.z[2]).tau.item() == ds.tau.values[3, 2], "selection by coordinate")
bad = os.path.join(scratch, "incomplete.h5")
with h5py.File(bad, "w") as f:
    f.attrs["wetshear_complete"] = 0
try:
    wio.open_run(bad)
    check(False, "an incomplete run file is refused")
except ValueError as e:
    check("wetshear_complete" in str(e), f"an incomplete run file is refused: {e}")

# load_laws: one row per parameter, the values and χ²_red of laws.json.
laws = json.load(open(os.path.join(res, "laws.json")))
tab = wio.load_laws(os.path.join(res, "laws.json"))
mu = tab.query("section == 'macroscopic'").iloc[0]
check(mu.value == laws["mu"]["value"] and mu.stderr == laws["mu"]["stderr"], "laws table: the macroscopic μ")
liq = laws["families"]["liquid"]
key = next(k for k in ("E12", "c0_over_gamma") if liq[k].get("residual", {}).get("dof"))  # a fit with dof > 0
name, = liq[key]["parameters"]
p = tab.query(f"section == 'liquid' and law == '{liq[key]['law']}' and parameter == '{name}'").iloc[0]
r = liq[key]["residual"]
check(p.value == liq[key]["parameters"][name]["value"] and abs(p.chi2_red - r["rss"] / r["dof"]) < 1e-12
      and abs(p.birge - math.sqrt(max(1, r["rss"] / r["dof"]))) < 1e-12,
      f"laws table: {key}'s {name} with χ²_red = rss/dof = {p.chi2_red:.3g} and its Birge factor")

# laws.h5 (beside laws.json): estimates with X_unit and X_stderr, integer counts, the points on
# the dimension scale `point` with their runs named.
with h5py.File(os.path.join(res, "laws.h5")) as f:
    m = f["mu"]
    check(m.attrs["value"] == laws["mu"]["value"] and m.attrs["value_stderr"] == laws["mu"]["stderr"]
          and m.attrs["value_unit"] == "1", "laws.h5 /mu: value, value_stderr, value_unit")
    check(np.issubdtype(m.attrs["n_points"].dtype, np.integer) and m.attrs["n_points"] == laws["mu"]["n_points"],
          "laws.h5: n_points is an integer")
    e12, j12 = f["families/liquid/E12"], laws["families"]["liquid"]["E12"]
    check(e12.attrs["p_stderr"] == j12["parameters"]["p"]["stderr"] and e12.attrs["p_unit"] == "1"
          and np.issubdtype(e12.attrs["residual_dof"].dtype, np.integer), "laws.h5 E12: p_stderr, p_unit, integer dof")
    check(e12["x"].dims[0][0].name.endswith("/point") and list(e12["point"][:]) == list(range(len(j12["data"]["x"])))
          and e12.attrs["runs"].split("\n") == j12["runs"], "laws.h5 E12: x on the scale `point`, runs named per point")
    check(f.attrs["torque_N_m_unit"] == "N m" and f.attrs["d_p_m_unit"] == "m", "laws.h5: the scales' units")

# The worked example, as docs/loading-data.md shows it.
png = os.path.join(scratch, "example.png")
ex = subprocess.run(["/usr/bin/python3", os.path.join(src, "docs", "examples", "load_and_plot.py"), res, png],
                    capture_output=True, text=True)
check(ex.returncode == 0 and os.path.getsize(png) > 10000, "docs/examples/load_and_plot.py runs: " + ex.stderr[-500:])
bad = subprocess.run(["/usr/bin/python3", os.path.join(src, "pipelines", "wetshear_io.py"), "runs-csv", scratch],
                     capture_output=True, text=True)
check(bad.returncode == 2 and "manifest.json" in bad.stderr, "runs-csv on a folder without a sweep: exit 2, says why")
finish("wetshear_io")
