#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Report of a sweep: one figure per relation of docs/physics.md §7 (PNG at print resolution and
SVG beside it) and report.md with every fitted constant, its χ²_red and Birge factor.

Usage: report.py results/NAME [--report-dir DIR]   (reads manifest.json, laws.json,
laws-OTHER.json, runs/*.ct.json or *.calib.json, runs/*.pred.json, runs/*.h5, contact/*.csv;
writes DIR/*.png, DIR/*.svg, DIR/curves.json and DIR/report.md; DIR defaults to results/NAME/report)

A shear-box sweep's results (manifest instrument "shear-box", docs/shear-box.md) give the box's
report: runs/*.box.json for each point's E8 fit, the laws on the yield basis, the plots that box
data make (tau* against P* per point, mu_eff and the solid fraction against P*, the cohesion laws);
the ring's torque, band and continuum parts are left out, with one line saying why.
"""
import argparse
import csv
import datetime
import json
import math
import os
import re
import subprocess
from types import SimpleNamespace

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from report_laws import (SYMBOL, curve, estimate_of, fit_quality, fitted, group_label,  # noqa: E402
                         label_of, law_entries, line_parameters, power_parameters, resolved, val)
from run_stats import WRITER_KEYS  # noqa: E402
from wetshear_io import run_digest  # noqa: E402

plt.rcParams.update({"font.size": 11, "axes.titlesize": 11, "axes.labelsize": 11, "legend.fontsize": 9,
                     "svg.fonttype": "none", "svg.hashsalt": "wetshear"})
PNG_DPI = 300  # print resolution
# What differs between two reports of the same sweep's results, made twice (the rest is
# deterministic; report.md says so, tests/slurm/test_slurm.py compares everything else):
# the date, the wall times and throughputs (the columns "wall time" and "particle-steps/s"
# and the line "Total DEM wall time") and the CPU costs derived from them.
VARYING = (r"made \d{4}-\d\d-\d\d \d\d:\d\d UTC", r"^Total DEM wall time: .*$", r"measured [0-9.]+ CPU s per run",
           r"\([0-9.]+ CPU h\)")
VARYING_COLUMNS = ("wall time", "particle-steps/s")
BASIS_LABEL = {"yield": "yield basis: c* (E8)", "torque": "torque basis: c_T* (E52)"}


# ---------------------------------------------------------------- inputs

def load(out):
    """The sweep's manifest, laws on both cohesion bases, and per run its calibration and prediction."""
    man = json.load(open(f"{out}/manifest.json"))
    laws = json.load(open(f"{out}/laws.json"))
    runs = man["runs"]
    box = man.get("instrument") == "shear-box"
    for r in runs:
        base = f"{out}/runs/{r['name']}"
        if box:  # a shear-box point: its E8 fit has the model and yield sections of a ring run's calibration
            r["calib"], r["pred"] = json.load(open(f"{base}.box.json")), None
            with h5py.File(f"{out}/runs/{r['box_runs'][0]['name']}.h5") as f:
                r["writer"] = {k: str(f.attrs[k]) for k in WRITER_KEYS if k in f.attrs}
        else:
            # RUN.ct.json is the calibration with the torque cohesion (E52) added; older sweeps have .calib.json only
            r["calib"] = json.load(open(f"{base}.ct.json" if os.path.exists(f"{base}.ct.json") else f"{base}.calib.json"))
            r["pred"] = json.load(open(f"{base}.pred.json")) if os.path.exists(f"{base}.pred.json") else None
            # what the report reads of the run file, also for a kept run whose run file is not here
            r["digest"] = run_digest(base)
            r["writer"] = r["digest"]["writer"]
        r["family"] = r["calib"]["model"]["family"]
    # laws.json is on the sweep's basis, laws-OTHER.json on the other one (E8's c* and E52's c_T*).
    basis = laws.get("cohesion_basis", {}).get("basis", "yield")
    laws_by_basis = {basis: laws}
    other_path = f"{out}/{man.get('laws_other', '')}"
    if man.get("laws_other") and os.path.exists(other_path):
        o = json.load(open(other_path))
        laws_by_basis[o.get("cohesion_basis", {}).get("basis", "other")] = o
    return SimpleNamespace(out=out, man=man, laws=laws, runs=runs, basis=basis, laws_by_basis=laws_by_basis,
                           sc=laws["scales"], by_name={r["name"]: r for r in runs}, box=box)


def run_of(ctx, path):
    """The manifest run of a laws.json run path (results/NAME/runs/RUN.ct.json)."""
    return ctx.by_name.get(os.path.basename(path.split(" + ")[0]).split(".")[0])  # replicas: "A + B", one point


def provenance(ctx):
    """Who made the report from what: the DEM runs' writer, this checkout, date, command."""
    dem = ctx.runs[0]["writer"]
    here = os.path.dirname(os.path.abspath(__file__))
    git = subprocess.run(["git", "describe", "--always", "--dirty", "--tags"], cwd=here, capture_output=True, text=True)
    name = os.path.splitext(os.path.basename(ctx.man["sweep"]))[0]
    return {"wetshear_version": dem.get("wetshear_version", "?"),
            "git": dem.get("git", "?"), "git_hash": dem.get("git_hash", "?"),
            "report_git": git.stdout.strip() if git.returncode == 0 else "unknown",
            "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
            "sweep": ctx.man["sweep"], "command": f"python3 pipelines/report.py {ctx.out}  (all stages: make pipeline "
                                                  f"SWEEP={name})"}


# ---------------------------------------------------------------- drawing

class Figures:
    """Saves figures atomically as PNG (PNG_DPI) and SVG with provenance; collects the drawn fit curves."""

    def __init__(self, rep, prov):
        self.rep, self.prov, self.figs, self.curves, self.pending = rep, prov, [], [], []
        self.clearance = {}  # per figure: suptitle bottom minus the highest panel title top [px]

    def save(self, fig, name, title, bottom=0.0):
        fig.suptitle(title, fontsize=10)
        # tight_layout alone lets a tall grid's panel titles run into the suptitle: lay the panels
        # out below it (and above a figure legend at the bottom), and record the clearance.
        renderer = fig.canvas.get_renderer()
        top = fig._suptitle.get_window_extent(renderer).y0 / fig.bbox.height - 0.01
        fig.tight_layout(rect=(0, bottom, 1, top))
        fig.canvas.draw()
        panels = max((a.title.get_window_extent(renderer).y1 for a in fig.axes if a.get_title()), default=0.0)
        self.clearance[name] = fig._suptitle.get_window_extent(renderer).y0 - panels  # pixels, >= 0
        p = self.prov
        software = f"wetshear {p['wetshear_version']} (git {p['git']}) pipelines/report.py"
        source = f"sweep {p['sweep']}; DEM git {p['git_hash']}; report git {p['report_git']}"
        meta = {"png": {"Title": title, "Software": software, "Source": source, "Creation Time": p["date"],
                        "Comment": p["command"]},
                "svg": {"Title": title, "Creator": software, "Source": source, "Date": p["date"],
                        "Description": p["command"]}}
        for ext in ("png", "svg"):
            path = f"{self.rep}/{name}.{ext}"
            fig.savefig(path + ".partial", format=ext, dpi=PNG_DPI, metadata=meta[ext])
            os.replace(path + ".partial", path)
        for c in self.pending:
            c["figure"] = name
        self.curves.extend(self.pending)
        self.pending.clear()
        plt.close(fig)
        self.figs.append((name, title))


def not_fitted(ax, law, what):
    reason = law.get("reason", "not in the sweep") if isinstance(law, dict) else "not in the sweep"
    ax.text(0.5, 0.97, f"{what}: not fitted\n{reason}", ha="center", va="top", wrap=True, fontsize=9,
            transform=ax.transAxes, bbox={"facecolor": "white", "alpha": 0.8, "edgecolor": "0.7"})


def left_out_reason(law):
    """One short reason for the runs a law's selection left out: 'gamma = 0.04 N/m not = 0.02 N/m'
    for several γ becomes 'γ ≠ 0.02 N/m'."""
    reasons = sorted({x.get("reason", "") for x in law.get("left_out", []) if isinstance(x, dict)})
    m = [re.match(r"(\w+) = \S+ (.*?) not = (\S+) (.*)", s) for s in reasons]
    if reasons and all(m) and len({(x[1], x[3], x[4]) for x in m}) == 1:
        name = {"gamma": "γ", "vb_nl": "V_b", "model": "model"}.get(m[0][1], m[0][1])
        return f"{name} ≠ {m[0][3]} {m[0][4]}".replace("N/m", "N/m").strip()
    return "; ".join(reasons) if len(reasons) <= 2 else f"{reasons[0]}; … ({len(reasons)} reasons)"


def law_text(law, kind):
    """The fitted parameters as legend text, and whether every one is resolved."""
    p, n = law["parameters"], int(law.get("n_points", 0))
    if kind == "prop":
        names = list(p.keys())
    elif kind == "line":
        names = list(line_parameters(law))
    else:
        names = [next(x for x in ("alpha", "beta") if x in p)]
    parts = [f"{SYMBOL.get(x, x).split(' =')[0]} = {val(p[x]):.4g} ± {val(p[x], 'stderr'):.2g}" for x in names]
    if kind == "power":
        exponent, pre = power_parameters(law)
        parts.append(f"b = e^k = {pre:.4g}" if "k" in p else f"prefactor {pre:.4g}")
    ok = all(resolved(val(p[x]), val(p[x], "stderr"), n) for x in names)
    chi2, _ = fit_quality(law)
    return ", ".join(parts) + f"; χ²_red {fmt_num(chi2, '.2g')}; {'resolved' if ok else 'NOT resolved'}"


def law_plot(F, ax, law, kind, label, what, color=None, color_by=None, zero_label=None):
    """Data (x, y, sigma) of a law object and its fitted line. color_by: (values per point, label)
    colours the points by a run parameter; zero_label marks the points at x = 0 apart."""
    if isinstance(law, dict) and law.get("status") == "not selected":
        return  # the sweep asked for no fit of this group
    if not fitted(law):
        not_fitted(ax, law, what)
        return
    d = law["data"]
    x, y = np.array(d["x"], float), np.array(d["y"], float)
    s = np.array([np.nan if v is None else v for v in d.get("sigma", [np.nan] * len(x))], float)
    zero = (x == 0) if zero_label else np.zeros(len(x), bool)
    if color_by is not None and len(color_by[0]) == len(x):
        ax.errorbar(x, y, yerr=s, fmt="none", ecolor="0.6", capsize=2)
        sc_ = ax.scatter(x, y, c=color_by[0], cmap="viridis", s=22, zorder=3, label=f"{label} data")
        ax.figure.colorbar(sc_, ax=ax, label=color_by[1])
        color = color or "k"
    else:
        data = ax.errorbar(x[~zero], y[~zero], yerr=s[~zero], fmt="o", ms=4, capsize=2, color=color,
                           label=f"{label} data")
        color = data[0].get_color()  # the fit in the colour of its data
    if zero.any():
        ax.errorbar(x[zero], y[zero], yerr=s[zero], fmt="s", ms=6, capsize=2, color="k", mfc="none",
                    label=zero_label)
    left = law.get("left_out_data")
    if left and left.get("x"):  # runs the law's selection left out: hollow, same colour
        ax.plot(left["x"], left["y"], "o", ms=5, mfc="none", color=color,
                label=f"{label}: left out ({len(left['x'])}: {left_out_reason(law)})")
    xs = np.linspace(min(0.0, x.min()), x.max() * 1.05 if x.max() > 0 else 1.0, 100)
    if kind == "power":  # y = b x^alpha (b from the law, not its logarithm k)
        xs = np.geomspace(x[x > 0].min() * 0.8, x.max() * 1.2, 100)
    ys = curve(law, kind, xs)
    ax.plot(xs, ys, "-", color=color, label=f"{label}: {law_text(law, kind)}")
    F.pending.append({"label": label, "what": what, "kind": kind, "relation": law.get("relation", ""),
                      "data_x": x.tolist(), "data_y": y.tolist(), "x": xs.tolist(), "y": ys.tolist()})
    ax.legend(fontsize=7)


def family_law(doc, fam, key):
    return doc.get("families", {}).get(fam, {}).get(key, {})


def read_loop(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return (np.array([float(r["delta"]) for r in rows]), np.array([float(r["force"]) for r in rows]),
            np.array([r["phase"] for r in rows]))


def phase_arrows(ax, x, y, phase, color):
    """An arrow along each phase (approach, retract) of a loop, in its direction of travel."""
    for ph in dict.fromkeys(phase):
        idx = np.flatnonzero(phase == ph)
        if len(idx) < 10:
            continue
        for f in (0.3, 0.75):
            i, j = idx[int(f * len(idx))], idx[min(int(f * len(idx)) + max(1, len(idx) // 25), len(idx) - 1)]
            ax.annotate("", xy=(x[j], y[j]), xytext=(x[i], y[i]),
                        arrowprops={"arrowstyle": "-|>", "color": color, "lw": 1.2, "mutation_scale": 12})


def fig01_force_overlap(ctx, F):
    """Force-overlap loops (wetshear-dem contact), approach and retract arrowed; the y axis is
    linear over the adhesive range and logarithmic beyond, so the bridge is not flattened."""
    man, out = ctx.man, ctx.out
    fig, axs = plt.subplots(1, 3, figsize=(16, 4.8))
    d_p, f_g = ctx.sc["d_p_m"], ctx.sc["f_g_N"]
    adhesive = []
    for vb in man["contact_vb_nl"]:
        path = f"{out}/contact/liquid_v{vb:g}.csv"
        if os.path.exists(path):
            x, fo, ph = read_loop(path)
            line, = axs[0].plot(x / d_p, fo / f_g, label=f"liquid V_b = {vb:g} nl")
            axs[2].plot(x / d_p, fo / f_g, color=line.get_color(), label=f"V_b = {vb:g} nl")
            phase_arrows(axs[0], x / d_p, fo / f_g, ph, line.get_color())
            phase_arrows(axs[2], x / d_p, fo / f_g, ph, line.get_color())
            adhesive += [(xi / d_p, fi / f_g) for xi, fi in zip(x, fo) if fi < 0]
    lin = max([abs(a[1]) for a in adhesive], default=1.0)  # the adhesive range, linear on the y axis
    axs[0].set(title=f"liquid bridge, γ = {man['contact_gamma']} N/m")
    vb_show = next((v for v in man["contact_vb_nl"] if v > 0 and os.path.exists(f"{out}/contact/linear-ed_v{v:g}.csv")),
                   None)
    if vb_show is not None:
        for tag, lab in (("liquid", "liquid"), ("linear-ed", "linear, equal distance"),
                         ("linear-ee", "linear, equal energy")):
            x, fo, ph = read_loop(f"{out}/contact/{tag}_v{vb_show:g}.csv")
            line, = axs[1].plot(x / d_p, fo / f_g, label=lab)
            phase_arrows(axs[1], x / d_p, fo / f_g, ph, line.get_color())
        axs[1].set(title=f"models at V_b = {vb_show:g} nl")
    for ax in axs[:2]:
        ax.set_yscale("symlog", linthresh=lin)
        ax.set(xlabel="overlap δ/d_p", ylabel=f"normal force F/f_g (linear within ±{lin:.2g})")
    if adhesive:  # the 3rd panel: the adhesive range (bridge, rupture) alone
        ax_, af_ = np.array(adhesive).T
        axs[2].set(xlim=(ax_.min() * 1.1 if ax_.min() < 0 else -0.01, max(0.02, 0.2 * abs(ax_.min()))),
                   ylim=(af_.min() * 1.2, -0.3 * af_.min()))
    axs[2].set(xlabel="overlap δ/d_p (negative: bridge stretched)", ylabel="F/f_g", title="adhesive range (liquid bridge)")
    axs[2].axvline(0, color="k", lw=0.5, ls=":")
    for ax in axs:
        ax.axhline(0, color="k", lw=0.5)
        ax.plot([], [], " ", label="arrows: approach, then retract")
        ax.legend(fontsize=8)
    F.save(fig, "01_force_overlap", "Force-overlap loops of the contact models (§5), arrows along approach and retract")


def yield_grid(ctx, F, name, title, draw_points, quality=False):
    """A panel per run (a shear-box point) of τ* against P*: its points (draw_points(ax, r) draws them
    and returns where the fit's line ends) and the line of E8 with μ and c* in the panel's title, and
    the fit's χ²_red where its points have errors (quality)."""
    n = len(ctx.runs)
    cols = min(4, n)
    rows_ = math.ceil(n / cols)
    fig, axs = plt.subplots(rows_, cols, figsize=(3.4 * cols, 2.9 * rows_ + 0.4), squeeze=False)
    for ax, r in zip(axs.flat, ctx.runs):
        x_end = draw_points(ax, r)
        y = r["calib"]["yield"]
        mu, cs = y["mu"], y["c_star"]
        xs = np.linspace(0, x_end, 50)
        ax.plot(xs, val(mu) * xs + val(cs), "r-", lw=1)
        chi2 = f", χ²_red {fmt_num(fit_quality(y)[0], '.2g')}" if quality else ""
        ax.set_title(f"{r['name']}\nμ = {val(mu):.3f} ± {val(mu, 'stderr'):.2g}, "
                     f"c* = {val(cs):.3f} ± {val(cs, 'stderr'):.2g}{chi2}", fontsize=8)
        ax.set_xlabel("P*", fontsize=9)
        ax.set_ylabel("τ*", fontsize=9)
    for ax in list(axs.flat)[n:]:
        ax.axis("off")
    F.save(fig, name, title)


def fig02_tau_vs_P(ctx, F):
    """τ* against P* in the band, per run, with the E8 fit and its μ, c* with standard errors."""
    def band_points(ax, r):
        c = r["calib"]
        pts = c["band"].get("points", {})
        P, T = np.array(pts.get("P_star", [])), np.array(pts.get("tau_star", []))
        pmin = c["yield"]["P_min_star"]
        ax.plot(P[P <= pmin], T[P <= pmin], "x", color="0.6", ms=4)
        ax.plot(P[P > pmin], T[P > pmin], "o", ms=3)
        return max(P.max() if P.size else 1, 1)
    yield_grid(ctx, F, "02_tau_vs_P", "τ* against P* in the shear band with the fit τ* = μ P* + c* (E8); grey: "
                                      "P* ≤ P*_min", band_points)


def fig02_box_tau_vs_P(ctx, F):
    """τ* against P* of each shear-box point, one box run per pressure with its block-averaged errors,
    and the point's E8 fit with μ, c* and χ²_red (docs/shear-box.md)."""
    def box_points(ax, r):
        pts = r["calib"]["points"]
        ax.errorbar([p["P_star"] for p in pts], [p["tau_star"] for p in pts], xerr=[p["P_star_se"] for p in pts],
                    yerr=[p["tau_star_se"] for p in pts], fmt="o", ms=3, capsize=2)
        return 1.1 * max(p["P_star"] for p in pts)
    yield_grid(ctx, F, "02_box_tau_vs_P", "τ* against P* of the shear box, one run per prescribed pressure (steady "
                                          "means ± block-averaged errors), with E8's τ* = μ P* + c* per point",
               box_points, quality=True)


def fig13_box_state(ctx, F):
    """μ_eff = τ*/P* of every box run against P* with E8's μ + c*/P* of its point (a cohesion shows as
    μ_eff falling with P*), and the steady solid fraction against P*."""
    fig, axs = plt.subplots(1, 2, figsize=(12, 4.8))
    for k, r in enumerate(ctx.runs):
        b, color = r["calib"], f"C{k % 10}"
        pts = b["points"]
        P = np.array([p["P_star"] for p in pts])
        axs[0].errorbar(P, [p["mu_eff"] for p in pts], yerr=[p["mu_eff_se"] for p in pts], fmt="o", ms=4, capsize=2,
                        color=color, label=r["name"])
        xs = np.linspace(P.min() * 0.9, P.max() * 1.1, 50)
        axs[0].plot(xs, val(b["yield"]["mu"]) + val(b["yield"]["c_star"]) / xs, "-", lw=1, color=color)
        axs[1].plot(P, [val(p, "solid_fraction") for p in pts], "o-", ms=4, color=color, label=r["name"])
    axs[0].set(xlabel="P*", ylabel="μ_eff = τ*/P*", title="μ_eff of each box run; lines: μ + c*/P* (E8 of the point)")
    axs[1].set(xlabel="P*", ylabel="steady solid fraction", title="solid fraction of the box at each pressure")
    for ax in axs:
        ax.legend(fontsize=7)
    F.save(fig, "13_box_state", "The shear box's μ_eff and solid fraction against the prescribed pressure")


def vb_axis(ax):
    """V_b on a log axis that keeps the dry and the V_b = 0 runs (linear below 1 nl)."""
    ax.set_xscale("symlog", linthresh=1.0)
    ax.set_xlim(-0.2, ax.get_xlim()[1] * 1.5)


def fig03_mu(ctx, F):
    """μ of every run against γ* and V_b; filled: the runs of the macroscopic μ; its error band."""
    laws = ctx.laws
    fig, axs = plt.subplots(1, 2, figsize=(11, 4.8))
    mu_e8 = laws.get("mu_E8", laws["mu"])  # every run's μ is E8's; the contract's μ_T (E58) beside it
    used = set(mu_e8.get("runs", []))
    for fam, color in (("liquid", "C0"), ("dry", "k"), ("linear:equal-distance", "C1"), ("linear:equal-energy", "C2")):
        rs = [m for m in laws.get("mu_by_run", []) if m["family"] == fam or (fam == "dry" and m["gamma_N_m"] == 0)]
        for k, ax in enumerate(axs):
            for filled in (True, False):
                sub = [m for m in rs if (m["run"] in used) == filled]
                if sub:
                    ax.errorbar([m["gamma_star"] if k == 0 else (m["vb_nl"] if m["gamma_N_m"] > 0 else 0.0) for m in sub], [m["mu"] for m in sub],
                                yerr=[m["mu_stderr"] for m in sub], fmt="o", capsize=2, color=color,
                                mfc=color if filled else "none", label=f"{fam}{'' if filled else ' (not in μ)'}")
    mu, se = val(mu_e8), val(mu_e8, "stderr")
    for ax in axs:
        ax.axhspan(mu - se, mu + se, color="r", alpha=0.15, lw=0)
        ax.axhline(mu, color="r", lw=1, label=f"macroscopic μ (E8) = {mu:.4f} ± {se:.2g} (band: ± 1 stderr)")
        if laws["mu"].get("law") == "E58":
            mt, st = val(laws["mu"]), val(laws["mu"], "stderr")
            ax.axhspan(mt - st, mt + st, color="m", alpha=0.15, lw=0)
            ax.axhline(mt, color="m", lw=1, ls="--", label=f"μ_T of the dry torque (E58) = {mt:.4f} ± {st:.2g}")
    axs[0].set(xlabel="γ* = γ/(ρ g d_p²)", ylabel="μ", title="μ against γ* (all runs)")
    axs[1].set(xlabel="V_b [nl] (log; linear below 1 nl)", ylabel="μ", title="μ against V_b (all runs)")
    vb_axis(axs[1])
    handles, labels = axs[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=8, frameon=False)  # below: off the data
    F.save(fig, "03_mu", "Friction μ of every run; filled: the runs of the macroscopic μ (selection)", bottom=0.1)


def fig04_E10(ctx, F):
    """c − c0 against S_c* (E10) per γ on both cohesion bases."""
    docs = sorted(ctx.laws_by_basis.items())
    fig, axs = plt.subplots(1, len(docs), figsize=(6.5 * len(docs), 4.8), squeeze=False)
    for ax, (b, doc) in zip(axs[0], docs):
        for gl, law in family_law(doc, "liquid", "E10").items():
            law_plot(F, ax, law, "prop", group_label(gl, law), "E10")
        for r in (r for r in ctx.runs if r["family"] == "liquid" and r["vb_nl"] > 200):
            ax.annotate("outside pendular", (r["calib"]["model"]["S_c_star"], 0), fontsize=9, color="r")
        ax.set(xlabel="S_c* (rupture distance / d_p)", ylabel="c* − c0* (scaled by f_g/d_p²)", title=BASIS_LABEL.get(b, b))
    F.save(fig, "04_E10", f"c* − c0* = a S_c* (E10) per surface tension, {bases_text(ctx)}")


def fig05_E11(ctx, F):
    """c* against γ*, log-log (E11), for each bridge volume the sweep fits."""
    fig, ax = plt.subplots(figsize=(7, 4.8))
    vbs = []
    for sl, law in family_law(ctx.laws, "liquid", "E11").items():
        if fitted(law):
            vbs.append(f"{float(law.get('vb_nl', float('nan'))):g}")
        law_plot(F, ax, law, "power", group_label(sl, law), "E11")
    ax.set(xscale="log", yscale="log", xlabel="γ*", ylabel=f"c* ({BASIS_LABEL.get(ctx.basis, ctx.basis)})")
    where = f"at V_b = {', '.join(vbs)} nl" if vbs else "no bridge volume fitted"
    F.save(fig, "05_E11", f"c* = b γ*^α (E11), log-log, {where}; {BASIS_LABEL.get(ctx.basis, ctx.basis)}")


def fig06_E12(ctx, F):
    """(c − c0)/γ* against S_c* (E12), all γ, coloured by γ, on both cohesion bases."""
    docs = sorted(ctx.laws_by_basis.items())
    fig, axs = plt.subplots(1, len(docs), figsize=(6.5 * len(docs), 4.8), squeeze=False)
    for ax, (b, doc) in zip(axs[0], docs):
        law = family_law(doc, "liquid", "E12")
        gam = [run_of(ctx, p) for p in law.get("runs", [])]
        color_by = ([r["gamma"] for r in gam], "γ [N/m]") if gam and all(gam) else None
        law_plot(F, ax, law, "prop", "liquid, all γ", "E12", color="k", color_by=color_by)
        ax.set(xlabel="S_c*", ylabel="(c* − c0*)/γ*", title=BASIS_LABEL.get(b, b))
    F.save(fig, "06_E12", f"(c* − c0*)/γ* = p S_c* (E12), all surface tensions (colour: γ), {bases_text(ctx)}")


def fig07_torque(ctx, F):
    """The net torque T_z* (E9) against the rotation, with the window its mean is taken over."""
    sc = ctx.sc
    fig, ax = plt.subplots(figsize=(8, 4.6))
    g_fixed = mode([r["gamma"] for r in ctx.runs if r["family"] == "liquid"])
    wet = sorted((r for r in ctx.runs if r["family"] == "liquid" and r["gamma"] == g_fixed), key=lambda r: r["vb_nl"])
    for r in ([wet[0], wet[-1]] if len(wet) > 1 else wet):
        t = r["calib"]["torque"]
        ts = r["digest"]["timeseries"]  # block means of the run's /timeseries (pipelines/run_stats.py)
        time, turns = np.asarray(ts["t"]), np.asarray(ts["rotation_angle"]) / (2 * np.pi)
        line, = ax.plot(turns, np.asarray(ts["torque_net"]) / sc["torque_N_m"], lw=0.8, label=f"V_b = {r['vb_nl']} nl")
        t_end = r["digest"]["fields_window_s"][1]
        a0, a1 = np.interp([t["t_steady_s"], t_end], time, turns)
        ax.axvspan(a0, a1, color=line.get_color(), alpha=0.08)
        ax.hlines(t["mean_star"], a0, a1, color=line.get_color(), ls="--", lw=1.2,
                  label=f"V_b = {r['vb_nl']} nl: mean {t['mean_star']:.4g} ± {val(t, 'stderr_star'):.2g} over "
                        f"t = {t['t_steady_s']:.3g}–{t_end:.3g} s (shaded)")
    ax.set(xlabel="θ_rot (turns of the rotating walls)",
           ylabel="net torque T_z* = (T_outer − T_inner)/(f_g d_p)")
    ax.legend(fontsize=8)
    F.save(fig, "07_torque_evolution", f"Net torque on the material (E9) against rotation, γ = {g_fixed} N/m, in "
                                       f"block means of the time series (the runs' digests); "
                                       f"f_g d_p = {sc['torque_N_m']:.4g} N m")


def fig08_E13(ctx, F):
    """T_z* against γ* per V_b (E13); the dry run (γ = 0, no bridge) marked apart."""
    fig, ax = plt.subplots(figsize=(7, 4.8))
    for sl, law in family_law(ctx.laws, "liquid", "E13").items():
        law_plot(F, ax, law, "line", group_label(sl, law), "E13", zero_label="γ* = 0: dry run (no bridges; in the fit)")
    ax.set(xlabel="γ*", ylabel="T_z* = T_z/(f_g d_p)")
    F.save(fig, "08_E13", f"T_z* = l γ* + t (E13) per bridge volume; T* = T/(f_g d_p), f_g d_p = "
                          f"{ctx.sc['torque_N_m']:.4g} N m")


def fig09_E17_E14(ctx, F):
    """E17 and, per run, the measured T_z* against E14 with the run's own μ, c* (calibrate)."""
    runs = ctx.runs
    fig, axs = plt.subplots(1, 2, figsize=(12, 4.8))
    law_plot(F, axs[0], family_law(ctx.laws, "liquid", "E17"), "prop", "liquid", "E17")
    axs[0].set(xlabel="S_c*", ylabel="(c_eq* − c_eq0*)/γ*")
    tm = np.array([r["calib"]["torque"]["macro_star"] for r in runs])
    tz = np.array([r["calib"]["torque"]["mean_star"] for r in runs])
    te = np.array([val(r["calib"]["torque"], "stderr_star") for r in runs])
    axs[1].errorbar(tm, tz, yerr=te, fmt="o", capsize=2)
    lim = [0, max(tm.max(), tz.max()) * 1.1]
    axs[1].plot(lim, lim, "k--", lw=0.8, label="equal")
    axs[1].set(xlabel="T_z^run* = M*(μ P_avg* + c*), each run's own μ, c* (E14)", ylabel="measured net T_z*",
               title="E14 per run (report.md's 'E14 (laws)' uses the sweep's laws)")
    axs[1].legend(fontsize=9)
    F.save(fig, "09_E17_E14", "Equivalent cohesion from the torque (E16, E17); measured torque against E14 with each "
                              "run's own fit")


