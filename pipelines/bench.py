#!/usr/bin/python3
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
ap.add_argument("--particle-steps", type=float, default=4e7, help="work per measurement")
a = ap.parse_args()
os.makedirs(a.out, exist_ok=True)
rows = []
# (packing, --replicate, extra --set, particles for sizing the step count, wedge angle)
cases = [(a.narrow_packing, 1, [f"geometry.phi_deg={a.narrow_phi:g}"], 13500 * a.narrow_phi / 30, a.narrow_phi)] \
    if a.narrow_packing else []
cases += [(a.packing, k, [], 13500 * k, 30 * k) for k in (1, 2, 4)]
for packing, replicate, sets, size, phi in cases:
    for model in ("dry", "liquid", "linear"):
        for threads in (1, 2):
            steps = max(200, int(a.particle_steps / size))
            cmd = [f"{a.bin}/wetshear-dem", "bench", "--preset", "paper", "--packing", packing, "--model", model,
                   "--threads", str(threads), "--steps", str(steps), "--replicate", str(replicate)]
            for s in sets:
                cmd += ["--set", s]
            out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout.split()
            kv = dict(x.split("=", 1) for x in out if "=" in x)
            kv["wedge_deg"] = f"{phi:g}"
            rows.append(kv)
            print(f"{int(kv['particles']):6d} particles  {model:6s}  {threads} thread(s): "
                  f"{float(kv['particle_steps_per_s']):.3g} particle-steps/s, "
                  f"{float(kv['contact_updates_per_s']):.3g} contact updates/s, "
                  f"{float(kv['pairs_per_particle']):.2f} pairs/particle", flush=True)
keys = ["wedge_deg", "replicate", "model", "threads", "particles", "free", "steps", "seconds", "rebuilds", "contacts_per_particle",
        "particle_steps_per_s", "contact_updates_per_s", "pairs_per_particle"]
tmp = f"{a.out}/bench.csv.partial"
with open(tmp, "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
    w.writeheader()
    w.writerows(rows)
fig, ax = plt.subplots(figsize=(7, 4.5))
for model in ("dry", "liquid", "linear"):
    for threads, style in ((1, "o-"), (2, "s--")):
        sel = [r for r in rows if r["model"] == model and int(r["threads"]) == threads]
        ax.plot([int(r["particles"]) for r in sel], [float(r["particle_steps_per_s"]) for r in sel], style,
                label=f"{model}, {threads} thread(s)")
ax.axhline(0.16e6, color="k", lw=0.8, ls=":", label="reference code, liquid (0.16e6)")
ax.set(xlabel="particles (free + wall)", ylabel="particle-steps/s", xscale="log", yscale="log",
       title=f"wetshear-dem throughput, sheared paper wedge ({os.cpu_count()} cores)")
ax.legend(fontsize=7)
fig.tight_layout()
fig.savefig(f"{a.out}/bench.png", dpi=110)
os.replace(tmp, f"{a.out}/bench.csv")
print(f"wrote {a.out}/bench.csv and {a.out}/bench.png")
