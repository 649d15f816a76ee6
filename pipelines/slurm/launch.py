#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Run one DEM target of a sweep as a Slurm job (docs/cluster.md).

The makefile that pipelines/sweep.py writes with `--launcher slurm` calls this for the shared
packing and for every DEM run, where the local launcher runs `wetshear-dem` itself. Make stays
the orchestrator: this program returns 0 exactly when the target file is complete.

    launch.py job --kind run|fill|box --bin BIN --scene SCENE --out FILE [--packing P] [--args FILE] ...
    launch.py dry LEDGER        # reads `make -n` output on stdin: job scripts and the core-hours total

A job: `sbatch --wait` of a generated script (FILE.slurm.sh, log FILE.slurm.log) whose single
`srun` step is the wetshear-dem command. CPUs, memory and wall time come from the scene
(`wetshear-dem plan`: particles and steps) and the rate measured in docs/performance.md, times a
safety factor. On SIGTERM (time limit, preemption, `scancel --signal=TERM`) the run writes its
checkpoint and exits with 75; the script then requeues its job, which resumes from the
checkpoint. A run longer than the partition's limit is so split into chained parts: Slurm sends
SIGTERM `--signal` seconds before each part's limit. The job id is kept in FILE.slurm-job, so a
make that was interrupted re-attaches to a job still queued or running instead of submitting
another; a job that ended without the file but left a checkpoint is resubmitted.
"""
import argparse
import json
import math
import os
import re
import shlex
import shutil
import subprocess
import sys
import time

# Particle-steps per second of one thread on the paper wedge with liquid bridges, the slowest
# model (docs/performance.md, "Against the targets of issue 8"), and the two-thread speed-up.
RATE_ONE_THREAD = 5.67e6
SPEEDUP_TWO_THREADS = 1.78
# The shear box (docs/shear-box.md, "Cost"): 3.4e-7 CPU s per particle-step on one thread with liquid
# bridges, the slower model (dry 2.3e-7), 1000 particles on box-default; the two-thread speed-up is
# taken from the ring's, not measured for the box.
BOX_RATE_ONE_THREAD = 1 / 3.4e-7
EXIT_INTERRUPTED = 75   # wetshear-dem run stopped by SIGTERM/SIGINT: the same command goes on (dem/scene/run.hpp)
SIGNAL_MARGIN_S = 180   # --signal=TERM@: Slurm signals up to 60 s early; the checkpoint takes seconds
STARTUP_S = 60          # per job: loading the packing, writing the run file
MIN_WALL_S = 300
# Resident memory (measured with /usr/bin/time -v on `wetshear-dem run`, docs/cluster.md):
# a base plus a cost per particle; the safety factor applies on top.
MEM_BASE_MB = 64
MEM_PER_PARTICLE_KB = 4.0
ACTIVE = {"PENDING", "RUNNING", "CONFIGURING", "COMPLETING", "SUSPENDED", "REQUEUED", "REQUEUE_FED",
          "REQUEUE_HOLD", "RESIZING", "SIGNALING", "STAGE_OUT", "STOPPED"}
# Our make variables share the SLURM_ prefix with srun's input variables: never hand them on.
OWN_VARS = ("SLURM_ARGS", "SLURM_PARTITION", "SLURM_ACCOUNT", "SLURM_SAFETY", "SLURM_TIME_LIMIT", "SLURM_RATE")


def fail(msg, code=1):
    print(f"launch: {msg}", file=sys.stderr)
    sys.exit(code)


def rate(threads, override=None, box=False):
    """Particle-steps/s of one job: measured for 1 and 2 threads, extrapolated linearly beyond; the
    shear box's (box=True) from its own one-thread measurement."""
    if override:
        return override
    return (BOX_RATE_ONE_THREAD if box else RATE_ONE_THREAD) * (1.0 + (SPEEDUP_TWO_THREADS - 1.0) * (threads - 1))


def parse_time_limit(text):
    """Slurm time ([D-]H:M:S, M:S, M, D-H, 'infinite'/'UNLIMITED') to seconds; None if unlimited."""
    t = text.strip()
    if t.lower() in ("infinite", "unlimited", ""):
        return None
    days = 0
    if "-" in t:
        d, t = t.split("-", 1)
        days = int(d)
        parts = [int(x) for x in t.split(":")]
        parts += [0] * (3 - len(parts))  # D-H, D-H:M, D-H:M:S
        h, m, s = parts
    else:
        parts = [int(x) for x in t.split(":")]
        if len(parts) == 1:
            h, m, s = 0, parts[0], 0
        elif len(parts) == 2:
            h, (m, s) = 0, parts
        else:
            h, m, s = parts
    return ((days * 24 + h) * 60 + m) * 60 + s


