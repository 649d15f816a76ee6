#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""`make test-slurm` (issue 18): the tiny sweep through a real, private Slurm cluster.

Starts munged, slurmctld and slurmd on loopback with their own key, config and state under
BUILD/slurm-test (tests/slurm/cluster.sh), then checks that
  1. `make pipeline SWEEP=tiny LAUNCHER=slurm` ends with the files of the local launcher, bit for
     bit (packing, run files), and the same calibration, laws and report;
  2. `DRY=1` prints the job scripts and the core-hours total without submitting anything;
  3. a job sent `scancel --signal=TERM` while running checkpoints, requeues itself, resumes where
     it stopped and ends bitwise identical to an uninterrupted run; a launcher interrupted (as
     by Ctrl-C on make) while the job runs leaves it running, and started again re-attaches;
and stops every daemon it started (by pid), also when a check fails or the test is interrupted.

    PYTHONPATH=SRC/pipelines:SRC/tests/pipelines tests/slurm/test_slurm.py SRC BUILD   (as make test-slurm runs it)
"""
import json
import os
import re
import signal
import subprocess
import sys
import time

import h5py
import numpy as np

from checks import check, failures, finish, fresh
from report_compare import report_body

src, build = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
root = os.path.join(build, "slurm-test")
cluster = os.path.join(root, "cluster")
cluster_sh = os.path.join(src, "tests", "slurm", "cluster.sh")
bindir = os.path.join(build, "bin")
env = dict(os.environ, SLURM_CONF=os.path.join(cluster, "slurm.conf"), WETSHEAR_TEST_CLUSTER=cluster)
timings = {}


def stop_cluster():
    subprocess.run([cluster_sh, "stop", cluster], env={k: v for k, v in os.environ.items()
                                                       if k != "WETSHEAR_TEST_CLUSTER"})


def on_signal(sig, _frame):
    raise SystemExit(128 + sig)  # unwinds through the finally below: the cluster is stopped


def make_pipeline(results, *extra):
    t = time.monotonic()
    r = subprocess.run(["make", "--no-print-directory", "pipeline", "SWEEP=tiny", f"RESULTS={results}",
                        f"BUILD={build}", *extra], cwd=src, env=env, capture_output=True, text=True)
    return r, time.monotonic() - t


def datasets(path):
    """Every dataset of an HDF5 file as raw bytes, by name (the bits, not the values)."""
    out = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda name, obj: out.__setitem__(name, np.asarray(obj[()]).tobytes())
                     if isinstance(obj, h5py.Dataset) else None)
    return out


def same_bits(a, b, what):
    da, db = datasets(a), datasets(b)
    differ = sorted(k for k in set(da) | set(db) if da.get(k) != db.get(k))
    check(bool(da) and not differ, f"{what}: bitwise identical ({len(da)} datasets){' differ: ' + str(differ[:5]) if differ else ''}")


def strip_paths(obj, dirs):
    """A calibration or laws JSON with the results folder taken out of every string."""
    if isinstance(obj, dict):
        return {k: strip_paths(v, dirs) for k, v in obj.items()}
    if isinstance(obj, list):
        return [strip_paths(v, dirs) for v in obj]
    if isinstance(obj, str):
        for d in dirs:
            obj = obj.replace(d, "RESULTS")
        return obj
    return obj


def run_tiny_sweeps():
    local, slurm = os.path.join(root, "local"), os.path.join(root, "slurm")
    r, timings["local"] = make_pipeline(local)
    check(r.returncode == 0, "the tiny sweep with the local launcher: " + r.stderr[-1500:])
    r, timings["slurm"] = make_pipeline(slurm, "LAUNCHER=slurm")
    check(r.returncode == 0, "make pipeline SWEEP=tiny LAUNCHER=slurm: " + (r.stdout + r.stderr)[-3000:])
    if r.returncode != 0:
        return local
    lt, st = os.path.join(local, "tiny"), os.path.join(slurm, "tiny")
    same_bits(f"{lt}/packing.h5", f"{st}/packing.h5", "packing from the Slurm fill job")
    man = json.load(open(f"{lt}/manifest.json"))
    for run in man["runs"]:
        n = run["name"]
        same_bits(f"{lt}/runs/{n}.h5", f"{st}/runs/{n}.h5", f"run {n} from its Slurm job")
        script = open(f"{st}/runs/{n}.h5.slurm.sh").read()
        check("#SBATCH --cpus-per-task=1" in script and "#SBATCH --requeue" in script and
              f"#SBATCH --signal=TERM@" in script, f"{n}: job script asks for 1 CPU, requeue and the TERM signal")
        log = open(f"{st}/runs/{n}.h5.slurm.log").read()
        check("steps in" in log and "wrote" in log, f"{n}: the job log has the run's summary line")
        check(not os.path.exists(f"{st}/runs/{n}.h5.slurm-job"), f"{n}: no job id left once done")
        cl = strip_paths(json.load(open(f"{lt}/runs/{n}.calib.json")), [local, slurm, lt, st])
        cs = strip_paths(json.load(open(f"{st}/runs/{n}.calib.json")), [local, slurm, lt, st])
        check(cl == cs, f"{n}: the same calibration")
    ll = strip_paths(json.load(open(f"{lt}/laws.json")), [local, slurm, lt, st])
    ls = strip_paths(json.load(open(f"{st}/laws.json")), [local, slurm, lt, st])
    check(ll == ls, "the same laws.json")
    check(report_body(f"{lt}/report/report.md", local) == report_body(f"{st}/report/report.md", slurm),
          "the same report (apart from wall times)")
    r = subprocess.run(["make", "--no-print-directory", "-q", "-f", f"{st}/sweep.mk", "all"], cwd=src, env=env)
    check(r.returncode == 0, "a second make has nothing to do (no job is submitted)")
    return local


def dry_run():
    dry = os.path.join(root, "dry")
    before = squeue_ids()
    r, _ = make_pipeline(dry, "LAUNCHER=slurm", "DRY=1")
    check(r.returncode == 0, "DRY=1 with the Slurm launcher: " + r.stderr[-1500:])
    man = json.load(open(f"{dry}/tiny/manifest.json"))
    jobs = len(man["runs"]) + len({r["packing"] for r in man["runs"]})  # a job per run and per fill
    check(jobs == 7 and r.stdout.count("#!/bin/bash") == jobs and r.stdout.count("#SBATCH --time=") == jobs,
          f"DRY=1 prints {jobs} job scripts (two fills and five runs): {r.stdout.count('#!/bin/bash')}")
    m = re.search(rf"slurm: {jobs} jobs, {jobs} parts, ([0-9.e+]+) core-hours requested", r.stdout)
    check(m is not None and float(m.group(1)) > 0, "DRY=1 prints the total core-hours: " + r.stdout[-300:])
    check(squeue_ids() == before and not os.path.exists(f"{dry}/tiny/packing.h5"), "DRY=1 submits nothing")


def squeue_ids():
    return subprocess.run(["squeue", "-h", "-o", "%i"], env=env, capture_output=True, text=True).stdout.split()


def launcher_cmd(out, packing, args):
    return ["/usr/bin/python3", "pipelines/slurm/launch.py", "job", "--kind", "run", "--name", "ws-term", "--bin",
            bindir, "--scene", "pipelines/scenes/tiny.toml", "--out", out, "--packing", packing, "--args", args]


def wait_for(what, cond, timeout=90):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if cond():
            return True
        time.sleep(0.2)
    check(False, f"{what} within {timeout} s")
    return False


def sigterm_requeue(local):
    """One run, longer than the sweep's, stopped by scancel --signal=TERM while it runs; then,
    in its second part, the launcher is interrupted as by Ctrl-C on make and started again."""
    d = os.path.join(root, "term")
    os.makedirs(d)
    lt = os.path.join(local, "tiny")
    run = json.load(open(f"{lt}/manifest.json"))["runs"][-1]
    name, packing = run["name"], f"{lt}/{run['packing']}.h5"  # a replica's run needs its own packing (run.seed)
    sets = open(f"{lt}/runs/{name}.args").read().split() + ["--set", "time.t_end=2.0"]
    with open(f"{d}/run.args", "w") as f:
        f.write(" ".join(sets) + "\n")
    ref, out, log = f"{d}/uninterrupted.h5", f"{d}/stopped.h5", f"{d}/stopped.h5.slurm.log"
    subprocess.run([f"{bindir}/wetshear-dem", "run", "--config", "pipelines/scenes/tiny.toml", "--packing",
                    packing, *sets, "--out", ref, "--quiet"], cwd=src, check=True)
    first = subprocess.Popen(launcher_cmd(out, packing, f"{d}/run.args"), cwd=src, env=env,
                             stderr=subprocess.PIPE, text=True, start_new_session=True)
    ids = []

    def running(part):
        if not ids and os.path.exists(f"{out}.slurm-job"):
            ids.append(open(f"{out}.slurm-job").read().strip())
        return bool(ids) and squeue_state(ids[0]) == "RUNNING" and f"restart {part}" in _read(log)

    if not wait_for("the run's job is running", lambda: running(0)):
        first.kill()
        return
    job_id = ids[0]
    time.sleep(2.0)  # well into the shear loop (the whole run takes ~10 s here)
    t_signal = time.monotonic()
    r = subprocess.run(["scancel", "--signal=TERM", job_id], env=env, capture_output=True, text=True)
    check(r.returncode == 0, "scancel --signal=TERM " + job_id + r.stderr)
    # The requeued part: Ctrl-C on make ends the launcher (and its sbatch --wait), not the job.
    if wait_for("the requeued job runs again", lambda: running(1)):
        timings["requeue"] = time.monotonic() - t_signal
    os.killpg(first.pid, signal.SIGINT)
    _, err1 = first.communicate(timeout=30)
    check(squeue_state(job_id) in ("RUNNING", "COMPLETING"), "the job runs on after the launcher was interrupted")
    second = subprocess.run(launcher_cmd(out, packing, f"{d}/run.args"), cwd=src, env=env,
                            stderr=subprocess.PIPE, text=True, timeout=240)
    check(second.returncode == 0, "the launcher started again ends with the run complete: " + second.stderr[-1500:])
    check(f"re-attaching to job {job_id}" in second.stderr and ": job " not in second.stderr,
          "it re-attached to the running job instead of submitting another")
    check(err1.count(": job ") == 1, "one submission: the requeue kept the job id")
    text = _read(log)
    stop = re.search(r"stopped by SIGTERM at t = (\S+) s \(step (\d+) of (\d+)\)", text)
    check(stop is not None and 0 < int(stop.group(2)) < int(stop.group(3)),
          "the run checkpointed mid-run on SIGTERM (exit 75)")
    check(f"requeueing job {job_id}" in text and "restart 1" in text, "the job requeued itself and ran again")
    resume = re.search(r"resuming \S+ at t = (\S+) s", text)
    check(stop is not None and resume is not None and resume.group(1) == stop.group(1),
          "the resumed part starts where the signal stopped it (no simulated time lost)")
    if os.path.exists(out):
        same_bits(ref, out, "the SIGTERM-stopped, requeued, re-attached run against an uninterrupted one")
    check(not os.path.exists(f"{out}.ckpt") and not os.path.exists(f"{out}.slurm-job"),
          "checkpoint and job id are gone once the run is complete")


def squeue_state(job_id):
    return subprocess.run(["squeue", "-h", "-j", job_id, "-o", "%T"], env=env, capture_output=True,
                          text=True).stdout.strip()


def _read(path):
    try:
        return open(path).read()
    except FileNotFoundError:
        return ""


def leftovers():
    """Processes still carrying the cluster's mark (zombies awaiting their parent do not run)."""
    left = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            environ = open(f"/proc/{pid}/environ", "rb").read().split(b"\0")
            state = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if f"WETSHEAR_TEST_CLUSTER={cluster}".encode() in environ and state != "Z":
            left.append(int(pid))
    return left


def main():
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, on_signal)
    fresh(root)
    t0 = time.monotonic()
    try:
        r = subprocess.run([cluster_sh, "start", cluster], env=dict(os.environ), capture_output=True, text=True)
        check(r.returncode == 0, "the private cluster starts: " + r.stderr[-2000:])
        if r.returncode == 0:
            local = run_tiny_sweeps()
            dry_run()
            if not failures:
                sigterm_requeue(local)
    finally:
        stop_cluster()
    check(not leftovers(), "every daemon and job step of the cluster has stopped")
    timings["total"] = time.monotonic() - t0
    print("timings: " + ", ".join(f"{k} {v:.1f} s" for k, v in timings.items()))
    finish("slurm")


main()
