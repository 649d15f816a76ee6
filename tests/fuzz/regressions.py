#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Regression tests of issue 22's items 1-13 and issue 32's items 2-10 (docs/reliability.md), against
the real binaries (issue 32's item 1, sweep files: tests/pipelines/sweep_hostile.py).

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
sys.path.insert(0, os.path.join(ROOT, "pipelines"))
import json_checksum  # noqa: E402  (the checksum of the documents, issue 32 item 9)
import faults  # noqa: E402  (tests/fuzz: a SIGTERM in the time loop, after the handlers)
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
P, R = faults.base_inputs(DEM, TINY, S)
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
        # --disk: past the estimate of issue 32 item 8 (it would refuse with exit 2), to the write itself
        for name, argv in [("fill", [DEM, "fill", "--config", TINY, "--out", f"{m}/out.h5", "--quiet", "--disk", "1000"]),
                           ("run", [DEM, "run", "--config", TINY, "--packing", P, "--out", f"{m}/out.h5", "--quiet",
                                    "--disk", "1000"] + SHORT),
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
json_checksum.write_json(bad, doc)  # a wrong document with a valid checksum: the reader's own checks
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
json_checksum.write_json(f"{S}/null.calib.json", doc)
rc, err, _ = run([CAL, "laws", f"{S}/null.calib.json", "--out", f"{S}/o9.json"])
check(rc == 2 and "null.calib.json" in err and "[json.exception" not in err,
      f"9 laws on \"model\": null: exit 2 naming the file, no library code (rc {rc}: {err.strip()[-120:]})")
runs = json.load(open(f"{DATA}/run.calib.json"))
runs["yield_fit"] = {"mu": None}
json_checksum.write_json(f"{S}/null.run.calib.json", runs)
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

# ---------------------------------------------------------------- issue 32
def fresh(name):
    d = f"{S}/{name}"
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    return d


def new_files(d, before):
    return sorted(set(os.listdir(d)) - set(before))


# 32.2 No command writes over one of its inputs, sidecars included, under any alias.
d = fresh("i32-2")
shutil.copy(P, f"{d}/R.h5.ckpt")
shutil.copy(P, f"{d}/Q.xmf")
shutil.copy(TINY, f"{d}/R.h5.xmf")
shutil.copy(R, f"{d}/W.xmf")
os.makedirs(f"{d}/O.h5_vtu")
shutil.copy(P, f"{d}/O.h5_vtu/p.h5")
shutil.copy(os.path.join(ROOT, "pipelines", "sweeps", "tiny.toml"), f"{d}/S.toml")
shutil.copy(P, f"{d}/T.h5.partial-999999")  # named like a dead writer's temporary of T.h5
os.symlink(f"{d}/R.h5.ckpt", f"{d}/link.ckpt")
for what, argv, victim in [
        ("run --packing R.h5.ckpt --out R.h5 --no-resume",
         [DEM, "run", "--config", TINY, "--packing", f"{d}/R.h5.ckpt", "--out", f"{d}/R.h5", "--no-resume", "--quiet"],
         "R.h5.ckpt"),
        ("run --packing Q.xmf --out Q", [DEM, "run", "--config", TINY, "--packing", f"{d}/Q.xmf", "--out", f"{d}/Q",
                                         "--quiet"], "Q.xmf"),
        ("run --config R.h5.xmf --out R.h5", [DEM, "run", "--config", f"{d}/R.h5.xmf", "--packing", P, "--out",
                                              f"{d}/./R.h5", "--quiet"], "R.h5.xmf"),
        ("run --packing O.h5_vtu/p.h5 --out O.h5", [DEM, "run", "--config", TINY, "--packing", f"{d}/O.h5_vtu/p.h5",
                                                    "--out", f"{d}/O.h5", "--quiet"], "O.h5_vtu/p.h5"),
        ("cg W.xmf --out W", [DEM, "cg", f"{d}/W.xmf", "--window", "0.1,0.3", "--out", f"{d}/W"], "W.xmf"),
        ("laws --select S.toml --out S.toml", [CAL, "laws", C, "--select", f"{d}/S.toml", "--out", f"{d}/S.toml",
                                               "--allow-partial"], "S.toml"),
        ("run --packing T.h5.partial-999999 --out T.h5",
         [DEM, "run", "--config", TINY, "--packing", f"{d}/T.h5.partial-999999", "--out", f"{d}/T.h5", "--quiet"] + SHORT,
         "T.h5.partial-999999"),
]:
    h = sha(f"{d}/{victim}")
    rc, err, dt = run(argv)
    # an input named like a dead writer's temporary of the output is read, not cleaned up
    temporary = ".partial-" in victim
    check((rc == 0 if temporary else rc == 2 and "input" in err) and os.path.exists(f"{d}/{victim}")
          and sha(f"{d}/{victim}") == h, f"32.2 {what}: exit {0 if temporary else 2}, the input unchanged "
                                         f"(rc {rc}, {dt:.2f} s) {err[-200:]}")
rc, err, _ = run([CON, "predict", "--laws", f"{DATA}/laws.json", "--config", TINY, "--out", f"{d}/X.band.csv",
                  "--csv", f"{d}/X"])
check(rc == 2 and not os.path.exists(f"{d}/X.band.csv"), f"32.2 predict --out X.band.csv --csv X: exit 2 (rc {rc})")

# 32.3 Every check before the first write; a failed command leaves nothing new.
d = fresh("i32-3")
shutil.copy(R, f"{d}/R.h5")
for n in ("1", "-1", "721", "2147483648"):
    before = os.listdir(d)
    rc, err, _ = run([DEM, "xdmf", f"{d}/R.h5", "--revolve", n])
    check(rc == 2 and new_files(d, before) == [], f"32.3 xdmf --revolve {n}: exit 2, nothing written "
                                                  f"({new_files(d, before)}, rc {rc})")
shutil.copy(C, f"{d}/a.calib.json")
shutil.copy(C, f"{d}/b.calib.json")
os.makedirs(f"{d}/b.ct.json")
before = os.listdir(d)
rc, err, _ = run([CON, "invert", f"{d}/a.calib.json", f"{d}/b.calib.json"])
check(rc == 2 and new_files(d, before) == [], f"32.3 invert a b with b.ct.json a directory: exit 2, no a.ct.json "
                                              f"({new_files(d, before)}, rc {rc})")
shutil.copy(R, f"{d}/a.h5")
with open(R, "rb") as f:
    data = f.read()
with open(f"{d}/b.h5", "wb") as f:
    f.write(data[: len(data) // 2])
before = os.listdir(d)
rc, err, _ = run([CAL, "run", f"{d}/a.h5", f"{d}/b.h5", "--p-min", "0"])
check(rc == 2 and new_files(d, before) == [], f"32.3 calibrate run a.h5 b.h5, b damaged: exit 2, no a.calib.json "
                                              f"({new_files(d, before)}, rc {rc})")
os.remove(f"{d}/b.h5")
shutil.rmtree(f"{d}/b.ct.json")
for what, argv in [("calibrate run", [CAL, "run", f"{d}/a.h5", "--p-min", "0"]),
                   ("invert", [CON, "invert", f"{d}/a.calib.json"]),
                   ("predict --csv (JSON on stdout)", [CON, "predict", "--laws", f"{DATA}/laws.json", "--config", TINY,
                                                       "--csv", f"{d}/P"])]:
    before = os.listdir(d)
    with open("/dev/full", "w") as full:
        rc, err, _ = run(argv, stdout=full)
    check(rc == 1 and new_files(d, before) == [], f"32.3 {what} > /dev/full: exit 1, nothing new "
                                                  f"({new_files(d, before)}, rc {rc})")

# 32.4 A resume never mixes settings: a key that changes the output, or another packing, is
# refused with exit 2 naming it; run.threads may change; the run file records the packing.
d = fresh("i32-4")
P2 = f"{d}/packing2.h5"  # a valid packing for the same scene with other bytes
shutil.copy(P, P2)
with h5py.File(P2, "a") as f:
    f.attrs["note"] = "another packing"
out = f"{d}/res.h5"
argv = [DEM, "run", "--config", TINY, "--packing", P, "--out", out, "--quiet", "--set", "time.t_end=1.0"]
rc, _ = faults.stop_in_loop(argv, out + ".ckpt", 0.6)
check(rc == 75 and os.path.exists(out + ".ckpt"), f"32.4 setup: SIGTERM leaves a checkpoint (rc {rc})")
ck = sha(out + ".ckpt")
for what, extra, word in [("output.ts_interval", ["--set", "output.ts_interval=0.05"], "output.ts_interval"),
                          ("output.keep_snapshots", ["--set", "output.keep_snapshots=true"], "output.keep_snapshots"),
                          ("scene.name", ["--set", "scene.name=other"], "scene.name")]:
    rc, err, dt = run(argv + extra)
    check(rc == 2 and word in err and dt < 5 and sha(out + ".ckpt") == ck and not os.path.exists(out),
          f"32.4 resume with another {what}: exit 2 naming it, the checkpoint kept (rc {rc}) {err[-200:]}")
rc, err, _ = run([a if a != P else P2 for a in argv])
check(rc == 2 and "packing_sha256" in err and sha(out + ".ckpt") == ck,
      f"32.4 resume with another --packing: exit 2 naming the packing (rc {rc}) {err[-200:]}")
shutil.copy(P, f"{d}/same-bytes.h5")
rc, err, _ = run([a if a != P else f"{d}/same-bytes.h5" for a in argv] + ["--set", "run.threads=2"])
import hashlib  # noqa: E402
with h5py.File(out) as f:
    rec = (f.attrs.get("packing"), f.attrs.get("packing_sha256"))
want = hashlib.sha256(open(P, "rb").read()).hexdigest()
check(rc == 0 and rec[1] == want and rec[0] == f"{d}/same-bytes.h5",
      f"32.4 resume with the same packing under another name and run.threads=2 completes; the run file records "
      f"the packing's path and SHA-256 (rc {rc}, {rec}) {err[-200:]}")

# 32.8 Limits above the machine: the estimate before any compute, exit 2 giving it; --memory
# and --disk stand for another machine; an allocation that fails anyway is a clear exit 1.
d = fresh("i32-8")
PAPER = os.path.join(ROOT, "pipelines", "scenes", "paper.toml")
for what, argv, words in [
        ("a 2.2 M-particle fill with --memory 1", [DEM, "fill", "--config", PAPER, "--out", f"{d}/big.h5", "--quiet",
                                                   "--set", "particles.d_mean=0.4e-3", "--memory", "1"],
         ["2.19 GiB of memory", "2.23e+06 particles", "--memory"]),
        ("a fine field grid with --memory 0.05", [DEM, "run", "--config", TINY, "--packing", P, "--out", f"{d}/g.h5",
                                                  "--quiet", "--set", "cg.spacing=0.05", "--memory", "0.05"],
         ["field-grid nodes", "GiB of memory"]),
        ("kept snapshots with --disk 1e-6", [DEM, "run", "--config", TINY, "--packing", P, "--out", f"{d}/s.h5", "--quiet",
                                             "--set", "output.keep_snapshots=true", "--disk", "1e-6"],
         ["kept snapshots", "--disk"]),
        ("--memory -1", [DEM, "run", "--config", TINY, "--packing", P, "--out", f"{d}/s.h5", "--memory", "-1"],
         ["--memory -1"])]:
    rc, err, dt = run(argv, timeout=30)
    check(rc == 2 and all(w in err for w in words) and dt < 10 and os.listdir(d) == [],
          f"32.8 {what}: exit 2 with the estimate before any compute ({dt:.1f} s, rc {rc}) {err[-250:]}")
if faults.SANITIZED:
    print("skip 32.8 an allocation that fails (ulimit -v): AddressSanitizer cannot start under ulimit -v")
else:
    rc, err, dt = run(["bash", "-c", f"ulimit -v 150000; exec {DEM} fill --config {PAPER} --out {d}/big.h5 --quiet "
                       "--set particles.d_mean=0.4e-3 --memory 100"], timeout=90)
    check(rc == 1 and "out of memory" in err and "std::bad_alloc" not in err and os.listdir(d) == [],
          f"32.8 an allocation that fails (ulimit -v): exit 1 saying out of memory (rc {rc}, {dt:.1f} s) {err[-200:]}")

# 32.9 JSON documents carry a content checksum: a changed digit is refused with exit 2 naming
# the file, saying the content changed and naming --accept-edited-json; with it, exit 0 and one
# warning line. Python's json_checksum gives the checksum the C++ programs give.
d = fresh("i32-9")
known = json_checksum.json_text({"a": 1, "b": [0.5, "x"]})
check(known == '{\n  "checksum": "sha256:c072ba557fc68e54c0a9140b941a989d701b3fd9cd25c8888bbcb55cb0bf2760",\n'
      '  "a": 1,\n  "b": [\n    0.5,\n    "x"\n  ]\n}\n', "32.9 Python's checksum: the known answer of test_common")
check(all(json_checksum.problem(open(f).read()) is None for f in (C, f"{DATA}/laws.json", f"{DATA}/run.calib.json")),
      "32.9 the C++ programs' calib.json and the sealed fixtures verify in Python")
text = open(C).read()
i = text.index('"P_avg_Pa": ') + len('"P_avg_Pa": ')
j = i + next(k for k, ch in enumerate(text[i:]) if ch in ",\n")
old_value = float(text[i:j])
digit = j - 1 if text[j - 1].isdigit() else j - 2
edited = text[:digit] + ("1" if text[digit] != "1" else "2") + text[digit + 1:]
new_value = float(edited[i:j])
older = json.dumps({k: v for k, v in json.loads(text).items() if k != "checksum"}, indent=2)  # before checksums
for name, body in [("digit", edited), ("reformatted", json.dumps(json.loads(text), indent=1)), ("older", older)]:
    f = f"{d}/{name}.calib.json"
    with open(f, "w") as g:
        g.write(body)
    why = "no content checksum" if name == "older" else "content changed since it was written"
    for what, argv, out in [("invert", [CON, "invert", f], f"{d}/{name}.ct.json"),
                            ("calibrate laws", [CAL, "laws", f, "--out", f"{d}/{name}.laws.json", "--allow-partial"],
                             f"{d}/{name}.laws.json"),
                            ("predict --runs", [CON, "predict", "--laws", f"{DATA}/laws.json", "--config", TINY,
                                                "--runs", f, "--out", f"{d}/{name}.pred.json"], f"{d}/{name}.pred.json")]:
        before = os.listdir(d)
        rc, err, _ = run(argv)
        check(rc == 2 and f in err and why in err and "--accept-edited-json" in err and new_files(d, before) == [],
              f"32.9 {what} on a {name} calib.json: exit 2 naming the file, the change and the flag, nothing "
              f"written (rc {rc}) {err.strip()[-200:]}")
        rc, err, _ = run(argv + ["--accept-edited-json"])
        warnings = [x for x in err.splitlines() if "--accept-edited-json" in x]
        check(rc == 0 and os.path.exists(out) and len(warnings) == 1 and warnings[0].startswith(
              f"{os.path.basename(argv[0])}: warning: {f}: ") and why in warnings[0],
              f"32.9 {what} --accept-edited-json on a {name} calib.json: exit 0, one warning line (rc {rc}) {err[-300:]}")
ct = json.load(open(f"{d}/digit.ct.json"))
check(new_value != old_value and ct["band"]["P_avg_Pa"] == new_value and json_checksum.problem(
      open(f"{d}/digit.ct.json").read()) is None,
      f"32.9 the accepted edit ({old_value} -> {new_value}) reaches invert's output, which has a checksum of its own")
json_checksum.write_json(f"{d}/py.calib.json", json.load(open(C)))  # Python's json.dumps, not nlohmann's dump
rc, err, _ = run([CON, "invert", f"{d}/py.calib.json"])
check(rc == 0 and "warning" not in err, f"32.9 a document Python wrote with json_checksum is accepted (rc {rc}) {err[-200:]}")
outs = [f"{d}/{n}.{k}.json" for n in ("digit", "reformatted", "older") for k in ("ct", "laws", "pred")]
check(all(json_checksum.problem(open(f).read()) is None for f in outs),
      "32.9 the outputs of invert, laws and predict made from accepted inputs carry checksums of their own")

# 32.8 (remainder) An allocation that fails inside an OpenMP parallel region (the neighbour
# list's, WETSHEAR_TEST_BAD_ALLOC=neighbours) is the same exit 1, not "terminate called" (an
# exception cannot leave the region: it is kept and thrown after it).
d = fresh("i32-8-omp")
for what, argv in [("run, 1 thread", [DEM, "run", "--config", TINY, "--packing", P, "--out", f"{d}/o.h5", "--quiet",
                                      "--set", "run.threads=1"] + SHORT),
                   ("run, 2 threads", [DEM, "run", "--config", TINY, "--packing", P, "--out", f"{d}/o.h5", "--quiet",
                                       "--set", "run.threads=2"] + SHORT),
                   ("fill, 6 173 particles on 2 threads: the region's second thread fails",
                    [DEM, "fill", "--config", os.path.join(ROOT, "pipelines", "scenes", "quick.toml"), "--out",
                     f"{d}/o.h5", "--quiet", "--set", "run.threads=2"])]:
    p = subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, timeout=60,
                       env=dict(os.environ, WETSHEAR_TEST_BAD_ALLOC="neighbours"))
    err = p.stderr.decode(errors="replace")
    check(p.returncode == 1 and "out of memory" in err and "terminate called" not in err and os.listdir(d) == [],
          f"32.8 an allocation failing in the neighbour list's OpenMP region ({what}): exit 1 saying out of memory, "
          f"nothing left (rc {p.returncode}, {os.listdir(d)}) {err[-200:]}")

# 32.5 The output lock cannot race: a process delayed between its open and its flock (while
# the first holder finished and removed the lock file, and a third took a new one) must not
# write the output beside the third.
d = fresh("i32-5")
out = f"{d}/race.h5"
base = [DEM, "run", "--config", TINY, "--packing", P, "--out", out, "--quiet", "--no-resume"]
late = subprocess.Popen(base + SHORT, stderr=subprocess.PIPE, env=dict(os.environ, WETSHEAR_TEST_LOCK_DELAY_MS="2500"))
time.sleep(0.3)  # `late` has opened race.h5.lock and sleeps before its flock
rc1, err1, _ = run(base + SHORT)  # takes the lock, runs, removes race.h5.lock
third = subprocess.Popen(base + ["--set", "time.t_end=5"], stderr=subprocess.PIPE)  # holds a new lock file
rc_late = late.wait(60)
third.send_signal(signal.SIGTERM)  # it held the lock all the while the delayed one tried
rc_third = third.wait(120)
check(rc1 == 0 and rc_late == 2 and rc_third == 75,
      f"32.5 lock race (injected delay): the delayed writer exits 2 while the third holds the lock "
      f"(first {rc1}, delayed {rc_late}, third {rc_third})")

# 32.6 A signal during start-up (before the handlers used to be installed) stops the run with
# exit 75 (with a checkpoint once it computes, with nothing written before: hang_regressions.py);
# the same command then completes. Temporaries of dead writers of
# the XDMF sidecar, the PVD series and the VTU folder are removed.
d = fresh("i32-6")
for delay in (0, 0.01, 0.03, 0.06, 0.1, 0.15):  # after main installed the handlers (faults.catching)
    out = f"{d}/sig.h5"
    argv = [DEM, "run", "--config", TINY, "--packing", P, "--out", out, "--quiet", "--set", "time.t_end=0.3"]
    p = subprocess.Popen(argv, stderr=subprocess.PIPE)
    faults.catching(p)
    time.sleep(delay)
    p.send_signal(signal.SIGTERM)
    rc = p.wait(60)
    rc2, err2, _ = run(argv)
    check(rc == 75 and rc2 == 0 and h5py.is_hdf5(out), f"32.6 SIGTERM {delay} s after the handlers: exit 75, then "
                                                       f"the resume completes (rc {rc}, {rc2})")
    os.remove(out)
out = f"{d}/lit.h5"
os.makedirs(f"{out}_vtu")
stale = [f"{out}.xmf.partial-999999", f"{out}.pvd.partial-999999", f"{out}_vtu/snap_0000000.vtu.partial-999999"]
alive = f"{out}.xmf.partial-{os.getpid()}"
for n in stale + [alive]:
    open(n, "w").close()
rc, err, _ = run([DEM, "run", "--config", TINY, "--packing", P, "--out", out, "--quiet",
                  "--set", "output.snapshot_interval=0.01"] + SHORT)
check(rc == 0 and not any(os.path.exists(n) for n in stale) and os.path.exists(alive),
      f"32.6 stale .xmf/.pvd/_vtu temporaries of dead writers removed, a live writer's kept (rc {rc}, "
      f"{[n for n in stale if os.path.exists(n)]})")
os.remove(alive)

print(f"{len(failures)} failed" if failures else "reliability regressions: all checks passed")
sys.exit(1 if failures else 0)
