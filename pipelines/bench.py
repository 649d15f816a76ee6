#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Run the throughput matrix (model x threads x wedge size) and write CSV, table and plot."""
import argparse
import csv
import os
import subprocess

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ap = argparse.ArgumentParser(description=__doc__)
ap.add_argument("--bin", required=True)
ap.add_argument("--packing", required=True)
ap.add_argument("--out", required=True)
ap.add_argument("--narrow-packing", help="settled packing of a narrow paper wedge (the ~3k-particle case)")
ap.add_argument("--narrow-phi", type=float, default=7.5, help="its wedge angle [deg]")
ap.add_argument("--particle-steps", type=float, default=2e7, help="work per measurement")
ap.add_argument("--repeats", type=int, default=3,
                help="rounds over all cases; each case's median is reported (and its best): the machine's speed drifts")
a = ap.parse_args()
os.makedirs(a.out, exist_ok=True)
rows = []
# (packing, --replicate, extra --set, particles for sizing the step count, wedge angle, settings, models)
MODELS = ("dry", "liquid", "linear")
cases = [(a.narrow_packing, 1, [f"geometry.phi_deg={a.narrow_phi:g}"], 13500 * a.narrow_phi / 30, a.narrow_phi, "paper",
          MODELS)] if a.narrow_packing else []
cases += [(a.packing, k, [], 13500 * k, 30 * k, "paper", MODELS) for k in (1, 2, 4)]
# The settings users run (quick, full-cell presets): f_rot 0.05 and dt 0.05 t_col on the paper
# wedge; particles move ~12 times further per step and the list is rebuilt every ~30 steps.
QUICK = ["drive.f_rot=0.05", "time.dt_over_tcol=0.05"]
cases += [(a.packing, 1, QUICK, 13500, 30, "quick", ("dry", "liquid"))]
# The `reference` preset's own settings (pipelines/scenes/reference.toml: f_rot 0.025, dt 0.1 t_col):
# as far per step as the case above (x2.5 the rate, x2 the step), half the steps per turn.
REFERENCE = ["drive.f_rot=0.025", "time.dt_over_tcol=0.1"]
cases += [(a.packing, 1, REFERENCE, 13500, 30, "reference", ("dry", "liquid"))]
# (threads, mode): the deterministic mode on 1 and 2 threads, the fast mode on 2
configs = [(1, "deterministic"), (2, "deterministic"), (2, "fast")]
jobs = []  # (command, wedge angle, model, threads, mode, settings)
for packing, replicate, sets, size, phi, settings, models in cases:
    for model in models:
        for threads, mode in configs:
            steps = max(200, int(a.particle_steps / size))
            cmd = [f"{a.bin}/wetshear-dem", "bench", "--preset", "paper", "--packing", packing, "--model", model,
                   "--threads", str(threads), "--steps", str(steps), "--replicate", str(replicate)]
            cmd += ["--fast"] if mode == "fast" else []
            for s in sets:
                cmd += ["--set", s]
            jobs.append((cmd, phi, model, threads, mode, settings))
# Rounds over the whole matrix rather than repeats back to back: a slow phase of a shared
# machine (minutes) then spoils one measurement of a case, which the median discards.
runs = [[] for _ in jobs]
for rnd in range(a.repeats):
    for (cmd, phi, model, threads, mode, settings), got in zip(jobs, runs):
        out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout.split()
        kv = dict(x.split("=", 1) for x in out if "=" in x)
        got.append(kv)
        print(f"round {rnd + 1}/{a.repeats}  {int(kv['particles']):6d} particles  {settings:5s} {model:6s}  {threads} thread(s) "
              f"{mode:13s}: {float(kv['particle_steps_per_s']):.3g} particle-steps/s, "
              f"{float(kv['rebuilds_per_1000_steps']):.3g} rebuilds/1000 steps", flush=True)
print("\nmedians:")
for (cmd, phi, model, threads, mode, settings), got in zip(jobs, runs):
    got.sort(key=lambda kv: float(kv["particle_steps_per_s"]))
    kv = dict(got[len(got) // 2])  # the median run
    kv["wedge_deg"] = f"{phi:g}"
    kv["settings"] = settings
    kv["best_particle_steps_per_s"] = got[-1]["particle_steps_per_s"]
    kv["repeats"] = str(len(got))
    rows.append(kv)
    print(f"{int(kv['particles']):6d} particles  {settings:5s} {model:6s}  {threads} thread(s) {mode:13s}: "
          f"{float(kv['particle_steps_per_s']):.3g} particle-steps/s (best {float(kv['best_particle_steps_per_s']):.3g}), "
          f"{float(kv['contact_updates_per_s']):.3g} contact updates/s, "
          f"{float(kv['pairs_per_particle']):.2f} pairs/particle, {float(kv['rebuilds_per_1000_steps']):.3g} rebuilds/1000 "
          f"steps ({float(kv['rebuild_share']):.1%} of the time)", flush=True)
keys = ["settings", "wedge_deg", "replicate", "model", "threads", "mode", "particles", "free", "steps", "seconds", "rebuilds", "rebuilds_per_1000_steps", "rebuild_share", "contacts_per_particle", "seam_pair_fraction",
        "particle_steps_per_s", "best_particle_steps_per_s", "repeats", "contact_updates_per_s", "pairs_per_particle"]
tmp = f"{a.out}/bench.csv.partial"
with open(tmp, "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
    w.writeheader()
    w.writerows(rows)
fig, ax = plt.subplots(figsize=(7, 4.5))
for model, colour in (("dry", "C0"), ("liquid", "C1"), ("linear", "C2")):
    for (threads, mode), style in zip(configs, ("o-", "s--", "^:")):
        sel = [r for r in rows if r["model"] == model and int(r["threads"]) == threads and r["mode"] == mode
               and r["settings"] == "paper"]
        ax.plot([int(r["particles"]) for r in sel], [float(r["particle_steps_per_s"]) for r in sel], style,
                color=colour, label=f"{model}, {threads} thread(s), {mode}")
ax.axhline(0.16e6, color="k", lw=0.8, ls=":", label="reference code, liquid (0.16e6)")
ax.set(xlabel="particles (free + wall)", ylabel="particle-steps/s", xscale="log", yscale="log",
       title=f"wetshear-dem throughput, sheared paper wedge ({os.cpu_count()} cores)")
ax.legend(fontsize=7)
fig.tight_layout()
fig.savefig(f"{a.out}/bench.png", dpi=110)
os.replace(tmp, f"{a.out}/bench.csv")


def rate(model, threads, mode, wedge="30", settings="paper"):
    for r in rows:
        if (r["model"], int(r["threads"]), r["mode"], r["wedge_deg"], r["settings"]) == (model, threads, mode, wedge, settings):
            return float(r["particle_steps_per_s"])
    return float("nan")


# The targets of issue 19 on the 30 degree paper wedge with liquid bridges (medians): 8e6 on one
# thread, 1.4e7 on two, at the paper's and the quick settings; liquid/dry <= 1.2.
for settings in ("paper", "quick", "reference"):
    one = rate("liquid", 1, "deterministic", settings=settings)
    print(f"{settings} settings, 30 deg, liquid: 1 thread {one:.3g} particle-steps/s (target 8e6); 2 threads "
          f"{rate('liquid', 2, 'deterministic', settings=settings):.3g} deterministic, "
          f"{rate('liquid', 2, 'fast', settings=settings):.3g} fast (target 1.4e7); "
          f"liquid/dry cost {rate('dry', 1, 'deterministic', settings=settings) / one:.2f} (target <= 1.2)")
print(f"wrote {a.out}/bench.csv and {a.out}/bench.png")