def fig10_E18(ctx, F):
    fig, ax = plt.subplots(figsize=(7.5, 5))
    for fam, color in (("liquid", "C0"), ("linear:equal-distance", "C1"), ("linear:equal-energy", "C2")):
        law_plot(F, ax, family_law(ctx.laws, fam, "E18"), "line", fam, f"E18 {fam}", color)
    ax.set(xlabel="S_c*", ylabel="(c* − c0*)/γ*")
    F.save(fig, "10_E18", "(c* − c0*)/γ* = g S_c* + h (E18): liquid bridge against linear equivalents")


def fig11_energy(ctx, F):
    runs = ctx.runs
    fig, axs = plt.subplots(1, 2, figsize=(12, 4.8))
    for fam, color in (("liquid", "C0"), ("linear:equal-distance", "C1"), ("linear:equal-energy", "C2")):
        sel = [r for r in runs if r["family"] == fam]
        if sel:
            axs[0].errorbar([r["calib"]["model"]["energy_star"] for r in sel],
                            [r["calib"]["yield"]["c_star"]["value"] for r in sel],
                            yerr=[val(r["calib"]["yield"]["c_star"], "stderr") for r in sel], fmt="o", capsize=2,
                            color=color, label=fam)
    axs[0].set(xlabel="E* (adhesive energy / (f_g d_p))", ylabel="c*")
    axs[0].legend(fontsize=9)
    law_plot(F, axs[1], family_law(ctx.laws, "liquid", "energy").get("scaling_line", {}), "line", "liquid",
             "energy scaling")
    axs[1].set(xlabel="E*/γ*", ylabel="c*/γ*")
    F.save(fig, "11_energy", "Cohesion against adhesive energy (E7): model families and the energy scaling")


