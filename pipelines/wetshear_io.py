#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Load wetshear's outputs in one line each (issue 33):

    import wetshear_io as wio
    ds = wio.open_run("results/default/runs/liquid_g0.02_v14.h5")  # xarray.Dataset: fields (r, z), timeseries (t)
    runs = wio.load_runs("results/default")                          # pandas.DataFrame: runs.csv, one row per run
    laws = wio.load_laws("results/default/laws.json")                # pandas.DataFrame: one row per fitted parameter

Every variable of `open_run` carries its unit (`units`, as in the run file's `unit`) and the
run file's description; `r`, `z` and `t` are coordinates. The scene parameters are attributes
`parameters/KEY`, the fields' averaging window `fields/t_start`, `fields/t_end`.

As a program: `wetshear_io.py runs-csv RESULTS` writes RESULTS/runs.csv from the sweep's
manifest, per-run calibrations and run files (the pipeline's last step beside laws.json); for a
shear-box sweep one row per box run (one pressure of a point) with the point's E8 fit beside it.
"""
import csv
import json
import math
import os
import sys

import h5py
import numpy as np

from report_laws import estimate_of, fit_quality, law_entries


def _py(v):
    """An HDF5 attribute as a plain Python value (strings, numbers, booleans, lists)."""
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, np.generic):
        return v.item()
    return v


def open_run(path):
    """A DEM run file (docs/run-file.md) as an xarray.Dataset: every /fields dataset on (r, z),
    every /timeseries dataset on t, with units; root and /parameters attributes as attributes."""
    import xarray as xr
    with h5py.File(path, "r") as f:
        if f.attrs.get("wetshear_complete") != 1:
            raise ValueError(f"{path}: not a complete wetshear run file (no wetshear_complete = 1)")
        coords, data = {}, {}

        def var(ds, dims):
            attrs = {k: _py(v) for k, v in ds.attrs.items() if k not in ("DIMENSION_LIST", "REFERENCE_LIST",
                                                                           "CLASS", "NAME")}
            if "unit" in attrs:
                attrs["units"] = attrs["unit"]
            return xr.Variable(dims, ds[()], attrs)

        if "fields" in f:
            g = f["fields"]
            coords["r"], coords["z"] = var(g["r"], ("r",)), var(g["z"], ("z",))
            for k, ds in g.items():
                if k not in ("r", "z") and isinstance(ds, h5py.Dataset) and ds.ndim == 2:
                    data[k] = var(ds, ("r", "z"))
        if "timeseries" in f:
            g = f["timeseries"]
            coords["t"] = var(g["t"], ("t",))
            for k, ds in g.items():
                if k != "t" and isinstance(ds, h5py.Dataset) and ds.ndim == 1:
                    data[k] = var(ds, ("t",))
        attrs = {k: _py(v) for k, v in f.attrs.items()}
        if "parameters" in f:
            attrs.update({f"parameters/{k}": _py(v) for k, v in f["parameters"].attrs.items()})
        if "fields" in f:
            attrs.update({f"fields/{k}": _py(v) for k, v in f["fields"].attrs.items()})
        attrs["source"] = os.path.abspath(path)
    return xr.Dataset(data, coords=coords, attrs=attrs)


def dem_run_names(man):
    """The DEM run files (runs/NAME.h5) of a sweep's manifest: one per ring run, or a shear-box
    point's box runs, one per pressure (pipelines/sweep.py)."""
    return [b["name"] for r in man["runs"] for b in r.get("box_runs", [r])]


def load_runs(results):
    """RESULTS/runs.csv (or a runs.csv path) as a pandas.DataFrame indexed by run name."""
    import pandas as pd
    path = results if results.endswith(".csv") else os.path.join(results, "runs.csv")
    return pd.read_csv(path, comment="#", float_precision="round_trip").set_index("run")  # the written bits


def load_laws(path):
    """A laws.json as a pandas.DataFrame, one row per parameter of each law: section (family),
    law, group, parameter, value, stderr, n_points, chi2_red, birge, status, relation."""
    import pandas as pd
    with open(path) as f:
        doc = json.load(f)
    rows = []
    for e in law_entries(doc):
        law = e["law"]
        ok = law.get("status") == "fitted"
        v, s, n = estimate_of(e) if ok else (math.nan, math.nan, 0)
        chi2, birge = fit_quality(law) if ok else (math.nan, math.nan)
        rows.append({"section": e["section"], "law": e["tag"], "group": e["where"], "parameter": e["name"] or "value",
                     "symbol": e["symbol"], "value": v, "stderr": s, "n_points": n, "chi2_red": chi2, "birge": birge,
                     "status": law.get("status", ""), "relation": law.get("relation", "")})
    return pd.DataFrame(rows)


# The columns of runs.csv with their units (the header's second comment line lists them).
RUN_COLUMNS = (
    ("run", ""), ("family", ""), ("model", ""), ("equivalence", ""), ("gamma_N_m", "N/m"), ("vb_nl", "nl"),
    ("seed", "1"), ("packing", ""), ("S_c_star", "1"), ("energy_star", "1"),
    ("mu", "1"), ("mu_stderr", "1"), ("c_star", "1"), ("c_star_stderr", "1"),
    ("c_T_star", "1"), ("c_T_star_stderr", "1"),
    ("torque_net_N_m", "N m"), ("torque_net_stderr_N_m", "N m"), ("torque_outer_N_m", "N m"),
    ("torque_inner_N_m", "N m"), ("torque_net_star", "1"), ("torque_E14_laws_N_m", "N m"),
    ("torque_band_net_N_m", "N m"), ("P_avg_star", "1"),
    ("band_z_m", "m"), ("band_centre_m", "m"), ("band_centre_stderr_m", "m"), ("band_width_m", "m"),
    ("band_width_stderr_m", "m"), ("n_contacts_mean", "1"), ("n_bridges_mean", "1"), ("n_free", "1"),
    ("wall_time_s", "s"), ("cpu_time_s", "s"), ("particle_steps_per_s", "1/s"))


def _get(d, *keys):
    for k in keys:
        d = d.get(k) if isinstance(d, dict) else None
    return math.nan if d is None or isinstance(d, str) else d


def run_digest(base):
    """A sweep run's digest (runs/NAME.digest.json, pipelines/run_stats.py): what the pages read of
    its run file, also where the run is a kept one whose run file is not here. A cost the run file
    did not record (null in the JSON) is NaN here."""
    with open(f"{base}.digest.json") as f:
        dg = json.load(f)
    dg["cost"] = {k: math.nan if v is None else v for k, v in dg["cost"].items()}
    return dg


COST_KEYS = ("wall_time", "cpu_time", "particle_steps_per_s")  # a run file's cost attributes ([s], [s], [1/s])


def run_cost(f, missing=math.nan):
    """A run file's cost (COST_KEYS), `missing` for what the file did not record (run_stats.py's
    digest writes None)."""
    return {k: float(f.attrs[k]) if k in f.attrs else missing for k in COST_KEYS}


def _cost(f):
    """A run file's cost (run_cost) and its free particles."""
    return run_cost(f), (int(f["parameters"].attrs["n_free"]) if "n_free" in f["parameters"].attrs else "")


def run_row(results, r):
    """One runs.csv row: the run's parameters, its calibration (μ, c*, c_T*, torques, the band at its
    highest fitted height), the steady-state mean contacts and bridges, and its cost."""
    base = os.path.join(results, "runs", r["name"])
    calib = json.load(open(f"{base}.ct.json" if os.path.exists(f"{base}.ct.json") else f"{base}.calib.json"))
    pred = json.load(open(f"{base}.pred.json")) if os.path.exists(f"{base}.pred.json") else {}
    y, t = calib["yield"], calib["torque"]
    heights = [h for h in calib["band"].get("heights", []) if h.get("erf", {}).get("fitted")]
    top = max(heights, key=lambda h: h["z_m"]) if heights else {}
    p = ((pred.get("runs") or [{}])[0]).get("predicted", {})
    dg = run_digest(base)
    n_c, n_b = dg["counts_steady"]["contacts_mean"], dg["counts_steady"]["bridges_mean"]
    cost, n_free = dg["cost"], dg["n_free"]
    return {"run": r["name"], "family": calib["model"]["family"], "model": r["model"],
            "equivalence": r.get("equivalence", ""), "gamma_N_m": r["gamma"], "vb_nl": r["vb_nl"],
            "seed": r.get("seed", ""), "packing": r.get("packing", ""),
            "S_c_star": _get(calib, "model", "S_c_star"), "energy_star": _get(calib, "model", "energy_star"),
            "mu": _get(y, "mu", "value"), "mu_stderr": _get(y, "mu", "stderr"),
            "c_star": _get(y, "c_star", "value"), "c_star_stderr": _get(y, "c_star", "stderr"),
            "c_T_star": _get(calib, "torque_cohesion", "c_T_star", "value"),
            "c_T_star_stderr": _get(calib, "torque_cohesion", "c_T_star", "stderr"),
            "torque_net_N_m": t["mean_N_m"], "torque_net_stderr_N_m": _get(t, "stderr_N_m"),
            "torque_outer_N_m": _get(t, "outer", "mean_N_m"), "torque_inner_N_m": _get(t, "inner", "mean_N_m"),
            "torque_net_star": t["mean_star"], "torque_E14_laws_N_m": _get(p, "torque_E14", "T", "value"),
            "torque_band_net_N_m": _get(p, "band", "torque_net", "value"),
            "P_avg_star": _get(calib, "band", "P_avg_star"),
            "band_z_m": top.get("z_m", math.nan), "band_centre_m": _get(top, "erf", "centre_m", "value"),
            "band_centre_stderr_m": _get(top, "erf", "centre_m", "stderr"),
            "band_width_m": _get(top, "erf", "width_m", "value"),
            "band_width_stderr_m": _get(top, "erf", "width_m", "stderr"),
            "n_contacts_mean": n_c, "n_bridges_mean": n_b, "n_free": n_free,
            "wall_time_s": cost["wall_time"], "cpu_time_s": cost["cpu_time"],
            "particle_steps_per_s": cost["particle_steps_per_s"]}


# The columns of a shear-box sweep's runs.csv: one row per box run, its point's E8 fit beside it.
BOX_COLUMNS = (
    ("run", ""), ("point", ""), ("family", ""), ("model", ""), ("equivalence", ""), ("gamma_N_m", "N/m"),
    ("vb_nl", "nl"), ("seed", "1"), ("S_c_star", "1"), ("energy_star", "1"), ("P_set_star", "1"),
    ("P_star", "1"), ("P_star_stderr", "1"), ("tau_star", "1"), ("tau_star_stderr", "1"), ("mu_eff", "1"),
    ("mu_eff_stderr", "1"), ("inertial_number", "1"), ("solid_fraction", "1"), ("coordination", "1"),
    ("n_bridges_mean", "1"), ("n_free", "1"), ("point_mu", "1"), ("point_mu_stderr", "1"), ("point_c_star", "1"),
    ("point_c_star_stderr", "1"), ("wall_time_s", "s"), ("cpu_time_s", "s"), ("particle_steps_per_s", "1/s"))


def box_rows(results, r):
    """The runs.csv rows of a shear-box point: each box run's steady state (its row of the point's
    runs/NAME.box.json), its cost, and the point's E8 fit."""
    doc = json.load(open(os.path.join(results, "runs", r["name"] + ".box.json")))
    m, y = doc["model"], doc["yield"]
    rows = []
    for b, pt in zip(r["box_runs"], doc["points"]):
        with h5py.File(os.path.join(results, "runs", b["name"] + ".h5"), "r") as f:
            cost, n_free = _cost(f)
        rows.append({"run": b["name"], "point": r["name"], "family": m["family"], "model": r["model"],
                     "equivalence": r.get("equivalence", ""), "gamma_N_m": r["gamma"], "vb_nl": r["vb_nl"],
                     "seed": r.get("seed", ""), "S_c_star": _get(m, "S_c_star"), "energy_star": _get(m, "energy_star"),
                     "P_set_star": b["pressure"], "P_star": pt["P_star"], "P_star_stderr": pt["P_star_se"],
                     "tau_star": pt["tau_star"], "tau_star_stderr": pt["tau_star_se"], "mu_eff": pt["mu_eff"],
                     "mu_eff_stderr": pt["mu_eff_se"], "inertial_number": pt["inertial_number"],
                     "solid_fraction": _get(pt, "solid_fraction"), "coordination": _get(pt, "coordination"),
                     "n_bridges_mean": _get(pt, "n_bridges"), "n_free": n_free,
                     "point_mu": _get(y, "mu", "value"), "point_mu_stderr": _get(y, "mu", "stderr"),
                     "point_c_star": _get(y, "c_star", "value"), "point_c_star_stderr": _get(y, "c_star", "stderr"),
                     "wall_time_s": cost["wall_time"], "cpu_time_s": cost["cpu_time"],
                     "particle_steps_per_s": cost["particle_steps_per_s"]})
    return rows


def write_runs_csv(results, path=None):
    """RESULTS/runs.csv, one row per run of the manifest (per box run of a shear-box sweep), written atomically."""
    path = path or os.path.join(results, "runs.csv")
    man = json.load(open(os.path.join(results, "manifest.json")))
    box = man.get("instrument") == "shear-box"
    columns = BOX_COLUMNS if box else RUN_COLUMNS
    tmp = f"{path}.partial-{os.getpid()}"
    with open(tmp, "w", newline="") as f:
        f.write(f"# wetshear runs table of {man['sweep']}: one row per "
                f"{'shear-box run (one pressure of a point)' if box else 'DEM run'} (pipelines/wetshear_io.py)\n")
        f.write("# units: " + ", ".join(f"{c} [{u}]" for c, u in columns if u) + "; * quantities scaled "
                "(docs/physics.md §2); " + ("steady means over strain >= box.strain_steady; point_*: E8 of the "
                                            "point's box runs (runs/POINT.box.json)" if box else
                                            "n_contacts_mean, n_bridges_mean over the torque's steady-state window")
                + "\n")
        w = csv.DictWriter(f, fieldnames=[c for c, _ in columns], lineterminator="\n")
        w.writeheader()
        for row in (x for r in man["runs"] for x in (box_rows(results, r) if box else [run_row(results, r)])):
            w.writerow({k: (repr(v) if isinstance(v, float) and math.isfinite(v) else
                            ("" if isinstance(v, float) else v)) for k, v in row.items()})
    os.replace(tmp, path)
    return path


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2 or argv[0] != "runs-csv":
        print("usage: wetshear_io.py runs-csv RESULTS   (writes RESULTS/runs.csv)", file=sys.stderr)
        return 2
    if not os.path.exists(os.path.join(argv[1], "manifest.json")):
        print(f"wetshear_io.py: RESULTS = {argv[1]!r}: no manifest.json there (a results/NAME folder of "
              "pipelines/sweep.py expected)", file=sys.stderr)
        return 2
    print(write_runs_csv(argv[1]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
