#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The protocol's own knobs in the full cell, one at a time (issue 28, docs/reference-study.md
"The averaging window and the rotation rate").

    protocol.py window --bin build/bin --out DIR --windows 4,10:10,20:20,32:32,80 dry=RUN.h5 liquid75=RUN.h5
        runs that kept their snapshots over a long shear (`output.keep_snapshots = true`): each is
        re-coarse-grained over every window (`wetshear-dem cg`, the default width 1 d_p) and
        calibrated with the default analysis, so that the same run answers for each window.
    protocol.py rate --bin build/bin --out DIR --group "0.025 1/s" dry=A.h5,B.h5 liquid75=C.h5 \\
                     --group "0.01 1/s" dry=D.h5,E.h5 liquid75=F.h5
        runs of one protocol each (their own coarse-graining): per group and run kind the mean over
        the replicas (different packings) with the standard error of that mean from their scatter
        (the fit's own error for one run), and each group's difference from the first in per cent.
    protocol.py walls --bin build/bin --out DIR --group "RSA walls" dry=... --group "shell walls" dry=...
        the same for the wall build (`fill.walls`): a packing and its runs per replica.
    protocol.py bridge --bin build/bin --out DIR --group "E5" dry=... v75=... --group "E59" dry=... v75=...
        the same for the bridge force (`liquid.radius`, pipelines/study/bridge_radius.sh): the
        study sweep's runs beside their E59 twins on the same packing.
    protocol.py timestep --bin build/bin --out DIR --group "0.1 t_col" dry=... --group "0.02 t_col" dry=...
        the same for the time step (pipelines/study/timestep.sh).
    protocol.py packing --out DIR --group "drag 20 1/s" packing=A.h5,B.h5 --group "drag 5 1/s" packing=C.h5
        settled packings of one fill protocol each (pipelines/study/packing.sh): per packing the free
        particles, their mass, the bed height, the solid fraction, the settling time and the
        coordination (run_stats.coordination), the mean over the replicas of each group and each
        group's difference from the first.

Per run: E8's mu and c*, c_T* (E52) at the run's own mu, mu_T (E58: the friction at which the
band model gives the run's torque with c = 0), c_T* at the dry runs' mu_T of the same window or
group (the laws' default torque basis; its error includes the dry mu_T's, which every run of the
group shares), and the net torque T [N m]. Writes DIR/protocol-KIND.json
and DIR/protocol-KIND.md; with --page, the table goes between the page's <!-- protocol-KIND -->
markers. Existing outputs are reused while current (offsets.made: newer than their input, made by
the same command and program version), so an interrupted study continues.
"""
import argparse
import json
import math
import os
import sys

import offsets
import page

PACKING_QUANTITIES = [("n_free", "free particles", 0), ("mass_g", "free mass [g]", 2), ("bed_height_mm", "H_bed [mm]", 3),
                      ("solid_fraction", "solid fraction", 4), ("settle_time_s", "settling [s]", 3),
                      ("Z_mean", "Z", 3), ("rattlers_percent", "Z ≤ 1 [%]", 3)]
QUANTITIES = [("mu", "mu", 4), ("c_star", "c*", 3), ("c_T_star", "c_T* (own mu)", 3), ("mu_T", "mu_T", 4),
              ("c_T_star_at_dry_mu_T", "c_T* (dry mu_T)", 3), ("torque_N_m", "T [N m]", 4)]


def analyse(a, h5, tag):
    """offsets.row() of one run file (its own fields) with the torque in N m."""
    try:
        doc = offsets.calibrate(a.bin, h5, tag, a.calibrate_args.split(), a.out)
    except offsets.Failed as e:
        sys.exit(f"protocol: {h5}: {e}")
    r = offsets.row(doc, None)
    r["torque_N_m"], r["torque_N_m_stderr"] = doc["torque"]["mean_N_m"], doc["torque"]["stderr_N_m"]
    r["c_T_star_at_dry_mu_T_stderr"] = r["c_T_star_stderr_from_torque"]
    return r


def analyse_packing(a, h5, tag):
    """A settled packing's numbers: its fill's attributes and the coordination of its particles."""
    import h5py
    import run_stats
    with h5py.File(h5, "r") as f:
        if run_stats.value(f.attrs.get("kind", "")) != "wetshear settled packing":
            sys.exit(f"protocol: {h5}: not a settled packing (wetshear-dem fill)")
        keys = dict(line.split("=", 1) for line in run_stats.value(f.attrs["packing_keys"]).splitlines() if "=" in line)
        p = f["particles"]
        z = run_stats.coordination(p, float(keys["geometry.phi_deg"]))
        free = p["kind"][:] == 0
        return {"packing": tag, "n_free": int(f.attrs["n_free"]), "mass_g": 1e3 * float(p["mass"][:][free].sum()),
                "bed_height_mm": 1e3 * float(f.attrs["bed_height"]), "solid_fraction": float(f.attrs["solid_fraction"]),
                "settle_time_s": float(f.attrs["settle_time"]), "hit_cap": int(f.attrs["hit_cap"]),
                "cpu_s": float(f.attrs["cpu_time"]), "Z_mean": z["Z_mean"],
                "rattlers_percent": 100 * (z["fraction_Z0"] + z["fraction_Z1"]),
                "contacts_per_free_particle": z["contacts_per_free_particle"], "keys": keys}


def at_dry_mu_t(rows, dry_mu_t, dry_mu_t_se):
    """Each run's c_T* moved to the dry runs' mu_T along E52's sensitivity (E58). The dry mu_T's own
    error moves every run of the group alike: it is kept apart (`..._shared_stderr`, |dc_T*/dmu|
    times it), so that a group's mean carries it once beside the runs' scatter (mean_of)."""
    for r in rows:
        r["c_T_star_at_dry_mu_T"] = offsets.c_T_at_mu(r, dry_mu_t)
        r["c_T_star_at_dry_mu_T_shared_stderr"] = abs(r["dc_T_dmu"]) * dry_mu_t_se


def mean_of(rows, q):
    """Mean over replicas and its standard error: their scatter / sqrt(n), the fit's own for one run;
    with an error all the rows share (the dry reference's, at_dry_mu_t) added in quadrature."""
    v = [r[q] for r in rows if r.get(q) is not None]
    if not v:
        return None, None
    m = sum(v) / len(v)
    if len(v) > 1:
        e = math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1) / len(v))
    else:
        e = rows[0].get(f"{q}_stderr")
    shared = [r[f"{q}_shared_stderr"] for r in rows if r.get(f"{q}_shared_stderr") is not None]
    if shared and e is not None:
        e = math.hypot(e, sum(shared) / len(shared))
    return m, e


def weighted(rows, q):
    """Inverse-variance weighted mean of q (mu_T over the dry runs), Birge-scaled."""
    v = [(r[q], r[f"{q}_stderr"]) for r in rows if r.get(q) is not None and r.get(f"{q}_stderr")]
    w = sum(1 / e ** 2 for _, e in v)
    m = sum(x / e ** 2 for x, e in v) / w
    chi2 = sum(((x - m) / e) ** 2 for x, e in v) / (len(v) - 1) if len(v) > 1 else 1.0
    return m, math.sqrt(max(1.0, chi2) / w)


def pm(v, e, d):
    if v is None:
        return "–"
    return f"{v:.{d}f}" + (f" ± {e:.{d}f}" if e is not None else "")


def spec_runs(specs):
    """NAME=A.h5[,B.h5...] -> {NAME: [A.h5, ...]}."""
    out = {}
    for s in specs:
        if "=" not in s:
            sys.exit(f"protocol: {s!r}: expected NAME=RUN.h5[,RUN.h5...]")
        n, files = s.split("=", 1)
        out[n] = files.split(",")
        for f in out[n]:
            if not os.path.exists(f):
                sys.exit(f"protocol: {n}: {f}: no such run file")
    return out


def table(groups, label, quantities=QUANTITIES):
    """groups: [(group label, {kind: [rows]})]: one line per group and kind, difference from the first."""
    head = f"| {label} | runs | n | " + " | ".join(t for _, t, _ in quantities) + " |"
    lines = [head, "|" + " --- |" * (head.count("|") - 1)]
    base = {}
    for gi, (g, kinds) in enumerate(groups):
        for kind, rows in kinds.items():
            cells = []
            for q, _, d in quantities:
                m, e = mean_of(rows, q)
                cell = pm(m, e, d)
                if gi == 0:
                    base[(kind, q)] = (m, e)
                elif base.get((kind, q), (None,))[0] is not None and m is not None:
                    # the difference from the first group: in per cent of a resolved value, else absolute
                    b, be = base[(kind, q)]
                    err = math.hypot(e or 0, be or 0)
                    if abs(b) > 2 * (be or 0) and b != 0:
                        cell += f" ({100 * (m - b) / abs(b):+.1f} ± {100 * err / abs(b):.1f} %)"
                    else:
                        cell += f" (Δ {m - b:+.{d}f} ± {err:.{d}f})"
                cells.append(cell)
            lines.append(f"| {g} | {kind} | {len(rows)} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def finish(a, kind, out_doc, md):
    path = os.path.join(a.out, f"protocol-{kind}.json")
    tmp = f"{path}.partial-{os.getpid()}"
    with open(tmp, "w") as f:
        json.dump(out_doc, f, indent=1)
    os.replace(tmp, path)
    with open(os.path.join(a.out, f"protocol-{kind}.md"), "w") as f:
        f.write(md)
    if a.page:
        page.fill_markers(a.page, {a.marker or f"protocol-{kind}": md.rstrip("\n").split("\n")})
    print(md)


def window(a):
    runs = {n: fs[0] for n, fs in spec_runs(a.runs).items()}
    groups, doc = [], {"schema": "wetshear/protocol-window/1", "runs": runs, "windows_s": a.windows.split(":"), "result": {}}
    for w in a.windows.split(":"):
        kinds = {}
        for name, h5 in runs.items():
            cg = os.path.join(a.out, f"{name}.t{w.replace(',', '-')}.h5")
            offsets.made(cg, h5, [f"{a.bin}/wetshear-dem", "cg", h5, "--window", w, "--out", cg, "-q"],
                         f"protocol: {name}: coarse-graining over [{w}] s")
            kinds[name] = [analyse(a, cg, f"{name}.t{w.replace(',', '-')}")]
        if "dry" in kinds:
            at_dry_mu_t([r for rs in kinds.values() for r in rs], *weighted(kinds["dry"], "mu_T"))
        groups.append((f"[{w}] s", kinds))
        doc["result"][w] = kinds
    finish(a, "window", doc, table(groups, "window"))


GROUPED = {"rate": "rotation rate", "walls": "wall build", "packing": "fill protocol",
           "bridge": "bridge force (E5, E59)", "timestep": "time step"}  # groups of replicas


def grouped(a):
    """rate, walls, packing: one group per protocol variant, each with its replicas."""
    one, quantities = (analyse_packing, PACKING_QUANTITIES) if a.kind == "packing" else (analyse, QUANTITIES)
    if len(a.group) < 1:
        sys.exit(f"protocol {a.kind}: give at least one --group LABEL NAME=RUNS...")
    groups, doc = [], {"schema": f"wetshear/protocol-{a.kind}/1", "result": {}}
    for g in a.group:
        label, specs = g[0], spec_runs(g[1:])
        kinds = {}
        for name, files in specs.items():
            kinds[name] = [one(a, h5, os.path.basename(h5)[:-3]) for h5 in files]
        if "dry" in kinds:
            at_dry_mu_t([r for rs in kinds.values() for r in rs], *weighted(kinds["dry"], "mu_T"))
        groups.append((label, kinds))
        doc["result"][label] = {"runs": specs, "rows": kinds}
    finish(a, a.kind, doc, table(groups, GROUPED[a.kind], quantities))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="kind", required=True)
    for name in ("window", *GROUPED):
        p = sub.add_parser(name)
        p.add_argument("--bin", required=name != "packing", help="the wetshear programs (not needed by packing)")
        p.add_argument("--out", required=True)
        p.add_argument("--page", help="put the table between the page's <!-- protocol-KIND --> markers")
        p.add_argument("--marker", help="the page's markers instead of protocol-KIND")
        p.add_argument("--calibrate-args", default="", help="options for every `wetshear-calibrate run` "
                       "(e.g. '--p-min 0' for the shallow tiny cell)")
    sub.choices["window"].add_argument("--windows", required=True, help="t0,t1[:t0,t1...] [s]")
    sub.choices["window"].add_argument("runs", nargs="+", help="NAME=RUN.h5 (kept snapshots)")
    for name in GROUPED:
        sub.choices[name].add_argument("--group", nargs="+", action="append", required=True,
                                       metavar="LABEL NAME=RUNS", help="a label, then NAME=A.h5,B.h5 ...")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    (window if a.kind == "window" else grouped)(a)


if __name__ == "__main__":
    main()
