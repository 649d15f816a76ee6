# SPDX-License-Identifier: GPL-3.0-or-later
"""Shared scaffolding of the pipeline smoke tests: a fresh scratch folder and named checks."""
import os
import shutil
import subprocess
import sys

failures = []


def fresh(scratch):
    """Empty the scratch folder (a previous run's results must not count)."""
    shutil.rmtree(scratch, ignore_errors=True)
    os.makedirs(scratch)


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def finish(name):
    print(f"{len(failures)} failed" if failures else f"{name}: all checks passed")
    sys.exit(1 if failures else 0)


def make_sweep(src, out, *extra):
    """make -j2 of a sweep's generated makefile (OUT/sweep.mk) from the source folder, its `all`."""
    cmd = ["make", "--no-print-directory", "-j2", "-f", os.path.join(out, "sweep.mk"), "all", *extra]
    return subprocess.run(cmd, cwd=src, capture_output=True, text=True)
