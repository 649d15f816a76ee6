#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Our constants beside what the reference study published (issue 28, "Against the study").

    /usr/bin/python3 pipelines/study_compare.py LAWS.json [--label NAME] [--causes FILE] [--out PAGE.md]

reads a sweep's laws.json and pipelines/study/published.toml (the study's values, conditions and
points), and prints (or writes) a Markdown table: the study's value, ours with its standard error,
the difference in per cent and in our standard errors (the study quotes none), whether the
definition and the points are the study's, and the measured cause of a difference beyond 2 sigma
from pipelines/study/causes.toml (or "not measured" where no experiment has settled it yet).
Nothing here is tuned: every number comes from the two files.
"""
import argparse
import json
import math
import os
import sys
import tomllib

import page

HERE = os.path.dirname(os.path.abspath(__file__))


def fail(msg):
    print(f"study_compare: {msg}", file=sys.stderr)
    sys.exit(2)


def resolve(laws, pointer):
    """The law object or parameter at a JSON pointer; S_c_star=VB75 names the group at 75 nl,
    S_c_star=FITTED the first fitted group."""
    parts = pointer.strip("/").split("/")
    if parts[0] == "mu_E8" and "mu_E8" not in laws:  # laws.json before E58: its mu was E8's
        parts[0] = "mu"
    node = laws
    for k in parts:
        if k in ("S_c_star=VB75", "S_c_star=FITTED") and isinstance(node, dict):
            k = next((g for g, v in node.items() if isinstance(v, dict) and v.get("status") == "fitted"
                      and (k.endswith("FITTED") or v.get("vb_nl") == 75)), None)
            if k is None:
                return None
        if not isinstance(node, dict) or k not in node:
            return None
        node = node[k]
    return node


def law_of(laws, pointer):
    """The law object a parameter pointer lies in (the pointer itself for a one-value law)."""
    parts = pointer.strip("/").split("/")
    if "parameters" in parts:
        parts = parts[:parts.index("parameters")]
    return resolve(laws, "/" + "/".join(parts))


def used_points(laws, law):
    """(gamma, V_b) of every run the law used, from mu_by_run (replicas are one point)."""
    # a dry run (gamma = 0) is one point whatever its unused liquid.vb_nl says
    by_run = {r["run"]: (r["gamma_N_m"], r["vb_nl"] if r["gamma_N_m"] > 0 else 0.0) for r in laws.get("mu_by_run", [])}
    pts = set()
    for r in law.get("runs", []):
        if r not in by_run:
            continue
        if by_run[r][0] == 0 and isinstance(law.get("vb_nl"), list):
            # E13 with one t: the dry run is the gamma* = 0 point of every bridge volume of the law
            pts |= {(0, v) for v in law["vb_nl"]}
        else:
            pts.add(by_run[r])
    return pts


def definition(name, laws, law):
    """Whether our law is defined as the study's (and why not)."""
    if name.startswith("e (E17)"):
        d = (law.get("P_avg") or {}).get("definition", "")
        return ("yes", "") if d.startswith("one P_avg") else ("no", "each run's own P_avg (the study: one)")
    if name.startswith("t (E13)"):
        return ("yes", "") if "E13_shared_t" in laws.get("families", {}).get("liquid", {}) else \
            ("no", "t per volume (the study: one t)")
    return ("yes", "")


def points_text(study_pts, ours):
    want = {(g, v) for g in study_pts["gamma"] for v in study_pts["vb_nl"]}
    if not ours:
        return "no (none)"
    missing = sorted(want - ours)
    extra = sorted(ours - want)
    if not missing and not extra:
        return "yes"
    out = f"no: {len(ours & want)} of the study's {len(want)}"
    if extra:
        out += f", {len(extra)} others"
    return out


