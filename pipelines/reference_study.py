#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The page of a finished reference sweep (issue 16): docs/reference-study.md and .json.

    /usr/bin/python3 pipelines/reference_study.py results/reference --quick results/default

reads the sweep's results (laws.json, the per-run calibrations, torque cohesions, predictions
and run files, the report's PNGs) and the `quick` sweep's laws.json, and writes

- docs/reference-study.json: every fitted constant (value, standard error, points, the runs
  used), the `quick` value beside it and their difference in combined standard errors,
  whether it is resolved (error below the value) and, where not, the runs and CPU time that
  would resolve it; per run the cost and the torque predictions; the replica spreads (E53);
- docs/reference-study/: the report's 12 plots, the dry band against the model and the
  Fenistein-van Hecke law, the torque predictions per run, and the sweep's laws.json;
- docs/reference-study.md: the tables, the plots and what they say, with the numbers.

Nothing here is tuned: every number comes from the files; a missing file is an error.
"""
import argparse
import csv
import glob
import json
import math
import os
import shutil
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import page  # noqa: E402
from wetshear_io import run_digest  # noqa: E402


def fail(msg):
    print(f"reference_study: {msg}", file=sys.stderr)
    sys.exit(1)


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        fail(f"{path}: {e}")


def num(x):
    return x if isinstance(x, (int, float)) and x is not None and math.isfinite(x) else None


def short(run):
    """results/NAME/runs/RUN.ct.json (or several joined by ' + ') -> RUN (+ RUN ...)."""
    return " + ".join(os.path.basename(p).split(".")[0] for p in run.split(" + "))


def constants(laws):
    """Every fitted constant of a laws.json: {path: {law, relation, value, stderr, n_points, runs}}."""
    out = {}

    def visit(node, path):
        if not isinstance(node, dict):
            return
        if node.get("status") == "fitted":
            base = {"law": node.get("law"), "relation": node.get("relation", node.get("method", "")),
                    "n_points": node.get("n_points"), "runs": [short(r) for r in node.get("runs", [])]}
            if "parameters" in node:
                for p, pv in node["parameters"].items():
                    out[f"{path}/{p}"] = dict(base, parameter=p, value=num(pv.get("value")), stderr=num(pv.get("stderr")))
            elif "value" in node:
                out[path] = dict(base, parameter=path.rsplit("/", 1)[-1], value=num(node["value"]),
                                 stderr=num(node.get("stderr")))
            return
        for k, v in node.items():
            visit(v, f"{path}/{k}" if path else k)

    visit({"mu": laws["mu"], "families": laws["families"], **({"mu_E8": laws["mu_E8"]} if "mu_E8" in laws else {})}, "")
    return out


LAW_ORDER = ["mu", "mu_E8", "c0", "E10", "c0_over_gamma", "E11", "E12", "E13", "E17", "E18", "energy"]


def order_key(path):
    parts = path.split("/")
    fam = parts[1] if parts[0] == "families" else ""
    law = parts[2] if parts[0] == "families" and len(parts) > 2 else parts[0]
    fam_rank = {"": 0, "liquid": 1, "linear:equal-distance": 2, "linear:equal-energy": 3, "dry": 4}.get(fam, 5)
    return (LAW_ORDER.index(law) if law in LAW_ORDER else 99, fam_rank, path)


def label(path, law=None):
    parts = path.split("/")
    if parts[0] == "mu_E8":
        return "μ (E8, macroscopic)"
    if parts[0] == "mu":
        return "μ_T (E58, the dry runs' torque)" if law == "E58" else "μ (E8, macroscopic)"
    fam, rest = parts[1], parts[2:]
    return f"{fam}: " + " / ".join(rest)


def run_table(ref, manifest):
    rows = []
    for r in manifest["runs"]:
        base = f"{ref}/runs/{r['name']}"
        cal, ct, pred = load(f"{base}.calib.json"), load(f"{base}.ct.json"), load(f"{base}.pred.json")
        # the run's digest (pipelines/run_stats.py): its cost, the study's C_L and the contacts over the
        # fields' averaging window, the bed's height profile
        dg = run_digest(base)
        cpu, wall, rate = (dg["cost"][k] for k in ("cpu_time", "wall_time", "particle_steps_per_s"))
        counts, profile = dg["counts_window"], dg["height_profile"]
        p = (pred.get("runs") or [{}])[0]
        rel, pr, me = p.get("relative_difference", {}), p.get("predicted", {}), p.get("measured", {})
        band = pr.get("band", {})
        tc = ct.get("torque_cohesion", {})
        rows.append({
            "run": r["name"], "family": cal["model"]["family"], "gamma_N_m": r["gamma"], "vb_nl": r["vb_nl"],
            "seed": r.get("seed", 1), "cpu_s": cpu, "wall_s": wall, "particle_steps_per_s": rate,
            "mu": cal["yield"]["mu"]["value"], "mu_stderr": num(cal["yield"]["mu"]["stderr"]),
            "c_star": cal["yield"]["c_star"]["value"], "c_star_stderr": num(cal["yield"]["c_star"]["stderr"]),
            "c_T_star": num(tc.get("c_T_star", {}).get("value")), "c_T_star_stderr": num(tc.get("c_T_star", {}).get("stderr")),
            "torque_net_N_m": me.get("torque_net_N_m"), "torque_net_stderr_N_m": me.get("torque_net_stderr_N_m"),
            "torque_outer_N_m": me.get("torque_outer_N_m"),
            "E14_N_m": num(pr.get("torque_E14", {}).get("T", {}).get("value")),
            "band_net_N_m": num(band.get("torque_net", {}).get("value")) if band.get("status") == "solved" else None,
            "band_outer_N_m": num(band.get("torque", {}).get("value")) if band.get("status") == "solved" else None,
            "rel_E14_vs_net": num(rel.get("torque_net_E14")), "rel_band_vs_net": num(rel.get("torque_net_band")),
            "rel_band_vs_outer": num(rel.get("torque_outer_band")), "rel_band_centre": num(rel.get("band_centre")),
            "H_bed_m": cal["geometry"]["H_bed_m"],
            "contacts": counts, "height_profile": profile,
        })
    return rows


def mean_sd(xs):
    xs = [x for x in xs if x is not None]
    if not xs:
        return None, None, 0
    m = sum(xs) / len(xs)
    sd = math.sqrt(sum((x - m) ** 2 for x in xs) / (len(xs) - 1)) if len(xs) > 1 else None
    return m, sd, len(xs)


def fmt(v, s=None, digits=4):
    if v is None:
        return "–"
    if s is None:
        return f"{v:.{digits}g}"
    return f"{v:.{digits}g} ± {s:.2g}"


def band_plot(ref, manifest, outdir):
    """DEM band centre (erf fits) of the dry runs against the model's r_c(z) and E51 at the surface."""
    fig, ax = plt.subplots(figsize=(5.5, 4.5))
    info = []
    for k, r in enumerate([r for r in manifest["runs"] if r["model"] == "dry"]):
        base = f"{ref}/runs/{r['name']}"
        cal, pred = load(f"{base}.calib.json"), load(f"{base}.pred.json")
        hs = [h for h in cal["band"]["heights"] if h.get("erf", {}).get("fitted")]
        ax.errorbar([h["erf"]["centre_m"]["value"] for h in hs], [h["z_m"] for h in hs],
                    xerr=[num(h["erf"]["centre_m"].get("stderr")) or 0 for h in hs], fmt="o", ms=3, capsize=1,
                    color=f"C{k}", label=f"DEM {r['name']} (erf centres, E39)")
        with open(f"{base}.band.csv") as f:
            rows = list(csv.DictReader(f))
        ax.plot([float(x["r_c_m"]) for x in rows], [float(x["z_m"]) for x in rows], "-", color=f"C{k}", lw=1,
                label=f"model r_c(z), {r['name']} (§8)")
        b = pred["runs"][0]["predicted"]["band"]
        fvh = b["fenistein_van_hecke_r"]["value"]
        ax.plot([fvh], [r_h := cal["geometry"]["H_bed_m"]], "*", ms=12, color=f"C{k}", mec="k",
                label=f"Fenistein–van Hecke E51 at H_bed, {r['name']}")
        surf = [h for h in hs if h["z_m"] >= 0.75 * r_h]
        info.append({"run": r["name"], "H_bed_m": r_h, "fvh_r_m": fvh, "model_r_surface_m": b["r_surface"]["value"],
                     "dem_r_top_m": surf[-1]["erf"]["centre_m"]["value"] if surf else None,
                     "dem_z_top_m": surf[-1]["z_m"] if surf else None})
    R_s = load(f"{ref}/laws.json")["geometry"]["R_s_m"]
    ax.axvline(R_s, color="grey", lw=0.8, ls=":", label="R_s (split)")
    ax.set(xlabel="r [m]", ylabel="z [m]", title="dry band centre: DEM, model, E51")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(f"{outdir}/13_band_dry.png", dpi=110)
    plt.close(fig)
    return info


