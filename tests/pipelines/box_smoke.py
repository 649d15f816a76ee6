#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The shear-box sweep end to end (issue 31; part of `make test`): pipelines/sweeps/box-tiny.toml
through pipelines/sweep.py and the generated makefile into a scratch folder. Every box run is
complete, every point's E8 fit (runs/NAME.box.json) names its runs relative to itself and holds
what `laws` reads; laws.json fits mu, c0*, E10, E12 and the contract from the box points and says
"not defined" for the laws of the ring's torque and band; report.md lists every fitted law with
its chi2_red and Birge factor, leaves the ring's parts out with one line, and has its figures;
runs.csv has a row per box run; a second make does nothing, and a deleted box run redoes only it
and what depends on it. Then the sweep's refusals: pressures for a ring scene, none for a box
scene, the torque basis and `wetshear-calibrate run` options for a box scene, bad pressures.

Usage: box_smoke.py SOURCE_DIR BIN_DIR SCRATCH"""
import json
import os
import subprocess
import sys
import time

import h5py

import report
import sweep_progress
import wetshear_io as wio
from checks import check, finish, fresh, make_sweep

src, bindir, scratch = sys.argv[1], sys.argv[2], sys.argv[3]
out = os.path.join(scratch, "results", "box-tiny")
fresh(scratch)


def make(*extra):
    return make_sweep(src, out, *extra)


def sweep(path, *extra):
    return subprocess.run(["/usr/bin/python3", "pipelines/sweep.py", path, "--bin", bindir, "--out", out, *extra],
                          cwd=src, capture_output=True, text=True)


t0 = time.monotonic()
gen = sweep("pipelines/sweeps/box-tiny.toml")
check(gen.returncode == 0 and "3 points x 3 pressures = 9 shear-box runs" in gen.stderr
      and "estimate: 9 box runs, 200 particles" in gen.stderr and "per particle-step" in gen.stderr,
      "the sweep lists its box runs and states its CPU estimate from wetshear-dem plan: " + gen.stderr[-400:])
r = make()
check(r.returncode == 0, "the box-tiny pipeline runs: " + r.stderr[-2000:])
print(f"box-tiny sweep: {time.monotonic() - t0:.1f} s wall")
check("wetshear-dem fill" not in r.stdout and "--packing" not in r.stdout, "no fill and no packing")

man = json.load(open(os.path.join(out, "manifest.json")))
check(man["instrument"] == "shear-box" and len(man["runs"]) == 3 and man["pressures"] == [5, 10, 15],
      "manifest: three points at three pressures")
names = wio.dem_run_names(man)
check(len(names) == 9 and "dry_p10" in names and "liquid_g0.02_v14_p15" in names, f"nine box runs ({names[:3]})")
for name in names:
    with h5py.File(os.path.join(out, "runs", name + ".h5")) as f:
        check(f.attrs.get("wetshear_complete") == 1 and f.attrs["scene"] in ("shear-box", b"shear-box")
              and "steady" in f, f"{name}.h5 is a complete shear-box run")
        p_set = float(f["parameters"].attrs["box.pressure"])
    check(name.endswith(f"_p{p_set:g}"), f"{name}: run at box.pressure = {p_set:g}")
for point in man["runs"]:
    d = json.load(open(os.path.join(out, "runs", point["name"] + ".box.json")))
    check(d["schema"] == "wetshear-calibrate/box/1" and d["model"]["family"] == ("dry" if point["model"] == "dry"
                                                                                   else "liquid"),
          f"{point['name']}.box.json: the box schema and the point's model")
    check(len(d["points"]) == 3 and all(os.path.isfile(os.path.join(out, "runs", p["run"])) and not
                                        os.path.isabs(p["run"]) for p in d["points"]),
          f"{point['name']}.box.json: three points, their runs relative to the document")
    y = d["yield"]
    check(0.1 < y["mu"]["value"] < 0.5 and y["mu"]["stderr"] > 0 and y["covariance"]["mu_c_star"] < 0,
          f"{point['name']}: mu = {y['mu']['value']:.3f} +- {y['mu']['stderr']:.2g}, mu and c* anti-correlated")

laws = json.load(open(os.path.join(out, "laws.json")))
check(laws["instrument"] == "shear-box" and laws["cohesion_basis"]["basis"] == "yield", "laws.json: box, yield basis")
check(all(not os.path.isabs(p) and os.path.isfile(os.path.join(out, p)) for p in laws["inputs"]),
      "laws.json's inputs are the box documents, relative to it")
L = laws["families"]["liquid"]
for what, law in (("mu", laws["mu"]), ("c0*", L["c0"]["gamma=0.02"]), ("E10", L["E10"]["gamma=0.02"]),
                  ("E12 (the contract's p)", laws["cohesion"]["p"]), ("c0/gamma", laws["cohesion"]["c0_over_gamma"]),
                  ("the dry c*", laws["families"]["dry"]["c_star"])):
    check(law["status"] == "fitted" and law["stderr"] > 0, f"laws.json: {what} fitted ({law.get('value')})")
for what, law in [("E13 " + k, v) for k, v in L["E13"].items()] + [("E13_shared_t", L["E13_shared_t"]),
                                                                     ("E17", L["E17"])]:
    check(law["status"] == "not defined" and "shear-box" in law["reason"] and "value" not in law,
          f"laws.json: {what} not defined for the box, with its reason")
check({"E13", "E14", "E16", "E17"} <= set(laws["not_defined"]["laws"]), "laws.json lists the laws the box cannot define")
check(laws["mu"]["value"] > 0.1 and laws["density"]["solid_fraction"]["value"] > 0.5, "mu and the solid fraction")

rep = os.path.join(out, "report")
md = open(os.path.join(rep, "report.md")).read()
check("Not defined for shear-box runs: E13" in md and "## Left out for the shear box" in md
      and "a shear box has no torque" in md, "report.md says which laws and parts the box leaves out, and why")
check("## Torque: DEM against the continuum" not in md, "no torque table for the box")
rows = {}
for line in md.splitlines():  # the constants table's row (the resolution table's comes later)
    if line.startswith("| "):
        rows.setdefault(line.split(" | ")[0][2:], line)
for label, law in (("μ (E8, macroscopic friction)", laws["mu"]), ("p (E12)", laws["cohesion"]["p"]),
                   ("a (E10, γ = 0.02 N/m)", L["E10"]["gamma=0.02"])):
    chi2, birge = report.fit_quality(law)
    row = rows.get(label, "")
    check(row and f"{law['value']:.5g}" in row and report.fmt_num(chi2, ".3g") in row
          and report.fmt_num(birge, ".3g") in row,
          f"report.md: {label} with its value, χ²_red and Birge factor: {row}")
check("| dry_p10 | 10 |" in md and "| liquid_g0.02_v14 | liquid |" in md, "report.md tables the points and the box runs")
dry_c = json.load(open(os.path.join(out, "runs", "dry.box.json")))["yield"]["c_star"]
n_err = abs(dry_c["value"]) / dry_c["stderr"]
check(f"The dry box (dry): c* = {dry_c['value']:.4f} ± {dry_c['stderr']:.2g}, " in md
      and (("zero within two errors" in md) == (n_err <= 2)) and (n_err <= 2 or f"{n_err:.1f} errors from zero" in md),
      f"report.md states the dry box's cohesion against zero ({dry_c['value']:.4f} ± {dry_c['stderr']:.2g})")
pngs = sorted(f[:-4] for f in os.listdir(rep) if f.endswith(".png"))
check(len(pngs) == len(report.BOX_FIGURES) and "02_box_tau_vs_P" in pngs and "13_box_state" in pngs
      and not any(p.startswith(("07", "08", "09", "12")) for p in pngs),
      f"the box's figures, none of the ring's torque, band or continuum ({pngs})")
check(all(os.path.getsize(os.path.join(rep, f + ".png")) > 5000 for f in pngs), "plots are not empty")

csv_rows = wio.load_runs(out)
check(list(csv_rows.index) == names and (csv_rows["point"] == [n.rsplit("_p", 1)[0] for n in names]).all(),
      "runs.csv: one row per box run, with its point")
dry10 = csv_rows.loc["dry_p10"]
box_dry = json.load(open(os.path.join(out, "runs", "dry.box.json")))
check(dry10.P_star == box_dry["points"][1]["P_star"] and dry10.point_mu == box_dry["yield"]["mu"]["value"],
      "runs.csv: the steady P* and the point's mu as fitted (to the last bit)")
check(sweep_progress.progress(out, 2).startswith("sweep: 9 of 9 runs done"), "the progress line counts the box runs")

r = make("-q")
check(r.returncode == 0, "a second make has nothing to do")
os.remove(os.path.join(out, "runs", "liquid_g0.02_v14_p10.h5"))
planned = make("-n").stdout
check("--out " + os.path.join(out, "runs", "liquid_g0.02_v14_p10.h5") in planned and planned.count("wetshear-dem run") == 1,
      "the deleted box run is redone, no other")
check("liquid_g0.02_v14.box.json" in planned and "dry.box.json --out" not in planned.replace("dry.box.json ", "")
      and "wetshear-calibrate laws" in planned and "report.py" in planned,
      "its point's fit, the laws and the report follow")

# Refusals (exit 2, a sweep: message): the instruments' keys are their own.
bad = os.path.join(scratch, "bad.toml")
for text, what in (('scene = "tiny"\npressures = [5, 10]\n[[group]]\nmodel = "dry"\n', "prescribed pressures are for a shear-box"),
                   ('scene = "box-tiny"\n[[group]]\nmodel = "dry"\n', "needs `pressures`"),
                   ('scene = "box-tiny"\npressures = [5]\n[[group]]\nmodel = "dry"\n', "2 to 64 numbers"),
                   ('scene = "box-tiny"\npressures = [5, -1]\n[[group]]\nmodel = "dry"\n', "must be > 0"),
                   ('scene = "box-tiny"\npressures = [5, 5.0]\n[[group]]\nmodel = "dry"\n', "twice"),
                   ('scene = "box-tiny"\npressures = [5, 10]\n[calibrate]\nlaws_basis = "torque"\n[[group]]\n'
                    'model = "dry"\n', "torque basis (c_T*, E52) is not defined"),
                   ('scene = "box-tiny"\npressures = [5, 10]\n[calibrate]\nargs = ["--p-min", "0"]\n[[group]]\n'
                    'model = "dry"\n', "takes none"),
                   ('scene = "box-tiny"\npressures = [5, 10]\nshare = ["tiny"]\n[[group]]\nmodel = "dry"\n',
                    "shares nothing")):
    with open(bad, "w") as f:
        f.write(text)
    g = sweep(bad)
    check(g.returncode == 2 and g.stderr.startswith("sweep: ") and what in g.stderr and "Traceback" not in g.stderr,
          f"refused: {what} ({g.stderr.strip()[:200]!r})")
finish("box pipeline smoke")
