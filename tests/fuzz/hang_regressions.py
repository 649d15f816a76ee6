#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Regression of the hang and the crash the fuzz suite found (issue 32, second round;
docs/reliability.md): a packing, run file or checkpoint with a zeroed object header in its
global heap made libhdf5 loop for ever in H5Aread of a variable-length string, and
`wetshear-dem run` ignored SIGTERM there (its handler only set the flag the time loop reads);
a high bit flipped in such an object's size made `cg` die by SIGSEGV in H5HG_read.

  hang_regressions.py BIN_DIR SCRATCH_DIR

Asserted: every program given such a file exits 2 within a bounded time, naming the file and
saying that reading it hangs or crashed the library, and leaves nothing (no output, no lock);
a SIGTERM or SIGINT to a run that is still reading its inputs ends it at once with exit 75,
nothing written. Before the fix each of these invocations ran until its timeout here, or died
by SIGSEGV.
"""
import os
import shutil
import signal
import subprocess
import sys
import time

import faults

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TINY = os.path.join(ROOT, "pipelines", "scenes", "tiny.toml")
BIN, S = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
DEM, CAL = f"{BIN}/wetshear-dem", f"{BIN}/wetshear-calibrate"
SHORT = ["--set", "time.t_end=0.02", "--set", "cg.t_start=0", "--set", "cg.interval=0.01"]
HANGS, CRASHED = "reading hangs", "reading it crashed the HDF5 library"  # the two refusals
LIMIT_S = 120  # wall time allowed for a refusal: the read deadline is 2 s of CPU time, on a loaded machine
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def damaged(src, dst, crash=False):
    """`src` with the first object header of its first global heap collection zeroed (a hang) or,
    with `crash`, a high bit of its size flipped (as the fuzz suite found it: SIGSEGV)."""
    with open(src, "rb") as f:
        data = f.read()
    objects = faults.global_heap_objects(data)
    check(bool(objects), f"{os.path.basename(src)} has a global heap collection (variable-length strings)")
    with open(dst, "wb") as f:
        f.write(faults.flip(data, objects[0] + 15, 5) if crash else faults.zero(data, objects[0], 64))
    return dst


def left(d, keep):
    return sorted(set(os.listdir(d)) - set(keep))


shutil.rmtree(S, ignore_errors=True)
os.makedirs(S)
P, R = faults.base_inputs(DEM, TINY, S)
ZP, ZR = damaged(P, f"{S}/zp.h5"), damaged(R, f"{S}/zr.h5")
K = f"{S}/k.h5"  # a run stopped in its time loop: its checkpoint, damaged
faults.stop_in_loop([DEM, "run", "--config", TINY, "--packing", P, "--out", K, "--quiet"], K + ".ckpt", 0.5)
damaged(K + ".ckpt", K + ".ckpt")
FR = damaged(R, f"{S}/fr.h5", crash=True)  # the case the fuzz suite found (cg: SIGSEGV in H5HG_read)
inputs = ["packing.h5", "run.h5", "run.h5.xmf", "zp.h5", "zr.h5", "k.h5.ckpt", "fr.h5"]

# A damaged global heap: exit 2 in bounded time, the file named, nothing left.
for what, argv, bad, why in [
        ("run --packing", [DEM, "run", "--config", TINY, "--packing", ZP, "--out", f"{S}/o.h5", "--quiet"] + SHORT, ZP,
         HANGS),
        ("plan --packing", [DEM, "plan", "--config", TINY, "--packing", ZP], ZP, HANGS),
        ("cg", [DEM, "cg", ZR, "--window", "0.1,0.3", "--out", f"{S}/o.h5"], ZR, HANGS),
        ("calibrate run", [CAL, "run", ZR, "--p-min", "0", "--out", f"{S}/o.json"], ZR, HANGS),
        ("run resumed from the checkpoint", [DEM, "run", "--config", TINY, "--packing", P, "--out", K, "--quiet"],
         K + ".ckpt", HANGS),
        ("cg", [DEM, "cg", FR, "--window", "0.1,0.3", "--out", f"{S}/o.h5"], FR, CRASHED)]:
    if why == CRASHED and faults.SANITIZED:
        print(f"skip {what} with a global heap object of a huge size: AddressSanitizer stops libhdf5's overrun first")
        continue
    t0 = time.time()
    try:
        p = subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, timeout=LIMIT_S)
        rc, err = p.returncode, p.stderr.decode(errors="replace")
    except subprocess.TimeoutExpired:
        rc, err = "timeout", ""
    check(rc == 2 and f"{bad}: cannot be read (a damaged file: {why})" in err and not left(S, inputs),
          f"{what} with a global heap object {'zeroed' if why == HANGS else 'of a huge size'}: exit 2 naming the "
          f"file, nothing left "
          f"(rc {rc}, {time.time() - t0:.1f} s, left {left(S, inputs)}) {err[-200:]}")

# A signal while the run still reads its inputs (here: hanging in the damaged packing) ends it
# at once with exit 75 and nothing written; the undamaged packing still loads (variable-length strings).
for sig in (signal.SIGTERM, signal.SIGINT):
    out = f"{S}/s.h5"
    p = subprocess.Popen([DEM, "run", "--config", TINY, "--packing", ZP, "--out", out, "--quiet"] + SHORT,
                         stderr=subprocess.PIPE)
    faults.catching(p, sig)
    time.sleep(0.5)  # in the damaged packing's read by now
    p.send_signal(sig)
    t0 = time.time()
    try:
        rc = p.wait(10)
    except subprocess.TimeoutExpired:
        p.kill()
        rc = "no exit"
    err = p.stderr.read().decode(errors="replace")
    check(rc == 75 and "before any compute" in err and time.time() - t0 < 5 and not left(S, inputs),
          f"{sig.name} during the input phase: exit 75 at once, nothing written (rc {rc}, {time.time() - t0:.2f} s, "
          f"left {left(S, inputs)}) {err[-200:]}")
p = subprocess.run([DEM, "run", "--config", TINY, "--packing", P, "--out", f"{S}/fine.h5", "--quiet"] + SHORT,
                   stderr=subprocess.PIPE, timeout=LIMIT_S)
check(p.returncode == 0, f"the undamaged packing runs (rc {p.returncode})")

print(f"{len(failures)} failed" if failures else "hang regressions: all checks passed")
sys.exit(1 if failures else 0)
