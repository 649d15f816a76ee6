#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Kept runs (pipelines/sweep.py --keep, share.kept_run): the tiny sweep with a keep folder copies
each run's calibration and digest there; the sweep made again in an empty folder from the kept
runs alone computes no run, no fill and no calibration and gives the same laws, runs.csv and
report; a kept run whose digest differs in one scene key, or whose packing here has other
content, is computed again.

    kept_runs.py SOURCE_DIR BIN_DIR SMOKE_RESULTS WORK_DIR
"""
import json
import os
import re
import shutil
import subprocess
import sys

from checks import check, finish, fresh

src, bins, smoke, work = sys.argv[1:5]
fresh(work)


def sweep(out, keep, *extra, dry=False):
    g = subprocess.run(["/usr/bin/python3", "pipelines/sweep.py", "pipelines/sweeps/tiny.toml", "--bin", bins, "--out", out,
                        "--keep", keep, *extra], cwd=src, capture_output=True, text=True)
    check(g.returncode == 0, f"sweep.py {out} ({g.stderr[-400:]})")
    m = subprocess.run(["make", "--no-print-directory", "-j2", "-f", os.path.join(out, "sweep.mk")] +
                       (["-n"] if dry else []) + ["all"], cwd=src, capture_output=True, text=True)
    check(m.returncode == 0, f"make {out} ({m.stderr[-400:]})")
    return g.stderr, m.stdout


def same(a, b):
    return open(a, "rb").read() == open(b, "rb").read()


def report_body(path):  # the report less its date and the folder it names
    return re.sub(r"made \d{4}-\d\d-\d\d \d\d:\d\d UTC|report\.py \S+", "", open(path).read())


# 1. The smoke test's runs (shared, not computed) into a keep folder.
keep = os.path.join(work, "keep")
first = os.path.join(work, "first")
err, out = sweep(first, keep, "--share", smoke, "--jobs", "2")
man = json.load(open(os.path.join(first, "manifest.json")))
names = [r["name"] for r in man["runs"]]
# with --jobs 2, run k starts after run k - 2 is calibrated and kept (make -j2 would start them all first)
lines = out.splitlines()


def first_line(text):
    return next((i for i, ln in enumerate(lines) if text in ln), None)


order = [(first_line(f"runs/{names[k - 2]} --to"), first_line(f"--out {first}/runs/{names[k]}.h5"))
         for k in range(2, len(names))]
check(order and all(a is not None and b is not None and a < b for a, b in order),
      f"each run starts after the run two before it is kept ({order})")
for n in names:
    for ext in ("calib.json", "digest.json"):
        k = os.path.join(keep, f"{n}.{ext}")
        check(os.path.exists(k) and same(k, os.path.join(first, "runs", f"{n}.{ext}")), f"{n}.{ext} kept")
dg = json.load(open(os.path.join(keep, f"{names[0]}.digest.json")))
check(dg["schema"] == "wetshear/run-digest/1" and dg["keys"]["contact.model"] == man["runs"][0]["sets"][0].split("=")[1]
      and len(dg["timeseries"]["t"]) <= 400 and dg["counts_window"]["n_free"] == dg["n_free"] > 0
      and dg["packing_keys"].startswith("contact."), "the digest holds the run's keys, packing keys, counts and series")

# 2. An empty folder, the kept runs alone: nothing computed, the same results.
second = os.path.join(work, "second")
err, out = sweep(second, keep)
check(f"{len(names)} of {len(names)} runs restored" in err, f"every run restored ({err[-300:]})")
check(not re.search(r"wetshear-dem (run|fill)|wetshear-calibrate run", out), "no run, fill or calibration computed")
check(not any(os.path.exists(os.path.join(second, p)) for p in ("packing.h5", "packing_s2.h5")), "no packing filled")
for f in ("laws.json", "runs.csv"):
    check(same(os.path.join(first, f), os.path.join(second, f)), f"{f}: the same as from the run files")
check(report_body(os.path.join(first, "report", "report.md")) == report_body(os.path.join(second, "report", "report.md")),
      "report.md: the same as from the run files")
m2 = json.load(open(os.path.join(second, "manifest.json")))
check(all(r.get("kept") for r in m2["runs"]), "the manifest marks the runs kept")
check("kept run(s) were calibrated" not in err, "no warning for calibrations by this checkout's sources")

# 3. A kept digest with one scene key changed, and a packing here with other content: computed again.
doctored = os.path.join(work, "keep-doctored")
shutil.copytree(keep, doctored)
p = os.path.join(doctored, f"{names[0]}.digest.json")
d = json.load(open(p))
d["keys"]["drive.f_rot"] = 2 * d["keys"]["drive.f_rot"]
json.dump(d, open(p, "w"))
third = os.path.join(work, "third")
p2 = os.path.join(doctored, f"{names[1]}.calib.json")  # a calibration by another build: restored, with a warning
c2 = json.load(open(p2))
c2["version"] = "wetshear-calibrate 0.0.0 (git old)"
json.dump(c2, open(p2, "w"))
err, out = sweep(third, doctored, dry=True)
check("1 kept run(s) were calibrated by a program whose calibrate/" in err and names[1] in err,
      f"a calibration of an unknown build is named ({err[-300:]})")
check(f"{names[0]}.digest.json is another run" in err and f"{len(names) - 1} of {len(names)} runs restored" in err,
      f"the doctored run is not restored ({err[-300:]})")
check(f"runs/{names[0]}.h5" in out and "wetshear-dem run" in out, "its run is planned")
fourth = os.path.join(work, "fourth")
os.makedirs(fourth)
pack = os.path.join(fourth, "packing.h5")
shutil.copyfile(os.path.join(smoke, "packing.h5"), pack)
with open(pack, "r+b") as f:  # the same packing keys, other content
    f.seek(0, 2)
    f.write(b"\0")
err, out = sweep(fourth, keep, dry=True)
on_it = [r["name"] for r in man["runs"] if r.get("packing", "packing") == "packing"]
check(f"{len(names) - len(on_it)} of {len(names)} runs restored" in err and all(f"runs/{n}.h5" in out for n in on_it),
      f"the runs of a packing with other content are not restored ({err[-300:]})")
finish("kept_runs")
