#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The analysis knobs of one run, one at a time (issue 28, docs/reference-study.md "Offsets").

Given full-cell runs that kept their coarse-graining snapshots (`output.keep_snapshots = true`),
re-coarse-grain each at several kernel widths (`wetshear-dem cg`), then calibrate every width
with the default analysis and with one knob changed at a time: the P* cut of E8, the band
fraction, the stress measure (sqrt(J2) against the shear the split-bottom flow carries) and the
bulk criterion that leaves heights near the walls out of the band. Each calibration is also
inverted through the band model (`wetshear-continuum invert`, E52: the cohesion at which the band
model reproduces the measured torque), and E8's intercept is reported at a fixed mu as well
(physics.md §7.2 after E42). Writes OUT/offsets.json and OUT/offsets.md; existing outputs are
reused while current (`made`: newer than their input, made by the same command and program
version; a sidecar OUT.made records both), so an interrupted study continues.

    offsets.py --bin build/bin --out results/offsets --window 4,10 dry=RUN0.h5 liquid75=RUN1.h5
"""
import argparse
import functools
import json
import math
import os
import subprocess
import sys

import h5py

import page
import run_stats

# One knob at a time against the default analysis (wetshear-calibrate run's defaults).
VARIANTS = [
    ("default", []),
    ("P* > 8", ["--p-min", "8"]),
    ("band 60 %", ["--band-fraction", "0.6"]),
    ("band 90 %", ["--band-fraction", "0.9"]),
    ("tau = shear", ["--stress", "shear"]),
    ("bulk 90 %", ["--bulk-fraction", "0.9"]),
]


class Failed(Exception):
    pass


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode == 2:  # the input cannot give this analysis (e.g. no band points above the P* cut)
        raise Failed(" ".join(r.stderr.split("\n")[1:]).strip() or r.stderr.strip())
    if r.returncode != 0:
        sys.exit(f"offsets: {' '.join(cmd)} failed ({r.returncode}):\n{r.stderr}")
    return r.stdout


def merged(base, args):
    """The base options with the variant's own replacing any of the same name (--opt value pairs)."""
    opts = dict(zip(base[::2], base[1::2]))
    opts.update(zip(args[::2], args[1::2]))
    return [x for kv in opts.items() for x in kv]


def estimate(doc, pointer):
    node = doc
    for k in pointer.strip("/").split("/"):
        node = node[k]
    return node.get("value"), node.get("stderr")


@functools.lru_cache(maxsize=None)
def program_version(program):
    return subprocess.run([program, "--version"], capture_output=True, text=True, check=True).stdout.strip()


def made(out, source, cmd, say=None):
    """Make `out` from `source` with `cmd`, unless an earlier `out` is still current: newer than its
    source, and made by the same command and the same program version (its sidecar OUT.made); a
    stale one (another program build, other options, a newer input) is made again."""
    stamp = {"command": cmd, "version": program_version(cmd[0])}
    side = f"{out}.made"
    try:
        if os.path.getmtime(out) >= os.path.getmtime(source) and json.load(open(side)) == stamp:
            return
    except (OSError, ValueError):
        pass
    if say:
        print(say, flush=True)
    run(cmd)
    with open(side, "w") as f:
        json.dump(stamp, f)


def calibrate(bins, h5, name, args, out_dir):
    calib = os.path.join(out_dir, f"{name}.calib.json")
    made(calib, h5, [f"{bins}/wetshear-calibrate", "run", h5, "--out", calib, "-q", *args])
    ct = os.path.join(out_dir, f"{name}.ct.json")
    made(ct, calib, [f"{bins}/wetshear-continuum", "invert", calib, "--out", ct, "-q"])
    with open(ct) as f:
        return json.load(f)


