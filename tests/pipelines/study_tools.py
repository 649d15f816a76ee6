#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The issue-28 tools on small inputs: pipelines/offsets.py on a tiny run that kept its snapshots
(every knob at two kernel widths, E8 at a fixed mu against the run's own), pipelines/protocol.py
(two windows of that run; the run as two rate groups), and
pipelines/study_compare.py on the committed reference sweep's laws.json (known differences),
pipelines/study_extremes.py on a synthetic surface-tension series.

    study_tools.py SOURCE_DIR BIN_DIR WORK_DIR
"""
import json
import math
import os
import shutil
import subprocess
import sys

import h5py

src, bins, work = sys.argv[1:4]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
scene = os.path.join(src, "pipelines/scenes/tiny.toml")
fails = []
checked = []


def check(cond, what):
    checked.append(what)
    if not cond:
        fails.append(what)
        print(f"FAIL {what}")


def run(*cmd):
    return subprocess.run(cmd, check=True, capture_output=True, text=True, cwd=work).stdout


run(f"{bins}/wetshear-dem", "fill", "--config", scene, "--out", "pack.h5", "-q")
run(f"{bins}/wetshear-dem", "run", "--config", scene, "--packing", "pack.h5", "--set", "contact.model=dry",
    "--set", "liquid.gamma=0", "--set", "output.keep_snapshots=true", "--out", "dry.h5", "-q")
out = run("/usr/bin/python3", f"{src}/pipelines/offsets.py", "--bin", bins, "--out", "o", "--window", "0.2,0.4",
          "--widths", "0.5,1", "--calibrate-args", "--p-min 0", "dry=dry.h5")
with open(os.path.join(work, "o", "offsets.json")) as f:
    doc = json.load(f)
res = doc["result"]["dry"]
check(set(res) == {"default", "P* > 8", "band 60 %", "band 90 %", "tau = shear", "bulk 90 %"}, "every knob")
d05, d1 = res["default"]["0.5"], res["default"]["1"]
check(d05["mu"] != d1["mu"], "the width changes the fit (two widths re-coarse-grained)")
# E8 at mu0 = the w = 1 run's own mu is that run's own intercept
check(abs(doc["mu_fixed"] - d1["mu"]) < 1e-12, "mu0 defaults to the mean w = 1 mu")
check(abs(d1["c_star_at_mu_fixed"] - d1["c_star"]) < 1e-9, "c*(mu) at the run's own mu is its c*")
# at another mu the intercept moves by (mu - mu0) times the band's mean P* (> 0): the sign is fixed
check((d05["c_star_at_mu_fixed"] - d05["c_star"]) * (d05["mu"] - doc["mu_fixed"]) > 0, "sign of c*(mu0) - c*")
check("error" in res["P* > 8"]["1"] and "P* > 8" in res["P* > 8"]["1"]["error"], "an impossible cut is reported")
check("tau = shear" in out and "| dry | default | 0.5 |" in out, "the Markdown table")
# a second call reuses every output (resumable)
before = {f: os.path.getmtime(os.path.join(work, "o", f)) for f in os.listdir(os.path.join(work, "o"))
          if f.endswith(".h5")}
run("/usr/bin/python3", f"{src}/pipelines/offsets.py", "--bin", bins, "--out", "o", "--window", "0.2,0.4",
    "--widths", "0.5,1", "--calibrate-args", "--p-min 0", "dry=dry.h5")
check(all(os.path.getmtime(os.path.join(work, "o", f)) == t for f, t in before.items()), "outputs reused")
# a calibration made by another program build is stale: made again, the others still reused
stale = os.path.join(work, "o", "dry.w1.default.calib.json")
stamp = json.load(open(stale + ".made"))
json.dump({**stamp, "version": "wetshear-calibrate 0.0.0 (git old)"}, open(stale + ".made", "w"))
calib_times = {f: os.path.getmtime(os.path.join(work, "o", f)) for f in os.listdir(os.path.join(work, "o"))
               if f.endswith(".calib.json")}
run("/usr/bin/python3", f"{src}/pipelines/offsets.py", "--bin", bins, "--out", "o", "--window", "0.2,0.4",
    "--widths", "0.5,1", "--calibrate-args", "--p-min 0", "dry=dry.h5")
remade = {f for f, t in calib_times.items() if os.path.getmtime(os.path.join(work, "o", f)) != t}
check(remade == {"dry.w1.default.calib.json"}, f"only the stale calibration is made again ({sorted(remade)})")
check(json.load(open(stale + ".made"))["version"] == stamp["version"], "its sidecar names this build")

# protocol.py (the window and the rate): two windows of the same run, and the run as two "groups"
out = run("/usr/bin/python3", f"{src}/pipelines/protocol.py", "window", "--bin", bins, "--out", "p",
          "--windows", "0.2,0.3:0.3,0.4", "--calibrate-args=--p-min 0", "dry=dry.h5")
with open(os.path.join(work, "p", "protocol-window.json")) as f:
    win = json.load(f)["result"]
w1, w2 = win["0.2,0.3"]["dry"][0], win["0.3,0.4"]["dry"][0]
check(w1["torque_N_m"] != w2["torque_N_m"], "each window its own torque")
for w in (w1, w2):
    # E58: the dry run's c_T* vanishes at its own mu_T, mu_T = mu - c_T* / (dc_T*/dmu)
    check(abs(w["c_T_star_at_dry_mu_T"]) < 1e-9, "the dry run's c_T* at its mu_T is zero")
    check(abs(w["mu_T"] - (w["mu"] - w["c_T_star"] / w["dc_T_dmu"])) < 1e-12 and w["dc_T_dmu"] < 0,
          "mu_T from E52's sensitivity (negative: more friction, less cohesion for the same torque)")
check("| [0.3,0.4] s | dry | 1 |" in out, "the window table")
out = run("/usr/bin/python3", f"{src}/pipelines/protocol.py", "rate", "--bin", bins, "--out", "p",
          "--calibrate-args=--p-min 0", "--group", "A", "dry=dry.h5", "--group", "B", "dry=dry.h5,dry.h5")
line = next(ln for ln in out.splitlines() if ln.startswith("| B | dry | 2 |"))
check("(+0.0 ± " in line and "(Δ +0.000 ± " in line,
      "the same run twice: 0 % from the first group, an unresolved base as an absolute difference")
out = run("/usr/bin/python3", f"{src}/pipelines/protocol.py", "walls", "--bin", bins, "--out", "p",
          "--calibrate-args=--p-min 0", "--group", "RSA", "dry=dry.h5", "--group", "shells", "dry=dry.h5")
check("| wall build | runs | n |" in out and "| shells | dry | 1 |" in out
      and os.path.exists(os.path.join(work, "p", "protocol-walls.json")), "the wall-build table, its own file")
out = run("/usr/bin/python3", f"{src}/pipelines/protocol.py", "bridge", "--bin", bins, "--out", "p",
          "--calibrate-args=--p-min 0", "--group", "E5", "dry=dry.h5", "v0=dry.h5", "--group", "E59", "dry=dry.h5", "v0=dry.h5")
check("| bridge force (E5, E59) | runs | n |" in out and "| E59 | v0 | 1 |" in out
      and os.path.exists(os.path.join(work, "p", "protocol-bridge.json")), "the bridge-force table, its own file")
out = run("/usr/bin/python3", f"{src}/pipelines/protocol.py", "timestep", "--bin", bins, "--out", "p",
          "--calibrate-args=--p-min 0", "--group", "0.1 t_col", "dry=dry.h5", "--group", "0.02 t_col", "dry=dry.h5")
check("| time step | runs | n |" in out and "| 0.02 t_col | dry | 1 |" in out, "the time-step table")
# c_T* at the dry mu_T carries the dry reference's error: |dc_T*/dmu| sigma(mu_T), shared by the group's runs
ts = json.load(open(os.path.join(work, "p", "protocol-timestep.json")))["result"]["0.1 t_col"]["rows"]["dry"][0]
shared = abs(ts["dc_T_dmu"]) * ts["mu_T_stderr"]
cell = next(ln for ln in out.splitlines() if ln.startswith("| 0.1 t_col | dry | 1 |")).split(" | ")[7]
check(abs(ts["c_T_star_at_dry_mu_T_shared_stderr"] - shared) < 1e-12 and shared > 0
      and cell == f"{0.0:.3f} ± {math.hypot(ts['c_T_star_stderr_from_torque'], shared):.3f}"
      and math.hypot(ts['c_T_star_stderr_from_torque'], shared) > 1.2 * ts['c_T_star_stderr_from_torque'],
      f"c_T* at the dry mu_T: its own error and the dry mu_T's in quadrature ({cell}, shared {shared:.4f})")
out = run("/usr/bin/python3", f"{src}/pipelines/protocol.py", "packing", "--out", "p",
          "--group", "one", "packing=pack.h5", "--group", "again", "packing=pack.h5,pack.h5")
pk = json.load(open(os.path.join(work, "p", "protocol-packing.json")))["result"]["one"]["rows"]["packing"][0]
with h5py.File(os.path.join(work, "pack.h5")) as f:
    n_free, phi = int(f.attrs["n_free"]), float(f.attrs["solid_fraction"])
check(pk["n_free"] == n_free and pk["solid_fraction"] == phi and 3.0 < pk["Z_mean"] < 8.0
      and 0 < pk["contacts_per_free_particle"] < pk["Z_mean"], f"the packing's fill numbers and coordination ({pk})")
check("| fill protocol | runs | n |" in out and "| again | packing | 2 |" in out and "(+0.0 ± " in out,
      "the fill-protocol table against the first group")

# run_stats.coordination: a chain of three touching free spheres on a wall particle, and a pair that
# touches only across the wedge's periodic face (each sees the other's rotated image)
import numpy as np  # noqa: E402
import run_stats  # noqa: E402
R, rad = 0.05, 0.001
def at(phi_deg, z):  # noqa: E306
    return [R * math.cos(math.radians(phi_deg)), R * math.sin(math.radians(phi_deg)), z]
dphi = math.degrees(1.98 * rad / R)  # centres 1.98 radii apart: overlapping
parts = {"pos": np.array([at(10, 0.0), at(10, 1.98 * rad), at(10, 3.96 * rad), at(10, 5.94 * rad),
                          at(0.5 * dphi, 0.02), at(30 - 0.5 * dphi, 0.02)]),
         "radius": np.full(6, rad), "kind": np.array([1, 0, 0, 0, 0, 0])}
z = run_stats.coordination(parts, 30.0)
check(z["n_free"] == 5 and abs(z["Z_mean"] - (2 + 2 + 1 + 1 + 1) / 5) < 1e-12 and z["wall_contacts"] == 1
      and abs(z["contacts_per_free_particle"] - 4 / 5) < 1e-12 and abs(z["fraction_Z1"] - 3 / 5) < 1e-12,
      f"coordination: the chain on a wall and the pair across the periodic face ({z})")

# band_torque.py: a field doctored to carry exactly the yield law mu P_hyd across the run's band gives
# the law's torque above z_cut (ratio 1 within the bilinear interpolation), twice the stress twice it;
# the bottom layer is the measured torque less the traction above
import band_torque  # noqa: E402
h5, ctp = os.path.join(work, "o", "dry.w1.h5"), os.path.join(work, "o", "dry.w1.default.ct.json")
ct = json.load(open(ctp))
doctored = os.path.join(work, "doctored.h5")
shutil.copyfile(h5, doctored)
with h5py.File(doctored, "r+") as f:
    fl = f["fields"]
    zg, h_bed = fl["z"][:], ct["geometry"]["H_bed_m"]
    zz = np.linspace(0, h_bed, 801)
    rb, _, _ = band_torque.surface(ct, ct["geometry"]["R_s_m"], zz)
    slope = np.interp(zg, zz, np.gradient(rb, zz))
    law = ct["yield"]["mu"]["value"] * ct["torque_cohesion"]["inputs"]["rho_bulk_kg_m3"] * float(f["parameters"].attrs["g"]) \
        * np.maximum(h_bed - zg, 0) * np.sqrt(1 + slope ** 2)
    fl["stress_rphi"][...] = np.broadcast_to(law, fl["stress_rphi"].shape)
    fl["stress_phiz"][...] = 0.0
one = band_torque.analyse(doctored, ctp)
with h5py.File(doctored, "r+") as f:
    f["fields"]["stress_rphi"][...] *= 2
two = band_torque.analyse(doctored, ctp)
check(abs(one["ratios"]["above"] - 1) < 0.03 and abs(two["ratios"]["above"] / one["ratios"]["above"] - 2) < 1e-9,
      f"the law's own traction gives its torque above z_cut ({one['ratios']['above']:.4f}), twice it twice")
check(abs(one["T_bottom_N_m"] - (one["T_DEM_N_m"] - one["T_traction_above_N_m"])) < 1e-15
      and one["ratios"]["shape"] >= 1 - 1e-3, "the bottom is the rest of the measured torque; no surface beats the minimiser")
# --increment: a wet run 0.030 N m above its dry reference, 0.025 N m of it in the traction above z_cut,
# puts 1/6 of its increment below z_cut; the reference's share is its own bottom over its torque; a run
# with no increment is an error, not a share
ref = {"run": "dry", "z_cut_m": 0.0044, "T_DEM_N_m": 0.130, "T_DEM_stderr_N_m": 0.0012, "T_traction_above_N_m": 0.091,
       "T_bottom_N_m": 0.039, "uniform_share_below": 0.15}
wet = dict(ref, run="wet", T_DEM_N_m=0.160, T_DEM_stderr_N_m=0.0016, T_traction_above_N_m=0.116, uniform_share_below=0.14)
inc = band_torque.increment(ref, wet)
check(abs(inc["dT_N_m"] - 0.030) < 1e-12 and abs(inc["dT_above_N_m"] - 0.025) < 1e-12
      and abs(inc["share_below"] - 1 / 6) < 1e-12 and abs(inc["dT_stderr_N_m"] - 0.002) < 1e-12
      and abs(inc["reference_share_below"] - 0.3) < 1e-12 and inc["uniform_share_below"] == 0.14,
      f"the torque increment split at z_cut ({inc})")
try:
    band_torque.increment(wet, ref)
    check(False, "a run below its reference is refused")
except ValueError as e:
    check("no torque increment" in str(e), f"a run below its reference is refused ({e})")
check("| 0.167 | 0.140 | 0.300 |" in band_torque.increment_table([inc]), "the increment table's shares")

# study_extremes.py on a synthetic series: two dry runs (their mean profile is the reference), a run
# at 0.02 N/m whose surface is 1 mm above the dry bed everywhere (a level shift: no hump), and one at
# 0.5 N/m with a 2 d_p bump at r = 70 mm; the table orders the dry bed first, then by V_b and gamma.
ext = os.path.join(work, "extremes-in")
os.makedirs(ext)
d_p, r_bins = 2.2e-3, [0.02 + 0.0044 * i for i in range(20)]
def put(name, family, gamma, vb, mu, c, h, bridges):  # noqa: E306
    cal = {"model": {"family": family, "gamma_N_m": gamma, "gamma_star": gamma / 0.04972, "vb_nl": vb},
           "yield": {"mu": {"value": mu, "stderr": 0.002}, "c_star": {"value": c, "stderr": 0.02}},
           "torque": {"mean_N_m": 0.13}, "scales": {"d_p_m": d_p},
           "band": {"heights": [{"erf": {"fitted": True, "centre_m": {"value": 0.07}}}, {"erf": {"fitted": False}}]}}
    dg = {"counts_window": {"bridges_per_free_particle": bridges, "contacts_per_free_particle": 3.2},
          "height_profile": {"r_m": r_bins, "h_m": h}}
    json.dump(cal, open(os.path.join(ext, f"{name}.calib.json"), "w"))
    json.dump(dg, open(os.path.join(ext, f"{name}.digest.json"), "w"))
base = [0.039 + 0.0001 * math.sin(i) for i in range(20)]  # noqa: E305
put("dry", "dry", 0.0, 14, 0.144, 0.09, [b + 1e-4 for b in base], 0.0)
put("dry_s2", "dry", 0.0, 14, 0.140, 0.11, [b - 1e-4 for b in base], 0.0)
put("liquid_g0.02_v75", "liquid", 0.02, 75, 0.150, 0.37, [b + 1e-3 for b in base], 4.3)
put("liquid_g0.5_v75", "liquid", 0.5, 75, 0.193, 6.5,
    [b + (2 * d_p if abs(r - 0.0684) < 1e-4 else 0.0) for b, r in zip(base, r_bins)], 4.1)
run("/usr/bin/python3", f"{src}/pipelines/study_extremes.py", ext, "--out", "extremes", "--vb", "75")
pts = json.load(open(os.path.join(work, "extremes", "extremes.json")))["points"]
check([p["run"] for p in pts] == ["dry", "liquid_g0.02_v75", "liquid_g0.5_v75"], f"one point each, dry first ({[p['run'] for p in pts]})")
check(abs(pts[1]["rise_over_dry"]["hump_d_p"]) < 1e-9, "a level shift is no hump")
check(abs(pts[2]["rise_over_dry"]["hump_d_p"] - 2.0) < 1e-9 and abs(pts[2]["rise_over_dry"]["r_m"] - 0.0684) < 1e-9,
      f"the bump: 2 d_p at 68 mm ({pts[2]['rise_over_dry']})")
check(pts[2]["band_centre_top_m"] == 0.07 and pts[0]["bridges_per_particle"] == 0.0,
      "the highest fitted band centre; a dry run has no bridges")
check(os.path.exists(os.path.join(work, "extremes", "16_surface_tension_series.png")), "the figure")

# study_compare on the committed reference sweep: E12's p is 2.725 +- 0.187 against 2.1977 (+24 %,
# +2.8 sigma); E17 there used each run's own P_avg (not the study's definition); mu 0.1447 +- 0.0015 is
# inside the rounding of the study's 0.15 (0.145-0.155) once the 0.0003 below it is counted.
rows_file = os.path.join(work, "compare.json")
run("/usr/bin/python3", f"{src}/pipelines/study_compare.py", f"{src}/docs/reference-study/laws.json",
    "--json", rows_file, "--out", os.path.join(work, "compare.md"))
with open(rows_file) as f:
    rows = {r["name"]: r for r in json.load(f)}
p = rows["p (E12)"]
check(abs(p["diff_pct"] - 24.0) < 0.5 and abs(p["diff_sigma"] - 2.82) < 0.05, f"E12 difference {p}")
check(rows["e (E17)"]["same_definition"] == "no", "E17 per-run P_avg is not the study's definition")
check(abs(rows["mu (E8)"]["diff_sigma"]) < 0.5, "mu within the study's rounding")
check(rows["k (E11)"]["ours"] is None, "no 75 nl E11 in the reference sweep: not fitted, no number")
check(rows["a (E10)"]["same_points"].startswith("no: 5 of the study's 9"), "E10 points counted")
print(f"{len(checked) - len(fails)} passed, {len(fails)} failed")
sys.exit(1 if fails else 0)