def slurm_time(seconds):
    """Seconds to Slurm's D-HH:MM:SS, rounded up to whole minutes."""
    minutes = math.ceil(seconds / 60)
    d, rest = divmod(minutes, 24 * 60)
    h, m = divmod(rest, 60)
    return f"{d}-{h:02d}:{m:02d}:00"


def request(plan, kind, safety, limit_s, retries, rate_override=None):
    """The job's CPUs, memory [MB] and time, and how many parts (requeues) the run needs."""
    if not safety >= 1:
        fail(f"SLURM_SAFETY = {safety}: must be >= 1", 2)
    threads = plan["threads"] if plan["threads"] > 0 else 1  # run.threads = 0 (all cores): one in a job
    cpus = threads
    if kind == "fill":
        particles, steps = plan["fill_free"] + plan["wall"], plan["fill_steps_max"]  # fill.t_max caps the settling
    else:
        particles, steps = plan["free"] + plan["wall"], plan["steps"]
    compute_s = particles * steps / rate(threads, rate_override, box=kind == "box")
    wall_s = max(MIN_WALL_S, safety * compute_s + STARTUP_S)
    mem_mb = math.ceil(safety * (MEM_BASE_MB + MEM_PER_PARTICLE_KB * particles / 1024))
    parts, time_s = 1, wall_s
    if limit_s is not None and wall_s > limit_s:
        if kind == "fill":
            fail(f"the fill needs up to {wall_s / 3600:.2f} h (fill.t_max cap), more than the partition's limit "
                 f"{limit_s / 3600:.2f} h, and cannot be split: raise the limit (SLURM_TIME_LIMIT) or lower fill.t_max", 2)
        if limit_s <= 2 * SIGNAL_MARGIN_S:
            fail(f"SLURM_TIME_LIMIT = {limit_s} s: too short to checkpoint before it (> {2 * SIGNAL_MARGIN_S} s)", 2)
        parts = math.ceil(wall_s / (limit_s - SIGNAL_MARGIN_S - STARTUP_S))
        time_s = limit_s
    return {"cpus": cpus, "threads": threads, "mem_mb": mem_mb, "time_s": time_s, "parts": parts,
            "max_requeues": parts - 1 + retries, "particles": particles, "steps": steps, "compute_s": compute_s,
            "core_hours": cpus * time_s * parts / 3600.0, "particles_from": plan["particles_from"]}


def job_script(name, cmd, req, log, src, partition="", account="", extra=""):
    """The batch script: one srun step; exit 75 requeues the job (up to max_requeues times)."""
    head = [f"--job-name={name}", "--ntasks=1", f"--cpus-per-task={req['cpus']}", f"--mem={req['mem_mb']}M",
            f"--time={slurm_time(req['time_s'])}", f"--output={log}", "--open-mode=append", f"--chdir={src}"]
    if req["kind"] in ("run", "box"):  # a run (the ring's or the box's) checkpoints on SIGTERM
        head += ["--requeue", f"--signal=TERM@{SIGNAL_MARGIN_S}"]
    if partition:
        head.append(f"--partition={partition}")
    if account:
        head.append(f"--account={account}")
    lines = ["#!/bin/bash",
             f"# wetshear {req['kind']} job, generated by pipelines/slurm/launch.py (docs/cluster.md).",
             f"# {req['particles']} particles ({req['particles_from']}) x {req['steps']} steps at "
             f"{rate(req['threads'], box=req['kind'] == 'box'):.3g} particle-steps/s: {req['compute_s'] / 3600:.3g} h of compute; "
             f"{req['parts']} part(s), {req['core_hours']:.3g} core-hours requested."]
    lines += [f"#SBATCH {h}" for h in head]
    for opt in sbatch_lines(extra):
        lines.append(f"#SBATCH {opt}")
    lines += ["set -u",
              f"echo \"[$(date -u +%FT%TZ)] job $SLURM_JOB_ID on $(hostname), restart ${{SLURM_RESTART_COUNT:-0}}\"",
              f"export OMP_NUM_THREADS={req['threads']}",
              f"srun --ntasks=1 --cpus-per-task={req['cpus']} {shlex.join(cmd)}",
              "rc=$?"]
    if req["kind"] in ("run", "box"):  # a run (the ring's or the box's) checkpoints on SIGTERM
        lines += [f"if [ $rc -eq {EXIT_INTERRUPTED} ] && [ \"${{SLURM_RESTART_COUNT:-0}}\" -lt {req['max_requeues']} ]; then",
                  "  echo \"[$(date -u +%FT%TZ)] stopped with exit 75 (resumable); requeueing job $SLURM_JOB_ID\"",
                  "  scontrol requeue \"$SLURM_JOB_ID\"",
                  "fi"]
    lines += ["exit $rc", ""]
    return "\n".join(lines)