def rows(laws, published, causes):
    out = []
    for r in published["result"]:
        pointer = r["ours"]
        if resolve(laws, pointer) is None and "fallback" in r:  # an older laws.json: the nearest fit it has
            pointer = r["fallback"]
        node = resolve(laws, pointer)
        law = law_of(laws, pointer)
        row = {"name": r["name"], "study": r["value"], "approx": r.get("approx", False),
               "conditions": r["conditions"], "cause": causes.get(r["name"], "")}
        if node is None or law is None or law.get("status", "fitted") != "fitted" or node.get("value") is None:
            why = (law or {}).get("reason") or (law or {}).get("status") or "this sweep has no such fit"
            row.update(ours=None, stderr=None, status=f"not fitted: {why}", same_definition="–", same_points="–")
            out.append(row)
            continue
        v, se = node["value"], node.get("stderr")
        row.update(ours=v, stderr=se, status="fitted")
        row["diff_pct"] = 100.0 * (v - r["value"]) / abs(r["value"]) if r["value"] != 0 else None
        # a roughly stated value (0.15) stands for an interval (0.145-0.155): the distance from it
        half = float(r.get("approx", 0.0))
        dist = v - r["value"]
        dist = math.copysign(max(0.0, abs(dist) - half), dist)
        row["diff_sigma"] = dist / se if se else None
        row["same_definition"], row["definition_note"] = definition(r["name"], laws, law)
        row["same_points"] = points_text(r["points"], used_points(laws, law))
        res = law.get("residual") or {}
        row["chi2_red"] = res.get("chi2_red", law.get("chi2_red"))
        out.append(row)
    return out


def fmt_num(v, digits=4):
    if v is None:
        return "–"
    return f"{v:.{digits}g}"


def markdown(rs, label):
    lines = [f"| quantity | the study | {label} | difference | same definition | same points | "
             "measured cause (beyond 2 sigma) |", "| --- | --- | --- | --- | --- | --- | --- |"]
    for r in rs:
        study = (f"≈ {fmt_num(r['study'])} (± {r['approx']:g})" if r["approx"] else fmt_num(r["study"]))
        if r["ours"] is None:
            lines.append(f"| {r['name']} | {study} | {r['status']} | – | – | – | {r['cause'] or '–'} |")
            continue
        ours = f"{fmt_num(r['ours'])} ± {fmt_num(r['stderr'], 2)}"
        if r.get("chi2_red") is not None:
            ours += f" (χ²_red {r['chi2_red']:.2g})"
        pct = "–" if r["diff_pct"] is None else f"{r['diff_pct']:+.0f} %"
        sig = "–" if r["diff_sigma"] is None else f"{r['diff_sigma']:+.1f} σ"
        beyond = r["diff_sigma"] is not None and abs(r["diff_sigma"]) > 2.0
        cause = r["cause"] or ("**not measured yet**" if beyond else "")
        d = r["same_definition"] + (f" ({r['definition_note']})" if r.get("definition_note") else "")
        lines.append(f"| {r['name']} | {study} | {ours} | {pct}, {sig} | {d} | {r['same_points']} | {cause} |")
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("laws")
    ap.add_argument("--label", default="ours")
    ap.add_argument("--published", default=os.path.join(HERE, "study", "published.toml"))
    ap.add_argument("--causes", default=os.path.join(HERE, "study", "causes.toml"))
    ap.add_argument("--json", help="also write the rows as JSON")
    ap.add_argument("--out", help="write the table here (default: standard output)")
    ap.add_argument("--page", help="also put the table between the page's <!-- study --> markers")
    a = ap.parse_args()
    try:
        with open(a.laws) as f:
            laws = json.load(f)
        with open(a.published, "rb") as f:
            published = tomllib.load(f)
        causes = {}
        if os.path.exists(a.causes):
            with open(a.causes, "rb") as f:
                causes = {c["name"]: c["cause"] for c in tomllib.load(f).get("cause", [])}
    except (OSError, ValueError) as e:
        fail(str(e))
    rs = rows(laws, published, causes)
    md = markdown(rs, a.label)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rs, f, indent=1, default=lambda x: None if isinstance(x, float) and math.isnan(x) else x)
    if a.page:
        try:
            page.fill_markers(a.page, {"study": md.rstrip("\n").split("\n")})
        except (OSError, ValueError) as e:
            fail(str(e))
    if a.out:
        with open(a.out, "w") as f:
            f.write(md)
    elif not a.page:
        sys.stdout.write(md)


if __name__ == "__main__":
    main()