def torque_plot(rows, outdir):
    fig, ax = plt.subplots(figsize=(9, 4))
    xs = list(range(len(rows)))
    for key, lab, mk in (("rel_E14_vs_net", "E14 vs net (E9)", "o"), ("rel_band_vs_net", "2 × band vs net (E50)", "s"),
                         ("rel_band_vs_outer", "band vs outer (E50)", "^")):
        ax.plot([x for x, r in zip(xs, rows) if r[key] is not None], [100 * r[key] for r in rows if r[key] is not None],
                mk, label=lab, ms=4)
    ax.axhline(0, color="k", lw=0.8)
    ax.set_xticks(xs, [r["run"] for r in rows], rotation=90, fontsize=6)
    ax.set(ylabel="(predicted − measured) / measured [%]", title="torque predictions per run")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(f"{outdir}/14_torque_prediction.png", dpi=110)
    plt.close(fig)


def parse_args():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("ref", help="results/reference")
    ap.add_argument("--quick", default="results/default", help="the quick sweep's results (make pipeline)")
    ap.add_argument("--out", default="docs/reference-study", help="folder of the PNGs and laws.json")
    ap.add_argument("--doc", default="docs/reference-study", help="the page: DOC.md (its tables) and DOC.json")
    ap.add_argument("--fill-cpu-s", type=float, default=None,
                    help="CPU seconds of one fill (packings do not record it), for the total")
    ap.add_argument("--previous", default=None, metavar="LABEL=DIR",
                    help="another sweep of this cell (e.g. at other settings): its constants beside these, with the "
                         "difference in combined standard errors")
    ap.add_argument("--settings-check", action="append", default=[], metavar="LABEL=RUN.ct.json",
                    help="a run of the default bridge at other settings (same packing), compared with the sweep's "
                         "liquid_g0.02_v14 (the settings table of the page)")
    return ap.parse_args()


