#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Report of a sweep: one PNG per relation of docs/physics.md §7 and report.md with every fitted constant.

Usage: report.py results/NAME   (reads manifest.json, laws.json, runs/*.calib.json,
runs/*.pred.json, runs/*.h5, contact/*.csv; writes report/*.png and report/report.md)
"""
import csv
import json
import math
import os
import sys

import datetime
import subprocess

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from report_laws import curve, line_parameters, power_parameters  # noqa: E402

plt.rcParams.update({"font.size": 11, "axes.titlesize": 11, "axes.labelsize": 11, "legend.fontsize": 9})

OUT = sys.argv[1]
REP = f"{OUT}/report"
os.makedirs(REP, exist_ok=True)
man = json.load(open(f"{OUT}/manifest.json"))
laws = json.load(open(f"{OUT}/laws.json"))
runs = man["runs"]
for r in runs:
    base = f"{OUT}/runs/{r['name']}"
    # RUN.ct.json is the per-run calibration with the torque cohesion (E52) added; older sweeps have .calib.json only
    r["calib"] = json.load(open(f"{base}.ct.json" if os.path.exists(f"{base}.ct.json") else f"{base}.calib.json"))
    r["pred"] = json.load(open(f"{base}.pred.json")) if os.path.exists(f"{base}.pred.json") else None
    r["h5"] = f"{base}.h5"
    r["family"] = r["calib"]["model"]["family"]
# The laws on both cohesion bases (E8's c* and the torque's c_T*, E52): laws.json is on the
# sweep's basis, laws-OTHER.json on the other one.
basis = laws.get("cohesion_basis", {}).get("basis", "yield")
other_path = f"{OUT}/{man.get('laws_other', '')}"
laws_by_basis = {basis: laws}
if man.get("laws_other") and os.path.exists(other_path):
    o = json.load(open(other_path))
    laws_by_basis[o.get("cohesion_basis", {}).get("basis", "other")] = o
BASIS_LABEL = {"yield": "yield basis: c* (E8)", "torque": "torque basis: c_T* (E52)"}
sc = laws["scales"]
figs = []
curves, pending = [], []  # every drawn fit curve, written to report/curves.json (tests compare them)


def provenance():
    """Who made the report from what: the DEM runs' writer, this checkout, date, command."""
    with h5py.File(runs[0]["h5"]) as f:
        dem = {k: str(f.attrs[k]) for k in ("wetshear_version", "git", "git_hash") if k in f.attrs}
    here = os.path.dirname(os.path.abspath(__file__))
    git = subprocess.run(["git", "describe", "--always", "--dirty", "--tags"], cwd=here, capture_output=True, text=True)
    return {"wetshear_version": dem.get("wetshear_version", "?"),
            "git": dem.get("git", "?"), "git_hash": dem.get("git_hash", "?"),
            "report_git": git.stdout.strip() if git.returncode == 0 else "unknown",
            "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
            "sweep": man["sweep"], "command": f"python3 pipelines/report.py {OUT}  (all stages: make pipeline "
                                              f"SWEEP={os.path.splitext(os.path.basename(man['sweep']))[0]})"}


PROV = provenance()


def val(x, key="value"):
    v = x.get(key) if isinstance(x, dict) else None
    return float("nan") if v is None or isinstance(v, str) else float(v)


def fitted(law):
    return isinstance(law, dict) and law.get("status") == "fitted"


def save(fig, name, title):
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    path = f"{REP}/{name}.png"
    meta = {"Title": title, "Software": f"wetshear {PROV['wetshear_version']} (git {PROV['git']}) pipelines/report.py",
            "Source": f"sweep {PROV['sweep']}; DEM git {PROV['git_hash']}; report git {PROV['report_git']}",
            "Creation Time": PROV["date"], "Comment": PROV["command"]}
    fig.savefig(path + ".partial.png", dpi=110, metadata=meta)
    for c in pending:
        c["figure"] = name
    curves.extend(pending)
    pending.clear()
    os.replace(path + ".partial.png", path)
    plt.close(fig)
    figs.append((name, title))


def not_fitted(ax, law, what):
    reason = law.get("reason", "not in the sweep") if isinstance(law, dict) else "not in the sweep"
    ax.text(0.5, 0.97, f"{what}: not fitted\n{reason}", ha="center", va="top", wrap=True, fontsize=9,
            transform=ax.transAxes, bbox={"facecolor": "white", "alpha": 0.8, "edgecolor": "0.7"})


def law_plot(ax, law, kind, label, what, color=None):
    """Data (x, y, sigma) of a law object and its fitted line."""
    if isinstance(law, dict) and law.get("status") == "not selected":
        return  # the sweep asked for no fit of this group
    if not fitted(law):
        not_fitted(ax, law, what)
        return
    d = law["data"]
    x, y = np.array(d["x"], float), np.array(d["y"], float)
    s = np.array([np.nan if v is None else v for v in d.get("sigma", [np.nan] * len(x))], float)
    data = ax.errorbar(x, y, yerr=s, fmt="o", ms=4, capsize=2, color=color, label=f"{label} data")
    color = data[0].get_color()  # the fit in the colour of its data
    left = law.get("left_out_data")
    if left and left.get("x"):  # runs the law's selection left out: hollow, same colour
        ax.plot(left["x"], left["y"], "o", ms=5, mfc="none", color=color, label=f"{label}: left out ({len(left['x'])})")
    p = law["parameters"]
    xs = np.linspace(min(0.0, x.min()), x.max() * 1.05 if x.max() > 0 else 1.0, 100)
    if kind == "prop":
        (name,) = p.keys()
        txt = f"{name} = {p[name]['value']:.4g} ± {val(p[name], 'stderr'):.2g}"
    elif kind == "line":
        k = line_parameters(law)
        txt = ", ".join(f"{n} = {p[n]['value']:.4g} ± {val(p[n], 'stderr'):.2g}" for n in k)
    else:  # power law y = b x^alpha (b from the law, not its logarithm k)
        xs = np.geomspace(x[x > 0].min() * 0.8, x.max() * 1.2, 100)
        alpha, b = power_parameters(law)
        txt = f"α = {alpha:.4g} ± {val(p['alpha'], 'stderr') if 'alpha' in p else float('nan'):.2g}, b = {b:.4g}"
    ys = curve(law, kind, xs)
    ax.plot(xs, ys, "-", color=color, label=f"{label}: {txt}")
    pending.append({"label": label, "what": what, "kind": kind, "relation": law.get("relation", ""),
                    "data_x": x.tolist(), "data_y": y.tolist(), "x": xs.tolist(), "y": ys.tolist()})
    ax.legend(fontsize=8)


def family_law(fam, key, doc=None):
    return (doc or laws).get("families", {}).get(fam, {}).get(key, {})


# 1. Force-overlap loops (wetshear-dem contact).
def read_loop(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return (np.array([float(r["delta"]) for r in rows]), np.array([float(r["force"]) for r in rows]),
            [r["phase"] for r in rows])


fig, axs = plt.subplots(1, 3, figsize=(16, 4.8))
d_p, f_g = sc["d_p_m"], sc["f_g_N"]
adhesive = []  # the attractive part of every liquid loop, for the zoomed panel
for vb in man["contact_vb_nl"]:
    path = f"{OUT}/contact/liquid_v{vb:g}.csv"
    if os.path.exists(path):
        x, fo, ph = read_loop(path)
        line, = axs[0].plot(x / d_p, fo / f_g, label=f"liquid V_b = {vb:g} nl")
        axs[2].plot(x / d_p, fo / f_g, color=line.get_color(), label=f"V_b = {vb:g} nl")
        adhesive += [(xi / d_p, fi / f_g) for xi, fi in zip(x, fo) if fi < 0]
axs[0].set(xlabel="overlap δ/d_p", ylabel="normal force F/f_g", title=f"liquid bridge, γ = {man['contact_gamma']} N/m")
axs[0].axhline(0, color="k", lw=0.5)
axs[0].legend(fontsize=9)
vb_show = next((v for v in man["contact_vb_nl"] if v > 0 and os.path.exists(f"{OUT}/contact/linear-ed_v{v:g}.csv")), None)
if vb_show is not None:
    for tag, lab in (("liquid", "liquid"), ("linear-ed", "linear, equal distance"), ("linear-ee", "linear, equal energy")):
        x, fo, ph = read_loop(f"{OUT}/contact/{tag}_v{vb_show:g}.csv")
        axs[1].plot(x / d_p, fo / f_g, label=lab)
    axs[1].set(title=f"models at V_b = {vb_show:g} nl")
axs[1].set(xlabel="overlap δ/d_p", ylabel="F/f_g")
axs[1].axhline(0, color="k", lw=0.5)
axs[1].legend(fontsize=9)
# 3rd panel: the adhesive range (bridge, rupture), which the elastic branch flattens in the first.
if adhesive:
    ax_, af_ = np.array(adhesive).T
    axs[2].set(xlim=(ax_.min() * 1.1 if ax_.min() < 0 else -0.01, max(0.02, 0.2 * abs(ax_.min()))),
               ylim=(af_.min() * 1.2, -0.3 * af_.min()))
axs[2].set(xlabel="overlap δ/d_p (negative: bridge stretched)", ylabel="F/f_g",
           title="adhesive range (liquid bridge)")
axs[2].axhline(0, color="k", lw=0.5)
axs[2].axvline(0, color="k", lw=0.5, ls=":")
axs[2].legend(fontsize=9)
save(fig, "01_force_overlap", "Force-overlap loops of the contact models (§5)")

# 2. tau* against P* in the band, per run, with the E8 fit.
n = len(runs)
cols = min(4, n)
rows_ = math.ceil(n / cols)
fig, axs = plt.subplots(rows_, cols, figsize=(3.2 * cols, 2.8 * rows_), squeeze=False)
for ax, r in zip(axs.flat, runs):
    c = r["calib"]
    pts = c["band"].get("points", {})
    P, T = np.array(pts.get("P_star", [])), np.array(pts.get("tau_star", []))
    pmin = c["yield"]["P_min_star"]
    ax.plot(P[P <= pmin], T[P <= pmin], "x", color="0.6", ms=4)
    ax.plot(P[P > pmin], T[P > pmin], "o", ms=3)
    mu, cs = c["yield"]["mu"]["value"], c["yield"]["c_star"]["value"]
    xs = np.linspace(0, max(P.max() if P.size else 1, 1), 50)
    ax.plot(xs, mu * xs + cs, "r-", lw=1)
    ax.set_title(f"{r['name']}\nμ={mu:.3f} c*={cs:.3f}", fontsize=9)
    ax.set_xlabel("P*", fontsize=9)
    ax.set_ylabel("τ*", fontsize=9)
for ax in list(axs.flat)[n:]:
    ax.axis("off")
save(fig, "02_tau_vs_P", "τ* against P* in the shear band with the fit τ* = μ P* + c* (E8); grey: P* ≤ P*_min")


# Helpers for per-run series.
def liquid(filter_fn):
    return [r for r in runs if r["family"] == "liquid" and filter_fn(r)]


def mode(values):
    return max(set(values), key=values.count) if values else None


vb_fixed = mode([r["vb_nl"] for r in runs if r["family"] == "liquid" and r["vb_nl"] > 0])
g_fixed = mode([r["gamma"] for r in runs if r["family"] == "liquid"])

# 3. mu of every run against gamma* and against V_b; the runs the continuum's mu used filled.
fig, axs = plt.subplots(1, 2, figsize=(10, 4))
used = set(laws["mu"].get("runs", []))
for fam, color in (("liquid", "C0"), ("dry", "k"), ("linear:equal-distance", "C1"), ("linear:equal-energy", "C2")):
    rs = [m for m in laws.get("mu_by_run", []) if m["family"] == fam or (fam == "dry" and m["gamma_N_m"] == 0)]
    for k, ax in enumerate(axs):
        for filled in (True, False):
            sub = [m for m in rs if (m["run"] in used) == filled]
            if sub:
                ax.errorbar([m["gamma_star"] if k == 0 else m["vb_nl"] for m in sub], [m["mu"] for m in sub],
                            yerr=[m["mu_stderr"] for m in sub], fmt="o", capsize=2, color=color,
                            mfc=color if filled else "none", label=f"{fam}{'' if filled else ' (not in μ)'}")
axs[0].set(xlabel="γ*", ylabel="μ", title="μ against γ* (all runs)")
axs[1].set(xlabel="V_b [nl]", ylabel="μ", title="μ against V_b (all runs)")
for ax in axs:
    ax.axhline(val(laws["mu"]), color="r", lw=1, label=f"macroscopic μ = {val(laws['mu']):.4f}")
    ax.legend(fontsize=8)
save(fig, "03_mu", "Friction μ of every run; filled: the runs of the macroscopic μ (selection)")

# 4. c - c0 against S_c* (E10) on both cohesion bases, runs outside the pendular regime marked.
fig, axs = plt.subplots(1, len(laws_by_basis), figsize=(6 * len(laws_by_basis), 4.4), squeeze=False)
for ax, (b, doc) in zip(axs[0], sorted(laws_by_basis.items())):
    for gl, law in family_law("liquid", "E10", doc).items():
        law_plot(ax, law, "prop", gl, "E10")
    for r in (r for r in runs if r["family"] == "liquid" and r["vb_nl"] > 200):
        ax.annotate("outside pendular", (r["calib"]["model"]["S_c_star"], 0), fontsize=9, color="r")
    ax.set(xlabel="S_c*", ylabel="c − c0 (scaled)", title=BASIS_LABEL.get(b, b))
save(fig, "04_E10", "c − c0 = a S_c* (E10) per surface tension, on both cohesion bases")

# 5. c* against gamma*, log-log (E11).
fig, ax = plt.subplots(figsize=(6, 4.2))
for sl, law in family_law("liquid", "E11").items():
    law_plot(ax, law, "power", f"V_b = {law.get('vb_nl', '?')} nl", "E11")
ax.set(xscale="log", yscale="log", xlabel="γ*", ylabel="c*")
save(fig, "05_E11", "c* = b γ*^α (E11), log-log, per bridge volume")

# 6. (c - c0)/gamma* against S_c* (E12) on both cohesion bases.
fig, axs = plt.subplots(1, len(laws_by_basis), figsize=(6 * len(laws_by_basis), 4.4), squeeze=False)
for ax, (b, doc) in zip(axs[0], sorted(laws_by_basis.items())):
    law_plot(ax, family_law("liquid", "E12", doc), "prop", "liquid, all γ", "E12")
    ax.set(xlabel="S_c*", ylabel="(c − c0)/γ*", title=BASIS_LABEL.get(b, b))
save(fig, "06_E12", "(c − c0)/γ* = p S_c* (E12), all surface tensions, on both cohesion bases")

# 7. T_z* against the rotation angle for a small and a large V_b.
fig, ax = plt.subplots(figsize=(7, 4.2))
wet = sorted(liquid(lambda r: r["gamma"] == g_fixed), key=lambda r: r["vb_nl"])
for r in ([wet[0], wet[-1]] if len(wet) > 1 else wet):
    with h5py.File(r["h5"]) as f:
        ts = f["timeseries"]
        ax.plot(ts["rotation_angle"][:] / (2 * np.pi), ts["torque_net"][:] / sc["torque_N_m"], lw=0.8,
                label=f"V_b = {r['vb_nl']} nl")
ax.set(xlabel="θ_rot* (turns)", ylabel="T_z*")
ax.legend(fontsize=9)
save(fig, "07_torque_evolution", f"Torque evolution (E9), γ = {g_fixed} N/m")

# 8. T_z* against gamma* per V_b (E13).
fig, ax = plt.subplots(figsize=(6, 4.2))
for sl, law in family_law("liquid", "E13").items():
    law_plot(ax, law, "line", f"V_b = {law.get('vb_nl', '?')} nl", "E13")
ax.set(xlabel="γ*", ylabel="T_z*")
save(fig, "08_E13", "T_z* = l γ* + t (E13) per bridge volume")

# 9. (c_eq* - c_eq0*)/gamma* against S_c* (E17), and measured T_z* against T_z^macro* (E14).
fig, axs = plt.subplots(1, 2, figsize=(11, 4.2))
law_plot(axs[0], family_law("liquid", "E17"), "prop", "liquid", "E17")
axs[0].set(xlabel="S_c*", ylabel="(c_eq* − c_eq0*)/γ*")
tm = np.array([r["calib"]["torque"]["macro_star"] for r in runs])
tz = np.array([r["calib"]["torque"]["mean_star"] for r in runs])
te = np.array([val(r["calib"]["torque"], "stderr_star") for r in runs])
axs[1].errorbar(tm, tz, yerr=te, fmt="o", capsize=2)
lim = [0, max(tm.max(), tz.max()) * 1.1]
axs[1].plot(lim, lim, "k--", lw=0.8, label="T_z = T_z^macro")
axs[1].set(xlabel="T_z^macro* = M*(μ P_avg* + c*) (E14)", ylabel="measured T_z*")
axs[1].legend(fontsize=9)
save(fig, "09_E17_E14", "Equivalent cohesion from the torque (E16, E17) and the macroscopic torque (E14)")

# 10. E18 for the liquid model and the two linear equivalents.
fig, ax = plt.subplots(figsize=(6.5, 4.5))
for fam, color in (("liquid", "C0"), ("linear:equal-distance", "C1"), ("linear:equal-energy", "C2")):
    law_plot(ax, family_law(fam, "E18"), "line", fam, f"E18 {fam}", color)
ax.set(xlabel="S_c*", ylabel="(c* − c0*)/γ*")
save(fig, "10_E18", "(c* − c0*)/γ* = g S_c* + h (E18): liquid bridge against linear equivalents")

# 11. c* against E* per family; c*/gamma* against E*/gamma* across surface tensions.
fig, axs = plt.subplots(1, 2, figsize=(11, 4.2))
for fam, color in (("liquid", "C0"), ("linear:equal-distance", "C1"), ("linear:equal-energy", "C2")):
    sel = [r for r in runs if r["family"] == fam]
    if sel:
        axs[0].errorbar([r["calib"]["model"]["energy_star"] for r in sel],
                        [r["calib"]["yield"]["c_star"]["value"] for r in sel],
                        yerr=[val(r["calib"]["yield"]["c_star"], "stderr") for r in sel], fmt="o", capsize=2,
                        color=color, label=fam)
axs[0].set(xlabel="E*", ylabel="c*")
axs[0].legend(fontsize=9)
law_plot(axs[1], family_law("liquid", "energy").get("scaling_line", {}), "line", "liquid", "energy scaling")
axs[1].set(xlabel="E*/γ*", ylabel="c*/γ*")
save(fig, "11_energy", "Cohesion against adhesive energy (E7): model families and the energy scaling")

# 12. Continuum band and torque against the DEM.
fig, axs = plt.subplots(1, 2, figsize=(11, 4.2))
for r in runs[:6]:
    base = f"{OUT}/runs/{r['name']}"
    if os.path.exists(f"{base}.band.csv"):
        with open(f"{base}.band.csv") as f:
            rows = [row for row in csv.DictReader(f)]
        if rows:
            zk = next(k for k in rows[0] if k.startswith("z"))
            rk = next(k for k in rows[0] if k.startswith("r_c") and "'" not in k and "prime" not in k)
            line, = axs[0].plot([float(x[rk]) for x in rows], [float(x[zk]) for x in rows], "-", lw=1,
                                label=f"model {r['name']}")
            color = line.get_color()
        else:
            color = None
    else:
        color = None
    hs = [h for h in r["calib"]["band"]["heights"] if h.get("erf", {}).get("fitted")]
    axs[0].plot([h["erf"]["centre_m"]["value"] for h in hs], [h["z_m"] for h in hs], "o", ms=3, color=color)
axs[0].set(xlabel="r [m]", ylabel="z [m]", title="band centre: model (lines), DEM erf fits (points)")
axs[0].legend(fontsize=8)
# Like with like (§8): E14 and twice the band integral predict the net torque (E9), the band
# integral alone the outer wall's torque.
pred = {"E14 vs net": ([], [], []), "2 × band vs net": ([], [], []), "band vs outer": ([], [], [])}
for r in runs:
    p = ((r["pred"] or {}).get("runs") or [{}])[0].get("predicted", {})  # this run's own cell (bed height)
    t = r["calib"]["torque"]
    meas, err = t["mean_N_m"], val(t, "stderr_N_m")
    if "torque_E14" in p:
        pred["E14 vs net"][0].append(p["torque_E14"]["T"]["value"])
        pred["E14 vs net"][1].append(meas)
        pred["E14 vs net"][2].append(err)
    if p.get("band", {}).get("status") == "solved":
        pred["2 × band vs net"][0].append(p["band"]["torque_net"]["value"])
        pred["2 × band vs net"][1].append(meas)
        pred["2 × band vs net"][2].append(err)
        if "outer" in t:
            pred["band vs outer"][0].append(p["band"]["torque"]["value"])
            pred["band vs outer"][1].append(t["outer"]["mean_N_m"])
            pred["band vs outer"][2].append(val(t["outer"], "stderr_N_m"))
top = 0.0
for label, (x, y, e) in pred.items():
    if x:
        axs[1].errorbar(x, y, yerr=e, fmt="o", capsize=2, label=f"{label} (§8)")
        top = max(top, max(x), max(y))
axs[1].plot([0, top * 1.1], [0, top * 1.1], "k--", lw=0.8)
axs[1].set(xlabel="predicted torque [N m]", ylabel="DEM torque [N m]")
axs[1].legend(fontsize=9)
save(fig, "12_continuum", "Continuum model (§8) against the DEM")

# report.md
def cell(law, name=None):
    if not fitted(law):
        return "not fitted", "–", law.get("reason", "") if isinstance(law, dict) else ""
    if name is None:
        v, s = val(law), val(law, "stderr")
    else:
        v, s = val(law["parameters"][name]), val(law["parameters"][name], "stderr")
    return f"{v:.5g}", f"{s:.2g}", f"{law.get('n_points', len(law.get('runs', [])))} points"


rows = [("μ (macroscopic friction)", laws.get("mu", {}), None)]
for gl, law in family_law("liquid", "c0").items():
    rows.append((f"c0* at {gl} N/m", law, None))
for gl, law in family_law("liquid", "E10").items():
    rows.append((f"a (E10) at {gl} N/m", law, "a"))
rows += [("p (E12)", family_law("liquid", "E12"), "p"), ("e (E17)", family_law("liquid", "E17"), "e")]
for fam in ("liquid", "linear:equal-distance", "linear:equal-energy"):
    rows += [(f"g (E18, {fam})", family_law(fam, "E18"), "g"), (f"h (E18, {fam})", family_law(fam, "E18"), "h")]
for sl, law in family_law("liquid", "E11").items():
    rows += [(f"α (E11, V_b = {law.get('vb_nl')} nl)", law, "alpha"), (f"k (E11, V_b = {law.get('vb_nl')} nl)", law, "k")]
for sl, law in family_law("liquid", "E13").items():
    rows += [(f"l (E13, V_b = {law.get('vb_nl')} nl)", law, "l"), (f"t (E13, V_b = {law.get('vb_nl')} nl)", law, "t")]
en = family_law("liquid", "energy")
rows += [("u (c*/γ* = u E*/γ* + v)", en.get("scaling_line", {}), "u"), ("v", en.get("scaling_line", {}), "v"),
         ("β ((c*−c0*)/γ* = A (E*/γ*)^β)", en.get("scaling_power", {}), "beta")]

md = [f"# wetshear report: {man['sweep']}", "",
      f"wetshear {PROV['wetshear_version']}, DEM runs by git {PROV['git']} ({PROV['git_hash']}), report by git "
      f"{PROV['report_git']}; made {PROV['date']} from the sweep `{PROV['sweep']}`. Reproduce: `{PROV['command']}`. "
      "The same is in every PNG's metadata (Software, Source, Creation Time, Comment).", "",
      f"Scene `{man['scene']}`, {len(runs)} DEM runs. Units: §2 (* quantities scaled by d_p = {sc['d_p_m']} m, "
      f"f_g = {sc['f_g_N']:.5g} N, stress unit {sc['stress_Pa']:.4g} Pa).", "",
      "## Fitted constants", "", "| constant | value | standard error | basis |", "| --- | --- | --- | --- |"]
for label, law, name in rows:
    try:
        v, s, b = cell(law, name)
    except (KeyError, TypeError):
        v, s, b = "not fitted", "–", "parameter missing"
    md.append(f"| {label} | {v} | {s} | {b} |")
md += ["", f"Continuum contract: {laws.get('cohesion', {}).get('relation', '')}; bulk solid fraction "
       f"{val(laws.get('density', {}).get('solid_fraction', {})):.4f}.", "",
       "## Runs", "", "| run | family | γ [N/m] | V_b [nl] | μ | c* | T_z [N m] | wall time [s] | particle-steps/s |",
       "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
total = 0.0
for r in runs:
    with h5py.File(r["h5"]) as f:
        wall = float(f.attrs.get("wall_time", float("nan")))
        rate = float(f.attrs.get("particle_steps_per_s", float("nan")))
    total += wall
    c = r["calib"]
    md.append(f"| {r['name']} | {r['family']} | {r['gamma']} | {r['vb_nl']} | {c['yield']['mu']['value']:.4f} ± "
              f"{val(c['yield']['mu'], 'stderr'):.2g} | {c['yield']['c_star']['value']:.4f} ± "
              f"{val(c['yield']['c_star'], 'stderr'):.2g} | {c['torque']['mean_N_m']:.4g} ± "
              f"{val(c['torque'], 'stderr_N_m'):.2g} | {wall:.1f} | {rate:.3g} |")
md += ["", f"Total DEM wall time: {total:.0f} s ({total / 60:.1f} min of one core each).", ""]

# Which constants are resolved (|value| > 3 standard errors), per cohesion basis; for an
# unresolved one, what it would cost to resolve: the standard error falls as 1/sqrt(N) with
# N independent points, so 3 sigma needs (3 sigma / |value|)^2 times the law's points.
cpu_per_run = total / max(len(runs), 1)


def resolution_rows(doc):
    out = []
    fam = doc.get("families", {}).get("liquid", {})
    for gl, law in fam.get("E10", {}).items():
        out.append((f"a (E10, {gl} N/m)", law, "a"))
    out.append(("p (E12)", fam.get("E12", {}), "p"))
    out.append(("e (E17)", fam.get("E17", {}), "e"))
    for sl, law in fam.get("E11", {}).items():
        out.append((f"α (E11, V_b = {law.get('vb_nl')} nl)", law, "alpha"))
    for sl, law in fam.get("E13", {}).items():
        out += [(f"l (E13, V_b = {law.get('vb_nl')} nl)", law, "l"), (f"t (E13, V_b = {law.get('vb_nl')} nl)", law, "t")]
    return out


md += ["## Which laws are resolved", "",
       "Resolved: |value| > 3 standard errors. For an unresolved constant, the cost to resolve it assumes its "
       f"standard error falls as 1/√N with more runs like its own (measured {cpu_per_run:.0f} CPU s per run here).", "",
       "| constant | basis | value ± stderr | value / stderr | points | resolved | to resolve |",
       "| --- | --- | --- | --- | --- | --- | --- |"]
for b, doc in sorted(laws_by_basis.items()):
    for label, law, name in resolution_rows(doc):
        if isinstance(law, dict) and law.get("status") == "not selected":
            continue  # the sweep's selection asked for no fit of this group
        if not fitted(law):
            md.append(f"| {label} | {b} | not fitted | – | – | no | {law.get('reason', '') if isinstance(law, dict) else ''} |")
            continue
        par = law["parameters"].get(name, {}) if "parameters" in law else {"value": law.get("value"), "stderr": law.get("stderr")}
        v, e = val(par), val(par, "stderr")
        n = int(law.get("n_points", 0))
        ratio = abs(v) / e if e and e > 0 else float("nan")
        ok = ratio > 3 and n >= 4
        need = "–"
        if ratio <= 3 and ratio > 0:
            extra = max(0, math.ceil(n * ((3 / ratio) ** 2 - 1)))
            need = f"≈ {extra} more runs ({extra * cpu_per_run / 3600:.1f} CPU h)"
        elif n < 4:
            need = f"needs >= 4 points (has {n})"
        md.append(f"| {label} | {b} | {v:.4g} ± {e:.2g} | {ratio:.1f} | {n} | {'yes' if ok else 'no'} | {need} |")
md.append("")

# Torques like with like (§8): measured outer, inner, net and their balance; E14 and the band
# model's predictions of the net torque; relative differences (predicted - measured) / measured.
md += ["## Torque: DEM against the continuum", "",
       "Measured: block-averaged steady-state means ± standard errors (E9, net = outer − inner; balance = "
       "outer + inner, zero in steady state). Predicted: E14 = M (μ P_avg + c) and 2 × the band integral, both "
       "for the net torque, with M at the run's bed height.", "",
       "| run | outer [N m] | inner [N m] | net [N m] | balance / outer | E14 [N m] | Δ E14 | 2 × band [N m] | Δ band |",
       "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
rel_e14, rel_band = [], []
for r in runs:
    t = r["calib"]["torque"]
    p = (r["pred"] or {})
    rel = (p.get("runs") or [{}])[0].get("relative_difference", {})
    pr = (p.get("runs") or [{}])[0].get("predicted", {})  # predicted for this run's own cell (bed height)
    e14 = pr.get("torque_E14", {}).get("T", {}).get("value", float("nan"))
    band = pr.get("band", {}).get("torque_net", {}).get("value", float("nan"))
    de, db = rel.get("torque_net_E14"), rel.get("torque_net_band")
    if de is not None:
        rel_e14.append(de)
    if db is not None:
        rel_band.append(db)
    o, i = t.get("outer", {}), t.get("inner", {})
    md.append(f"| {r['name']} | {val(o, 'mean_N_m'):.4g} ± {val(o, 'stderr_N_m'):.2g} | "
              f"{val(i, 'mean_N_m'):.4g} ± {val(i, 'stderr_N_m'):.2g} | {t['mean_N_m']:.4g} ± "
              f"{val(t, 'stderr_N_m'):.2g} | {val(t.get('balance', {}), 'relative_to_outer'):+.3f} | {e14:.4g} | "
              f"{'–' if de is None else f'{100 * de:+.1f} %'} | {band:.4g} | {'–' if db is None else f'{100 * db:+.1f} %'} |")
for name, v in (("E14", rel_e14), ("2 × band", rel_band)):
    if v:
        md.append("")
        md.append(f"{name} against the measured net torque over {len(v)} runs: mean {100 * np.mean(v):+.1f} %, "
                  f"range {100 * min(v):+.1f} % to {100 * max(v):+.1f} %, standard deviation {100 * np.std(v, ddof=1) if len(v) > 1 else float('nan'):.1f} %.")
md += ["", "## Plots", ""]
md += [f"![{t}]({n}.png)  \n{t}" for n, t in figs]
with open(f"{REP}/curves.json.partial", "w") as f:
    json.dump({"provenance": PROV, "curves": curves}, f)
os.replace(f"{REP}/curves.json.partial", f"{REP}/curves.json")
tmp = f"{REP}/report.md.partial"
with open(tmp, "w") as f:
    f.write("\n".join(md) + "\n")
os.replace(tmp, f"{REP}/report.md")
print(f"{REP}/report.md")
