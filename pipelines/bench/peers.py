#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Peer benchmark: wetshear against LAMMPS on one settled bed (docs/performance.md).

LAMMPS (pair gran/hooke/history) settles a bed of the paper wedge's particle count and size
distribution in a cylinder on a floor and writes it (write_data); both programs then
integrate that bed for the same steps with the same contact law, in rounds that alternate
the programs. Writes the ratio table (wetshear / LAMMPS, particle-steps/s and contact
updates/s, min/median/max over the rounds) to OUT/peers.csv and OUT/peers.md, every run to
OUT/peers_runs.csv, and checks that the two agree physically over the timed steps."""
import argparse
import csv
import math
import os
import re
import shutil
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
ap.add_argument("--bin", required=True, help="folder of wetshear-dem")
ap.add_argument("--packing", required=True, help="settled paper packing (for its particle count)")
ap.add_argument("--out", required=True)
ap.add_argument("--lmp", default="lmp")
ap.add_argument("--rounds", type=int, default=3)
ap.add_argument("--steps", type=int, default=2000, help="timed steps per run")
ap.add_argument("--cores", type=int, default=os.cpu_count(), help="'all cores': threads of wetshear, ranks of LAMMPS")
ap.add_argument("--height", type=float, default=0.040, help="bed height aimed at [m] (the paper cell's H)")
ap.add_argument("--overlap-tol", type=float, default=0.01, help="allowed relative difference of the mean overlap")
ap.add_argument("--scalar", action="store_true",
                help="also time wetshear's scalar reference path (--simd scalar) on the dry bed in every round")
ap.add_argument("--ke-tol", type=float, default=0.10, help="allowed relative difference of the kinetic energy")
a = ap.parse_args()
dem = os.path.join(a.bin, "wetshear-dem")
work = os.path.join(a.out, "peers")
os.makedirs(work, exist_ok=True)
env = dict(os.environ, OMP_NUM_THREADS="1", OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")


def keyvals(text):
    return dict(x.split("=", 1) for x in text.split() if "=" in x)


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if r.returncode != 0:
        sys.exit(f"failed ({r.returncode}): {' '.join(cmd)}\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}")
    return r.stdout


# The scene's parameters, from wetshear itself (paper preset): the LAMMPS inputs get the same numbers.
P = {k: float(v) for k, v in keyvals(run([dem, "bench", "--preset", "paper", "--params", "--packing", a.packing])).items()}
N = int(P["particles"])
d0, d1 = P["d_min"], P["d_max"]
v_mean = math.pi / 6 * (d1 ** 4 - d0 ** 4) / (4 * (d1 - d0))  # <d^3> of the uniform distribution
R = math.sqrt(N * v_mean / (0.6 * a.height) / math.pi)  # a bed about `height` high at solid fraction 0.6
# Damping: wetshear's gamma0 is a coefficient in kg/s (E2); gran/hooke/history's gamma_n is
# per unit effective mass (F = -m_eff gamma_n v_n). gamma_n = gamma0 / m_eff of two mean
# particles (m_eff = m(d_p) / 2, the pair t_col and dt are defined on): equal for that pair,
# m_eff / m_eff,mean times wetshear's for others (docs/performance.md).
m_eff = 0.5 * P["mass_mean"]
lmp_law = {"kn": P["k"], "kt": P["kt"], "gn": P["gamma0"] / m_eff, "gt": P["gammat"] / m_eff, "mu": P["mu"],
           "skin": P["skin"], "R": R}


def lammps(script, procs, variables, log):
    cmd = ["mpirun", "-np", str(procs), a.lmp, "-in", os.path.join(HERE, "peers", script), "-log", log, "-screen", "none"]
    for k, v in variables.items():
        cmd += ["-var", k, repr(v) if isinstance(v, float) else str(v)]
    run(cmd)
    return open(log).read()


if shutil.which(a.lmp) is None:
    sys.exit(f"{a.lmp}: LAMMPS not found (make bench-peers installs Debian's lammps package)")
bed = os.path.join(work, "bed.data")
stamp = f"N={N} R={R!r} law={sorted(lmp_law.items())} dt={P['dt']!r} input={open(os.path.join(HERE, 'peers', 'settle.in')).read()}"
if not (os.path.exists(bed) and os.path.exists(bed + ".stamp") and open(bed + ".stamp").read() == stamp):
    spacing = 1.02 * d1
    per_layer = math.pi * (R - 0.5 * d1) ** 2 / spacing ** 2
    zins = (math.ceil(N / per_layer) * 1.3 + 2) * spacing
    dt_settle = 2.5 * P["dt"]  # 0.05 t_col: stable, and only the settling uses it
    fall = math.sqrt(2 * zins / P["g"]) * 3.0  # the fall, and as long again twice to come to rest
    print(f"settling {N} grains with LAMMPS in a cylinder of radius {R * 1e3:.1f} mm ...", flush=True)
    lammps("settle.in", a.cores, dict(lmp_law, N=N, zins=zins, dmin=d0, dmax=d1, rho=P["density"], dt=dt_settle,
                                      seed=4711, drag=10.0 * P["mass_mean"], settle_steps=int(fall / dt_settle),
                                      relax_steps=3000, out=bed + ".partial"), os.path.join(work, "settle.log"))
    os.replace(bed + ".partial", bed)
    open(bed + ".stamp", "w").write(stamp)

loop_re = re.compile(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")


def lammps_run(procs, tag):
    final = os.path.join(work, f"lammps_final_{tag}.data")
    log = lammps("timed.in", procs, dict(lmp_law, bed=bed, dt=P["dt"], steps=a.steps, out=final),
                 os.path.join(work, f"lammps_{tag}.log"))
    m = loop_re.findall(log)[-1]
    seconds, steps, atoms = float(m[0]), int(m[2]), int(m[3])
    neigh = int(re.findall(r"Total # of neighbors = (\d+)", log)[-1])
    builds = int(re.findall(r"Neighbor list builds = (\d+)", log)[-1])
    return {"program": "lammps", "model": "dry", "threads": procs, "particles": atoms, "steps": steps,
            "seconds": seconds, "particle_steps_per_s": atoms * steps / seconds,
            "contact_updates_per_s": neigh * steps / seconds, "pairs_per_particle": neigh / atoms,
            "rebuilds": builds, "final": final}


def wetshear_run(model, threads, simd=None):
    kv = keyvals(run([dem, "bench", "--preset", "paper", "--bed", bed, "--model", model, "--steps", str(a.steps),
                      "--threads", str(threads)] + (["--simd", simd] if simd else [])))
    return {"program": "wetshear" if simd is None else f"wetshear-{simd}", "kernel": kv.get("kernel", "?"),
            "model": model, "threads": threads, "particles": int(kv["particles"]),
            "steps": int(kv["steps"]), "seconds": float(kv["seconds"]),
            "particle_steps_per_s": float(kv["particle_steps_per_s"]),
            "contact_updates_per_s": float(kv["contact_updates_per_s"]),
            "pairs_per_particle": float(kv["pairs_per_particle"]), "rebuilds": int(kv["rebuilds"]),
            "ke_end": float(kv["ke_end"]), "overlap_end": float(kv["mean_overlap_end"]),
            "ke_start": float(kv["ke_start"]), "overlap_start": float(kv["mean_overlap_start"])}


threads = sorted({1, a.cores})
runs = []
for rnd in range(a.rounds):
    jobs = []
    for t in threads:
        pair = [("wetshear", "dry", t), ("lammps", "dry", t)]
        jobs += pair if rnd % 2 == 0 else pair[::-1]  # alternate which program goes first
        jobs += [("wetshear", "liquid", t), ("wetshear", "linear", t)]
        if a.scalar:
            jobs.append(("wetshear-scalar", "dry", t))
    for prog, model, t in jobs:
        if prog == "lammps":
            r = lammps_run(t, f"np{t}")
        else:
            r = wetshear_run(model, t, "scalar" if prog == "wetshear-scalar" else None)
        r["round"] = rnd + 1
        runs.append(r)
        print(f"round {rnd + 1}/{a.rounds}  {prog:15s} {model:6s} {t} {'rank(s)  ' if prog == 'lammps' else 'thread(s)'}: "
              f"{r['particle_steps_per_s']:.3g} particle-steps/s, {r['contact_updates_per_s']:.3g} contact updates/s, "
              f"{r['pairs_per_particle']:.2f} pairs/particle, {r['rebuilds']} rebuilds", flush=True)


def pick(prog, model, t, rnd=None):
    return [r for r in runs if (r["program"], r["model"], r["threads"]) == (prog, model, t) and rnd in (None, r["round"])]


def spread(xs):
    return min(xs), statistics.median(xs), max(xs)


rows = []
for t in threads:
    for q in ("particle_steps_per_s", "contact_updates_per_s"):
        ratios = [pick("wetshear", "dry", t, k)[0][q] / pick("lammps", "dry", t, k)[0][q] for k in range(1, a.rounds + 1)]
        rows.append({"quantity": f"wetshear/LAMMPS {q}", "threads": t, **dict(zip(("min", "median", "max"), spread(ratios)))})
    if a.scalar:  # the pair loop's levels against each other and the scalar path against LAMMPS, same rounds
        for num, den, label in (("wetshear", "wetshear-scalar", "wetshear default/scalar path"),
                                ("wetshear-scalar", "lammps", "wetshear scalar path/LAMMPS")):
            ratios = [pick(num, "dry", t, k)[0]["particle_steps_per_s"] / pick(den, "dry", t, k)[0]["particle_steps_per_s"]
                      for k in range(1, a.rounds + 1)]
            rows.append({"quantity": f"{label} particle_steps_per_s", "threads": t,
                         **dict(zip(("min", "median", "max"), spread(ratios)))})
    for model in ("liquid", "linear"):  # cost of adhesion on the same bed, same rounds
        ratios = [pick("wetshear", "dry", t, k)[0]["particle_steps_per_s"] /
                  pick("wetshear", model, t, k)[0]["particle_steps_per_s"] for k in range(1, a.rounds + 1)]
        rows.append({"quantity": f"wetshear {model}/dry cost", "threads": t, **dict(zip(("min", "median", "max"), spread(ratios)))})
    for prog, model in (("wetshear", "dry"), ("lammps", "dry"), ("wetshear", "liquid")):
        xs = [r["particle_steps_per_s"] for r in pick(prog, model, t)]
        rows.append({"quantity": f"{prog} {model} particle_steps_per_s", "threads": t,
                     **dict(zip(("min", "median", "max"), spread(xs)))})
if a.cores > 1:
    for prog in ("wetshear", "lammps"):
        ratios = [pick(prog, "dry", a.cores, k)[0]["particle_steps_per_s"] / pick(prog, "dry", 1, k)[0]["particle_steps_per_s"]
                  for k in range(1, a.rounds + 1)]
        rows.append({"quantity": f"{prog} speed-up {a.cores} / 1", "threads": a.cores,
                     **dict(zip(("min", "median", "max"), spread(ratios)))})

# Physical agreement over the timed steps: the same bed integrated by both, one rank / one
# thread, compared at the end (LAMMPS's final state read by wetshear's reader, evaluated by
# the same code as wetshear's own).
ws_end = pick("wetshear", "dry", 1, 1)[0]
lmp_kv = keyvals(run([dem, "bench", "--preset", "paper", "--bed", pick("lammps", "dry", 1, 1)[0]["final"],
                      "--model", "dry", "--steps", "0"]))
lmp_ke, lmp_ov = float(lmp_kv["ke_start"]), float(lmp_kv["mean_overlap_start"])
d_ov = abs(ws_end["overlap_end"] / lmp_ov - 1)
d_ke = abs(ws_end["ke_end"] / lmp_ke - 1) if lmp_ke > 0 else math.inf
agree = d_ov <= a.overlap_tol and d_ke <= a.ke_tol
check = (f"agreement after {a.steps} steps (start: kinetic energy {ws_end['ke_start']:.4g} J, mean overlap "
         f"{ws_end['overlap_start']:.4g} m): kinetic energy wetshear {ws_end['ke_end']:.4g} J, LAMMPS {lmp_ke:.4g} J "
         f"({d_ke:.1%}, allowed {a.ke_tol:.0%}); mean overlap wetshear {ws_end['overlap_end']:.5g} m, LAMMPS {lmp_ov:.5g} m "
         f"({d_ov:.2%}, allowed {a.overlap_tol:.0%}): {'PASS' if agree else 'FAIL'}")
rows.append({"quantity": "agreement kinetic energy (relative difference)", "threads": 1, "min": d_ke, "median": d_ke, "max": d_ke})
rows.append({"quantity": "agreement mean overlap (relative difference)", "threads": 1, "min": d_ov, "median": d_ov, "max": d_ov})

keys = ["round", "program", "kernel", "model", "threads", "particles", "steps", "seconds", "particle_steps_per_s",
        "contact_updates_per_s", "pairs_per_particle", "rebuilds"]
with open(os.path.join(a.out, "peers_runs.csv.partial"), "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
    w.writeheader()
    w.writerows(runs)
with open(os.path.join(a.out, "peers.csv.partial"), "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=["quantity", "threads", "min", "median", "max"])
    w.writeheader()
    w.writerows([{k: (f"{v:.4g}" if isinstance(v, float) else v) for k, v in r.items()} for r in rows])
kernel = pick("wetshear", "dry", 1, 1)[0]["kernel"]
lines = [f"Bed: {N} grains, d uniform in [{d0 * 1e3:.3f}, {d1 * 1e3:.3f}] mm, cylinder radius {R * 1e3:.1f} mm, "
         f"{a.steps} steps of {P['dt']:.4g} s, {a.rounds} rounds, {a.cores} cores; wetshear's pair loop: {kernel}.", "",
         "| quantity | threads / ranks | min | median | max |", "| --- | --- | --- | --- | --- |"]
lines += [f"| {r['quantity']} | {r['threads']} | {r['min']:.3g} | {r['median']:.3g} | {r['max']:.3g} |" for r in rows]
lines += ["", check]
open(os.path.join(a.out, "peers.md.partial"), "w").write("\n".join(lines) + "\n")
for name in ("peers_runs.csv", "peers.csv", "peers.md"):
    os.replace(os.path.join(a.out, name + ".partial"), os.path.join(a.out, name))
print("\n" + "\n".join(lines))
print(f"wrote {a.out}/peers.csv, {a.out}/peers_runs.csv, {a.out}/peers.md")
sys.exit(0 if agree else 1)