def fig12_continuum(ctx, F):
    """The continuum's band centre and torque against the DEM (§8), DEM erf centres with errors."""
    runs = ctx.runs
    fig, axs = plt.subplots(1, 2, figsize=(12, 4.8))
    for r in runs[:6]:
        base = f"{ctx.out}/runs/{r['name']}"
        color = None
        if os.path.exists(f"{base}.band.csv"):
            with open(f"{base}.band.csv") as f:
                rows = list(csv.DictReader(f))
            if rows:
                zk = next(k for k in rows[0] if k.startswith("z"))
                rk = next(k for k in rows[0] if k.startswith("r_c") and "'" not in k and "prime" not in k)
                line, = axs[0].plot([float(x[rk]) for x in rows], [float(x[zk]) for x in rows], "-", lw=1,
                                    label=f"model {r['name']}")
                color = line.get_color()
        hs = [h for h in r["calib"]["band"]["heights"] if h.get("erf", {}).get("fitted")]
        axs[0].errorbar([h["erf"]["centre_m"]["value"] for h in hs], [h["z_m"] for h in hs],
                        xerr=[val(h["erf"]["centre_m"], "stderr") for h in hs], fmt="o", ms=3, capsize=2, color=color)
    axs[0].set(xlabel="r [m]", ylabel="z [m]", title="band centre: model (lines), DEM erf fits ± stderr (points)")
    axs[0].legend(fontsize=8)
    # Like with like (§8): E14 and twice the band integral predict the net torque (E9), the band
    # integral alone the outer wall's torque.
    pred = {"E14 (laws) vs net": ([], [], []), "2 × band vs net": ([], [], []), "band vs outer": ([], [], [])}
    for r in runs:
        p = ((r["pred"] or {}).get("runs") or [{}])[0].get("predicted", {})  # this run's own cell (bed height)
        t = r["calib"]["torque"]
        meas, err = t["mean_N_m"], val(t, "stderr_N_m")
        if "torque_E14" in p:
            for lst, v in zip(pred["E14 (laws) vs net"], (p["torque_E14"]["T"]["value"], meas, err)):
                lst.append(v)
        if p.get("band", {}).get("status") == "solved":
            for lst, v in zip(pred["2 × band vs net"], (p["band"]["torque_net"]["value"], meas, err)):
                lst.append(v)
            if "outer" in t:
                for lst, v in zip(pred["band vs outer"], (p["band"]["torque"]["value"], t["outer"]["mean_N_m"],
                                                          val(t["outer"], "stderr_N_m"))):
                    lst.append(v)
    top = 0.0
    for label, (x, y, e) in pred.items():
        if x:
            axs[1].errorbar(x, y, yerr=e, fmt="o", capsize=2, label=f"{label} (§8)")
            top = max(top, max(x), max(y))
    axs[1].plot([0, top * 1.1], [0, top * 1.1], "k--", lw=0.8)
    axs[1].set(xlabel="predicted torque [N m]", ylabel="DEM torque [N m]")
    axs[1].legend(fontsize=9)
    F.save(fig, "12_continuum", "Continuum model (§8) against the DEM")


