#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Messages and progress (issue 33 item 6): the option parser's errors name the program (and
subcommand), an unknown subcommand gets the word, the closest one and the list, exit 2;
`wetshear-calibrate run` on a packing says it is a packing; the sweep's progress line
(pipelines/sweep_progress.py) counts the runs done, their CPU time and the ETA, and the
generated makefile prints it after each run.

Usage: messages_check.py SOURCE_DIR BIN RESULTS SCRATCH   (RESULTS: the smoke sweep's)"""
import json
import os
import re
import subprocess
import sys

import h5py

import sweep_progress
from checks import check, finish, fresh

src, bindir, res, scratch = sys.argv[1:5]

fresh(scratch)


def run(prog, *args):
    return subprocess.run([os.path.join(bindir, prog), *args], capture_output=True, text=True)


for prog, word, best in (("wetshear-dem", "rnu", "run"), ("wetshear-calibrate", "lasw", "laws"),
                         ("wetshear-continuum", "predcit", "predict")):
    r = run(prog, word)
    check(r.returncode == 2 and r.stderr.startswith(f"{prog}: unknown subcommand '{word}' (did you mean '{best}'?)")
          and "the subcommands are: " in r.stderr, f"{prog} {word}: exit 2, the word and the closest: {r.stderr!r}")
r = run("wetshear-dem", "xyzzy")
check(r.returncode == 2 and "unknown subcommand 'xyzzy'; the subcommands are: schema, run" in r.stderr,
      f"no close subcommand: the list alone: {r.stderr!r}")
r = run("wetshear-dem", "run", "--out", os.path.join(scratch, "x.h5"), "--preset", "tiny", "--bogus")
check(r.returncode == 2 and r.stderr.startswith("wetshear-dem run: ") and "--bogus" in r.stderr,
      f"an unknown option: the program and subcommand named: {r.stderr!r}")
r = run("wetshear-calibrate", "--help")
check(r.returncode == 0 and "run" in r.stdout, "--help still exits 0")
r = run("wetshear-calibrate", "run", os.path.join(res, "packing.h5"), "--out", os.path.join(scratch, "p.json"))
check(r.returncode == 2 and "settled packing" in r.stderr and "not a run file" in r.stderr,
      f"calibrate run on a packing says it is a packing: {r.stderr!r}")

# The progress line: all runs of the smoke sweep done; then one more run listed, not yet made.
man = json.load(open(os.path.join(res, "manifest.json")))
cpu = 0.0
for x in man["runs"]:
    with h5py.File(os.path.join(res, "runs", x["name"] + ".h5")) as f:
        cpu += float(f.attrs["cpu_time"])
n = len(man["runs"])
line = sweep_progress.progress(res, 2)
check(line == f"sweep: {n} of {n} runs done (100 %), {cpu:.0f} CPU s spent", f"all done: {line}")
part = os.path.join(scratch, "partial")
os.makedirs(os.path.join(part, "runs"))
for x in man["runs"]:
    os.symlink(os.path.join(os.path.abspath(res), "runs", x["name"] + ".h5"), os.path.join(part, "runs", x["name"] + ".h5"))
more = dict(man, runs=man["runs"] + [dict(man["runs"][0], name="not_yet_a"), dict(man["runs"][0], name="not_yet_b"),
                                     dict(man["runs"][0], name="not_yet_c")])
json.dump(more, open(os.path.join(part, "manifest.json"), "w"))
line = sweep_progress.progress(part, 2)
m = re.search(r"ETA (\d+) s at (\d+) CPU s per run, 2 at once", line)
check(line.startswith(f"sweep: {n} of {n + 3} runs done ({100 * n // (n + 3)} %)") and m is not None
      and abs(int(m.group(1)) - round(3 * cpu / n / 2)) <= 1,
      f"{n} of {n + 3}: ETA = 3 runs x the mean CPU time per run / 2 at once ({3 * cpu / n / 2:.1f} s): {line}")
check([sweep_progress.parallel_jobs(f) for f in ("s -j2 --jobserver-auth=3,4", "", "k -j12")] == [2, 1, 12],
      "make's -jN read from MAKEFLAGS")
mk = open(os.path.join(res, "sweep.mk")).read()
check(mk.count("pipelines/sweep_progress.py $(OUT)") == n, "the makefile prints the progress after each of the runs")
finish("messages")