def sbatch_lines(extra):
    """SLURM_ARGS ("--qos=long --constraint skylake") as one option per #SBATCH line."""
    opts = []
    for tok in shlex.split(extra):
        if tok.startswith("-") or not opts:
            opts.append(tok)
        else:
            opts[-1] += " " + shlex.quote(tok)
    return opts


def complete(path):
    """The target is done when its file exists and carries the completion mark (common/h5.hpp)."""
    if not os.path.exists(path):
        return False
    import h5py
    try:
        with h5py.File(path, "r") as f:
            return int(f.attrs.get("wetshear_complete", 0)) == 1
    except OSError:
        return False


def job_state(job_id):
    """The job's state from slurmctld, None once it has been purged (MinJobAge)."""
    r = subprocess.run(["scontrol", "show", "job", "-o", str(job_id)], capture_output=True, text=True)
    m = re.search(r"\bJobState=(\S+)", r.stdout)
    return m.group(1) if r.returncode == 0 and m else None


def wait_job(job_id):
    """Re-attach: poll as `sbatch --wait` does (2 s, then x4 up to 32 s) until the job has ended."""
    delay = 2
    while (state := job_state(job_id)) in ACTIVE:
        time.sleep(delay)
        delay = min(32, delay * 4)
    return state


def write_atomic(path, text):
    tmp = f"{path}.partial-{os.getpid()}"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def clean_env():
    return {k: v for k, v in os.environ.items() if k not in OWN_VARS}


def submit_and_wait(script_path, id_path):
    """`sbatch --wait`: the job id goes to id_path as soon as sbatch prints it; returns sbatch's exit code."""
    p = subprocess.Popen(["sbatch", "--parsable", "--wait", script_path], stdout=subprocess.PIPE, text=True,
                         env=clean_env())
    first = p.stdout.readline().strip()
    job_id = first.split(";")[0]
    if job_id.isdigit():
        write_atomic(id_path, job_id + "\n")
        print(f"launch: {os.path.basename(script_path)}: job {job_id}", file=sys.stderr)
    rest = p.stdout.read()
    rc = p.wait()
    if not job_id.isdigit():
        fail(f"sbatch {script_path} failed (exit {rc}): {first} {rest}")
    return rc


def partition_limit(partition, required=True):
    """The time limit of the partition (default: the cluster's default partition, marked '*')."""
    r = subprocess.run(["sinfo", "-h", "-o", "%P %l"], capture_output=True, text=True,
                       env=clean_env()) if shutil.which("sinfo") else None
    if (r is None or r.returncode != 0) and not required:
        return None
    if r is None or r.returncode != 0:
        fail(f"sinfo failed ({r.stderr.strip() if r else 'not installed'}); give the partition's limit as SLURM_TIME_LIMIT")
    for line in r.stdout.splitlines():
        name, limit = line.split()
        if (partition and name.rstrip("*") == partition) or (not partition and name.endswith("*")):
            return parse_time_limit(limit)
    fail(f"SLURM_PARTITION = {partition!r}: not among the partitions sinfo lists ({r.stdout.split()[::2]})", 2)


