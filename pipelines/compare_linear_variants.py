#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Linear model (E6): the reference study's constant law against the per-pair size-scaled
variant (linear.size_scaled), each against the liquid bridge it is equivalent to.

Usage: compare_linear_variants.py results/default results/linear-variants [OUT.md]
Reads RUN.ct.json of both sweeps (the constant law's runs are the default sweep's, the
size-scaled ones carry the suffix _ss) and prints a Markdown table: per equivalence and V_b,
the net torque, c* (E8) and c_T* (E52) of the liquid bridge and of both linear variants, and
each variant's distance from the liquid value in combined standard errors. c_T*(mu) is c_T*
at the default sweep's macroscopic mu (laws.json), as the laws on the torque basis use it."""
import glob
import json
import math
import os
import sys

base, variants = sys.argv[1], sys.argv[2]


def load(folder):
    out = {}
    for f in glob.glob(os.path.join(folder, "runs", "*.ct.json")):
        out[os.path.basename(f)[:-len(".ct.json")]] = json.load(open(f))
    return out


runs = {**load(base), **load(variants)}
# c_T* at one common mu (the default sweep's macroscopic mu), to first order as the laws on the
# torque basis take it: each run's own mu scatters far beyond its stated error.
mu_ref = json.load(open(os.path.join(base, "laws.json")))["mu"]["value"]


def q(doc, what):
    if what == "T":
        return doc["torque"]["mean_N_m"], doc["torque"]["stderr_N_m"]
    if what == "c*":
        return doc["yield"]["c_star"]["value"], doc["yield"]["c_star"]["stderr"]
    t = doc["torque_cohesion"]
    dcdmu = t["sensitivity"]["dc_dmu_Pa"] / doc["scales"]["stress_Pa"]
    return (t["c_T_star"]["value"] + dcdmu * (mu_ref - doc["yield"]["mu"]["value"]),
            t["c_T_star"]["stderr_from_torque"])


lines = [f"c_T*(mu) at mu = {mu_ref:.4f}.", "", "| equivalence | V_b [nl] | quantity | liquid | linear, constant (default) | Δ/σ | linear, size scaled | Δ/σ |",
         "| --- | --- | --- | --- | --- | --- | --- | --- |"]
dist = {"constant": [], "scaled": []}
for tag, kind in (("ed", "equal distance"), ("ee", "equal energy")):
    for vb in ("1", "4.2", "14", "75"):
        liq, const, scaled = (runs.get(f"liquid_g0.02_v{vb}"), runs.get(f"linear-{tag}_g0.02_v{vb}"),
                              runs.get(f"linear-{tag}_g0.02_v{vb}_ss"))
        if not (liq and const and scaled):
            continue
        for what, unit in (("T", "N m"), ("c*", ""), ("c_T*(mu)", "")):
            (l, ls), (c, cs), (s, ss) = q(liq, what), q(const, what), q(scaled, what)
            dc, ds = (c - l) / math.hypot(cs, ls), (s - l) / math.hypot(ss, ls)
            if what != "c*":  # c* is too noisy to decide (issue 21); the torque and c_T* decide
                dist["constant"].append(abs(dc))
                dist["scaled"].append(abs(ds))
            fmt = (lambda v, e: f"{v:.5f} ± {e:.5f}") if what == "T" else (lambda v, e: f"{v:.3f} ± {e:.3f}")
            lines.append(f"| {kind} | {vb} | {what}{' [' + unit + ']' if unit else ''} | {fmt(l, ls)} | "
                         f"{fmt(c, cs)} | {dc:+.1f} | {fmt(s, ss)} | {ds:+.1f} |")
for k, v in dist.items():
    if v:
        lines.append("")
        lines.append(f"{k}: mean |Δ|/σ over the T and c_T*(mu) rows: {sum(v) / len(v):.2f} ({len(v)} rows)")
text = "\n".join(lines) + "\n"
if len(sys.argv) > 3:
    tmp = sys.argv[3] + ".partial"
    open(tmp, "w").write(text)
    os.replace(tmp, sys.argv[3])
print(text)
