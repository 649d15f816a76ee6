#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The report draws the fitted laws, not something near them (issue 20: the E11 plot used
k = ln b as the prefactor, so its curve was negative on a log axis).

1. pipelines/report_laws.curve() against the laws' formulas written out here, on synthetic
   laws whose parameters would give a different curve if taken by position or as logarithms.
2. With RESULTS (a sweep's results folder with a report): every curve in report/curves.json
   against the law of laws.json with the same data, evaluated here from its relation, and the
   provenance in report.md and in the PNG metadata.

Usage: report_curves.py SOURCE_DIR [RESULTS]"""
import glob
import json
import math
import os
import sys

import numpy as np

from checks import check, finish
from report_laws import curve

src = sys.argv[1]


def law(**params):
    return {"status": "fitted", "parameters": {k: {"value": v, "stderr": 0.1} for k, v in sorted(params.items())}}


x = np.array([0.05, 0.3, 1.0, 4.0])
# E11: c* = b gamma*^alpha, with k = ln b. laws.json sorts keys: alpha, b, k; k (last) is not b.
e11 = law(alpha=0.62, k=math.log(0.35), b=0.35)
check(np.allclose(curve(e11, "power", x), 0.35 * x ** 0.62, rtol=1e-14), "E11: y = b x^alpha with b, not k = ln b")
e11_k = law(alpha=0.62, k=math.log(0.35))
check(np.allclose(curve(e11_k, "power", x), 0.35 * x ** 0.62, rtol=1e-14), "E11 without b: b = exp(k)")
check((curve(e11, "power", x) > 0).all(), "E11 curve positive (drawable on a log axis)")
e13 = law(l=2.5, t=-0.7)
check(np.allclose(curve(e13, "line", x), 2.5 * x - 0.7, rtol=1e-14), "E13: T* = l gamma* + t")
e18 = law(h=0.9, g=-1.5)  # keys in the other order than slope, intercept
check(np.allclose(curve(e18, "line", x), -1.5 * x + 0.9, rtol=1e-14), "E18: y = g S_c* + h (g slope, h intercept)")
scaling = law(u=3.0, v=0.25)
check(np.allclose(curve(scaling, "line", x), 3.0 * x + 0.25, rtol=1e-14), "energy scaling: u x + v")
e10 = law(a=1.7)
check(np.allclose(curve(e10, "prop", x), 1.7 * x, rtol=1e-14), "E10: a x")

if len(sys.argv) > 2:
    res = sys.argv[2]
    laws = json.load(open(os.path.join(res, "laws.json")))
    drawn = json.load(open(os.path.join(res, "report", "curves.json")))

    def fitted_laws(node):
        if isinstance(node, dict):
            if node.get("status") == "fitted" and "parameters" in node and "data" in node:
                yield node
            for v in node.values():
                yield from fitted_laws(v)

    def formula(lw, xs):
        """The law from its parameter names, independently of report_laws."""
        p = {k: v["value"] for k, v in lw["parameters"].items()}
        if set(p) >= {"alpha", "b"}:
            return p["b"] * xs ** p["alpha"]
        for s, i in (("l", "t"), ("g", "h"), ("u", "v"), ("q", "r")):
            if s in p and i in p:
                return p[s] * xs + p[i]
        (only,) = p.values()
        return only * xs

    all_laws = list(fitted_laws(laws))
    for other in glob.glob(os.path.join(res, "laws-*.json")):  # the laws on the other cohesion basis
        all_laws += list(fitted_laws(json.load(open(other))))
    compared = 0
    for c in drawn["curves"]:
        def same(a, b):
            return len(a) == len(b) and np.allclose(a, b, rtol=1e-12)
        match = [lw for lw in all_laws if lw.get("relation", "") == c["relation"] and same(lw["data"]["x"], c["data_x"])
                 and same(lw["data"]["y"], c["data_y"])]
        if not match:
            check(False, f"{c['figure']} {c['label']}: no law in laws.json or laws-*.json with the plotted data")
            continue
        xs, ys = np.array(c["x"]), np.array(c["y"])
        check(np.allclose(ys, formula(match[0], xs), rtol=1e-12, atol=1e-14),
              f"{c['figure']} {c['label']} ({c['what']}): drawn curve = fitted law at {len(xs)} x")
        compared += 1
    check(compared >= 1, f"{compared} drawn curves compared with laws.json")
    md = open(os.path.join(res, "report", "report.md")).read()
    check("wetshear " in md.split("\n")[2] and "Reproduce:" in md and "git" in md, "report.md: provenance header")
    from PIL import Image
    pngs = sorted(glob.glob(os.path.join(res, "report", "*.png")))
    meta_ok = [p for p in pngs if Image.open(p).info.get("Software", "").startswith("wetshear ")
               and "sweep" in Image.open(p).info.get("Source", "")]
    check(len(pngs) == 12 and len(meta_ok) == 12, f"provenance in the metadata of {len(meta_ok)} of {len(pngs)} PNGs")
finish("report curves")
