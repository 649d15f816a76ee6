# SPDX-License-Identifier: GPL-3.0-or-later
"""The curves pipelines/report.py draws for the fitted laws (docs/physics.md §7): one function
per kind of law, with the parameters picked by name, not by position (laws.json sorts its
keys). tests/pipelines/report_curves.py compares them with the laws numerically. And the
laws of a laws.json as table entries, one per parameter, with their fit quality, for
report.md and for pipelines/wetshear_io.py's laws table."""
import math

import numpy as np

# (slope, intercept) of the straight-line laws: E13, E18, the energy scaling line, c_vs_E.
LINE_PARAMETERS = (("l", "t"), ("g", "h"), ("u", "v"), ("q", "r"))


def value(law, name):
    return float(law["parameters"][name]["value"])


def line_parameters(law):
    p = law["parameters"]
    for slope, intercept in LINE_PARAMETERS:
        if slope in p and intercept in p:
            return slope, intercept
    raise KeyError(f"no (slope, intercept) pair among {sorted(p)}")


def power_parameters(law):
    """(exponent, prefactor) of y = prefactor x^exponent: E11 c* = b gamma*^alpha (b = exp(k))."""
    p = law["parameters"]
    exponent = next(n for n in ("alpha", "beta") if n in p)
    if "b" in p:
        return value(law, exponent), value(law, "b")
    if "A" in p:
        return value(law, exponent), value(law, "A")
    return value(law, exponent), math.exp(value(law, "k"))


def curve(law, kind, xs):
    """y of the fitted law `law` (a laws.json object) at xs; kind: prop, line or power."""
    xs = np.asarray(xs, float)
    if kind == "prop":
        (name,) = law["parameters"].keys()
        return value(law, name) * xs
    if kind == "line":
        slope, intercept = line_parameters(law)
        return value(law, slope) * xs + value(law, intercept)
    if kind == "power":
        exponent, prefactor = power_parameters(law)
        return prefactor * xs ** exponent
    raise ValueError(f"unknown kind of law '{kind}'")


FAMILIES = ("liquid", "linear:equal-distance", "linear:equal-energy", "dry")
# Display names of the laws' parameters (laws.json keys), in the order the tables list them.
SYMBOL = {"alpha": "α", "k": "k = ln b", "b": "b = e^k", "beta": "β", "lnA": "ln A", "A": "A = e^(ln A)",
          "mu": "μ", "c_star": "c*", "c0": "c0*", "c0_over_gamma": "c0/γ"}
# The parameters of each law, for the laws laws.json lists without them (not selected, not fitted).
LAW_PARAMETERS = {"E10": ("a",), "E11": ("alpha", "k", "b"), "E12": ("p",), "E13": ("l", "t"), "E17": ("e",),
                  "E18": ("g", "h"), "energy c_vs_E": ("q", "r"), "energy scaling_line": ("u", "v"),
                  "energy scaling_power": ("beta", "lnA", "A")}
PARAM_ORDER = ("a", "p", "e", "g", "h", "l", "t", "alpha", "k", "b", "u", "v", "q", "r", "beta", "lnA", "A")


def val(x, key="value"):
    v = x.get(key) if isinstance(x, dict) else None
    return float("nan") if v is None or isinstance(v, str) else float(v)


def fitted(law):
    return isinstance(law, dict) and law.get("status") == "fitted"


def fit_quality(law):
    """(χ²_red, Birge factor) of a fitted law: residual.chi2_red and residual.birge where
    wetshear-calibrate writes them, else χ²_red = rss/dof of the weighted residuals and the Birge
    factor sqrt(max(1, χ²_red)); a weighted mean's own chi2_red. NaN where the fit has no
    degree of freedom left (as many points as parameters)."""
    res = law.get("residual") if isinstance(law, dict) else None
    chi2 = float("nan")
    if isinstance(res, dict) and res.get("chi2_red") is not None:
        chi2 = float(res["chi2_red"])
    elif isinstance(res, dict) and res.get("dof"):
        chi2 = float(res["rss"]) / float(res["dof"])
    elif isinstance(law, dict) and law.get("chi2_red") is not None:
        chi2 = float(law["chi2_red"])
    if isinstance(res, dict) and res.get("birge") is not None:
        return chi2, float(res["birge"])
    return chi2, (math.sqrt(max(1.0, chi2)) if math.isfinite(chi2) else float("nan"))