def mode(values):
    return max(set(values), key=values.count) if values else None


FIGURES = (fig01_force_overlap, fig02_tau_vs_P, fig03_mu, fig04_E10, fig05_E11, fig06_E12, fig07_torque,
           fig08_E13, fig09_E17_E14, fig10_E18, fig11_energy, fig12_continuum)
# A shear-box sweep: the same cohesion laws, the box's own τ*(P*) and state; no torque, band or cell.
BOX_FIGURES = (fig01_force_overlap, fig02_box_tau_vs_P, fig03_mu, fig04_E10, fig05_E11, fig06_E12, fig10_E18,
               fig11_energy, fig13_box_state)
RING_ONLY = ("the torque table and the torque's evolution (07), E13 (08), E17 and E14 (09) and the continuum "
             "comparison (12) are left out: a shear box has no torque, no band and no cell (laws.json `not_defined`)")


# ---------------------------------------------------------------- tables

def fmt_num(x, spec):
    return "–" if not math.isfinite(x) else format(x, spec)


def torque_law(e):
    return e["tag"] == "E13"


def not_selected_line(entries):
    """The groups the sweep's selection leaves out, in one line: 'a (E10) at γ = 0.01, 0.03 N/m; ...'."""
    groups = {}
    for e in entries:
        if isinstance(e["law"], dict) and e["law"].get("status") == "not selected":
            key = (e["section"], e["tag"], e["where"].split(" = ")[0] if e["where"] else "")
            syms = groups.setdefault(key, ({}, {}))
            syms[0][e["symbol"].split(" =")[0]] = 1
            if e["where"]:
                syms[1][e["where"].split(" = ", 1)[1]] = 1
    if not groups:
        return None
    parts = []
    for (sec, tag, var), (syms, wheres) in groups.items():
        w = ""
        if wheres:
            unit = list(wheres)[0].split(" ")[-1]
            w = f" at {var} = " + ", ".join(x.split(" ")[0] for x in wheres) + f" {unit}"
        parts.append(f"{', '.join(syms)} ({tag}{'' if sec in ('liquid', 'macroscopic') else ', ' + sec}){w}")
    return ("Not fitted, because the sweep's selection (`selection` in laws.json) leaves out every run of the "
            "group: " + "; ".join(parts) + ".")