def row(doc, mu_fixed):
    if "error" in doc:
        return {"error": doc["error"]}
    mu, mu_se = estimate(doc, "/yield/mu")
    c, c_se = estimate(doc, "/yield/c_star")
    cov = doc["yield"].get("covariance") or {}
    c_fix = c_fix_se = None
    if cov and mu_fixed is not None and cov.get("mu_mu"):
        # E8 with mu fixed (physics.md §7.2 after E42): c*(mu0) = c* + (mu - mu0) P_w
        p_w = -cov["mu_c_star"] / cov["mu_mu"]
        c_fix = c + (mu - mu_fixed) * p_w
        var = cov["c_star_c_star"] - cov["mu_c_star"] ** 2 / cov["mu_mu"]
        c_fix_se = math.sqrt(var) if var > 0 else None
    ct, ct_se = estimate(doc, "/torque_cohesion/c_T_star")
    tc = doc["torque_cohesion"]
    # E52's sensitivity dc_T*/dmu (per unit mu, scaled): mu_T = mu - c_T*/s is the friction at which the
    # band model gives this run's torque with c = 0 (for a dry run: the torque's own mu)
    s = tc["sensitivity"]["dc_dmu_Pa"] / doc["scales"]["stress_Pa"]
    se_T = tc["c_T_star"].get("stderr_from_torque")
    return {"mu": mu, "mu_stderr": mu_se, "c_star": c, "c_star_stderr": c_se,
            "c_star_at_mu_fixed": c_fix, "c_star_at_mu_fixed_stderr": c_fix_se,
            "corr_mu_c": cov.get("correlation_mu_c_star"), "c_T_star": ct, "c_T_star_stderr": ct_se,
            "dc_T_dmu": s, "c_T_star_stderr_from_torque": se_T, "mu_T": mu - ct / s,
            "mu_T_stderr": abs(se_T / s) if se_T is not None else None,
            "n_points": doc["yield"]["n_points"], "P_avg_star": doc["band"]["P_avg_star"],
            "torque_star": doc["torque"]["mean_star"], "torque_stderr_star": doc["torque"]["stderr_star"],
            "macro_torque_star": doc["torque"].get("macro_star")}


def c_T_at_mu(r, mu):
    """A row's c_T* moved to the friction mu along E52's sensitivity (E58: mu = the dry runs' mu_T)."""
    return r["c_T_star"] + r["dc_T_dmu"] * (mu - r["mu"])


def pm(v, e, digits=3):
    if v is None:
        return "–"
    if e is None:
        return f"{v:.{digits}f}"
    return f"{v:.{digits}f} ± {e:.{digits}f}"


