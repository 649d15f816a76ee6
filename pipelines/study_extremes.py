#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The surface-tension series of the study sweep (issue 28): what the study reports beside its fits.

    /usr/bin/python3 pipelines/study_extremes.py RUNS_DIR --out DIR [--vb 0,75] [--page PAGE.md]

reads each liquid run's calibration (NAME.calib.json, NAME.ct.json where present) and digest
(NAME.digest.json) in RUNS_DIR -- a sweep's runs/ folder, or its kept runs -- and, for every
surface tension at the bridge volumes --vb, with the dry runs as gamma* = 0:

- E8's mu against gamma* (the study: constant for 0.02-0.04 N/m, rising for gamma* >~ 2);
- c* (E8) and c_T* (E52) against gamma* (E11 at 75 nl: c* = b gamma*^alpha, linear at low gamma*);
- the mean number of liquid bridges and of touching contacts per free particle over the fields'
  window (the study's C_L);
- the free surface: each run's height profile h(r) at the end, less the mean profile of the dry
  runs, dh(r); the hump is the largest dh above the run's own level at the walls (the mean dh of
  the three bins at each wall), in d_p, and where it sits ("a hump forms over the band for
  gamma* >~ 1").

Writes DIR/extremes.json, DIR/extremes.md (the table, also between the page's
<!-- study-extremes --> markers with --page) and DIR/16_surface_tension_series.png. Nothing is
fitted here; every number is read from the files.
"""
import argparse
import glob
import json
import math
import os
import sys

import page


def fail(msg):
    print(f"study_extremes: {msg}", file=sys.stderr)
    sys.exit(2)


def load(path):
    with open(path) as f:
        return json.load(f)


def runs_of(d):
    """{name: (calib, ct or None, digest)} of every run in d with a calibration and a digest."""
    out = {}
    for cal in sorted(glob.glob(os.path.join(d, "*.calib.json"))):
        name = os.path.basename(cal)[:-len(".calib.json")]
        dg = os.path.join(d, f"{name}.digest.json")
        if not os.path.exists(dg):
            continue
        ct = os.path.join(d, f"{name}.ct.json")
        out[name] = (load(cal), load(ct) if os.path.exists(ct) else None, load(dg))
    return out


def value(node, *keys):
    for k in keys:
        if not isinstance(node, dict) or node.get(k) is None:
            return None
        node = node[k]
    return node


def row(name, cal, ct, dg, dry_h):
    m = cal["model"]
    counts, prof = dg["counts_window"], dg["height_profile"]
    d_p = cal["scales"]["d_p_m"]
    rise = None
    if dry_h is not None and len(dry_h) == len(prof["h_m"]):
        dh = [h - h0 for h, h0 in zip(prof["h_m"], dry_h)]
        k = max(range(len(dh)), key=lambda i: dh[i])
        walls = (sum(dh[:3]) + sum(dh[-3:])) / 6.0  # the run's own level at both walls
        rise = {"hump_d_p": (dh[k] - walls) / d_p, "r_m": prof["r_m"][k], "dh_m": dh, "level_at_walls_m": walls}
    tc = (ct or {}).get("torque_cohesion", {})
    return {"run": name, "family": m["family"], "gamma_N_m": m.get("gamma_N_m", 0.0), "gamma_star": m.get("gamma_star", 0.0),
            "vb_nl": m.get("vb_nl", 0.0),
            "mu": cal["yield"]["mu"]["value"], "mu_stderr": cal["yield"]["mu"]["stderr"],
            "c_star": cal["yield"]["c_star"]["value"], "c_star_stderr": cal["yield"]["c_star"]["stderr"],
            "c_T_star": value(tc, "c_T_star", "value"), "c_T_star_stderr": value(tc, "c_T_star", "stderr"),
            "c_T_status": tc.get("status"),
            "torque_N_m": cal["torque"]["mean_N_m"],
            "bridges_per_particle": counts["bridges_per_free_particle"] if m["family"] != "dry" else 0.0,
            "contacts_per_particle": counts["contacts_per_free_particle"],
            "surface": {"r_m": prof["r_m"], "h_m": prof["h_m"]}, "rise_over_dry": rise,
            "band_centre_top_m": band_centre_top(cal)}


def band_centre_top(cal):
    """The erf band centre at the highest height where the fit succeeded (None if none did)."""
    for h in reversed(cal["band"]["heights"]):
        if h.get("erf", {}).get("fitted"):
            return h["erf"]["centre_m"]["value"]
    return None


def fmt(v, e=None, d=3):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "–"
    return f"{v:.{d}f}" + (f" ± {e:.{d}f}" if e is not None else "")


def table(rows):
    t = ["| γ [N/m] | γ* | V_b [nl] | μ (E8) | c* (E8) | c_T* (E52, at its own mu) | bridges / particle | contacts / particle "
         "| hump [d_p] at r [mm] | band centre at the top [mm] |",
         "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        ct = fmt(r["c_T_star"], r["c_T_star_stderr"]) if r["c_T_status"] != "no band solution" else "no band solution"
        rise = r["rise_over_dry"]
        vb = "– (dry)" if r["family"] == "dry" else f"{r['vb_nl']:g}"
        t.append(f"| {r['gamma_N_m']:g} | {r['gamma_star']:.3g} | {vb} | {fmt(r['mu'], r['mu_stderr'], 4)} | "
                 f"{fmt(r['c_star'], r['c_star_stderr'])} | {ct} | {r['bridges_per_particle']:.2f} | "
                 f"{r['contacts_per_particle']:.2f} | "
                 + (f"{rise['hump_d_p']:+.2f} at {1e3 * rise['r_m']:.0f}" if rise else "–") + " | "
                 + (f"{1e3 * r['band_centre_top_m']:.1f}" if r["band_centre_top_m"] else "–") + " |")
    return t


def plot(rows, vbs, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.3))
    colours = {vb: c for vb, c in zip(vbs, ("tab:blue", "tab:orange", "tab:green", "tab:red"))}
    for vb in vbs:
        rs = [r for r in rows if r["family"] == "dry" or r["vb_nl"] == vb]
        g = [r["gamma_star"] for r in rs]
        ax[0].errorbar(g, [r["mu"] for r in rs], [r["mu_stderr"] for r in rs], fmt="o-", color=colours[vb],
                       label=f"{vb:g} nl", capsize=2)
        wet = [r for r in rs if r["family"] != "dry"]
        ax[1].errorbar([r["gamma_star"] for r in wet], [r["c_star"] for r in wet], [r["c_star_stderr"] for r in wet],
                       fmt="o", color=colours[vb], label=f"c* (E8), {vb:g} nl", capsize=2)
        tw = [r for r in wet if r["c_T_star"] is not None]
        ax[1].errorbar([r["gamma_star"] for r in tw], [r["c_T_star"] for r in tw], [r["c_T_star_stderr"] for r in tw],
                       fmt="s", mfc="none", color=colours[vb], label=f"c_T* (E52), {vb:g} nl", capsize=2)
    ax[0].set(xscale="symlog", xlabel="γ*", ylabel="μ (E8)", title="friction against surface tension")
    ax[0].legend()
    ax[1].set(xscale="log", yscale="log", xlabel="γ*", ylabel="cohesion", title="cohesion against surface tension")
    ax[1].legend(fontsize=7)
    vb_top = vbs[-1]
    for r in sorted((r for r in rows if r["vb_nl"] == vb_top and r["family"] != "dry" and r["rise_over_dry"]),
                    key=lambda r: r["gamma_N_m"]):
        rise = r["rise_over_dry"]
        ax[2].plot([1e3 * x for x in r["surface"]["r_m"]], [1e3 * h for h in rise["dh_m"]], "-",
                   label=f"γ = {r['gamma_N_m']:g} N/m (γ* {r['gamma_star']:.2g})")
    ax[2].axhline(0.0, color="k", lw=0.5)
    ax[2].set(xlabel="r [mm]", ylabel="h(r) − h_dry(r) [mm]", title=f"free surface at {vb_top:g} nl, over the dry bed")
    ax[2].legend(fontsize=7)
    fig.tight_layout()
    tmp = f"{path}.partial-{os.getpid()}.png"
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, path)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", help="a folder of NAME.calib.json and NAME.digest.json (a sweep's runs/ or kept runs)")
    ap.add_argument("--out", required=True)
    ap.add_argument("--vb", default="0,75", help="bridge volumes of the series [nl] (default 0,75)")
    ap.add_argument("--page", help="put the table between the page's <!-- study-extremes --> markers")
    a = ap.parse_args()
    vbs = [float(v) for v in a.vb.split(",")]
    runs = runs_of(a.runs)
    if not runs:
        fail(f"{a.runs}: no run with both NAME.calib.json and NAME.digest.json")
    dry = [v for v in runs.values() if v[0]["model"]["family"] == "dry"]
    dry_h = None
    if dry:
        profiles = [v[2]["height_profile"]["h_m"] for v in dry]
        if len({len(p) for p in profiles}) == 1:
            dry_h = [sum(x) / len(x) for x in zip(*profiles)]
    rows = [row(n, *v, dry_h) for n, v in runs.items()
            if v[0]["model"]["family"] == "dry" or (v[0]["model"]["family"] == "liquid" and v[0]["model"]["vb_nl"] in vbs)]
    # one row per (gamma, V_b): the seed-1 run (replicas are the sweep's spread, not another point)
    seen, pts = set(), []
    for r in sorted(rows, key=lambda r: (r["family"] != "dry", r["vb_nl"], r["gamma_N_m"], r["run"])):
        k = (r["family"], r["gamma_N_m"], r["vb_nl"])
        if k not in seen:
            seen.add(k)
            pts.append(r)
    if not any(r["family"] != "dry" for r in pts):
        fail(f"{a.runs}: no liquid run at V_b in {a.vb} nl")
    os.makedirs(a.out, exist_ok=True)
    doc = {"schema": "wetshear/study-extremes/1", "runs_dir": a.runs, "vb_nl": vbs,
           "dry_profile": "mean of the dry runs' height profiles" if dry_h else None, "points": pts}
    with open(os.path.join(a.out, "extremes.json"), "w") as f:
        json.dump(doc, f, indent=1)
    t = table(pts)
    with open(os.path.join(a.out, "extremes.md"), "w") as f:
        f.write("\n".join(t) + "\n")
    plot(pts, vbs, os.path.join(a.out, "16_surface_tension_series.png"))
    if a.page:
        page.fill_markers(a.page, {"study-extremes": t})
    print("\n".join(t))


if __name__ == "__main__":
    main()