def resolved(value, stderr, n):
    """|value| > 3 standard errors from at least 4 points."""
    return bool(stderr and stderr > 0 and abs(value) / stderr > 3 and n >= 4)


def group_label(key, law):
    """'gamma=0.02' -> 'γ = 0.02 N/m'; 'S_c_star=0.128672' -> 'V_b = 14 nl' (the law's vb_nl)."""
    if key.startswith("gamma="):
        return f"γ = {float(key.split('=', 1)[1]):g} N/m"
    if key.startswith("S_c_star=") and isinstance(law, dict) and "vb_nl" in law:
        return f"V_b = {float(law['vb_nl']):g} nl"
    return key


def law_entries(doc, families=FAMILIES):
    """Every law of a laws.json with a row per parameter, as dicts: section, law (the object),
    name (the parameter, or None for a weighted mean's value), symbol, tag (the law), where
    (the group). In the order the report lists them."""
    mu = doc.get("mu", {})
    if mu.get("law") == "E58":  # the torque basis at mu_T of the dry runs: the contract's mu, E8's beside it
        out = [{"section": "macroscopic", "law": mu, "name": None, "symbol": "μ_T", "tag": "E58",
                "where": "contract friction, from the dry runs' torque"},
               {"section": "macroscopic", "law": doc.get("mu_E8", {}), "name": None, "symbol": "μ", "tag": "E8",
                "where": "macroscopic friction"}]
    else:
        out = [{"section": "macroscopic", "law": mu, "name": None, "symbol": "μ", "tag": "E8",
                "where": "macroscopic friction"}]
    coh = doc.get("cohesion", {})
    for key in ("c0_over_gamma", "p"):
        if isinstance(coh.get(key), dict) and "status" in coh[key]:
            out.append({"section": "continuum contract", "law": coh[key], "name": None,
                        "symbol": "c0/γ" if key == "c0_over_gamma" else "p", "tag": coh[key].get("law", ""),
                        "where": ""})
    for fam in families:
        node = doc.get("families", {}).get(fam, {})

        def add(law, tag, where):
            if not isinstance(law, dict) or "status" not in law:
                return
            names = list(law["parameters"]) if "parameters" in law else list(LAW_PARAMETERS.get(tag, [None]))
            names.sort(key=lambda n: PARAM_ORDER.index(n) if n in PARAM_ORDER else 99)
            for n in names:
                sym = SYMBOL.get(n, n) if n else SYMBOL.get(tag, tag)
                out.append({"section": fam, "law": law, "name": n, "symbol": sym,
                            "tag": tag if tag.startswith("energy") else law.get("law", tag), "where": where})

        for key, law in node.items():
            if key == "energy":
                for sub, lw in law.items():
                    if isinstance(lw, dict) and "status" not in lw:
                        for g, l2 in lw.items():
                            add(l2, f"energy {sub}", group_label(g, l2))
                    else:
                        add(lw, f"energy {sub}", "")
            elif isinstance(law, dict) and "status" in law:
                add(law, key, f"the {fam} runs" if key in ("mu", "c_star") else "")  # a weighted mean
            elif isinstance(law, dict):
                for g, lw in law.items():
                    add(lw, key, group_label(g, lw))
    return out


def estimate_of(e):
    """(value, stderr, points) of a table entry."""
    law = e["law"]
    par = law["parameters"][e["name"]] if e["name"] else law
    return val(par), val(par, "stderr"), int(law.get("n_points", len(law.get("runs", []))))


def label_of(e):
    tag = e["tag"]
    if e["symbol"] != tag and tag and tag not in ("c0", "c0_over_gamma"):
        return f"{e['symbol']} ({tag}{', ' + e['where'] if e['where'] else ''})"
    return f"{e['symbol']}{' (' + e['where'] + ')' if e['where'] else ''}"
