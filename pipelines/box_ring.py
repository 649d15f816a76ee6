#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The shear box against the ring, point for point (issue 31, docs/box-vs-ring.md).

Reads a box sweep's results (`make pipeline SWEEP=box-default`: runs/NAME.box.json, laws.json)
and the ring sweep at the same contact parameters (`make pipeline`: runs/NAME.calib.json,
NAME.ct.json, NAME.h5, laws-yield.json, laws.json), and writes
- per point: the box's E8 fit (mu, c*) beside the ring band's (E8) and the ring's torque
  cohesion c_T (E52) moved to the box's mu (E58's first order), their differences in combined
  errors, and the ring's net torque (E9) against the band model's net torque (E50) with the box's
  (mu, c*), to first order about the ring run's own inversion (E52's sensitivities);
- per point, the continuum prediction (`wetshear-continuum predict`) from the box's laws, from
  the ring's yield-basis laws and from the ring's torque-basis laws, each with the ring run's own
  measured density profile (`--density-from`), against the ring's measured net torque;
- the laws of both instruments side by side; OUT/box-vs-ring.json, OUT/*.png, and the tables
  between the markers of --page.

    box_ring.py --box results/box-default --ring results/default --bin build/bin \\
        --scene pipelines/scenes/quick.toml --out docs/box-vs-ring --page docs/box-vs-ring.md
"""
import argparse
import json
import math
import os
import subprocess
import sys

import json_checksum
import page
import wetshear_io

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    with open(path) as f:
        return json.load(f)


def est(d):
    """(value, stderr) of an estimate {"value", "stderr"}; NaN where absent."""
    if not isinstance(d, dict):
        return math.nan, math.nan
    return float(d.get("value", math.nan)), float(d.get("stderr", math.nan))


def sigmas(a, ea, b, eb):
    e = math.hypot(ea, eb)
    return (a - b) / e if e > 0 else math.nan


def point(box_dir, ring_dir, r):
    """One point's box and ring figures (None where either side lacks it)."""
    name = r["name"]
    paths = {k: os.path.join(d, "runs", f"{name}.{k}.json")
             for k, d in (("box", box_dir), ("calib", ring_dir), ("ct", ring_dir))}
    if not all(os.path.exists(p) for p in paths.values()):
        return None
    box, calib, ct = (read(paths[k]) for k in ("box", "calib", "ct"))
    y, tc = box["yield"], ct["torque_cohesion"]
    stress = calib["scales"]["stress_Pa"]
    mu_b, emu_b = est(y["mu"])
    c_b, ec_b = est(y["c_star"])
    mu_r, emu_r = est(calib["yield"]["mu"])
    c_r, ec_r = est(calib["yield"]["c_star"])
    cT, ecT = est(tc["c_T_star"])
    dc_dT, dc_dmu = tc["sensitivity"]["dc_dT_Pa_per_N_m"], tc["sensitivity"]["dc_dmu_Pa"]
    T, eT = tc["inputs"]["torque_net_N_m"], tc["inputs"]["torque_stderr_N_m"]
    cT_at_box = cT + dc_dmu / stress * (mu_b - mu_r)  # E58's first order, in f_g/d_p^2
    # E52's first order about the ring run's own inversion: the band model's net torque at the
    # box's (mu, c*), T + (c_box - c_T(mu_box)) / (dc/dT).
    dT = (c_b - cT_at_box) * stress / dc_dT
    eT_box = math.hypot(ec_b * stress, dc_dmu * emu_b) / dc_dT
    return {"name": name, "model": r["model"], "equivalence": r.get("equivalence", ""),
            "gamma_N_m": r.get("gamma", 0.0), "vb_nl": r.get("vb_nl", 0.0),
            "S_c_star": calib["model"]["S_c_star"],
            "box": {"mu": mu_b, "mu_se": emu_b, "c_star": c_b, "c_star_se": ec_b,
                    "solid_fraction": box["solid_fraction"]["value"],
                    "inertial_number": [box["inertial_number"]["min"], box["inertial_number"]["max"]],
                    "chi2_red": box["yield"]["residual"].get("chi2_red", math.nan)},
            "ring": {"mu": mu_r, "mu_se": emu_r, "c_star": c_r, "c_star_se": ec_r, "c_T_star": cT,
                     "c_T_star_se": ecT, "c_T_star_at_box_mu": cT_at_box,
                     "solid_fraction": calib["solid_fraction"]["value"],
                     "inertial_number_median": calib["band"]["inertial_number"]["median"],
                     "torque_net_N_m": T, "torque_net_se_N_m": eT},
            "mu_sigmas": sigmas(mu_b, emu_b, mu_r, emu_r),
            "c_sigmas_E8": sigmas(c_b, ec_b, c_r, ec_r),
            "c_sigmas_torque": sigmas(c_b, ec_b, cT_at_box, ecT),
            "torque_box_point_N_m": T + dT, "torque_box_point_se_N_m": eT_box,
            "torque_box_point_rel": dT / T}


def predict(a, laws, ring_dir, p, tag):
    """The ring's measured net torque against the continuum prediction from LAWS (the ring run's
    own density profile); kept in BOX/box-vs-ring/ and made again when an input is newer."""
    os.makedirs(os.path.join(a.box, "box-vs-ring"), exist_ok=True)
    out = os.path.join(a.box, "box-vs-ring", f"{p['name']}.{tag}.pred.json")
    run_h5, ct = (os.path.join(ring_dir, "runs", f"{p['name']}{x}") for x in (".h5", ".ct.json"))
    if not os.path.exists(out) or os.path.getmtime(out) < max(os.path.getmtime(f) for f in (laws, run_h5, ct, a.scene)):
        cmd = [os.path.join(a.bin, "wetshear-continuum"), "-q", "predict", "--laws", laws, "--config", a.scene,
               "--vb-nl", str(p["vb_nl"]), "--gamma", str(p["gamma_N_m"]),
               "--density-from", run_h5, "--runs", ct, "--out", out]
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            return {"status": f"failed: {r.stderr.strip().splitlines()[-1] if r.stderr.strip() else r.returncode}"}
    run = read(out)["runs"][0]
    band = run["predicted"]["band"]
    if band.get("status") != "solved":
        return {"status": band.get("status", "not solved")}
    T = run["measured"]["torque_net_N_m"]
    return {"status": "solved", "torque_net_N_m": band["torque_net"]["value"],
            "rel": band["torque_net"]["value"] / T - 1.0}


def label(p):
    if p["model"] == "dry":
        return "dry"
    m = "liquid" if p["model"] == "liquid" else f"linear {p['equivalence']}"
    return f"{m}, {p['gamma_N_m']:g} N/m, {p['vb_nl']:g} nl"


def f(v, e, d=3):
    return "–" if v is None or (isinstance(v, float) and math.isnan(v)) else (
        f"{v:.{d}f}" if e is None or math.isnan(e) else f"{v:.{d}f} ± {e:.{d}f}")


def points_table(rows):
    lines = ["| point | box μ | ring μ (E8) | Δμ [σ] | box c* | ring c* (E8) | Δc* [σ] | "
             "ring c_T* at box μ | Δ [σ] | φ box / ring |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for p in rows:
        b, r = p["box"], p["ring"]
        lines.append(f"| {label(p)} | {f(b['mu'], b['mu_se'])} | {f(r['mu'], r['mu_se'])} | {p['mu_sigmas']:+.1f} | "
                     f"{f(b['c_star'], b['c_star_se'])} | {f(r['c_star'], r['c_star_se'])} | {p['c_sigmas_E8']:+.1f} | "
                     f"{f(r['c_T_star_at_box_mu'], r['c_T_star_se'])} | {p['c_sigmas_torque']:+.1f} | "
                     f"{b['solid_fraction']:.3f} / {r['solid_fraction']:.3f} |")
    return lines


def torque_table(rows):
    lines = ["| point | ring DEM T_net [N m] | box point (μ, c*) | box laws | ring laws, yield basis | "
             "ring laws, torque basis |", "| --- | --- | --- | --- | --- | --- |"]
    for p in rows:
        r = p["ring"]
        cells = [f"{100 * p['torque_box_point_rel']:+.1f} ± {100 * p['torque_box_point_se_N_m'] / r['torque_net_N_m']:.1f} %"]
        for tag in ("box", "ring_yield", "ring_torque"):
            q = p["predict"].get(tag, {})
            cells.append(f"{100 * q['rel']:+.1f} %" if q.get("status") == "solved" else q.get("status", "–"))
        lines.append(f"| {label(p)} | {r['torque_net_N_m']:.4f} ± {r['torque_net_se_N_m']:.4f} | " + " | ".join(cells) + " |")
    return lines


def laws_table(box_laws, ring_laws):
    """Every fitted parameter of the box's laws beside the ring's (yield basis) of the same name."""
    b = wetshear_io.load_laws(box_laws)
    r = wetshear_io.load_laws(ring_laws)
    key = ["section", "law", "group", "parameter", "symbol"]
    m = b.merge(r, on=key, how="left", suffixes=("_box", "_ring"))
    lines = ["| section | law | group | parameter | box | ring (yield basis) | Δ [σ] |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    m = m.drop_duplicates(subset=key)  # one row per parameter (a key the ring lacks stays, its side empty)
    out = []
    for _, x in m.iterrows():
        if x["status_box"] != "fitted":
            continue
        s = sigmas(x["value_box"], x["stderr_box"], x["value_ring"], x["stderr_ring"])
        par = x["symbol"] if x["parameter"] == "value" else x["parameter"]
        lines.append(f"| {x['section']} | {x['law']} | {x['group']} | {par} | {f(x['value_box'], x['stderr_box'], 4)} | "
                     f"{f(x['value_ring'], x['stderr_ring'], 4)} | {'–' if math.isnan(s) else f'{s:+.1f}'} |")
        out.append({k: (None if isinstance(x[k], float) and math.isnan(x[k]) else x[k])
                    for k in key + ["value_box", "stderr_box", "value_ring", "stderr_ring"]})
    return lines, out


def figures(rows, out, suffix=""):
    liquid = [p for p in rows if p["model"] == "liquid"]
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.4))
    for g, mk in ((0.02, "o"), (0.04, "s")):
        q = sorted((p for p in liquid if abs(p["gamma_N_m"] - g) < 1e-12), key=lambda p: p["S_c_star"])
        if not q:
            continue
        x = [p["S_c_star"] for p in q]
        ax[0].errorbar(x, [p["box"]["mu"] for p in q], [p["box"]["mu_se"] for p in q], fmt=mk + "-", label=f"box, {g:g} N/m")
        ax[0].errorbar(x, [p["ring"]["mu"] for p in q], [p["ring"]["mu_se"] for p in q], fmt=mk + "--", mfc="none",
                       label=f"ring E8, {g:g} N/m")
        ax[1].errorbar(x, [p["box"]["c_star"] for p in q], [p["box"]["c_star_se"] for p in q], fmt=mk + "-", label=f"box, {g:g} N/m")
        ax[1].errorbar(x, [p["ring"]["c_star"] for p in q], [p["ring"]["c_star_se"] for p in q], fmt=mk + "--", mfc="none",
                       label=f"ring E8, {g:g} N/m")
        ax[1].errorbar(x, [p["ring"]["c_T_star_at_box_mu"] for p in q], [p["ring"]["c_T_star_se"] for p in q], fmt=mk + ":",
                       mfc="none", label=f"ring c_T at box μ, {g:g} N/m")
    for a_, yl in ((ax[0], "μ"), (ax[1], "c* [f_g/d_p²]")):
        a_.set_xlabel("S_c* (rupture distance / d_p, E4)")
        a_.set_ylabel(yl)
        a_.legend(fontsize=7)
    ax[0].set_title("friction: box against ring band")
    ax[1].set_title("cohesion: box against ring")
    n = range(len(rows))
    ax[2].errorbar(list(n), [100 * p["torque_box_point_rel"] for p in rows],
                   [100 * p["torque_box_point_se_N_m"] / p["ring"]["torque_net_N_m"] for p in rows], fmt="o", label="box point (μ, c*)")
    for tag, mk in (("box", "s"), ("ring_yield", "^"), ("ring_torque", "v")):
        v = [(i, 100 * p["predict"][tag]["rel"]) for i, p in enumerate(rows) if p["predict"].get(tag, {}).get("status") == "solved"]
        if v:
            ax[2].plot([i for i, _ in v], [y for _, y in v], mk, mfc="none", label=f"{tag.replace('_', ' ')} laws")
    ax[2].axhline(0, color="k", lw=0.6)
    ax[2].set_xticks(list(n))
    ax[2].set_xticklabels([label(p).replace(" N/m, ", "/").replace(" nl", "") for p in rows], rotation=90, fontsize=6)
    ax[2].set_ylabel("band model T_net / ring DEM T_net − 1 [%]")
    ax[2].set_title("the ring's torque predicted")
    ax[2].legend(fontsize=7)
    fig.tight_layout()
    path = os.path.join(out, f"box_vs_ring{suffix}.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--box", required=True, help="a box sweep's results folder (results/box-default)")
    ap.add_argument("--ring", required=True, help="the ring sweep's results folder at the same points (results/default)")
    ap.add_argument("--bin", default="build/bin")
    ap.add_argument("--scene", required=True, help="the ring sweep's scene (pipelines/scenes/quick.toml)")
    ap.add_argument("--out", required=True, help="folder for box-vs-ring.json and the plot (the predictions stay in BOX/box-vs-ring/)")
    ap.add_argument("--page", help="a page with the markers box-ring-points, box-ring-torque, box-ring-laws (each + TAG)")
    ap.add_argument("--tag", default="", help="appended to the markers' and the output files' names (a second set of points)")
    a = ap.parse_args(argv)
    man = read(os.path.join(a.box, "manifest.json"))
    rows = [p for p in (point(a.box, a.ring, r) for r in man["runs"]) if p]
    if not rows:
        sys.exit(f"box_ring: no point has both {a.box}/runs/NAME.box.json and {a.ring}/runs/NAME.calib.json, .ct.json")
    os.makedirs(a.out, exist_ok=True)
    laws = {"box": os.path.join(a.box, "laws.json"), "ring_yield": os.path.join(a.ring, "laws-yield.json"),
            "ring_torque": os.path.join(a.ring, "laws.json")}
    for p in rows:
        p["predict"] = {tag: predict(a, path, a.ring, p, tag) for tag, path in laws.items()
                        if os.path.exists(path) and p["model"] in ("liquid", "dry")}
    if os.path.exists(laws["box"]) and os.path.exists(laws["ring_yield"]):
        lt, lrows = laws_table(laws["box"], laws["ring_yield"])
    else:  # a box sweep still running, or a ring sweep without its yield-basis laws
        lt, lrows = [f"(no laws yet: {' or '.join(p for p in (laws['box'], laws['ring_yield']) if not os.path.exists(p))} missing)"], []
    doc = {"schema": "wetshear/box-vs-ring/1", "box": a.box, "ring": a.ring, "scene": a.scene,
           "definitions": {"c_T_star_at_box_mu": "E52's c_T moved to the box's mu by E58's first order",
                           "torque_box_point": "E52's first order: T_net + (c*_box - c_T*(mu_box)) / (dc/dT)",
                           "predict": "wetshear-continuum predict with each laws.json and the ring run's density profile"},
           "points": rows, "laws": lrows}
    json_checksum.write_json(os.path.join(a.out, f"box-vs-ring{a.tag}.json"), doc)
    fig = figures(rows, a.out, a.tag)
    tables = {f"box-ring-points{a.tag}": points_table(rows), f"box-ring-torque{a.tag}": torque_table(rows),
              f"box-ring-laws{a.tag}": lt}
    if a.page:
        page.fill_markers(a.page, tables, optional=(f"box-ring-laws{a.tag}",))  # few points: no laws table
    for k, v in tables.items():
        print(f"## {k}\n" + "\n".join(v) + "\n")
    print(f"box_ring: {len(rows)} points; {fig}")


if __name__ == "__main__":
    main()
