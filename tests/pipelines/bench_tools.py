# SPDX-License-Identifier: GPL-3.0-or-later
"""ctest bench_tools: pipelines/bench/wedge_summary.py on made-up runs whose medians and paired
ratios are known (a ratio taken from the medians instead of round by round, or the liquid/dry
cost inverted, gives other numbers), and a line that is not wedge-levels.sh's refused by number.
Usage: bench_tools.py SOURCE_DIR SCRATCH"""
import os
import subprocess
import sys

from checks import check, finish, fresh

src, scratch = sys.argv[1], sys.argv[2]
fresh(scratch)
tool = os.path.join(src, "pipelines", "bench", "wedge_summary.py")
# round, model, threads, level, rate: avx2/scalar per round 2, 4, 3 (median 3); the medians'
# ratio would be 8/3 = 2.67. Dry rates 2x the liquid ones on avx2: liquid/dry cost 2.
rates = {1: (8.0, 4.0), 2: (4.0, 1.0), 3: (9.0, 3.0)}
lines = []
for r, (vec, sca) in rates.items():
    for m, f in (("liquid", 1.0), ("dry", 2.0)):
        lines.append(f"{r} {m} 1 avx2 particle_steps_per_s={vec * f:g} contact_updates_per_s=1 pairs_per_particle=4")
        lines.append(f"{r} {m} 1 scalar particle_steps_per_s={sca * f:g} contact_updates_per_s=1 pairs_per_particle=4")
runs = os.path.join(scratch, "runs.txt")
with open(runs, "w") as fh:
    fh.write("\n".join(lines) + "\n")
out = subprocess.run([sys.executable, tool, runs, "--header", "HEADER"], capture_output=True, text=True)
check(out.returncode == 0, f"wedge_summary runs (exit {out.returncode}: {out.stderr.strip()})")
text = out.stdout
check(text.startswith("HEADER\n"), "the header comes first")
check("| liquid | 1 | 8 (4-9) | 3 (1-4) | 3.00 (2.00-4.00) |" in text,
      "liquid row: medians and ranges, the ratio round by round (3.00, not 2.67)")
check("| dry | 1 | 16 (8-18) | 6 (2-8) | 3.00 (2.00-4.00) |" in text, "dry row")
check("- liquid/dry cost per particle-step, 1 thread(s), avx2: 2.00 (2.00-2.00)" in text,
      "liquid/dry cost is dry rate / liquid rate (2.00, not 0.50)")
check(text.index("| liquid |") < text.index("| dry |"), "liquid before dry")
with open(runs, "a") as fh:
    fh.write("4 liquid 1 avx2 no rate here\n")
bad = subprocess.run([sys.executable, tool, runs], capture_output=True, text=True)
check(bad.returncode != 0 and "runs.txt:13:" in bad.stderr, f"a malformed line refused by number ({bad.stderr.strip()})")
finish("bench_tools")