def copy_report(ref, out):
    """The report's PNGs, report.md and the sweep's laws.json into the page's folder."""
    os.makedirs(out, exist_ok=True)
    for png in sorted(glob.glob(f"{ref}/report/*.png")):
        shutil.copy(png, out)
    shutil.copy(f"{ref}/laws.json", f"{out}/laws.json")
    shutil.copy(f"{ref}/report/report.md", f"{out}/report.md")


def sweep_cost(ref, manifest, rows, fill_cpu_s):
    """The sweep's CPU time (runs, fills) and wall time (None where its runs were not all computed
    between the start and the report: a resumed, restored or shared sweep)."""
    cpu_total = sum(r["cpu_s"] for r in rows)
    n_pack = len({r.get("packing", "packing") for r in manifest["runs"]})
    # The sweep's wall time: from started.epoch (if written) or the last generation of sweep.mk (a resumed
    # `make pipeline` writes it again, so write started.epoch to time a sweep across resumes) to the report.
    started = os.path.join(ref, "started.epoch")
    t0 = float(open(started).read()) if os.path.exists(started) else os.path.getmtime(f"{ref}/sweep.mk")
    wall_total = None
    # Only a sweep whose every run file was written after that start has one wall time: runs restored
    # from kept ones, shared from another folder or computed before a resumed make are not in the span.
    in_span = all(os.path.exists(f) and os.path.getmtime(f) >= t0
                  for f in (f"{ref}/runs/{r['run']}.h5" for r in rows))
    if os.path.exists(f"{ref}/report/report.md") and in_span:
        wall_total = os.path.getmtime(f"{ref}/report/report.md") - t0
    return {"runs": len(rows), "packings": n_pack, "cpu_s_runs": cpu_total, "cpu_s_per_run_mean": cpu_total / len(rows),
            "cpu_s_per_run_min": min(r["cpu_s"] for r in rows), "cpu_s_per_run_max": max(r["cpu_s"] for r in rows),
            "cpu_s_fills": (fill_cpu_s or 0.0) * n_pack, "wall_s_sweep": wall_total}


