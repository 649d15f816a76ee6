#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Table and plot of the speed/accuracy study (make accuracy; docs/speed-accuracy.md).

Usage: analyse.py results/accuracy   (reads manifest.json, the points' *.calib.json and run
files; writes table.csv, deviation.png, summary.json and report.md)

Each knob's points are compared with that knob's reference point (its most accurate
setting, the other knobs at base). For a quantity x the deviation is (x - x_ref) / |x_ref|
with the standard error sqrt(e^2 + e_ref^2) / |x_ref| (the runs are independent), e being
the fit's standard error or, for DEM runs, the replicas' run-to-run spread if larger. The
cost of a point is the CPU time of its DEM run (the part up to the window's end for the
re-averaged points) plus, for those, the CPU time of the re-averaging.
"""
import csv
import json
import math
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

TOL = 0.05  # the study's criterion: within 5 % of the accurate run
QUANTITIES = [  # key, label, unit of the absolute value
    ("mu", "mu", "1"),
    ("c_star", "c*", "1"),
    ("c_T", "c_T* (torque, E52)", "1"),  # the cohesion from the torque through the band model
    ("torque", "T_z / M", "Pa"),
    ("mu_T", "torque friction T_z / (M P_avg)", "1"),  # comparable across cell sizes (P_avg ~ H)
    ("centre", "band centre R_c / R_s", "1"),
    ("width", "band width W / d_p", "1"),
]


def est(node):
    if not isinstance(node, dict):
        return math.nan, math.nan
    v, s = node.get("value"), node.get("stderr")
    return (float(v) if isinstance(v, (int, float)) else math.nan,
            float(s) if isinstance(s, (int, float)) else math.nan)


def band_shape(calib):
    """Mean erf centre / R_s and width / d_p over the fitted heights in [H/4, 3H/4]."""
    g, d_p = calib["geometry"], calib["scales"]["d_p_m"]
    H, R_s = g["H_m"], g["R_s_m"]
    cs, ws_ = [], []
    for h in calib["band"]["heights"]:
        e = h.get("erf", {})
        if e.get("fitted") and 0.25 * H <= h["z_m"] <= 0.75 * H:
            cs.append(est(e["centre_m"]))
            ws_.append(est(e["width_m"]))
    if not cs:
        return (math.nan, math.nan), (math.nan, math.nan)

    def mean(xs, scale):
        n = len(xs)
        return (sum(x for x, _ in xs) / n / scale, math.sqrt(sum(s * s for _, s in xs)) / n / scale)
    return mean(cs, R_s), mean(ws_, d_p)


def load_point(out, p, long_cost):
    calib = json.load(open(f"{out}/{p['calib']}"))
    y = calib["yield"]
    tq = calib["torque"]
    M = calib["geometry"]["M_m3"]
    centre, width = band_shape(calib)
    ct_path = f"{out}/{p['calib']}".replace(".calib.json", ".ct.json")
    ct_doc = json.load(open(ct_path)) if os.path.exists(ct_path) else {}
    ct = ct_doc.get("torque_cohesion", {})
    vals = {"mu": est(y["mu"]), "c_star": est(y["c_star"]), "c_T": est(ct.get("c_T_star")),
            "torque": (tq["mean_N_m"] / M, tq["stderr_N_m"] / M), "centre": centre, "width": width}
    P_avg = calib["band"]["P_avg_Pa"]  # E14 with c = 0: the friction the torque alone implies
    vals["mu_T"] = (tq["mean_N_m"] / (M * P_avg), tq["stderr_N_m"] / (M * P_avg))
    if p["kind"] == "dem":
        with h5py.File(f"{out}/{p['file']}", "r") as f:
            cpu = float(f.attrs.get("cpu_time", math.nan))
            n = int(f["parameters"].attrs["n_free"]) + int(f["parameters"].attrs["n_wall"])
    else:
        cpu_long, t_long, n = long_cost
        cg = float(open(f"{out}/{p['cpu_file']}").read())
        cpu = cpu_long * p["window"][1] / t_long + cg
    inertial = calib["band"].get("inertial_number", {}).get("median", math.nan)
    # For c_T* at another mu (E52 to first order, as the laws take it at the macroscopic mu):
    # its slope in mu (star units) and its error from the torque alone.
    sens = ct.get("sensitivity", {})
    c_T = ct.get("c_T_star", {})
    stress = ct_doc["scales"]["stress_Pa"] if ct else math.nan
    move = {"dc_dmu": float(sens.get("dc_dmu_Pa", math.nan)) / stress,
            "stderr_from_torque": float(c_T.get("stderr_from_torque", math.nan))}
    return {"values": vals, "cpu_s": cpu, "particles": n, "inertial": inertial, "move": move,
            "n_yield_points": y.get("n_points", 0)}


def label(p):
    v = p["value"]
    if isinstance(v, list):
        return f"[{v[0]:g}, {v[1]:g}] s"
    return f"{v:g} {p['unit'] if p['unit'] != '1' else ''}".strip()


def load_study(out):
    """The manifest, its points (each with load_point's values and cost) and the knobs in order."""
    man = json.load(open(f"{out}/manifest.json"))
    long_cost = None
    if man.get("long_run"):
        with h5py.File(f"{out}/runs/{man['long_run']}.h5", "r") as f:
            long_cost = (float(f.attrs["cpu_time"]), float(f["parameters"].attrs["time.t_end"]),
                         int(f["parameters"].attrs["n_free"]) + int(f["parameters"].attrs["n_wall"]))
    points = man["points"]
    for p in points:
        p.update(load_point(out, p, long_cost))
    knobs = []
    for p in points:
        if p["knob"] not in knobs:
            knobs.append(p["knob"])
    return man, points, knobs


class Noise:
    """Run-to-run noise: the spread of the replicas (other random packings, same settings).
    A DEM run's error is taken as the larger of its fit's standard error and this spread."""

    def __init__(self, man, points):
        self.base_scale = man["base"].get("geometry.scale")
        self.groups = {}  # replica knob -> its points (same settings, other packings)
        for p in points:
            if p["kind"] == "dem" and p["key"] == "run.seed":
                self.groups.setdefault(p["knob"], []).append(p)
        self.spreads = {}  # replica knob -> {quantity: {...}}
        for k, reps in self.groups.items():
            self.spreads[k] = {"scale": self.cell_scale(reps[0]), "n": len(reps)}
            for q, _, _ in QUANTITIES:
                xs = [p["values"][q][0] for p in reps if math.isfinite(p["values"][q][0])]
                if len(xs) >= 2:
                    m = sum(xs) / len(xs)
                    self.spreads[k][q] = {"sd": math.sqrt(sum((x - m) ** 2 for x in xs) / (len(xs) - 1)), "mean": m,
                                          "fit_stderr_mean": sum(p["values"][q][1] for p in reps) / len(reps)}
        # The spread of a point's own cell size, else that of the base cell (conservative for
        # larger cells, whose pressure range is wider).
        self.base_group = next((k for k, reps in self.groups.items() if not reps[0].get("fixed")), None)

    def cell_scale(self, p):
        if p["key"] == "geometry.scale":
            return float(p["value"])
        return float(p.get("fixed", {}).get("geometry.scale",
                                            self.base_scale if self.base_scale is not None else 1.0))

    def spread_for(self, p):
        for k in self.groups:
            if self.spreads[k]["scale"] == self.cell_scale(p):
                return self.spreads[k]
        return self.spreads.get(self.base_group, {})

    def error(self, p, q):
        se = p["values"][q][1]
        sp = self.spread_for(p) if p["kind"] == "dem" else {}
        return max(se, sp[q]["sd"]) if q in sp else se


def deviations(points, knobs, noise):
    """Each point's deviation from its knob's reference (p["dev"]) and cost ratio; the rows in knob order."""
    rows = []
    for k in knobs:
        pts = [p for p in points if p["knob"] == k]
        ref = next(p for p in pts if p["reference"])
        for p in pts:
            p["dev"] = {}
            for q, _, _ in QUANTITIES:
                x, x0 = p["values"][q][0], ref["values"][q][0]
                s, s0 = noise.error(p, q), noise.error(ref, q)
                if p is ref:
                    p["dev"][q] = (0.0, 0.0)
                else:
                    p["dev"][q] = ((x - x0) / abs(x0), math.sqrt(s * s + s0 * s0) / abs(x0))
            p["cost_ratio"] = p["cpu_s"] / ref["cpu_s"]
            rows.append(p)
    return rows


def write_table(out, rows):
    """table.csv: every number, with units in the header."""
    with open(f"{out}/table.csv.partial", "w", newline="") as f:
        w = csv.writer(f)
        head = ["knob", "value", "unit", "reference", "base", "particles", "cpu_s", "cost_ratio", "inertial_number"]
        for q, _, unit in QUANTITIES:
            head += [f"{q}[{unit}]", f"{q}_stderr[{unit}]", f"{q}_dev", f"{q}_dev_stderr"]
        w.writerow(head)
        for p in rows:
            line = [p["knob"], label(p), p["unit"], p["reference"], p["base"], p["particles"], f"{p['cpu_s']:.1f}",
                    f"{p['cost_ratio']:.4g}", f"{p['inertial']:.3g}"]
            for q, _, _ in QUANTITIES:
                x, s = p["values"][q]
                d, ds = p["dev"][q]
                line += [f"{x:.6g}", f"{s:.3g}", f"{d:.4g}", f"{ds:.3g}"]
            w.writerow(line)
    os.replace(f"{out}/table.csv.partial", f"{out}/table.csv")


def knob_points(rows, k):
    """The points of knob k, cheapest first."""
    return sorted((p for p in rows if p["knob"] == k), key=lambda p: p["cpu_s"])


def plot_deviation(out, rows, knobs):
    """deviation.png: deviation against cost, one curve per knob, one panel per quantity."""
    ncol = math.ceil(len(QUANTITIES) / 2)
    fig, axes = plt.subplots(2, ncol, figsize=(5 * ncol, 9.5))
    for ax in list(axes.flat)[len(QUANTITIES):]:
        ax.axis("off")
    markers = "osD^vP*"
    for ax, (q, name, _) in zip(axes.flat, QUANTITIES):
        ax.axhspan(-100 * TOL, 100 * TOL, color="0.9", zorder=0, label="within 5 %")
        for i, k in enumerate(knobs):
            pts = knob_points(rows, k)
            xs = [p["cpu_s"] for p in pts]
            ys = [100 * p["dev"][q][0] for p in pts]
            es = [100 * p["dev"][q][1] for p in pts]
            ax.errorbar(xs, ys, yerr=es, marker=markers[i % len(markers)], capsize=2, label=k)
            for p, x, y in zip(pts, xs, ys):
                if math.isfinite(y):
                    ax.annotate(label(p).replace(" ", ""), (x, y), fontsize=6, xytext=(3, 3),
                                textcoords="offset points")
        ax.set_xscale("log")
        ax.set_xlabel("cost [CPU s]")
        ax.set_ylabel(f"deviation of {name} [%]")
        ax.set_title(name)
        ax.grid(alpha=0.3)
    h, lab = axes.flat[0].get_legend_handles_labels()
    fig.legend(h, lab, loc="lower center", ncol=min(len(lab), 5), fontsize=9)
    fig.suptitle("Speed vs accuracy: deviation from each knob's most accurate run (error bars: 1 standard error)")
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    fig.savefig(f"{out}/deviation.png.partial.png", dpi=110)
    os.replace(f"{out}/deviation.png.partial.png", f"{out}/deviation.png")


def verdict(p, q):
    """Within 5 % of the reference, and whether the comparison resolves 5 %."""
    d, s = p["dev"][q]
    if p["reference"]:
        return "ref"
    if not math.isfinite(d):
        return "n/a"
    # ok only where the measurement can tell: within 5 % and measured to 5 % or better
    if abs(d) <= TOL and s <= TOL:
        return "ok"
    return "off" if abs(d) - 2 * s > TOL else "?"


def pm(p, q):
    d, s = p["dev"][q]
    return "ref" if p["reference"] else f"{100 * d:+.1f} ± {100 * s:.1f}"


def points_md(man, rows):
    """The report's head and its table of every point's deviations and verdicts."""
    md = ["# Speed/accuracy study (generated by pipelines/accuracy/analyse.py)", "",
          f"Scene `{man['scene']}`; base settings (keys the scene leaves at their defaults omitted): "
          f"{json.dumps({k: v for k, v in man['base'].items() if v is not None})}.", "",
          "Deviation from each knob's reference run, in % (± one standard error). Verdict per "
          "quantity: ok = within 5 % with an error of at most 5 %; off = outside 5 % by more than two "
          "standard errors; ? = not resolved (the noise allows both).", "",
          "| knob | value | particles | CPU s | cost / ref | I | mu | c* | c_T* | Δmu % | Δc* % | Δc_T* % | ΔT/M % | "
          "ΔT/(M P_avg) % | Δcentre % | Δwidth % | verdict mu, c*, c_T* |",
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for p in rows:
        mu, mus = p["values"]["mu"]
        c, cs = p["values"]["c_star"]
        ct, cts = p["values"]["c_T"]
        star = " (base)" if p["base"] else ""
        md.append(f"| {p['knob']} | {label(p)}{star} | {p['particles']} | {p['cpu_s']:.0f} | {p['cost_ratio']:.2g} | "
                  f"{p['inertial']:.2g} | {mu:.4f} ± {mus:.4f} | {c:.3f} ± {cs:.3f} | {ct:.3f} ± {cts:.3f} | "
                  f"{pm(p, 'mu')} | {pm(p, 'c_star')} | {pm(p, 'c_T')} | {pm(p, 'torque')} | {pm(p, 'mu_T')} | "
                  f"{pm(p, 'centre')} | {pm(p, 'width')} | "
                  f"{verdict(p, 'mu')}, {verdict(p, 'c_star')}, {verdict(p, 'c_T')} |")
    return md


def spreads_md(spreads):
    """One table of the run-to-run noise per replica group."""
    md = []
    for k, sp in spreads.items():
        md += ["", f"## Run-to-run noise: {k} ({sp['n']} random packings, cell scale {sp['scale']:g})", "",
               "| quantity | mean | spread (sd) | sd / mean | mean fit stderr |", "|---|---|---|---|---|"]
        for q, name, unit in QUANTITIES:
            if q in sp:
                sc = sp[q]
                md.append(f"| {name} [{unit}] | {sc['mean']:.4g} | {sc['sd']:.3g} | "
                          f"{100 * sc['sd'] / abs(sc['mean']):.1f} % | {sc['fit_stderr_mean']:.3g} |")
    if spreads:
        md += ["", "A DEM point's error above is the larger of its fit's standard error and the spread of "
               "the replicas of its cell size (of the base cell where there are none)."]
    return md


def against_accurate_md(man, points, noise, summary):
    """Each replica group's mean against the most accurate run (summary["against_accurate"])."""
    acc_ref = next((p for p in points if p["knob"] == man.get("accurate") and p["reference"]), None)
    if acc_ref is None or not noise.spreads:
        return []
    md = ["", f"## Each replica group's mean against the most accurate run ({acc_ref['knob']} = "
          f"{label(acc_ref)})", "",
          "Error: the group's spread over sqrt(n) and the accurate run's fit error, in quadrature "
          "(a single run's real error can exceed its fit error: compare the spreads above with the "
          "mean fit errors).", "",
          "| group | n | CPU s per run | " + " | ".join(f"Δ{name} %" for _, name, _ in QUANTITIES) + " |",
          "|---|---|---|" + "---|" * len(QUANTITIES)]
    summary["against_accurate"] = {}
    for k, sp in noise.spreads.items():
        reps = noise.groups[k]
        cells, entry = [], {}
        for q, _, _ in QUANTITIES:
            x0, s0 = acc_ref["values"][q]
            if q not in sp or not math.isfinite(x0):
                cells.append("n/a")
                continue
            d = (sp[q]["mean"] - x0) / abs(x0)
            e = math.hypot(sp[q]["sd"] / math.sqrt(sp["n"]), s0) / abs(x0)
            cells.append(f"{100 * d:+.1f} ± {100 * e:.1f}")
            entry[q] = [d, e]
        cpu = sum(p["cpu_s"] for p in reps) / len(reps)
        md.append(f"| {k} | {sp['n']} | {cpu:.0f} | " + " | ".join(cells) + " |")
        summary["against_accurate"][k] = {"n": sp["n"], "cpu_s_per_run": cpu, "deviation": entry}
    return md


def cohesion_cost_md(noise, summary):
    """The cost of the cohesion to 10 % on each basis (summary["cohesion_to_10pc"]): a single run's
    error is the larger of its fit error and its group's replica spread; n runs bring it down by
    sqrt(n), so 10 % of |c| takes n = (error / (0.1 |c|))^2 runs of the group's CPU time."""
    md = ["", "## Cost of the cohesion to 10 %, per basis", "",
          "A single run's error: the larger of its mean fit error and the replicas' spread; runs needed "
          "for 10 % of the group's mean cohesion: (error / 0.1 |c|)², at the group's CPU time per run.", "",
          "| group | n | CPU s per run | basis | mean | single-run error | runs for 10 % | CPU h for 10 % |",
          "|---|---|---|---|---|---|---|---|"]
    summary["cohesion_to_10pc"] = {}
    for k, sp in noise.spreads.items():
        cpu = sum(p["cpu_s"] for p in noise.groups[k]) / len(noise.groups[k])
        # c_T* of every replica moved to the group's mean mu, as the laws move each point to the
        # macroscopic mu (docs/physics.md E53): the spread that remains is the torque's.
        reps = [p for p in noise.groups[k] if all(math.isfinite(x) for x in
                                                  (p["values"]["c_T"][0], p["values"]["mu"][0], p["move"]["dc_dmu"]))]
        if len(reps) >= 2 and "mu" in sp:
            moved = [p["values"]["c_T"][0] + p["move"]["dc_dmu"] * (sp["mu"]["mean"] - p["values"]["mu"][0])
                     for p in reps]
            m = sum(moved) / len(moved)
            sp["c_T_at_mu"] = {"mean": m, "sd": math.sqrt(sum((x - m) ** 2 for x in moved) / (len(moved) - 1)),
                               "fit_stderr_mean": sum(p["move"]["stderr_from_torque"] for p in reps) / len(reps)}
        for q, name in (("c_star", "yield (c*, E8)"), ("c_T", "torque (c_T*, E52, at each run's mu)"),
                        ("c_T_at_mu", "torque (c_T*, E52, at the group's mean mu, as the laws)")):
            if q not in sp:
                continue
            err = max(sp[q]["sd"], sp[q]["fit_stderr_mean"])
            m = sp[q]["mean"]
            n = (err / (0.1 * abs(m))) ** 2 if m else math.inf
            summary["cohesion_to_10pc"].setdefault(k, {})[q] = {"mean": m, "single_run_error": err, "runs": n,
                                                               "cpu_s": n * cpu}
            md.append(f"| {k} | {sp['n']} | {cpu:.0f} | {name} | {m:.3f} | {err:.3f} | {math.ceil(n)} | "
                      f"{n * cpu / 3600:.2g} |")
    return md


def cheapest(ok):  # the reference itself is within 5 % by definition: say when nothing cheaper is
    if not ok:
        return "no setting"
    return f"{label(ok[0])} (the reference: no cheaper setting resolved)" if ok[0]["reference"] else label(ok[0])


def cheapest_md(rows, knobs, summary):
    """The cheapest setting per knob within 5 % (summary["knobs"])."""
    md = ["", "## Cheapest setting per knob within 5 %", ""]
    for k in knobs:
        pts = knob_points(rows, k)
        ok_mu = [p for p in pts if verdict(p, "mu") in ("ok", "ref")]
        ok_both = [p for p in pts if verdict(p, "mu") in ("ok", "ref") and verdict(p, "c_star") in ("ok", "ref")]
        ok_torque = [p for p in pts if verdict(p, "mu") in ("ok", "ref") and verdict(p, "c_T") in ("ok", "ref")]
        base = next((p for p in pts if p["base"]), None)
        entry = {"cheapest_mu_within_5pc": label(ok_mu[0]) if ok_mu else None,
                 "cheapest_mu_and_c_within_5pc": label(ok_both[0]) if ok_both else None,
                 "cheapest_mu_and_c_T_within_5pc": label(ok_torque[0]) if ok_torque else None,
                 "base": None if base is None else {q: base["dev"][q] for q, _, _ in QUANTITIES},
                 "base_cost_ratio": None if base is None else base["cost_ratio"]}
        summary["knobs"][k] = entry
        line = f"- **{k}**: mu within 5 % from {cheapest(ok_mu)}"
        line += f"; mu and c* within 5 % from {cheapest(ok_both)}"
        line += f"; mu and c_T* within 5 % from {cheapest(ok_torque)}"
        if base is not None and base["reference"]:
            line += "; the base setting is the reference"
        elif base is not None:
            line += (f"; the base setting deviates by {pm(base, 'mu')} % (mu), {pm(base, 'c_star')} % (c*) and "
                     f"{pm(base, 'c_T')} % (c_T*) "
                     f"at {base['cost_ratio']:.2g} of the reference's cost")
        md.append(line + ".")
    return md


def write_replacing(path, text):
    """Write path through path.partial, so that a reader never sees half of it."""
    with open(f"{path}.partial", "w") as f:
        f.write(text)
    os.replace(f"{path}.partial", path)


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "results/accuracy"
    man, points, knobs = load_study(out)
    noise = Noise(man, points)
    rows = deviations(points, knobs, noise)
    write_table(out, rows)
    plot_deviation(out, rows, knobs)
    summary = {"criterion": "|deviation| <= 5 % with a standard error <= 5 %, for mu, c* and c_T*", "knobs": {},
               "replica_spread": noise.spreads}
    md = points_md(man, rows) + spreads_md(noise.spreads)
    md += against_accurate_md(man, points, noise, summary)
    md += cohesion_cost_md(noise, summary)
    md += cheapest_md(rows, knobs, summary)
    write_replacing(f"{out}/summary.json", json.dumps(summary, indent=1))
    md += ["", "![deviation vs cost](deviation.png)", ""]
    write_replacing(f"{out}/report.md", "\n".join(md) + "\n")
    print(f"accuracy: {len(rows)} points of {len(knobs)} knobs -> {out}/report.md, table.csv, deviation.png",
          file=sys.stderr)


if __name__ == "__main__":
    main()