def merge_unfitted(entries):
    """One entry per law that has no estimates (not fitted, not selected): 'α, k, b (E11, ...)'."""
    out = []
    for e in entries:
        if not fitted(e["law"]) and out and out[-1]["law"] is e["law"]:
            out[-1] = dict(out[-1], symbol=out[-1]["symbol"] + ", " + e["symbol"].split(" =")[0])
        else:
            out.append(dict(e, symbol=e["symbol"].split(" =")[0]) if not fitted(e["law"]) else e)
    return out


def constants_table(ctx, entries):
    """The fitted constants per section: value, standard error, points, χ²_red, Birge factor."""
    torque = ctx.sc["torque_N_m"]
    md = []
    section = None
    for e in merge_unfitted(entries):
        law = e["law"]
        if isinstance(law, dict) and law.get("status") == "not selected":
            continue
        if e["section"] != section:
            section = e["section"]
            md += ["", f"### {section}", "", "| constant | value | standard error | points | χ²_red | Birge factor |",
                   "| --- | --- | --- | --- | --- | --- |"]
        if not fitted(law):
            md.append(f"| {label_of(e)} | not fitted | – | – | – | {law.get('reason', law.get('status', ''))} |")
            continue
        v, s, n = estimate_of(e)
        chi2, birge = fit_quality(law)
        vs = f"{v:.5g}" + (f" (= {v * torque:.4g} N m)" if torque_law(e) else "")
        md.append(f"| {label_of(e)} | {vs} | {s:.2g} | {n} | {fmt_num(chi2, '.3g')} | {fmt_num(birge, '.3g')} |")
    return md


