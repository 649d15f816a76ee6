#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The README's stage-by-stage block runs verbatim (issue 20): extract the first ```sh block
under "## The stage programs", run each command (continuation lines joined) with the
programs of BIN_DIR first on PATH, in a scratch folder that sees the repository's pipelines/,
and check that each exits 0 and the files the block names exist.

Usage: readme_block.py SOURCE_DIR BIN_DIR SCRATCH"""
import os
import re
import subprocess
import sys

from checks import check, finish, fresh

src, bindir, scratch = sys.argv[1], os.path.abspath(sys.argv[2]), sys.argv[3]
fresh(scratch)
os.symlink(os.path.abspath(os.path.join(src, "pipelines")), os.path.join(scratch, "pipelines"))
readme = open(os.path.join(src, "README.md")).read()
section = readme[readme.index("## The stage programs"):]
block = re.search(r"```sh\n(.*?)```", section, re.S).group(1)
commands = [c.strip() for c in block.replace("\\\n", " ").split("\n") if c.strip() and not c.strip().startswith("#")]
check(len(commands) >= 13, f"{len(commands)} commands in the README block")
env = dict(os.environ, PATH=os.path.abspath(bindir) + os.pathsep + os.environ["PATH"])
for cmd in commands:
    r = subprocess.run(cmd, shell=True, cwd=scratch, env=env, capture_output=True, text=True, timeout=300)
    check(r.returncode == 0, f"exit 0: {cmd}" + (f"\n{r.stderr[-2000:]}" if r.returncode else ""))
for name in ("pack.h5", "run.h5", "run.h5.xmf", "run0.h5", "loop.csv", "run.cg-w1.5.h5", "run.h5.revolved.vts",
             "run.calib.json", "run0.calib.json", "laws.json", "pred.json", "pred.band.csv"):
    check(os.path.exists(os.path.join(scratch, name)), f"{name} written")
bad = subprocess.run([os.path.join(bindir, "wetshear-dem"), "run", "--out", os.path.join(scratch, "x.h5")],
                     capture_output=True, text=True)
check(bad.returncode == 2 and "--preset" in bad.stderr and not os.path.exists(os.path.join(scratch, "x.h5")),
      "run without --config or --preset: exit 2 naming --preset, nothing written")
# Conventions of the three programs: -q/-v, kebab-case with the old spellings as aliases.
def prog(*args):
    return subprocess.run([os.path.join(bindir, args[0]), *args[1:]], cwd=scratch, capture_output=True, text=True)


new, old = (prog("wetshear-continuum", "geometry-factor", f"--R{sep}o", "0.110", f"--R{sep}i", "0.0147", f"--R{sep}s",
                 "0.085", "--H", "0.040") for sep in ("-", "_"))
check(new.returncode == 0 and old.stdout == new.stdout and "deprecated, use --R-o" in old.stderr
      and "deprecated" not in new.stderr, "geometry-factor: --R_o is an alias of --R-o with a deprecation note")
q = prog("wetshear-calibrate", "run", "run.h5", "--p-min", "0", "-q")
v = prog("wetshear-calibrate", "run", "run.h5", "--p-min", "0", "--verbose")
check(q.returncode == 0 and q.stdout == "" and q.stderr == "", "calibrate -q: silent")
check(v.returncode == 0 and "run.calib.json" in v.stdout and "mu = " in v.stderr, "calibrate -v: mu and c* reported")
dv = prog("wetshear-dem", "run", "--preset", "tiny", "--packing", "pack.h5", "--out", "v.h5", "-v", "-q")
check(dv.returncode == 0 and "t_col" in dv.stderr and "steps to t_end" in dv.stderr, "dem run -v: derived parameters")
dq = prog("wetshear-dem", "xdmf", "run.h5", "-q")
check(dq.returncode == 0 and dq.stderr == "", "dem xdmf -q: silent")
cq = prog("wetshear-continuum", "predict", "--laws", "laws.json", "--config", "pipelines/scenes/tiny.toml", "--out", "p.json", "-q")
cv = prog("wetshear-continuum", "predict", "--laws", "laws.json", "--config", "pipelines/scenes/tiny.toml", "--out", "p.json", "-v")
check(cq.returncode == 0 and cq.stderr == "" and cv.returncode == 0 and "wrote p.json" in cv.stderr,
      "continuum predict: -q silent, -v names what it wrote")
finish("README block")
