#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The table of docs/bench/*/wedge.md from the runs pipelines/bench/wedge-levels.sh printed:
per model and thread count, the default level's and the scalar path's particle-steps/s
(median, min-max over the rounds), their ratio taken round by round (each round alternates
the two), and the liquid/dry cost per particle-step. Markdown on standard output.
  wedge_summary.py RUNS.txt [--header TEXT]"""
import argparse
import re
import statistics
import sys
from collections import defaultdict

RATE = re.compile(r"particle_steps_per_s=([0-9.eE+-]+)")


def load(path):
    """{(model, threads, level): {round: rate}}"""
    runs = defaultdict(dict)
    with open(path) as fh:
        for n, line in enumerate(fh, 1):
            words = line.split()
            m = RATE.search(line)
            if len(words) < 5 or m is None:
                sys.exit(f"{path}:{n}: not a wedge-levels.sh line (round model threads level ... particle_steps_per_s=X)")
            runs[(words[1], int(words[2]), words[3])][int(words[0])] = float(m.group(1))
    return runs


def spread(values, fmt):
    return f"{statistics.median(values):{fmt}} ({min(values):{fmt}}-{max(values):{fmt}})"


def paired(a, b):
    """a[r] / b[r] over the rounds both have."""
    return [a[r] / b[r] for r in sorted(a) if r in b]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs")
    ap.add_argument("--header", default="", help="text printed before the table (the machine, the date)")
    a = ap.parse_args()
    runs = load(a.runs)
    levels = sorted({k[2] for k in runs} - {"scalar"})
    if len(levels) != 1 or not any(k[2] == "scalar" for k in runs):
        sys.exit(f"{a.runs}: expected one vector level and the scalar path, found {sorted({k[2] for k in runs})}")
    vec = levels[0]
    if a.header:
        print(a.header + "\n")
    rounds = max(len(v) for v in runs.values())
    print(f"| model | threads | {vec} particle-steps/s, median (min-max) of {rounds} rounds | scalar path | "
          f"{vec}/scalar, median of the rounds (min-max) |")
    print("| --- | --- | --- | --- | --- |")
    models = sorted({k[0] for k in runs}, key=lambda m: (m != "liquid", m))
    threads = sorted({k[1] for k in runs})
    for m in models:
        for t in threads:
            v, s = runs.get((m, t, vec)), runs.get((m, t, "scalar"))
            if not v or not s:
                continue
            print(f"| {m} | {t} | {spread(list(v.values()), '.3g')} | {spread(list(s.values()), '.3g')} | "
                  f"{spread(paired(v, s), '.2f')} |")
    if "liquid" in models and "dry" in models:
        print()
        for t in threads:
            for lvl in (vec, "scalar"):
                liq, dry = runs.get(("liquid", t, lvl)), runs.get(("dry", t, lvl))
                if liq and dry:  # cost per particle-step = 1 / rate
                    print(f"- liquid/dry cost per particle-step, {t} thread(s), {lvl}: "
                          f"{spread(paired(dry, liq), '.2f')}")


if __name__ == "__main__":
    main()