def resolution(c, cpu_mean):
    """Whether constant c is resolved (error below the value) and the runs and CPU time that would
    bring it to 3 standard errors (resolved) or resolve it (not resolved)."""
    v, s = c["value"], c["stderr"]
    c["resolved"] = bool(v is not None and s is not None and abs(v) > s)
    c["significance"] = abs(v) / s if v is not None and s else None
    runs_used = sum(len(r.split(" + ")) for r in c["runs"])
    if c["resolved"] and c["significance"] < 3 and runs_used:
        k = (3.0 / c["significance"]) ** 2  # errors fall as 1/sqrt(runs)
        c["to_3_sigma"] = {"factor": k, "runs": math.ceil(runs_used * k),
                           "cpu_h": math.ceil(runs_used * k) * cpu_mean / 3600.0}
    if not c["resolved"] and v not in (None, 0) and s is not None and c["runs"]:
        k = (s / abs(v)) ** 2  # errors fall as 1/sqrt(runs): k times the runs to bring s to |v|
        c["to_resolve"] = {"factor": k, "runs": math.ceil(runs_used * k),
                           "cpu_h": math.ceil(runs_used * k) * cpu_mean / 3600.0,
                           "rule": "runs used x (stderr/|value|)^2 at the sweep's mean CPU time per run; "
                                   "the point errors include the replica spread (E53)"}


def constants_table(laws, quick, laws_other, manifest, previous, cpu_mean):
    """Every fitted constant with its resolution, the quick sweep's and the previous sweep's value
    beside it, and its value on the other cohesion basis."""
    cs, cq, co = constants(laws), constants(quick), constants(laws_other)
    prev_label, _, prev_dir = (previous or "").partition("=")
    cp = constants(load(f"{prev_dir.rstrip('/')}/laws.json")) if previous else {}
    table = []
    for path in sorted(cs, key=order_key):
        c = dict(cs[path], path=path)
        resolution(c, cpu_mean)
        # E13's torques belong to the cell (E14: T = M (mu P_avg + c), P_avg grows with the bed):
        # the quick cell's l and t are listed, not compared; the previous sweep has this cell.
        compared = compare(c, cq.get(path), comparable=c["law"] != "E13")
        if compared:
            c["quick"] = compared
        compared = compare(c, cp.get(path), comparable=True)
        if compared:
            c["previous"] = dict(compared, label=prev_label)
        o = co.get(path)
        if o:
            c["other_basis"] = {"basis": manifest.get("laws_other", "").replace("laws-", "").replace(".json", ""),
                                "value": o["value"], "stderr": o["stderr"]}
        table.append(c)
    return table


def replica_spreads(laws):
    """Run-to-run spread: the replicas (E53), against the runs' own fit errors."""
    rep = laws.get("replicas", {})
    members = [m for p in rep.get("points", []) for m in p["members"]]
    fit_mean = {q: sum(m[f"{q}_stderr"] for m in members) / len(members) for q in ("mu", "torque")} if members else {}
    key = {"mu": "mu", "torque": "torque_star"}  # the spread's name of each quantity
    return {"replicas": rep, "members_mean_fit_stderr": fit_mean,
            "spread_over_fit_stderr": {q: rep["spread"][key[q]] / fit_mean[q] for q in fit_mean
                                       if rep["spread"].get(key[q])}}


