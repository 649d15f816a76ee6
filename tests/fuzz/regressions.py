#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Regression tests of issue 22's items 1-13 (docs/reliability.md), against the real binaries.

  regressions.py BIN_DIR SCRATCH_DIR

Each item reproduces the reported fault and asserts the fixed behaviour: the exit code,
the message naming the key or file, and what is (not) left on disk. Every assertion here
fails on the code before the fix.
"""
import json
import os
import shutil
import signal
import subprocess
import sys
import time

import h5py
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TINY = os.path.join(ROOT, "pipelines", "scenes", "tiny.toml")
DATA = os.path.join(ROOT, "tests", "continuum", "data")
BIN, S = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
DEM, CAL, CON = f"{BIN}/wetshear-dem", f"{BIN}/wetshear-calibrate", f"{BIN}/wetshear-continuum"
SHORT = ["--set", "time.t_end=0.02", "--set", "cg.t_start=0", "--set", "cg.interval=0.01"]
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def run(argv, stdout=subprocess.DEVNULL, timeout=60):
    t0 = time.time()
    try:
        p = subprocess.run(argv, stdout=stdout, stderr=subprocess.PIPE, timeout=timeout)
    except subprocess.TimeoutExpired:
        return "timeout", "", timeout
    return p.returncode, p.stderr.decode(errors="replace"), time.time() - t0


def sha(path):
    with open(path, "rb") as f:
        return hash(f.read())


def leftovers(d):
    return sorted(n for n in os.listdir(d) if ".partial-" in n or n.endswith(".lock") or n.endswith("_vtu")
                  or n.endswith(".pvd") or n.endswith("_snapshots") or n.endswith(".ckpt"))


shutil.rmtree(S, ignore_errors=True)
os.makedirs(S)
P, R = f"{S}/packing.h5", f"{S}/run.h5"
subprocess.run([DEM, "fill", "--config", TINY, "--out", P, "--quiet"], check=True)
subprocess.run([DEM, "run", "--config", TINY, "--packing", P, "--out", R, "--quiet", "--set", "time.t_end=0.3",
                "--set", "cg.t_start=0.1", "--set", "cg.interval=0.05", "--set", "output.keep_snapshots=true"], check=True)
C = f"{S}/run.calib.json"
subprocess.run([CAL, "run", R, "--out", C, "--p-min", "0"], check=True, stdout=subprocess.DEVNULL)

# 1. Disk full: no SIGSEGV at exit, the message says the disk is full and names the file,
#    an earlier result stays.
m = f"{S}/tmpfs"
os.makedirs(m)
mounted = os.geteuid() == 0 and subprocess.run(["mount", "-t", "tmpfs", "-o", "size=200k", "tmpfs", m],
                                               stderr=subprocess.DEVNULL).returncode == 0
if mounted:
    try:
        for name, argv in [("fill", [DEM, "fill", "--config", TINY, "--out", f"{m}/out.h5", "--quiet"]),
                           ("run", [DEM, "run", "--config", TINY, "--packing", P, "--out", f"{m}/out.h5", "--quiet"] + SHORT),
                           ("cg", [DEM, "cg", R, "--window", "0.1,0.3", "--out", f"{m}/out.h5"])]:
            for f in os.listdir(m):
                os.remove(f"{m}/{f}")
            with open(f"{m}/out.h5", "w") as f:
                f.write("earlier result\n")
            with open(f"{m}/pad", "wb") as f:
                st = os.statvfs(m)
                f.write(b"\0" * (st.f_bavail * st.f_frsize - 8192))
            rc, err, _ = run(argv)
            check(rc == 1, f"1 disk full: {name} exits 1, no signal (rc {rc})")
            check("full" in err and f"{m}/out.h5" in err, f"1 disk full: {name}'s message says full and names the file")
            check(open(f"{m}/out.h5").read() == "earlier result\n", f"1 disk full: {name} leaves the earlier result")
            check(leftovers(m) == [], f"1 disk full: {name} leaves no temporary or lock files ({leftovers(m)})")
    finally:
        subprocess.run(["umount", m], check=False)
else:
    print("skip 1 disk full: cannot mount a small tmpfs (needs root and the right to mount)")

# 2. Values that hung the insertion loop are refused at once, with the reason.
for kv, word in [("contact.kt_over_k=0", "contact.kt_over_k"), ("fill.drag=1e6", "fill.drag"),
                 ("contact.k=5e-324", "contact.k")]:
    rc, err, dt = run([DEM, "fill", "--config", TINY, "--out", f"{S}/h.h5", "--quiet", "--set", kv], timeout=30)
    check(rc == 2 and word in err and dt < 10, f"2 {kv}: exit 2 naming {word} in {dt:.1f} s (rc {rc})")

# 3. A numerical blow-up ends with exit 3 and no run file, no checkpoint.
for sets in [["linear.kc=inf", "linear.fmax=1e6"], ["linear.kc=inf", "linear.fmax=0.1"]]:
    out = f"{S}/blow.h5"
    argv = [DEM, "run", "--config", TINY, "--packing", P, "--out", out, "--quiet", "--set", "contact.model=linear",
            "--set", "output.snapshot_interval=0.01", "--checkpoint-steps", "100"]
    for s in sets:
        argv += ["--set", s]
    rc, err, _ = run(argv)
    check(rc == 3 and "unphysical" in err, f"3 {sets}: exit 3 with the sanity guard's message (rc {rc})")
    check(not os.path.exists(out) and leftovers(S) == [],
          f"3 {sets}: no run file, checkpoint, VTU or lock left ({leftovers(S)})")  # also item 12

# 4. calibrate laws: LAWS.json and LAWS.h5 together or neither; earlier ones stay.
doc = json.load(open(C))
doc["model"]["family"] = None
bad = f"{S}/bad.calib.json"
json.dump(doc, open(bad, "w"))
for ext in (".json", ".h5"):
    with open(f"{S}/LAWS{ext}", "w") as f:
        f.write("earlier\n")
rc, err, _ = run([CAL, "laws", bad, "--out", f"{S}/LAWS.json", "--allow-partial"])
check(rc == 2 and "bad.calib.json" in err, f"4 laws with model.family null: exit 2 naming the file (rc {rc})")
check(all(open(f"{S}/LAWS{e}").read() == "earlier\n" for e in (".json", ".h5")),
      "4 laws failure: the earlier LAWS.json and LAWS.h5 are both intact")
rc, err, _ = run([CAL, "laws", C, "--out", f"{S}/LAWS.json", "--allow-partial"])
check(rc == 0 and json.load(open(f"{S}/LAWS.json"))["mu"] is not None and h5py.is_hdf5(f"{S}/LAWS.h5"),
      "4 laws success: both files replaced")

# 5. Step-count overflow and degenerate coarse-graining are refused naming the keys.
for kv, words in [("time.t_end=1e17", ["time.t_end"]), ("time.dt_over_tcol=1e-300", ["time.dt_over_tcol", "steps"]),
                  ("cg.spacing=1e-20", ["cg.spacing"]), ("cg.width=1e-30", ["cg.width"])]:
    rc, err, _ = run([DEM, "run", "--config", TINY, "--packing", P, "--out", f"{S}/o5.h5", "--quiet", "--set", kv])
    check(rc == 2 and all(w in err for w in words), f"5 {kv}: exit 2 naming {words} (rc {rc})")
rc, err, _ = run([DEM, "cg", R, "--window", "0.1,0.3", "--width", "1e-30", "--out", f"{S}/o5.h5"])
check(rc == 2 and "cg.width" in err, f"5 cg --width 1e-30: exit 2 (rc {rc})")

# 6. Output problems are found before the compute (fill alone takes ~1 s here).
for out, what in [("", "empty"), (S, "a directory")]:
    rc, err, dt = run([DEM, "run", "--config", TINY, "--out", out, "--quiet"])
    check(rc == 2 and dt < 0.5, f"6 run --out {what}: exit 2 before any compute ({dt:.2f} s, rc {rc})")
rc, err, dt = run([DEM, "run", "--config", TINY, "--out", f"{S}/o6.h5", "--quiet", "--set", "scene.name=" + "x" * 65536])
check(rc == 2 and "scene.name" in err and dt < 0.5, f"6 64 KB scene.name: exit 2 before any compute ({dt:.2f} s)")
rc, err, dt = run([DEM, "fill", "--config", TINY, "--out", f"{S}/{'y' * 250}.h5", "--quiet"])
check(rc == 2 and dt < 0.5, f"6 file name too long: exit 2 before any compute ({dt:.2f} s)")

# 7. --out equal to an input is refused and the input kept; two writers on one --out.
cases = [("calibrate run X --out X", [CAL, "run", R, "--out", R], R),
         ("cg X --out X", [DEM, "cg", R, "--window", "0.1,0.3", "--out", R], R),
         ("run --packing P --out P", [DEM, "run", "--config", TINY, "--packing", P, "--out", P, "--quiet"], P),
         ("laws X --out X", [CAL, "laws", C, "--out", C], C),
         ("predict --laws X --out X", [CON, "predict", "--laws", f"{S}/LAWS.json", "--config", TINY, "--out",
                                       f"{S}/./LAWS.json"], f"{S}/LAWS.json")]
for what, argv, src in cases:
    h = sha(src)
    rc, err, _ = run(argv)
    check(rc == 2 and sha(src) == h and "input" in err, f"7 {what}: exit 2, input unchanged (rc {rc})")
argv = [DEM, "run", "--config", TINY, "--packing", P, "--out", f"{S}/two.h5", "--quiet", "--set", "time.t_end=0.1",
        "--set", "cg.t_start=0"]
a, b = subprocess.Popen(argv, stderr=subprocess.PIPE), subprocess.Popen(argv, stderr=subprocess.PIPE)
rcs = sorted([a.wait(), b.wait()])
check(rcs == [0, 2], f"7 two writers on one --out: one succeeds, the other exits 2 ({rcs})")

# SIGKILL leaves an earlier result intact (and a resume finishes it).
out = f"{S}/killed.h5"
with open(out, "w") as f:
    f.write("earlier result\n")
argv = [DEM, "run", "--config", TINY, "--packing", P, "--out", out, "--quiet", "--no-resume", "--checkpoint-steps", "200",
        "--set", "time.t_end=0.2", "--set", "cg.t_start=0"]
p = subprocess.Popen(argv, stderr=subprocess.DEVNULL)
time.sleep(0.4)
p.send_signal(signal.SIGKILL)
p.wait()
check(open(out).read() == "earlier result\n", "7 SIGKILL during a run: the earlier file at --out is intact")
rc, err, _ = run(argv[:argv.index("--no-resume")] + argv[argv.index("--no-resume") + 1:])
check(rc == 0 and h5py.is_hdf5(out) and leftovers(S) == [], f"7 after SIGKILL a resume completes, nothing left (rc {rc}, {leftovers(S)}) {err[-300:]}")

# 8. Writes to stdout are checked.
for argv in [[DEM, "contact", "--rows", "200"], [DEM, "schema"],
             [CAL, "equivalence", "--gamma", "0.02", "--vb-nl", "1,14"],
             [CON, "geometry-factor", "--R_o", "0.1", "--R_i", "0.01", "--R_s", "0.08", "--H", "0.04"],
             [CON, "predict", "--laws", f"{DATA}/laws.json", "--config", TINY]]:
    with open("/dev/full", "w") as full:
        rc, err, _ = run(argv, stdout=full)
    check(rc == 1 and "standard output" in err, f"8 {os.path.basename(argv[0])} {argv[1]} > /dev/full: exit 1 (rc {rc})")

# 9. Wrong JSON and wrong-kind HDF5 inputs: exit 2 naming the file, no library text.
doc = json.load(open(C))
doc["model"] = None
json.dump(doc, open(f"{S}/null.calib.json", "w"))
rc, err, _ = run([CAL, "laws", f"{S}/null.calib.json", "--out", f"{S}/o9.json"])
check(rc == 2 and "null.calib.json" in err and "[json.exception" not in err,
      f"9 laws on \"model\": null: exit 2 naming the file, no library code (rc {rc}: {err.strip()[-120:]})")
runs = json.load(open(f"{DATA}/run.calib.json"))
runs["yield_fit"] = {"mu": None}
json.dump(runs, open(f"{S}/null.run.calib.json", "w"))
rc, err, _ = run([CON, "predict", "--laws", f"{DATA}/laws.json", "--config", TINY, "--runs", f"{S}/null.run.calib.json"])
check(rc in (0, 2) and "[json.exception" not in err, f"9 predict --runs with a mangled document: no library code (rc {rc})")
rc, err, _ = run([DEM, "run", "--config", TINY, "--packing", R, "--out", f"{S}/o9.h5", "--quiet"])
check(rc == 2 and "not a packing" in err, f"9 a run file as --packing: exit 2 saying what was expected (rc {rc})")
rc, err, _ = run([DEM, "cg", P, "--window", "0,1", "--out", f"{S}/o9.h5"])
check(rc == 2 and "not a run file" in err, f"9 a packing to cg: exit 2 saying what was expected (rc {rc})")

# 10. Derived NaN blamed on the right key; NaN inputs refused.
for kv, word in [("particles.d_mean=4.9e-324", "particles.d_mean"), ("contact.k=1e-3", "contact.gamma0"),
                 ("contact.gamma0=1000", "overdamped")]:
    rc, err, _ = run([DEM, "fill", "--config", TINY, "--out", f"{S}/o10.h5", "--quiet", "--set", kv])
    check(rc == 2 and word in err and "nan" not in err.lower(), f"10 {kv}: exit 2 naming {word}, no NaN in the message")
nanrun = f"{S}/nan-density.h5"
shutil.copy(f"{S}/two.h5", nanrun)
subprocess.run([DEM, "cg", R, "--window", "0.1,0.3", "--out", f"{S}/cg10.h5"], check=True, stderr=subprocess.DEVNULL)
with h5py.File(f"{S}/cg10.h5", "r") as f:
    fields = {k: f["fields"][k][()] for k in f["fields"]}
with h5py.File(nanrun, "a") as f:  # the same file with one density value NaN (written without checksum)
    d = np.array(f["fields/density"][()])
    d.flat[len(d.flat) // 2] = np.nan
    del f["fields/density"]
    f["fields/density"] = d
rc, err, _ = run([CON, "predict", "--laws", f"{DATA}/laws.json", "--config", TINY, "--density-from", nanrun])
check(rc == 2 and "density" in err, f"10 NaN in /fields/density: exit 2 (rc {rc})")
rc, err, _ = run([CAL, "run", R, "--out", f"{S}/o10.json", "--wall-margin", "nan"])
check(rc == 2 and "--wall-margin" in err, f"10 --wall-margin nan: exit 2 (rc {rc})")

# 11. Checksums: every dataset carries Fletcher32; a flipped bit in raw data is refused.
with h5py.File(R, "r") as f:
    plain = []
    f.visititems(lambda n, o: plain.append(n) if isinstance(o, h5py.Dataset) and o.size and not o.fletcher32 else None)
check(plain == [], f"11 every non-empty dataset of a run file has the Fletcher32 filter ({plain[:3]})")
with h5py.File(P, "r") as f:
    ds = f["particles/pos"] if "particles/pos" in f else f["particles"][list(f["particles"])[0]]
    offset = ds.id.get_chunk_info(0).byte_offset
flipped = f"{S}/flipped.h5"
data = bytearray(open(P, "rb").read())
data[offset + 11] ^= 0x10
open(flipped, "wb").write(data)
rc, err, _ = run([DEM, "run", "--config", TINY, "--packing", flipped, "--out", f"{S}/o11.h5", "--quiet"] + SHORT)
check(rc == 2 and "checksum" in err, f"11 a bit flip in a packing's data: exit 2 naming the checksum (rc {rc})")

# 12. Litter: stale temporaries go, a failed run's VTU and kept snapshots go.
out = f"{S}/litter.h5"
for n in ("litter.h5.ckpt.partial-999999999", "litter.h5.partial-999999998"):
    open(f"{S}/{n}", "w").close()
os.makedirs(f"{S}/litter.h5_snapshots")
open(f"{S}/litter.h5_snapshots/stale.h5", "w").close()
rc, err, _ = run([DEM, "run", "--config", TINY, "--packing", P, "--out", out, "--quiet", "--set",
                  "output.keep_snapshots=true", "--set", "output.snapshot_interval=0.01"] + SHORT)
check(rc == 0 and not any(n.startswith("litter.h5") and n not in ("litter.h5", "litter.h5.pvd", "litter.h5_vtu", "litter.h5.xmf")
                          for n in os.listdir(S)),
      f"12 a completed run removes stale temporaries and snapshots ({sorted(n for n in os.listdir(S) if 'litter' in n)})")

# 13. Small acceptance gaps.
for what, argv in [("contact --fmax -1", [DEM, "contact", "--model", "linear", "--fmax", "-1"]),
                   ("contact --gamma0 -1", [DEM, "contact", "--gamma0", "-1"]),
                   ("cg --window 0.2,0.4,0.6", [DEM, "cg", R, "--window", "0.2,0.4,0.6", "--out", f"{S}/o13.h5"]),
                   ("equivalence --vb-nl 1,,2", [CAL, "equivalence", "--gamma", "0.02", "--vb-nl", "1,,2"]),
                   ("run --checkpoint-steps -1", [DEM, "run", "--config", TINY, "--out", f"{S}/o13.h5",
                                                  "--checkpoint-steps", "-1"])]:
    rc, err, _ = run(argv)
    check(rc == 2, f"13 {what}: exit 2 (rc {rc})")
for rho in ("1e5", "3e4"):
    pk = f"{S}/dense{rho}.h5"
    rc, err, _ = run([DEM, "fill", "--config", TINY, "--out", pk, "--quiet", "--set", f"particles.density={rho}"])
    if rc == 0:
        rc2, err2, _ = run([DEM, "run", "--config", TINY, "--packing", pk, "--out", f"{S}/o13.h5", "--quiet",
                            "--set", f"particles.density={rho}"] + SHORT)
        check(rc2 == 0, f"13 density {rho}: run accepts the packing its fill made (rc {rc2}) {err2[-200:]}")
    else:
        check(rc == 2 and "contact.k" in err or "start checks" in err,
              f"13 density {rho}: fill refuses (exit 2, naming why) instead of writing a packing run refuses")

print(f"{len(failures)} failed" if failures else "reliability regressions: all checks passed")
sys.exit(1 if failures else 0)