def job(a):
    src = os.getcwd()
    out = os.path.abspath(a.out)
    sets = shlex.split(open(a.args).read()) if a.args else []
    plan_cmd = [f"{a.bin}/wetshear-dem", "plan", "--config", a.scene, *sets]
    if a.kind == "run" and a.packing and os.path.exists(a.packing):
        plan_cmd += ["--packing", a.packing]
    r = subprocess.run(plan_cmd, capture_output=True, text=True)
    if r.returncode != 0:
        fail(f"{shlex.join(plan_cmd)}: {r.stderr.strip()}", r.returncode)
    plan = json.loads(r.stdout)
    if a.time_limit:
        limit_s = parse_time_limit(a.time_limit)
    else:  # a DRY=1 look away from the cluster finds no limit: no chained parts
        limit_s = partition_limit(a.partition, required=not a.dry)
    req = request(plan, a.kind, a.safety, limit_s, a.retries, a.rate)
    req["kind"] = a.kind
    if a.kind == "fill":
        cmd = [f"{a.bin}/wetshear-dem", "fill", "--config", a.scene, *sets, "--out", out]
    elif a.kind == "box":  # the shear box makes its own start: no packing
        cmd = [f"{a.bin}/wetshear-dem", "run", "--config", a.scene, *sets, "--out", out]
    else:
        cmd = [f"{a.bin}/wetshear-dem", "run", "--config", a.scene, "--packing", os.path.abspath(a.packing), *sets,
               "--out", out]
    script = job_script(a.name, cmd, req, f"{out}.slurm.log", src, a.partition, a.account, a.sbatch_args)
    if a.dry:
        print(script)
        with open(a.dry, "a") as f:
            f.write(json.dumps({"name": a.name, **req}) + "\n")
        return 0
    script_path, id_path = f"{out}.slurm.sh", f"{out}.slurm-job"
    write_atomic(script_path, script)
    submissions = 0
    while not complete(out):
        job_id = open(id_path).read().strip() if os.path.exists(id_path) else ""
        if job_id and job_state(job_id) in ACTIVE:
            print(f"launch: {a.name}: re-attaching to job {job_id}", file=sys.stderr)
            wait_job(job_id)
            continue
        interrupted = a.kind in ("run", "box") and os.path.exists(f"{out}.ckpt")
        if submissions and not interrupted:
            fail(f"{a.name}: job ended without {out} and without a checkpoint; see {out}.slurm.log")
        if submissions > req["max_requeues"]:
            fail(f"{a.name}: {submissions} submissions and still no {out}; see {out}.slurm.log")
        submissions += 1
        submit_and_wait(script_path, id_path)
    if os.path.exists(id_path):
        os.remove(id_path)
    return 0


def dry(a):
    """`make -n` output on stdin: print it, running each launcher line in dry mode; then the total."""
    if os.path.exists(a.ledger):
        os.remove(a.ledger)
    env = dict(os.environ, WETSHEAR_SLURM_DRY=a.ledger)
    for line in sys.stdin:
        if "pipelines/slurm/launch.py job" in line:
            subprocess.run(["bash", "-c", line.strip()], check=True, env=env)
        else:
            sys.stdout.write(line)
    jobs = [json.loads(x) for x in open(a.ledger)] if os.path.exists(a.ledger) else []
    hours = sum(j["core_hours"] for j in jobs)
    compute = sum(j["cpus"] * j["compute_s"] for j in jobs) / 3600
    print(f"slurm: {len(jobs)} jobs, {sum(j['parts'] for j in jobs)} parts, {hours:.4g} core-hours requested "
          f"({compute:.4g} core-hours of compute at the measured rate, before the safety factor)")
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    j = sub.add_parser("job", help="run one DEM target as a Slurm job")
    j.add_argument("--kind", choices=("run", "fill", "box"), required=True,
                   help="run: a ring run from its packing; fill: a packing; box: a shear-box run (no packing)")
    j.add_argument("--name", required=True, help="job name")
    j.add_argument("--bin", required=True, help="directory of the wetshear programs")
    j.add_argument("--scene", required=True)
    j.add_argument("--out", required=True, help="run or packing file to make")
    j.add_argument("--packing", help="settled packing (runs)")
    j.add_argument("--args", help="file with the run's (or the fill's) --set options")
    j.add_argument("--partition", default="")
    j.add_argument("--account", default="")
    j.add_argument("--sbatch-args", default="", help="more sbatch options for every job (SLURM_ARGS)")
    j.add_argument("--safety", type=float, default=1.5, help="factor on the computed time and memory")
    j.add_argument("--time-limit", default="", help="the partition's time limit (default: asked from sinfo)")
    j.add_argument("--rate", type=float, default=None, help="particle-steps/s per job instead of the measured one")
    j.add_argument("--retries", type=int, default=2, help="resubmissions beyond the planned parts")
    d = sub.add_parser("dry", help="job scripts and core-hours of the targets in `make -n` output (stdin)")
    d.add_argument("ledger", help="scratch file for the per-job requests")
    a = ap.parse_args()
    if a.cmd == "job":
        a.dry = os.environ.get("WETSHEAR_SLURM_DRY")
        if a.kind == "run" and not (a.packing and a.args):
            fail("--kind run needs --packing and --args", 2)
        if a.kind == "box" and (a.packing or not a.args):
            fail("--kind box needs --args and no --packing (the shear box makes its own start)", 2)
        return job(a)
    return dry(a)


if __name__ == "__main__":
    try:
        sys.exit(main())
    except KeyboardInterrupt:  # Ctrl-C on make: the job runs on; the next make re-attaches to it
        print("launch: interrupted; the job keeps running, and make re-attaches to it (docs/cluster.md)",
              file=sys.stderr)
        sys.exit(130)
