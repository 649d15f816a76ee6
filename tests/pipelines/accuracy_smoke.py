#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Smoke test of the speed/accuracy study machinery on pipelines/accuracy/tiny.toml (make test).

Generates and runs the miniature study into a scratch folder, then checks the table, the
plot and the summary, and that the pieces do what they claim: each knob's value reaches its
run, rotation-rate runs cover the same number of turns, re-averaging a kept run over the
base window reproduces the base run's fit exactly, and another kernel width changes it.
"""
import csv
import json
import os
import subprocess
import sys

import h5py

from checks import check, finish, fresh

src, bindir, scratch = sys.argv[1], sys.argv[2], sys.argv[3]
out = os.path.join(scratch, "results", "accuracy-tiny")
fresh(scratch)


subprocess.run(["/usr/bin/python3", "pipelines/accuracy/study.py", "generate", "pipelines/accuracy/tiny.toml",
                "--bin", bindir, "--out", out], cwd=src, check=True)
r = subprocess.run(["make", "--no-print-directory", "-j2", "-f", os.path.join(out, "study.mk"), "all"], cwd=src,
                   capture_output=True, text=True)
check(r.returncode == 0, "the tiny study runs: " + r.stderr[-2000:])
man = json.load(open(os.path.join(out, "manifest.json")))
rows = list(csv.DictReader(open(os.path.join(out, "table.csv"))))
check(len(rows) == len(man["points"]) == 13, f"one table row per point ({len(rows)})")
for row in rows:
    if row["reference"] == "True":
        check(all(float(row[f"{q}_dev"]) == 0.0 for q in ("mu", "c_star", "torque")), f"{row['knob']}: reference 0")
    check(float(row["cpu_s"]) > 0 and float(row["mu[1]"]) > 0.05, f"{row['knob']} {row['value']}: cost and mu")
    check(0 < float(row["inertial_number"]) < 10, f"{row['knob']} {row['value']}: inertial number reported")


def point(knob, value):
    return next(p for p in man["points"] if p["knob"] == knob and p["value"] == value)


def attrs(p):
    with h5py.File(os.path.join(out, p["file"])) as f:
        return dict(f["parameters"].attrs), float(f.attrs["cpu_time"]) if "cpu_time" in f.attrs else None


par, cpu = attrs(point("time step", 0.02))
check(abs(par["time.dt_over_tcol"] - 0.02) < 1e-12 and cpu and cpu > 0, "the time-step knob reaches its run")
par, _ = attrs(point("rotation rate", 1.0))
check(abs(par["drive.f_rot"] - 1.0) < 1e-12 and abs(par["time.t_end"] * par["drive.f_rot"] - 0.2) < 1e-9,
      "the rotation-rate run covers the study's 0.2 turns")
par, _ = attrs(point("wedge angle", 45))
check(abs(par["Phi"] - 0.785398163397) < 1e-9, "the wedge knob reaches its run (Phi = pi/4)")


def calib(p):
    return json.load(open(os.path.join(out, p["calib"])))


base = calib(next(p for p in man["points"] if p["kind"] == "dem" and p["base"]))
again = calib(point("averaging window", [0.2, 0.4]))


def close(a, b, rel=1e-9):
    return abs(a - b) <= rel * max(abs(a), abs(b))


# the same 20 snapshots, coarse-grained in the run and from the stored snapshots: round-off only
check(all(close(base["yield"][k][e], again["yield"][k][e]) for k in ("mu", "c_star") for e in ("value", "stderr")),
      "re-averaging the kept run over the base window reproduces the base run's yield fit to 1e-9")
check(base["torque"]["mean_N_m"] == again["torque"]["mean_N_m"], "... and its torque exactly (the same window)")
w1, w2 = calib(point("coarse-graining width", 1.0)), calib(point("coarse-graining width", 2.0))
check(w1["yield"]["mu"]["value"] != w2["yield"]["mu"]["value"], "a wider kernel changes the fit")
check(os.path.getsize(os.path.join(out, "deviation.png")) > 20000, "the deviation plot is written")
md = open(os.path.join(out, "report.md")).read()
check("Cheapest setting per knob" in md and "| time step | 0.04 t_col (base)" in md, "report.md has the table")
check("Run-to-run noise: replica (seed) (3 random packings" in md, "report.md has the replicas' spread")
with h5py.File(os.path.join(out, point("replica (seed)", 2)["file"])) as f:
    check(int(f.attrs["seed"]) == 2, "the replica knob reaches its run (seed 2)")
summary = json.load(open(os.path.join(out, "summary.json")))
# The torque basis (E52) beside c*: each point's c_T* is its RUN.ct.json's, and the cost of the
# cohesion to 10 % is given per basis.
ct = json.load(open(os.path.join(out, point("time step", 0.02)["calib"].replace(".calib.json", ".ct.json"))))
row = next(r for r in rows if r["knob"] == "time step" and r["value"].startswith("0.02"))
check(close(float(row["c_T[1]"]), ct["torque_cohesion"]["c_T_star"]["value"], 1e-5),
      "table.csv's c_T* is the point's own torque cohesion")
check("## Cost of the cohesion to 10 %, per basis" in md and "| torque (c_T*, E52, at each run's mu) |" in md
      and "| torque (c_T*, E52, at the group's mean mu, as the laws) |" in md,
      "report.md gives the cost of c to 10 % on the torque basis, at each run's mu and at the group's")
c10 = summary["cohesion_to_10pc"]["replica (seed)"]
check(set(c10) == {"c_star", "c_T", "c_T_at_mu"} and all(c10[q]["runs"] > 0 for q in c10),
      "summary.json: both bases' cost")
# c_T* moved to the group's mean mu to first order (E52's slope in mu, from each RUN.ct.json)
reps = [p for p in man["points"] if p["knob"] == "replica (seed)"]
cts = [json.load(open(os.path.join(out, p["calib"].replace(".calib.json", ".ct.json")))) for p in reps]
mus = [c["yield"]["mu"]["value"] for c in cts]
mu_g = sum(mus) / len(mus)
moved = [c["torque_cohesion"]["c_T_star"]["value"] + c["torque_cohesion"]["sensitivity"]["dc_dmu_Pa"]
         / c["scales"]["stress_Pa"] * (mu_g - m) for c, m in zip(cts, mus)]
check(close(c10["c_T_at_mu"]["mean"], sum(moved) / len(moved), 1e-9),
      "the torque basis at the group's mu: each replica's c_T* moved along its slope in mu")
check(summary["replica_spread"]["replica (seed)"]["mu"]["sd"] > 0, "the replicas differ (mu spread > 0)")
check(set(summary["knobs"]) == {p["knob"] for p in man["points"]}, "summary.json covers every knob")
r = subprocess.run(["make", "--no-print-directory", "-q", "-f", os.path.join(out, "study.mk"), "all"], cwd=src)
check(r.returncode == 0, "a second make has nothing to do")
finish("accuracy smoke")