def defined(entries):
    """The table entries of laws that exist for the runs' instrument (a shear box lists its "not
    defined" laws, those of the ring's torque and band, apart in one line)."""
    return [e for e in entries if not (isinstance(e["law"], dict) and e["law"].get("status") == "not defined")]


def bases_text(ctx):
    return "on both cohesion bases" if len(ctx.laws_by_basis) > 1 else f"on the {ctx.basis} basis"


def resolution_table(ctx, cpu_per_run, unit="runs"):
    """Which constants are resolved (|value| > 3 standard errors, >= 4 points), per cohesion basis;
    for an unresolved one, what it would cost: the standard error falls as 1/sqrt(N) with N
    independent points, so 3 sigma needs (3 sigma / |value|)^2 times the law's points."""
    md = ["| constant | basis | value ± stderr | value / stderr | points | χ²_red | resolved | to resolve |",
          "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for b, doc in sorted(ctx.laws_by_basis.items()):
        for e in merge_unfitted(defined(law_entries(doc, ("liquid",)))):
            law = e["law"]
            if e["tag"] == "c0" or e["section"] == "continuum contract" or law.get("status") == "not selected":
                continue  # c0*: one run per γ; the contract: the liquid laws again; not selected: no fit asked for
            if not fitted(law):
                md.append(f"| {label_of(e)} | {b} | not fitted | – | – | – | no | {law.get('reason', '')} |")
                continue
            v, s, n = estimate_of(e)
            ratio = abs(v) / s if s and s > 0 else float("nan")
            need = "–"
            if 0 < ratio <= 3:
                extra = max(0, math.ceil(n * ((3 / ratio) ** 2 - 1)))
                need = f"≈ {extra} more {unit} ({extra * cpu_per_run / 3600:.1f} CPU h)"
            elif n < 4:
                need = f"needs >= 4 points (has {n})"
            chi2, _ = fit_quality(law)
            md.append(f"| {label_of(e)} | {b} | {v:.4g} ± {s:.2g} | {ratio:.1f} | {n} | {fmt_num(chi2, '.3g')} | "
                      f"{'yes' if resolved(v, s, n) else '**no**'} | {need} |")
    return md


def runs_table(ctx):
    md = ["| run | family | γ [N/m] | V_b [nl] | μ | c* | T_z [N m] | wall time [s] | particle-steps/s |",
          "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    total = 0.0
    for r in ctx.runs:
        cost = r["digest"]["cost"]
        wall, rate = cost["wall_time"], cost["particle_steps_per_s"]
        total += wall
        c = r["calib"]
        md.append(f"| {r['name']} | {r['family']} | {r['gamma']} | {r['vb_nl']} | {c['yield']['mu']['value']:.4f} ± "
                  f"{val(c['yield']['mu'], 'stderr'):.2g} | {c['yield']['c_star']['value']:.4f} ± "
                  f"{val(c['yield']['c_star'], 'stderr'):.2g} | {c['torque']['mean_N_m']:.4g} ± "
                  f"{val(c['torque'], 'stderr_N_m'):.2g} | {wall:.1f} | {rate:.3g} |")
    return md, total


def box_tables(ctx):
    """A shear-box sweep's points (E8 of each, its pressures, inertial number and cost summed over its box
    runs) and its box runs (the steady state at each prescribed pressure)."""
    pts = ["| point | family | γ [N/m] | V_b [nl] | P* range | μ | c* | χ²_red | I | wall time [s] | "
           "particle-steps/s |", "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    runs = ["| box run | P*_set | P* | τ* | μ_eff | I | solid fraction | coordination | bridges |",
            "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    total = 0.0
    for r in ctx.runs:
        b, y = r["calib"], r["calib"]["yield"]
        wall, rates = 0.0, []
        for br, p in zip(r["box_runs"], b["points"]):
            with h5py.File(f"{ctx.out}/runs/{br['name']}.h5") as f:
                wall += float(f.attrs.get("wall_time", float("nan")))
                rates.append(float(f.attrs.get("particle_steps_per_s", float("nan"))))
            runs.append(f"| {br['name']} | {br['pressure']:g} | {p['P_star']:.3f} ± {p['P_star_se']:.2g} | "
                        f"{p['tau_star']:.3f} ± {p['tau_star_se']:.2g} | {p['mu_eff']:.4f} ± {p['mu_eff_se']:.2g} | "
                        f"{p['inertial_number']:.3g} | {val(p, 'solid_fraction'):.4f} | {val(p, 'coordination'):.2f} | "
                        f"{val(p, 'n_bridges'):.0f} |")
        total += wall
        P = [p["P_star"] for p in b["points"]]
        chi2, _ = fit_quality(y)
        pts.append(f"| {r['name']} | {r['family']} | {r['gamma']} | {r['vb_nl']} | {min(P):.3g}–{max(P):.3g} | "
                   f"{val(y['mu']):.4f} ± {val(y['mu'], 'stderr'):.2g} | {val(y['c_star']):.4f} ± "
                   f"{val(y['c_star'], 'stderr'):.2g} | {fmt_num(chi2, '.3g')} | "
                   f"{val(b['inertial_number'], 'min'):.3g}–{val(b['inertial_number'], 'max'):.3g} | {wall:.1f} | "
                   f"{np.mean(rates):.3g} |")
    return pts + [""] + dry_box_cohesion(ctx) + ["Box runs (steady means over strain ≥ box.strain_steady with "
                                                 "block-averaged errors, E41, E57):", ""] + runs, total


def dry_box_cohesion(ctx):
    """The dry box's E8 intercept against zero (a cohesionless bed: c* = 0 expected, issue 31)."""
    out = []
    for r in ctx.runs:
        if r["family"] != "dry":
            continue
        c = r["calib"]["yield"]["c_star"]
        v, e = val(c), val(c, "stderr")
        n = abs(v) / e if e > 0 else float("nan")
        verdict = "zero within two errors" if n <= 2 else f"{n:.1f} errors from zero: an offset of the box's E8 fit"
        out += [f"The dry box ({r['name']}): c* = {v:.4f} ± {e:.2g}, {verdict} (a cohesionless bed: zero expected).", ""]
    return out


def torque_table(ctx):
    """Torques like with like (§8): measured outer, inner, net and their balance; E14 from the
    sweep's laws and the band model's predictions of the net torque; relative differences."""
    md = ["| run | outer [N m] | inner [N m] | net [N m] | balance / outer | E14 (laws) [N m] | Δ E14 | "
          "2 × band [N m] | Δ band |", "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    rel_e14, rel_band = [], []
    for r in ctx.runs:
        t = r["calib"]["torque"]
        p = (r["pred"] or {}).get("runs") or [{}]
        rel, pr = p[0].get("relative_difference", {}), p[0].get("predicted", {})  # the run's own cell (bed height)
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
                  f"{'–' if de is None else f'{100 * de:+.1f} %'} | {band:.4g} | "
                  f"{'–' if db is None else f'{100 * db:+.1f} %'} |")
    for name, v in (("E14 (laws)", rel_e14), ("2 × band", rel_band)):
        if v:
            sd = 100 * np.std(v, ddof=1) if len(v) > 1 else float("nan")
            md += ["", f"{name} against the measured net torque over {len(v)} runs: mean {100 * np.mean(v):+.1f} %, "
                       f"range {100 * min(v):+.1f} % to {100 * max(v):+.1f} %, standard deviation {sd:.1f} %."]
    return md


def markdown(ctx, F, prov):
    man, laws, sc = ctx.man, ctx.laws, ctx.sc
    entries = defined(law_entries(laws))
    if ctx.box:
        n_box = sum(len(r["box_runs"]) for r in ctx.runs)
        what = (f"{len(ctx.runs)} points x {len(man['pressures'])} prescribed pressures (P* = "
                f"{', '.join(f'{p:g}' for p in man['pressures'])}) = {n_box} shear-box runs (docs/shear-box.md)")
        torques = "."
    else:
        what = f"{len(ctx.runs)} DEM runs"
        torques = f", torques T* = T / (f_g d_p) with f_g d_p = {sc['torque_N_m']:.4g} N m."
    md = [f"# wetshear report: {man['sweep']}", "",
          f"wetshear {prov['wetshear_version']}, DEM runs by git {prov['git']} ({prov['git_hash']}), report by git "
          f"{prov['report_git']}; made {prov['date']} from the sweep `{prov['sweep']}`. Reproduce: `{prov['command']}`. "
          "The same is in every PNG's and SVG's metadata. Made twice from the same results, two reports differ "
          "only in the date, the wall times and throughputs, and the CPU costs derived from them.", "",
          f"Scene `{man['scene']}`, {what}. Units (§2): * quantities are scaled by d_p = "
          f"{sc['d_p_m']} m and f_g = {sc['f_g_N']:.5g} N: stresses by f_g/d_p² = {sc['stress_Pa']:.4g} Pa{torques}", "",
          f"## Fitted constants ({BASIS_LABEL.get(ctx.basis, ctx.basis)}, laws.json)", "",
          "χ²_red = Σ((y − fit)/σ)² / (points − parameters); the Birge factor √max(1, χ²_red) is what the standard "
          "error would grow by if the scatter, not σ, set it. E11 is fitted as ln c* = α ln γ* + k: "
          "its b = e^k is the prefactor the plot draws."]
    md += constants_table(ctx, entries)
    line = not_selected_line(entries)
    md += ["", line] if line else []
    if laws.get("not_defined"):
        nd = laws["not_defined"]
        md += ["", f"Not defined for shear-box runs: {', '.join(nd['laws'])} ({nd['reason']})."]
    md += ["", f"Continuum contract: {laws.get('cohesion', {}).get('relation', '')}; "
           f"{'mean steady solid fraction of the box points' if ctx.box else 'bulk solid fraction'} "
           f"{val(laws.get('density', {}).get('solid_fraction', {})):.4f}.", "",
           "## Points and box runs" if ctx.box else "## Runs", ""]
    rows, total = box_tables(ctx) if ctx.box else runs_table(ctx)
    md += rows + ["", f"Total DEM wall time: {total:.0f} s ({total / 60:.1f} min of one core each).", ""]
    cpu_per_run = total / max(len(ctx.runs), 1)
    md += ["## Which laws are resolved", "",
           "Resolved: |value| > 3 standard errors from at least 4 points. For an unresolved constant, the cost to "
           f"resolve it assumes its standard error falls as 1/√N with more {'points' if ctx.box else 'runs'} like its "
           f"own (measured {cpu_per_run:.0f} CPU s per {'point, all its pressures' if ctx.box else 'run'} here).", ""]
    md += resolution_table(ctx, cpu_per_run, "points" if ctx.box else "runs") + [""]
    if ctx.box:
        md += ["## Left out for the shear box", "", f"The ring's parts of the report: {RING_ONLY}."]
    else:
        md += ["## Torque: DEM against the continuum", "",
               "Measured: block-averaged steady-state means ± standard errors (E9, net = outer − inner; balance = "
               "outer + inner, zero in steady state). Predicted: E14 (laws) = M (μ P_avg + c) with the sweep's μ and "
               "cohesion law, and 2 × the band integral, both for the net torque, with M at the run's bed height "
               "(figure 09's right panel uses each run's own μ, c* instead).", ""]
        md += torque_table(ctx)
    md += ["", "## Plots", "", "Each plot as PNG (300 dpi) and SVG.", ""]
    md += [f"![{t}]({n}.png)  \n{t} ([SVG]({n}.svg))" for n, t in F.figs]
    return md


def write_atomic(path, text):
    with open(path + ".partial", "w") as f:
        f.write(text)
    os.replace(path + ".partial", path)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("results", help="results/NAME: a sweep's results folder")
    ap.add_argument("--report-dir", help="where the report goes (default RESULTS/report)")
    a = ap.parse_args(argv)
    ctx = load(a.results)
    rep = a.report_dir or f"{a.results}/report"
    os.makedirs(rep, exist_ok=True)
    prov = provenance(ctx)
    F = Figures(rep, prov)
    for draw in BOX_FIGURES if ctx.box else FIGURES:
        draw(ctx, F)
    md = markdown(ctx, F, prov)
    write_atomic(f"{rep}/curves.json", json.dumps({"provenance": prov, "curves": F.curves}))
    write_atomic(f"{rep}/report.md", "\n".join(md) + "\n")
    print(f"{rep}/report.md")
    return F


if __name__ == "__main__":
    main()