def main():
    a = parse_args()
    ref = a.ref.rstrip("/")
    manifest = load(f"{ref}/manifest.json")
    laws, quick = load(f"{ref}/laws.json"), load(f"{a.quick}/laws.json")
    laws_other = load(f"{ref}/{manifest.get('laws_other', 'laws-yield.json')}")
    copy_report(ref, a.out)
    rows = run_table(ref, manifest)
    cost = sweep_cost(ref, manifest, rows, a.fill_cpu_s)
    table = constants_table(laws, quick, laws_other, manifest, a.previous, cost["cpu_s_per_run_mean"])
    band = band_plot(ref, manifest, a.out)
    torque_plot(rows, a.out)
    pred_stats = {k: mean_sd([r[k] for r in rows]) for k in ("rel_E14_vs_net", "rel_band_vs_net", "rel_band_vs_outer",
                                                            "rel_band_centre")}
    settings = settings_checks(ref, a.settings_check, {
        "mu": pooled_member_sd(laws, "mu"), "c_T": pooled_member_sd(laws, "c_star"),
        "c_star": pooled_member_sd(laws_other if manifest.get("laws_basis") == "torque" else laws, "c_star"),
        "torque_relative": pooled_member_sd(laws, "torque_star", relative=True)})
    doc = {"schema": "wetshear/reference-study/1", "settings_checks": settings, "sweep": manifest["sweep"],
           "scene": manifest["scene"], "laws_basis": manifest.get("laws_basis"), "laws_version": laws.get("version"),
           "units": "* quantities scaled as docs/physics.md §2; torques N m; CPU and wall time s",
           "scales": laws["scales"], "geometry": laws["geometry"], "cost": cost,
           "constants": table, "runs": rows, "spreads": replica_spreads(laws), "torque_prediction": pred_stats,
           "band_dry": band, "solid_fraction": laws["density"]["solid_fraction"]}
    with open(f"{a.doc}.json.partial", "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    os.replace(f"{a.doc}.json.partial", f"{a.doc}.json")
    tables_md(doc, f"{a.doc}.md")
    print(f"reference_study: {len(table)} constants, {len(rows)} runs -> {a.doc}.json, {a.doc}.md (tables), {a.out}/",
          file=sys.stderr)


def compare(c, other, comparable):
    """Another sweep's value of constant c: value, stderr, points, and where comparable the difference
    (other - c) absolute, relative and in units of the two standard errors combined."""
    if not other or other["value"] is None:
        return None
    v, s = c["value"], c["stderr"]
    out = {"value": other["value"], "stderr": other["stderr"], "n_points": other["n_points"], "comparable": comparable}
    if comparable and v is not None and s is not None and other["stderr"] is not None:
        comb = math.hypot(s, other["stderr"])
        out["difference"] = other["value"] - v
        out["difference_in_combined_stderr"] = (other["value"] - v) / comb if comb > 0 else None
        out["relative_difference"] = (other["value"] - v) / abs(v) if v else None
    return out


def pooled_member_sd(laws, key, relative=False):
    """The pooled single-run spread of the replicas' own values (before any move to the macroscopic mu)."""
    ss, dof = 0.0, 0
    for p in laws.get("replicas", {}).get("points", []):
        xs = [m[key] for m in p["members"]]
        mean = sum(xs) / len(xs)
        ss += sum(((x - mean) / (abs(mean) if relative else 1.0)) ** 2 for x in xs)
        dof += len(xs) - 1
    return math.sqrt(ss / dof) if dof else None


def settings_checks(ref, checks, spread):
    """Each LABEL=RUN.ct.json against the sweep's default bridge (same packing): deviations of mu, c*, c_T*,
    T_z/M and the band centre, each run's error the larger of its fit error and the replicas' spread (E53)."""
    out = []
    base_path = f"{ref}/runs/liquid_g0.02_v14.ct.json"
    spread_of = {k: spread.get(k) for k in ("mu", "c_star", "c_T")}

    def quantities(path):
        d = load(path)
        y, t, g = d["yield"], d["torque"], d["geometry"]
        tc = d["torque_cohesion"]["c_T_star"]
        hs = [h for h in d["band"]["heights"] if h.get("erf", {}).get("fitted")
              and 0.25 * g["H_m"] <= h["z_m"] <= 0.75 * g["H_m"]]
        centre = sum(h["erf"]["centre_m"]["value"] for h in hs) / len(hs) / g["R_s_m"] if hs else None
        return {"mu": (y["mu"]["value"], y["mu"]["stderr"]), "c_star": (y["c_star"]["value"], y["c_star"]["stderr"]),
                "c_T": (tc["value"], tc["stderr"]),
                "torque_per_M": (t["mean_N_m"] / g["M_m3"], t["stderr_N_m"] / g["M_m3"]),
                "centre": (centre, None), "inertial": d["band"].get("inertial_number", {}).get("median")}
    base = quantities(base_path)
    for item in checks:
        lab, _, path = item.partition("=")
        q = quantities(path)
        row = {"label": lab, "run": path, "inertial": q["inertial"], "reference_inertial": base["inertial"],
               "deviation": {}}
        for k in ("mu", "c_star", "c_T", "torque_per_M", "centre"):
            (x, sx), (x0, s0) = q[k], base[k]
            if x is None or x0 is None:
                continue
            sp = spread_of.get(k)
            if k == "torque_per_M" and spread.get("torque_relative"):
                sp = spread["torque_relative"] * abs(x0)
            ex = max(sx or 0.0, sp or 0.0)
            e0 = max(s0 or 0.0, sp or 0.0)
            row["deviation"][k] = {"value": x, "reference": x0, "relative": (x - x0) / abs(x0),
                                   "stderr": math.hypot(ex, e0) / abs(x0) if (ex or e0) else None}
        out.append(row)
    return out


def tables_md(doc, path):
    """The generated tables of docs/reference-study.md, between its markers (the prose around them is written
    by hand from these numbers)."""
    prev = next((c["previous"]["label"] for c in doc["constants"] if "previous" in c), None)
    t = ["| constant | law | value ± stderr | points | resolved | `quick` value ± stderr | quick − ref [σ] | "
         + (f"{prev} value ± stderr | {prev} − ref [σ] | " if prev else "") + "other basis |",
         "| --- | --- | --- | --- | --- | --- | --- | " + ("--- | --- | " if prev else "") + "--- |"]
    for c in doc["constants"]:
        q = c.get("quick", {})
        d = q.get("difference_in_combined_stderr")
        z = c.get("significance")
        if "to_3_sigma" in c:
            res = f"yes, {z:.1f}σ (3σ: ~{c['to_3_sigma']['runs']} runs, {c['to_3_sigma']['cpu_h']:.2g} CPU h)"
        else:
            res = f"yes, {z:.1f}σ" if c["resolved"] else None
        res = res if c["resolved"] else (f"no: ~{c['to_resolve']['runs']} runs, {c['to_resolve']['cpu_h']:.2g} CPU h"
                                           if "to_resolve" in c else "no")
        o = c.get("other_basis", {})
        diff = "other cell" if q and not q.get("comparable", True) else ("–" if d is None else f"{d:+.1f}")
        p = c.get("previous", {})
        dp = p.get("difference_in_combined_stderr")
        prev_cells = (f"{fmt(p.get('value'), p.get('stderr'))} | {'–' if dp is None else f'{dp:+.1f}'} | "
                      if prev else "")
        t.append(f"| {label(c['path'], c['law'])} | {c['law']} | {fmt(c['value'], c['stderr'])} | {c['n_points']} | {res} | "
                 f"{fmt(q.get('value'), q.get('stderr'))} | {diff} | {prev_cells}"
                 f"{fmt(o.get('value'), o.get('stderr'))} |")
    r = ["| run | seed | μ | c* (E8) | c_T* (E52) | T_net [N m] | E14 | 2×band | band vs outer | CPU s |",
         "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    pct = lambda x: "–" if x is None else f"{100 * x:+.1f} %"  # noqa: E731
    for x in doc["runs"]:
        r.append(f"| {x['run']} | {x['seed']} | {fmt(x['mu'], x['mu_stderr'], 3)} | {fmt(x['c_star'], x['c_star_stderr'], 3)} | "
                 f"{fmt(x['c_T_star'], x['c_T_star_stderr'], 3)} | {fmt(x['torque_net_N_m'], x['torque_net_stderr_N_m'])} | "
                 f"{pct(x['rel_E14_vs_net'])} | {pct(x['rel_band_vs_net'])} | {pct(x['rel_band_vs_outer'])} | "
                 f"{x['cpu_s']:.0f} |")
    st = ["| settings (default bridge, same packing) | I | Δμ % | Δc* % | Δc_T* % | Δ(T_z/M) % | Δ band centre % |",
          "| --- | --- | --- | --- | --- | --- | --- |"]
    for c in doc["settings_checks"]:
        cells = []
        for k in ("mu", "c_star", "c_T", "torque_per_M", "centre"):
            d = c["deviation"].get(k)
            cells.append("–" if d is None else (f"{100 * d['relative']:+.1f}" + (f" ± {100 * d['stderr']:.1f}"
                                                                                 if d["stderr"] else "")))
        st.append(f"| {c['label']} | {c['inertial']:.2g} (ref. {c['reference_inertial']:.2g}) | " + " | ".join(cells) + " |")
    if not os.path.exists(path):
        with open(path, "w") as f:
            f.write("<!-- constants -->\n<!-- /constants -->\n<!-- runs -->\n<!-- /runs -->\n")
    try:
        page.fill_markers(path, {"constants": t, "runs": r, "settings": st}, optional=("settings",))
    except ValueError as e:
        fail(str(e))


if __name__ == "__main__":
    main()
