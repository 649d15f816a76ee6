#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The report reads at a glance (issue 33): pipelines/report.py renders every figure from a
sweep's results (the tiny sweep of pipeline_smoke_tiny) into a scratch folder, as PNG at print
resolution and SVG, and report.md states what laws.json holds: every fitted law with its value,
χ²_red and Birge factor (computed here from the residuals), the resolved table with μ, k, g, h,
u, v, β on both cohesion bases, the not-selected groups in one line, T* with its unit in N m.

Usage: report_figures.py SOURCE_DIR RESULTS SCRATCH"""
import glob
import json
import math
import os
import sys
import xml.etree.ElementTree as ET

import report
from checks import check, finish, fresh

src, res, scratch = sys.argv[1], sys.argv[2], sys.argv[3]

# 1. The fit quality, from the residuals where calibrate does not write it.
chi2, birge = report.fit_quality({"residual": {"rss": 6.0, "dof": 3, "rms": 1.0}})
check(chi2 == 2.0 and abs(birge - math.sqrt(2.0)) < 1e-15, f"χ²_red = rss/dof = 2, Birge √2 ({chi2}, {birge})")
chi2, birge = report.fit_quality({"residual": {"rss": 1.0, "dof": 4}})
check(chi2 == 0.25 and birge == 1.0, "χ²_red 0.25: Birge factor 1 (never below)")
chi2, birge = report.fit_quality({"residual": {"rss": 6.0, "dof": 3, "chi2_red": 5.0, "birge": 7.0}})
check((chi2, birge) == (5.0, 7.0), "residual.chi2_red and .birge are taken where laws.json has them")
chi2, birge = report.fit_quality({"chi2_red": 9.0, "value": 0.2})
check((chi2, birge) == (9.0, 3.0), "a weighted mean's chi2_red: Birge 3")
check(math.isnan(report.fit_quality({"residual": {"rss": 0.0, "dof": 0}})[0]), "no degree of freedom: χ²_red undefined")
check(report.left_out_reason({"left_out": [{"reason": "gamma = 0.01 N/m not = 0.02 N/m"},
                                           {"reason": "gamma = 0.04 N/m not = 0.02 N/m"}]}) == "γ ≠ 0.02 N/m",
      "left-out runs: one reason, γ ≠ 0.02 N/m")
check(report.resolved(0.099, 0.084, 5) is False and report.resolved(2.69, 0.27, 5) is True
      and report.resolved(2.69, 0.27, 3) is False, "resolved: |v| > 3 σ from >= 4 points (h = 0.099 ± 0.084 is not)")

# 2. The not-selected groups in one line, not one row each.
ns = {"status": "not selected", "reason": "the selection leaves out every run of this group"}
doc = {"mu": {"status": "fitted", "value": 0.2, "stderr": 0.01, "n_points": 4, "chi2_red": 1.5},
       "families": {"liquid": {"E10": {"gamma=0.01": dict(ns), "gamma=0.03": dict(ns)},
                               "E11": {"S_c_star=0": dict(ns, vb_nl=0.0), "S_c_star=0.2": dict(ns, vb_nl=75.0)}}}}
line = report.not_selected_line(report.law_entries(doc))
check(line is not None and line.endswith("a (E10) at γ = 0.01, 0.03 N/m; α, k, b (E11) at V_b = 0, 75 nl."),
      f"not-selected groups in one line: {line}")
md = report.constants_table(report.SimpleNamespace(sc={"torque_N_m": 1.0}), report.law_entries(doc))
check([m.split(" |")[0] for m in md if m.startswith("| ") and not m.startswith(("| ---", "| constant"))] == ["| μ (E8, macroscopic friction)"],
      "a table of the selected laws only (μ; the E10, E11 groups are not selected)")

# A law whose data include the dry run (x = γ* = 0, E13): drawn apart, labelled, still in the fit.
fig, ax = report.plt.subplots()
F = report.Figures(scratch, {})
e13 = {"status": "fitted", "relation": "T_z* = l gamma* + t", "n_points": 3, "residual": {"rss": 2.0, "dof": 1},
       "parameters": {"l": {"value": 2.0, "stderr": 0.1}, "t": {"value": 5.0, "stderr": 0.1}},
       "data": {"x": [0.0, 0.4, 1.2], "y": [5.0, 5.8, 7.4], "sigma": [0.1, 0.1, 0.1]}}
report.law_plot(F, ax, e13, "line", "V_b = 14 nl", "E13", zero_label="γ* = 0: dry run")
texts = [t.get_text() for t in ax.get_legend().get_texts()]
check("γ* = 0: dry run" in texts and any("V_b = 14 nl: l = 2 ± 0.1, t = 5 ± 0.1; χ²_red 2; NOT resolved" in t
                                          for t in texts), f"E13: the dry run marked apart, the fit labelled: {texts}")
report.plt.close(fig)

# A tall grid (figure 02 of a 28-run sweep): its panel titles stay below the figure's title.
fresh(scratch)
fig, axs = report.plt.subplots(7, 4, figsize=(13.6, 20.7))
for ax in axs.flat:
    ax.set_title("liquid_g0.02_v14\nμ = 0.177 ± 0.019, c* = 0.164 ± 0.038", fontsize=8)
F = report.Figures(scratch, {"wetshear_version": "0", "git": "g", "git_hash": "h", "report_git": "r", "sweep": "s",
                             "date": "d", "command": "c"})
F.save(fig, "grid", "τ* against P* in the shear band with the fit τ* = μ P* + c* (E8)")
check(F.clearance["grid"] > 0, f"a 7 x 4 grid: the panel titles {F.clearance['grid']:.0f} px below the figure's title")

# 3. Every figure rendered from the fixture (the tiny sweep's results) into the scratch folder.
fresh(scratch)
F = report.main([res, "--report-dir", scratch])
check(len(F.clearance) == 12 and min(F.clearance.values()) > 0,
      f"every figure's panel titles clear of its title: {min(F.clearance.values()):.0f} px at least")
pngs = sorted(os.path.basename(p)[:-4] for p in glob.glob(os.path.join(scratch, "*.png")))
svgs = sorted(os.path.basename(p)[:-4] for p in glob.glob(os.path.join(scratch, "*.svg")))
check(len(pngs) == len(report.FIGURES) == 12 and pngs == svgs, f"12 figures, each PNG and SVG ({len(pngs)}, {len(svgs)})")
from PIL import Image  # noqa: E402
svg_text = {}
for name in svgs:
    dpi = Image.open(os.path.join(scratch, name + ".png")).info.get("dpi", (0, 0))
    check(abs(dpi[0] - 300) < 1, f"{name}.png at print resolution ({dpi[0]:.0f} dpi)")
    root = ET.parse(os.path.join(scratch, name + ".svg")).getroot()
    svg_text[name] = " ".join(t for t in root.itertext())
    check(root.tag.endswith("svg") and "wetshear" in svg_text[name], f"{name}.svg parses, with provenance")
check("approach, then retract" in svg_text["01_force_overlap"], "01: the loops' direction is stated (arrows)")
check("± 1 stderr" in svg_text["03_mu"], "03: the macroscopic μ with its error band")
check("shaded" in svg_text["07_torque_evolution"] and "T_outer − T_inner" in svg_text["07_torque_evolution"],
      "07: the averaging window and which torque")
check("N m" in svg_text["08_E13"], "08: T* with its unit")
check("each run's own" in svg_text["09_E17_E14"], "09: E14 per run named apart from the laws' E14")

laws = json.load(open(os.path.join(res, "laws.json")))
md = open(os.path.join(scratch, "report.md")).read()
lines = md.splitlines()
sc = laws["scales"]
check(abs(sc["torque_N_m"] - sc["f_g_N"] * sc["d_p_m"]) < 1e-12 * sc["torque_N_m"]
      and f"T* = T / (f_g d_p) with f_g d_p = {sc['torque_N_m']:.4g} N m" in md, "report.md: T* = T/(f_g d_p) in N m")
check(" points |" not in md.replace("| points |", "") and "1 points" not in md, "no point counts in a 'basis' column")


# 4. Every fitted law of laws.json in the constants table with its value, χ²_red and Birge factor.
def fitted_laws(node, path=""):
    if isinstance(node, dict):
        if node.get("status") == "fitted":
            yield path, node
            return
        for k, v in node.items():
            yield from fitted_laws(v, f"{path}/{k}")


def quality(law):
    r = law.get("residual")
    c = (r["rss"] / r["dof"] if r.get("dof") else float("nan")) if r else law.get("chi2_red")
    c = float("nan") if c is None else c
    return c, math.sqrt(max(1.0, c)) if c == c else float("nan")


def shown(x, spec):
    return "–" if x != x else format(x, spec)


const = md.split("## Fitted constants")[1].split("## Runs")[0].splitlines()
n_laws = 0
for path, law in fitted_laws(laws):
    n_laws += 1
    c, b = quality(law)
    params = law.get("parameters") or {None: law}
    for name, p in params.items():
        cells = [f"| {p['value']:.5g}", f"| {shown(c, '.3g')} | {shown(b, '.3g')} |"]
        check(any(all(x in ln for x in cells) for ln in const),
              f"laws.json {path} {name or ''}: value {p['value']:.5g}, χ²_red {shown(c, '.3g')}, Birge {shown(b, '.3g')}")
check(n_laws >= 10, f"{n_laws} fitted laws in laws.json checked")

# 5. The resolved table: μ and the liquid laws' k, g, h, u, v, β on each cohesion basis, each
# flagged by |value| / stderr > 3 from >= 4 points.
resol = [ln for ln in md.split("## Which laws are resolved")[1].split("## Torque")[0].splitlines() if ln.startswith("| ")]
other = json.load(open(os.path.join(res, json.load(open(os.path.join(res, "manifest.json")))["laws_other"])))
for doc in (laws, other):
    b = doc["cohesion_basis"]["basis"]
    fam = doc["families"]["liquid"]
    want = [("μ (E8", doc.get("mu_E8", doc["mu"]))] + ([("μ_T (E58", doc["mu"])] if doc["mu"].get("law") == "E58" else [])
    want += [(sym, fam[key]) for sym, key in (("g (E18", "E18"), ("h (E18", "E18"), ("e (E17", "E17"), ("p (E12", "E12"))]
    want += [("u (energy", fam["energy"]["scaling_line"]), ("v (energy", fam["energy"]["scaling_line"]),
             ("β (energy", fam["energy"]["scaling_power"])]
    want += [(s, lw) for lw in fam["E11"].values() for s in ("α (E11", "k = ln b (E11", "b = e^k (E11")]
    for sym, law in want:
        if law.get("status") != "fitted":
            continue
        name = {"μ": None, "μ_T": None, "g": "g", "h": "h", "e": "e", "p": "p", "u": "u", "v": "v", "β": "beta", "α": "alpha",
                "k": "k", "b": "b"}[sym.split(" ")[0]]
        p = law["parameters"][name] if name else law
        ok = abs(p["value"]) > 3 * p["stderr"] and law["n_points"] >= 4
        row = [ln for ln in resol if ln.startswith(f"| {sym}") and f"| {b} | {p['value']:.4g} ±" in ln]
        check(len(row) >= 1 and ("| yes |" in row[0]) == ok,
              f"resolved table, {b} basis: {sym}) {p['value']:.4g} ± {p['stderr']:.2g} → {'yes' if ok else 'no'}")
finish("report figures")
