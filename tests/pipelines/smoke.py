#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Smoke test of the pipeline on the tiny sweep (part of `make test`).

Runs pipelines/sweep.py and the generated makefile into a scratch results folder, then
checks that every stage's output exists and parses, that a second make has nothing to do,
and that deleting one run file redoes only that run and what depends on it; then that the
reference study's page generator (pipelines/reference_study.py) compares constants across sweeps.
"""
import json
import os
import shutil
import subprocess
import sys

import h5py

from checks import check, finish, fresh, make_sweep

src, bindir, scratch = sys.argv[1], sys.argv[2], sys.argv[3]
out = os.path.join(scratch, "results", "tiny")
fresh(scratch)


def make(*extra):
    return make_sweep(src, out, *extra)


gen = subprocess.run(["/usr/bin/python3", "pipelines/sweep.py", "pipelines/sweeps/tiny.toml", "--bin", bindir,
                      "--out", out], cwd=src, check=True, capture_output=True, text=True)
check("estimate: 5 runs x" in gen.stderr and "CPU h, plus 2 fill(s)" in gen.stderr,
      "the sweep states its CPU estimate before anything runs: " + gen.stderr[-300:])
r = make()
check(r.returncode == 0, "the tiny pipeline runs: " + r.stderr[-2000:])
man = json.load(open(os.path.join(out, "manifest.json")))
check(len(man["runs"]) == 5, "five DEM runs in the tiny sweep (one a replica)")
again = subprocess.run(["/usr/bin/python3", "pipelines/sweep.py", "pipelines/sweeps/tiny.toml", "--bin", bindir,
                        "--out", out], cwd=src, check=True, capture_output=True, text=True)
check("5 of these runs are in" in again.stderr and "CPU s each on average" in again.stderr,
      "the estimate also gives what the runs already there took: " + again.stderr[-300:])
for run in man["runs"]:
    base = os.path.join(out, "runs", run["name"])
    with h5py.File(base + ".h5") as f:
        check(f.attrs.get("wetshear_complete") == 1, f"{run['name']}.h5 complete")
        check("fields" in f and f["fields/tau"].shape[0] > 3, f"{run['name']}.h5 has fields")
        check(len(f["timeseries/t"]) > 10, f"{run['name']}.h5 has a time series")
    c = json.load(open(base + ".calib.json"))
    check(c["schema"] == "wetshear-calibrate/run/1" and c["yield"]["n_points"] > 2, f"{run['name']}.calib.json parses")
    mu = c["yield"]["mu"]["value"]
    check(0.05 < mu < 1.0, f"{run['name']}: mu = {mu:.3f} is a friction coefficient")
    T = c["torque"]
    net, outer, inner = T["mean_N_m"], T["outer"]["mean_N_m"], T["inner"]["mean_N_m"]
    check(abs(net - (outer - inner)) <= 1e-9 * abs(net), f"{run['name']}: net torque = outer - inner (E9)")
    check(outer > 0 > inner, f"{run['name']}: the rotating walls drive ({outer:.3g}), the static ones hold ({inner:.3g})")
    bal = T["balance"]
    check(abs(bal["mean_N_m"]) < 0.5 * outer, f"{run['name']}: outer + inner = {bal['mean_N_m']:.3g} N m is small "
          f"against the outer torque {outer:.3g} N m")
    check(c["geometry"]["H_bed_m"] < c["geometry"]["H_m"] + 1e-3, f"{run['name']}: M at the bed height")
    p = json.load(open(base + ".pred.json"))
    check(p["schema"] == "wetshear-continuum/prediction/1" and p["prediction"]["torque_E14"]["T"]["value"] > 0,
          f"{run['name']}.pred.json parses with a positive torque")
    rel = p["runs"][0]["relative_difference"]
    band = p["runs"][0]["predicted"]["band"]  # the run's own cell, at its bed height
    if band["status"] == "solved":
        check(abs(band["torque_net"]["value"] - 2 * band["torque"]["value"]) < 1e-12,
              f"{run['name']}: the band's net torque is twice its surface torque")
        check(abs(rel["torque_net_band"] - (band["torque_net"]["value"] - net) / net) < 1e-9,
              f"{run['name']}: the band model is compared with the net torque")
laws = json.load(open(os.path.join(out, "laws.json")))


def strings_for_numbers(node, path=""):
    """Every string that stands for a non-finite number (JSON has none: the programs write null)."""
    if isinstance(node, dict):
        return [x for k, v in node.items() for x in strings_for_numbers(v, f"{path}/{k}")]
    if isinstance(node, list):
        return [x for i, v in enumerate(node) for x in strings_for_numbers(v, f"{path}[{i}]")]
    return [path] if isinstance(node, str) and node.strip().lower() in ("inf", "-inf", "+inf", "nan", "infinity") else []


# Every path a JSON records is relative to the JSON's own folder (docs/calibration-output.md,
# "Paths"): it names an existing file from there, also in a copy of the results folder.
copy = out + "-moved"
shutil.rmtree(copy, ignore_errors=True)
shutil.copytree(out, copy, symlinks=True)
for where in (out, copy):
    lj = json.load(open(os.path.join(where, "laws.json")))
    named = lj["inputs"] + [p for r in lj["mu"]["runs"] for p in r.split(" + ")]  # replicas: "A + B"
    check(all(not os.path.isabs(p) and os.path.isfile(os.path.join(where, p)) for p in named),
          f"{where}: laws.json's inputs and runs resolve from its folder ({named[:2]})")
    for f in sorted(os.listdir(os.path.join(where, "runs"))):
        d = json.load(open(os.path.join(where, "runs", f))) if f.endswith((".calib.json", ".ct.json")) else None
        if d is not None:
            check(os.path.isfile(os.path.join(where, "runs", d["run_file"])), f"{f}: run_file {d['run_file']} resolves")
        if f.endswith(".pred.json"):
            d = json.load(open(os.path.join(where, "runs", f)))
            check(all(os.path.isfile(os.path.join(where, "runs", r["run"])) for r in d["runs"]) and
                  os.path.isfile(os.path.join(where, "runs", d["inputs"]["laws"])), f"{f}: its run and laws resolve")
shutil.rmtree(copy)
for name in ["laws.json", "laws-yield.json"] + [os.path.join("runs", f) for f in sorted(os.listdir(os.path.join(out, "runs")))
                                                if f.endswith(".json")]:
    bad = strings_for_numbers(json.load(open(os.path.join(out, name))))
    check(not bad, f"{name}: no number written as a string ({bad[:3]})")
check(laws["mu"]["value"] > 0 and laws["cohesion"]["p"]["status"] == "fitted", "laws.json has mu and p")
check(all("runs" in law and "left_out" in law for law in (laws["mu"], laws["cohesion"]["p"])),
      "laws.json lists the runs used and left out")
check("## Torque: DEM against the continuum" in open(os.path.join(out, "report", "report.md")).read(),
      "report.md compares the torques like with like")
rep = os.path.join(out, "report")
pngs = sorted(f for f in os.listdir(rep) if f.endswith(".png"))
check(len(pngs) == 12, f"12 plots in the report ({len(pngs)})")
check(all(os.path.getsize(os.path.join(rep, f)) > 5000 for f in pngs), "plots are not empty")
md = open(os.path.join(rep, "report.md")).read()
check("| μ (E8, macroscopic friction) |" in md and "particle-steps/s" in md, "report.md has the table and the costs")

# The replica (seeds = [2]): its own packing from run.seed 2, and one merged point in the laws (E53).
with h5py.File(os.path.join(out, "packing_s2.h5")) as f:
    check(f.attrs["cpu_time"] > 0 and f.attrs["wall_time"] > 0 and f.attrs["cpu_time_unit"] in (b"s", "s"),
          "the packing records the fill's CPU and wall time [s]")
    keys = f.attrs["packing_keys"]
    check("run.seed=2" in (keys.decode() if isinstance(keys, bytes) else keys), "packing_s2.h5 is filled with seed 2")
with h5py.File(os.path.join(out, "packing.h5")) as f, h5py.File(os.path.join(out, "packing_s2.h5")) as g:
    check(f["particles/pos"].shape != g["particles/pos"].shape or (f["particles/pos"][:] != g["particles/pos"][:]).any(),
          "the two packings differ")
with h5py.File(os.path.join(out, "runs", "liquid_g0.02_v14_s2.h5")) as f:
    check(int(f.attrs["seed"]) == 2, "the replica run has seed 2")
rep_pts = laws["replicas"]["points"]
check(len(rep_pts) == 1 and rep_pts[0]["n"] == 2 and laws["replicas"]["dof"] == 1, "laws.json: one point of 2 replicas")
check(laws["replicas"]["spread"]["mu"] > 0, "the replicas' spread is measured")
merged = [r for r in laws["families"]["liquid"]["E10"]["gamma=0.02"]["runs"] if " + " in r]
check(len(merged) == 1 and "liquid_g0.02_v14_s2" in merged[0], "E10 takes the replicas as one point")

r = make("-q")
check(r.returncode == 0, "a second make has nothing to do")
victim = man["runs"][1]["name"]
os.remove(os.path.join(out, "runs", victim + ".h5"))
r = make("-n")
planned = r.stdout
check(f"runs/{victim}.h5" in planned and "wetshear-dem run" in planned, "the deleted run is redone")
others = [x["name"] for x in man["runs"] if x["name"] != victim]
check(all(f"--out {os.path.join(out, 'runs', o)}.h5" not in planned for o in others), "no other run is redone")
check("wetshear-calibrate laws" in planned and "report.py" in planned, "the laws and the report follow")
check("wetshear-dem fill" not in planned, "the packing is not remade")

# The page generator of the reference study (pipelines/reference_study.py) on this sweep: its
# constants beside `quick`'s (here the same sweep: difference 0) and beside a previous sweep's
# (here laws.json with E12's p moved by +2 standard errors: difference 2/sqrt(2) combined errors).
r = make()
check(r.returncode == 0, "the deleted run is redone: " + r.stderr[-1000:])
laws = json.load(open(os.path.join(out, "laws.json")))
p = laws["families"]["liquid"]["E12"]["parameters"]["p"]
shifted = os.path.join(scratch, "shifted")
os.makedirs(shifted, exist_ok=True)
p_value, p_stderr = p["value"], p["stderr"]
p["value"] = p_value + 2 * p_stderr
json.dump(laws, open(os.path.join(shifted, "laws.json"), "w"))
page = os.path.join(scratch, "page")
with open(page + ".md", "w") as f:
    f.write("<!-- constants -->\n<!-- /constants -->\n<!-- runs -->\n<!-- /runs -->\n")
r = subprocess.run(["/usr/bin/python3", "pipelines/reference_study.py", out, "--quick", out, "--out", page,
                    "--doc", page, "--previous", f"shifted={shifted}"], cwd=src, capture_output=True, text=True)
check(r.returncode == 0, "reference_study.py writes the page: " + r.stderr[-1500:])
doc = json.load(open(page + ".json"))
by_path = {c["path"]: c for c in doc["constants"]}
e12 = by_path["families/liquid/E12/p"]
check(abs(e12["previous"]["difference_in_combined_stderr"] - 2 / 2 ** 0.5) < 1e-9
      and abs(e12["previous"]["difference"] - 2 * p_stderr) < 1e-9 * abs(p_stderr),
      "a previous sweep's E12 p two errors higher is 1.414 combined errors above")
check(all(c["quick"]["difference_in_combined_stderr"] == 0 for c in doc["constants"]
          if c.get("quick", {}).get("difference_in_combined_stderr") is not None)
      and all(c["previous"]["difference_in_combined_stderr"] == 0 for p_, c in by_path.items()
              if p_ != "families/liquid/E12/p" and c.get("previous", {}).get("difference_in_combined_stderr") is not None),
      "the same sweep as quick and the unshifted constants differ by nothing")
md = open(page + ".md").read()
check("| shifted value ± stderr | shifted − ref [σ] |" in md and "+1.4 |" in md, "the page's table has the columns")
check(len(doc["runs"]) == len(man["runs"]) and all(x["cpu_s"] > 0 for x in doc["runs"]),
      "per-run cost in the page's data")
check(isinstance(doc["cost"]["wall_s_sweep"], float) and doc["cost"]["wall_s_sweep"] > 0,
      "a sweep computed in one span has its wall time")
mk = os.path.join(out, "sweep.mk")
os.utime(mk, (os.path.getmtime(mk) + 3600,) * 2)  # as if generated again after the runs (a resumed sweep)
r = subprocess.run(["/usr/bin/python3", "pipelines/reference_study.py", out, "--quick", out, "--out", page,
                    "--doc", page], cwd=src, capture_output=True, text=True)
check(r.returncode == 0 and json.load(open(page + ".json"))["cost"]["wall_s_sweep"] is None,
      "a sweep whose runs predate its start has no wall time: " + r.stderr[-500:])
finish("pipeline smoke")
