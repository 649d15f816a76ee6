#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""A sweep's progress, printed by the generated makefile after each DEM run (on the terminal and
in any log of make's output):

    sweep: 3 of 28 runs done (11 %), 312 CPU s spent; ETA 21 min at 104 CPU s per run, 2 at once

Runs done: the manifest's DEM runs (a shear-box point's: one per pressure) whose run file is complete
(wetshear_complete = 1), and the kept runs restored from the sweep's keep folder (their digest's
cost; pipelines/sweep.py); CPU time: their `cpu_time`; ETA: the runs left times the mean CPU time per finished run,
divided by the runs make runs at once (its -j, from MAKEFLAGS; 1 without).

Usage: sweep_progress.py RESULTS"""
import json
import os
import re
import sys

import h5py

from wetshear_io import dem_run_names, run_digest


def parallel_jobs(makeflags):
    """make's -jN from MAKEFLAGS (1 when absent; a bare -j counts as 1)."""
    m = re.search(r"(?:^|\s)-\w*j(\d+)", makeflags or "")
    return max(1, int(m.group(1))) if m else 1


def progress(results, jobs):
    man = json.load(open(os.path.join(results, "manifest.json")))
    names = dem_run_names(man)  # a shear-box point: its box runs, one per pressure
    n, done, cpu = len(names), 0, 0.0
    kept = {r["name"] for r in man["runs"] if r.get("kept")}
    for name in names:
        if name in kept:
            done += 1
            cpu += float(run_digest(os.path.join(results, "runs", name))["cost"].get("cpu_time") or 0.0)
            continue
        try:
            with h5py.File(os.path.join(results, "runs", name + ".h5"), "r") as f:
                if f.attrs.get("wetshear_complete") == 1:
                    done += 1
                    cpu += float(f.attrs.get("cpu_time", 0.0))
        except OSError:
            continue  # not written yet (or being written)
    line = f"sweep: {done} of {n} runs done ({100 * done // max(n, 1)} %), {cpu:.0f} CPU s spent"
    if 0 < done < n:
        per_run = cpu / done
        eta = (n - done) * per_run / min(jobs, n - done)
        when = f"{eta / 60:.0f} min" if eta >= 120 else f"{eta:.0f} s"
        line += f"; ETA {when} at {per_run:.0f} CPU s per run, {min(jobs, n - done)} at once"
    return line


def main():
    if len(sys.argv) != 2:
        print(__doc__.strip().splitlines()[-1], file=sys.stderr)
        return 2
    print(progress(sys.argv[1], parallel_jobs(os.environ.get("MAKEFLAGS", ""))), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
