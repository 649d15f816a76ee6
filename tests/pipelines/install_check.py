#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Installed like a program (issue 33): `cmake --install BUILD --prefix TMP` puts the three
programs in TMP/bin and the scene presets in TMP/share/wetshear/scenes; the installed
wetshear-dem finds its presets there (not in the source tree), lists every preset in its help
and for a typo, plans and runs `--preset tiny` from another directory; the Python loader
wetshear_io is installed in TMP/lib/python3.X/dist-packages with what it imports, and opens that
run from another directory with only the installed folder on the path (no source tree).

Usage: install_check.py CMAKE BUILD SCRATCH"""
import glob
import json
import os
import subprocess
import sys

import h5py

from checks import check, finish, fresh

cmake, build, scratch = sys.argv[1], os.path.abspath(sys.argv[2]), os.path.abspath(sys.argv[3])
fresh(scratch)
prefix, elsewhere = os.path.join(scratch, "prefix"), os.path.join(scratch, "elsewhere")
os.makedirs(elsewhere)
r = subprocess.run([cmake, "--install", build, "--prefix", prefix], capture_output=True, text=True)
check(r.returncode == 0, "cmake --install to a temporary prefix: " + r.stderr[-1000:])
for prog in ("wetshear-dem", "wetshear-calibrate", "wetshear-continuum"):
    check(os.access(os.path.join(prefix, "bin", prog), os.X_OK), f"{prog} installed in PREFIX/bin")
scenes = os.path.join(prefix, "share", "wetshear", "scenes")
names = sorted(os.path.basename(p)[:-5] for p in glob.glob(os.path.join(scenes, "*.toml")))
check({"paper", "quick", "reference", "tiny"} <= set(names), f"the presets in PREFIX/share/wetshear/scenes: {names}")
dem = os.path.join(prefix, "bin", "wetshear-dem")


def run(*args):
    return subprocess.run([dem, *args], cwd=elsewhere, capture_output=True, text=True)


h = run("run", "--help")
check(", ".join(names) in h.stdout and scenes in h.stdout, "run --help lists every preset, in the installed folder")
bad = run("run", "--preset", "tiyn", "--out", "x.h5")
check(bad.returncode == 2 and ", ".join(names) in bad.stderr and "did you mean 'tiny'" in bad.stderr,
      "a preset typo: exit 2, the list and the closest name: " + bad.stderr.strip())
plan = run("plan", "--preset", "tiny")
check(plan.returncode == 0 and json.loads(plan.stdout)["free"] > 0, "wetshear-dem plan --preset tiny: " + plan.stderr)
quick = json.loads(run("plan", "--preset", "quick").stdout)
check(quick["free"] > json.loads(plan.stdout)["free"], "plan --preset quick is another scene (more particles)")
r = run("run", "--preset", "tiny", "--out", "tiny.h5", "--quiet")
check(r.returncode == 0, "the installed wetshear-dem run --preset tiny from another directory: " + r.stderr[-1500:])
if r.returncode == 0:
    with h5py.File(os.path.join(elsewhere, "tiny.h5")) as f:
        check(f.attrs["wetshear_complete"] == 1 and f.attrs["scene_name"] == "tiny", "a complete run of the tiny scene")
    pydirs = glob.glob(os.path.join(prefix, "lib", "python3*", "dist-packages"))
    check(len(pydirs) == 1 and os.path.isfile(os.path.join(pydirs[0], "wetshear_io.py")),
          f"wetshear_io.py installed in PREFIX/lib/python3.X/dist-packages: {pydirs}")
    probe = ("import wetshear_io as wio, sys; ds = wio.open_run('tiny.h5'); "
             "print(wio.__file__); print(ds.attrs['scene_name'], ds.tau.attrs['units'], ds.r.size > 0)")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = pydirs[0] if pydirs else ""
    py = subprocess.run(["/usr/bin/python3", "-c", probe], cwd=elsewhere, env=env, capture_output=True, text=True)
    lines = py.stdout.split("\n")
    check(py.returncode == 0 and lines[0].startswith(prefix) and lines[1] == "tiny Pa True",
          "the installed wetshear_io opens the run from another directory: " + (py.stdout + py.stderr)[-1500:])
finish("install")