def table(result, runs, widths, mu_fixed):
    lines = [f"Kernel width w in d_p; c*(mu0) is E8's intercept at mu0 = {mu_fixed:.4g}; c_T* from the band model "
             "(E52) at the run's own mu; mu_T the friction at which the band model gives the run's torque with "
             "c = 0; c_T*(dry mu_T) the run's c_T* at the dry run's mu_T of the same width and analysis. Errors are "
             "each fit's own (1 sigma; mu_T's from the torque alone).", ""]
    head = "| run | analysis | w | mu | c* | c*(mu0) | corr(mu, c*) | c_T* | mu_T | c_T*(dry mu_T) | points |"
    lines += [head, "|" + " --- |" * (head.count("|") - 1)]
    for name in runs:
        for label, _ in VARIANTS:
            for w in widths:
                r = result[name][label].get(f"{w:g}")
                if r is None:
                    continue
                if "error" in r:
                    lines.append(f"| {name} | {label} | {w:g} | not fitted: {r['error']} | | | | | | | |")
                    continue
                lines.append(f"| {name} | {label} | {w:g} | {pm(r['mu'], r['mu_stderr'])} | "
                             f"{pm(r['c_star'], r['c_star_stderr'])} | "
                             f"{pm(r['c_star_at_mu_fixed'], r['c_star_at_mu_fixed_stderr'])} | "
                             f"{r['corr_mu_c']:.3f} | {pm(r['c_T_star'], r['c_T_star_stderr'])} | "
                             f"{pm(r['mu_T'], r['mu_T_stderr'], 4)} | {pm(r.get('c_T_star_at_dry_mu_T'), None)} | "
                             f"{r['n_points']} |")
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--window", required=True, help="averaging window t0,t1 [s] for wetshear-dem cg")
    ap.add_argument("--widths", default="0.25,0.5,0.75,1,1.5", help="kernel widths [d_p]")
    ap.add_argument("--mu-fixed", type=float, default=None,
                    help="mu0 for E8's intercept at a fixed slope (default: the mean mu of the default analysis "
                         "at w = 1 over the runs)")
    ap.add_argument("--calibrate-args", default="", help="options for every `wetshear-calibrate run` "
                    "(e.g. '--p-min 0' for the shallow tiny cell)")
    ap.add_argument("--dry", help="the run (NAME) whose torque calibrates mu_T for the others' c_T*")
    ap.add_argument("--page", help="also put the table between the page's <!-- offsets --> markers")
    ap.add_argument("runs", nargs="+", help="NAME=RUN.h5 (a run file with kept snapshots)")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    widths = [float(w) for w in a.widths.split(",")]
    runs = dict(s.split("=", 1) for s in a.runs)
    base = a.calibrate_args.split()
    docs = {}
    for name, h5 in runs.items():
        for w in widths:
            cg = os.path.join(a.out, f"{name}.w{w:g}.h5")
            made(cg, h5, [f"{a.bin}/wetshear-dem", "cg", h5, "--width", f"{w:g}", "--window", a.window, "--out", cg, "-q"],
                 f"offsets: {name}: coarse-graining at w = {w:g} d_p")
            for label, args in VARIANTS:
                tag = f"{name}.w{w:g}." + label.replace(" ", "").replace("*", "").replace("%", "pc").replace(">", "gt").replace("=", "")
                try:
                    docs[(name, label, w)] = calibrate(a.bin, cg, tag, merged(base, args), a.out)
                except Failed as e:
                    docs[(name, label, w)] = {"error": str(e)}
    mu_fixed = a.mu_fixed
    if mu_fixed is None:
        mus = [docs[(n, "default", 1.0)]["yield"]["mu"]["value"] for n in runs
               if "yield" in docs.get((n, "default", 1.0), {})]
        mu_fixed = sum(mus) / len(mus) if mus else None
    result = {n: {label: {} for label, _ in VARIANTS} for n in runs}
    for (name, label, w), doc in docs.items():
        result[name][label][f"{w:g}"] = row(doc, mu_fixed)
    # The torque basis calibrated against the dry run (--dry NAME): mu_T of the dry run at each width
    # and analysis, and every other run's c_T* moved to it along E52's sensitivity.
    if a.dry:
        if a.dry not in runs:
            sys.exit(f"offsets: --dry {a.dry}: not among the runs ({', '.join(runs)})")
        for label, by_w in result[a.dry].items():
            for wk, rd in by_w.items():
                if "error" in rd:
                    continue
                for name in runs:
                    r = result[name][label].get(wk)
                    if r is None or "error" in r:
                        continue
                    r["c_T_star_at_dry_mu_T"] = c_T_at_mu(r, rd["mu_T"])
    # the runs themselves: contacts and bridges over the window, the bed's height profile
    t0, t1 = (float(x) for x in a.window.split(","))
    run_info = {}
    for name, h5 in runs.items():
        with h5py.File(h5) as f:
            run_info[name] = {"contacts": run_stats.window_counts(f, t0, t1),
                              "height_profile": run_stats.height_profile(f, float(f["parameters"].attrs["d_p"])),
                              "solid_fraction_settled": float(f["parameters"].attrs["solid_fraction_settled"]),
                              "cpu_time_s": float(f.attrs["cpu_time"])}
    out = {"schema": "wetshear/offsets/1", "run_info": run_info, "window_s": a.window, "widths_d_p": widths, "mu_fixed": mu_fixed,
           "runs": runs, "variants": {label: args for label, args in VARIANTS}, "result": result}
    tmp = os.path.join(a.out, f"offsets.json.partial-{os.getpid()}")
    with open(tmp, "w") as f:
        json.dump(out, f, indent=1)
    os.replace(tmp, os.path.join(a.out, "offsets.json"))
    md = table(result, runs, widths, mu_fixed)
    with open(os.path.join(a.out, "offsets.md"), "w") as f:
        f.write(md)
    if a.page:
        page.fill_markers(a.page, {"offsets": md.rstrip("\n").split("\n")})
    print(md)


if __name__ == "__main__":
    main()
