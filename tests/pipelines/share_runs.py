#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Runs and packings shared between sweeps (pipelines/share.py, issue 28): the tiny sweep made
again with the smoke test's results to share from computes nothing (every run file and packing is
the smoke test's, hard-linked) and fits the same laws; a run that differs in one key, or starts
from another packing, is not shared.

    share_runs.py SOURCE_DIR BIN_DIR SMOKE_RESULTS WORK_DIR
"""
import json
import os
import shutil
import subprocess
import sys

from checks import check, finish, fresh

src, bins, smoke, work = sys.argv[1:5]
fresh(work)


out = os.path.join(work, "tiny")
subprocess.run(["/usr/bin/python3", "pipelines/sweep.py", "pipelines/sweeps/tiny.toml", "--bin", bins, "--out", out,
                "--share", smoke], cwd=src, check=True, capture_output=True, text=True)
r = subprocess.run(["make", "--no-print-directory", "-f", os.path.join(out, "sweep.mk"), "all"], cwd=src,
                   capture_output=True, text=True)
check(r.returncode == 0, f"the sweep with shared runs completes ({r.stderr[-500:]})")
man = json.load(open(os.path.join(out, "manifest.json")))
for run in man["runs"]:
    mine, theirs = (os.path.join(d, "runs", run["name"] + ".h5") for d in (out, smoke))
    check(os.path.exists(mine) and os.path.samefile(mine, theirs), f"{run['name']}: the smoke test's run file")
packs = {run.get("packing", "packing") for run in man["runs"]}
for p in packs:
    check(os.path.samefile(os.path.join(out, p + ".h5"), os.path.join(smoke, p + ".h5")), f"{p}: the same packing")
check(r.stdout.count("share: ") == len(man["runs"]) + len(packs), "one share line per run and packing")
a, b = (json.load(open(os.path.join(d, "laws.json"))) for d in (out, smoke))
check(a["cohesion"]["p"]["value"] == b["cohesion"]["p"]["value"] and a["mu"]["value"] == b["mu"]["value"],
      "the same laws from the same runs")

# Not shared: one key changed, or another packing.
run0 = man["runs"][0]
base = ["/usr/bin/python3", "pipelines/share.py", "run", "--bin", bins, "--from", smoke, "--config",
        man["scene"], "--out", os.path.join(work, "x.h5")]
sets = [w for s in run0["sets"] for w in ("--set", s)]
pack = os.path.join(smoke, run0.get("packing", "packing") + ".h5")
same = subprocess.run(base + ["--packing", pack] + sets, cwd=src, capture_output=True, text=True)
check(same.returncode == 0, f"the same run is found ({same.stderr.strip()})")
os.remove(os.path.join(work, "x.h5"))
other = subprocess.run(base + ["--packing", pack] + sets + ["--set", "drive.f_rot=0.031"], cwd=src, capture_output=True)
check(other.returncode == 1 and not os.path.exists(os.path.join(work, "x.h5")), "another rotation rate: not shared")
copy = os.path.join(work, "packing-copy.h5")
shutil.copyfile(pack, copy)
with open(copy, "r+b") as f:  # the same packing keys, another content: another start, another run
    f.seek(0, 2)
    f.write(b"\0")
other = subprocess.run(base + ["--packing", copy] + sets, cwd=src, capture_output=True)
check(other.returncode == 1, "another packing file (other content): not shared")
finish("share_runs")
