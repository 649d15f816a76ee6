#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The part of `make test-slurm` that needs no cluster (in `make test`; the full test takes ~3
minutes and root, docs/cluster.md): the Slurm launcher's DRY=1 listing of the tiny sweep (one
job per fill and run: 7) and the report comparison of test_slurm.py, which ignores exactly the
fields pipelines/report.py documents as varying.

Usage: test_reduced.py SOURCE_DIR BIN RESULTS SCRATCH   (RESULTS: the smoke sweep's)"""
import os
import re
import shutil
import subprocess
import sys

from checks import check, finish, fresh
from report_compare import report_body

src, bindir, res, scratch = sys.argv[1:5]
fresh(scratch)
out = os.path.join(scratch, "tiny")
subprocess.run(["/usr/bin/python3", "pipelines/sweep.py", "pipelines/sweeps/tiny.toml", "--bin", bindir, "--out", out,
                "--launcher", "slurm"], cwd=src, check=True, capture_output=True)
listing = subprocess.run(["make", "--no-print-directory", "-f", os.path.join(out, "sweep.mk"), "-n", "all"], cwd=src,
                         check=True, capture_output=True, text=True).stdout
dry = subprocess.run(["/usr/bin/python3", "pipelines/slurm/launch.py", "dry", os.path.join(out, "slurm-dry.jsonl")],
                     cwd=src, input=listing, capture_output=True, text=True)
check(dry.returncode == 0, "launch.py dry on the tiny sweep's make -n listing: " + dry.stderr[-500:])
check(dry.stdout.count("#!/bin/bash") == 7 and dry.stdout.count("#SBATCH --time=") == 7,
      f"DRY=1: 7 job scripts, two fills and five runs ({dry.stdout.count('#!/bin/bash')})")
m = re.search(r"slurm: 7 jobs, 7 parts, ([0-9.e+]+) core-hours requested", dry.stdout)
check(m is not None and float(m.group(1)) > 0, "DRY=1: the total core-hours of 7 jobs")

# Two reports of the same results: the same body once the documented varying fields differ, a
# different one when a fitted value differs.
rep = os.path.join(res, "report", "report.md")
text = open(rep).read()
other = os.path.join(scratch, "other")
os.makedirs(other)
shutil.copytree(os.path.join(res, "report"), os.path.join(other, "report"))
later = re.sub(r"made \d{4}-\d\d-\d\d \d\d:\d\d UTC", "made 2031-01-02 03:04 UTC", text)
later = re.sub(r"measured [0-9.]+ CPU s per run", "measured 9999 CPU s per run", later)
later = re.sub(r"\(([0-9.]+) CPU h\)", "(12.3 CPU h)", later)
later = re.sub(r"^Total DEM wall time: .*$", "Total DEM wall time: 1 s (0.0 min of one core each).", later, flags=re.M)
rows = later.split("## Runs")[1].split("\n\n")[1].splitlines()
slow = [r if not r.startswith("| liquid") else "|".join(r.split("|")[:-3] + [" 999.9 ", " 1e+03 ", ""]) for r in rows]
later = later.replace("\n".join(rows), "\n".join(slow))
check(later != text, "the second report differs in its date, wall times, throughputs and CPU costs")
path2 = os.path.join(other, "report", "report.md")
open(path2, "w").write(later.replace(res, other))
check(report_body(rep, res) == report_body(path2, other), "the comparison ignores exactly the varying fields")
mu_row = next(r for r in text.splitlines() if r.startswith("| μ (E8, macroscopic friction) |"))
open(path2, "w").write(later.replace(res, other).replace(mu_row, mu_row.replace("|", "| 9", 2).replace("| 9", "|", 1)))
check(report_body(rep, res) != report_body(path2, other), "a fitted value that differs is a difference")
finish("slurm reduced")
