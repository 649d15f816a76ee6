#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The Slurm launcher's requests without a cluster (part of `make test`): the rate it assumes is
the one docs/performance.md reports, the time and memory it asks for, the split of a run longer
than the partition's limit into chained parts, Slurm's time formats, and the job script.

    PYTHONPATH=SRC/pipelines:SRC/tests/pipelines tests/slurm/test_launch.py SRC   (as ctest runs it)
"""
import os
import re
import subprocess
import sys

from checks import check, finish
from slurm import launch

src = os.path.abspath(sys.argv[1])

# The rate is the measured one (a re-measurement that changes the doc must change the launcher).
perf = open(os.path.join(src, "docs", "performance.md")).read()
one = re.search(r"\*\*One thread: ([0-9.]+e[0-9]+) particle-steps/s\*\*", perf)
two = re.search(r"\*\*Two threads: [0-9.e]+ = ([0-9.]+)×\*\*", perf)
check(one is not None and float(one.group(1)) == launch.RATE_ONE_THREAD,
      f"one-thread rate {launch.RATE_ONE_THREAD:g} is docs/performance.md's ({one and one.group(1)})")
check(two is not None and float(two.group(1)) == launch.SPEEDUP_TWO_THREADS,
      f"two-thread speed-up {launch.SPEEDUP_TWO_THREADS} is docs/performance.md's ({two and two.group(1)})")
check(launch.rate(2) == launch.RATE_ONE_THREAD * launch.SPEEDUP_TWO_THREADS, "two threads: the measured speed-up")
check(launch.rate(1, 2e6) == 2e6, "SLURM_RATE overrides the rate")

# Slurm's time formats.
for text, want in (("1-00:00:00", 86400), ("4:00:00", 14400), ("30", 1800), ("45:30", 2730), ("2-12", 216000),
                   ("infinite", None), ("UNLIMITED", None)):
    check(launch.parse_time_limit(text) == want, f"time limit {text!r} = {want} s")
check(launch.slurm_time(3601) == "0-01:01:00" and launch.slurm_time(86400) == "1-00:00:00",
      "requests round up to whole minutes")

# The paper run (wetshear-dem plan --config pipelines/scenes/paper.toml): 14 273 particles,
# 1.48e7 steps, one thread: 37 170 s of compute at 5.67e6 particle-steps/s.
paper = {"free": 13259, "wall": 1014, "particles_from": "estimate", "steps": 14766826, "fill_free": 13259,
         "fill_steps_max": 369171, "threads": 1, "checkpoint_interval_s": 600}
compute = 14273 * 14766826 / 5.67e6
r = launch.request(paper, "run", 1.5, None, 2)
check(abs(r["compute_s"] - compute) < 1e-6 * compute, f"paper run: {compute:.0f} s of compute")
check(r["time_s"] == 1.5 * compute + launch.STARTUP_S and r["parts"] == 1 and r["cpus"] == 1,
      f"no limit: one part of 1.5 x compute + start-up ({r['time_s'] / 3600:.2f} h)")
check(abs(r["core_hours"] - r["time_s"] / 3600) < 1e-9, "core-hours: CPUs x requested time")
check(r["mem_mb"] == int(-(-1.5 * (launch.MEM_BASE_MB + launch.MEM_PER_PARTICLE_KB * 14273 / 1024) // 1)),
      f"memory: 1.5 x (base + per particle) = {r['mem_mb']} MB")
r4 = launch.request(paper, "run", 1.5, 4 * 3600, 2)
per_part = 4 * 3600 - launch.SIGNAL_MARGIN_S - launch.STARTUP_S
check(r4["parts"] == -(-r["time_s"] // per_part) == 4 and r4["time_s"] == 4 * 3600,
      f"a 4 h partition: {r4['parts']} chained parts of 4 h")
check(r4["max_requeues"] == 3 + 2, "requeues: the parts after the first plus the retries")
check(launch.request(paper, "run", 2.0, None, 2)["time_s"] > r["time_s"], "a larger safety factor asks for more")
two_threads = dict(paper, threads=2)
r2 = launch.request(two_threads, "run", 1.5, None, 2)
check(r2["cpus"] == 2 and abs(r2["compute_s"] * 1.78 - compute) < 1e-6 * compute, "run.threads = 2: 2 CPUs, 1.78x")
tiny = dict(paper, free=302, wall=134, steps=14767, fill_free=407, fill_steps_max=73835)
check(launch.request(tiny, "run", 1.5, None, 2)["time_s"] == launch.MIN_WALL_S, "a short run asks for the minimum")
fill = launch.request(paper, "fill", 1.5, None, 2)
check(fill["particles"] == 13259 + 1014 and fill["steps"] == 369171, "the fill: inserted particles, fill.t_max steps")

# Requests that cannot work are refused with exit 2 and the key.
for args, what in (((paper, "run", 0.5, None, 2), "SLURM_SAFETY"), ((paper, "run", 1.5, 300, 2), "SLURM_TIME_LIMIT"),
                   ((dict(paper, fill_steps_max=10**9), "fill", 1.5, 3600, 2), "fill.t_max")):
    p = subprocess.run([sys.executable, "-c", f"from slurm import launch; launch.request(*{args!r})"],
                       capture_output=True, text=True)
    check(p.returncode == 2 and what in p.stderr, f"refused with exit 2 naming {what}: {p.stderr.strip()[:120]}")

# The job script: one srun step, requeue on exit 75 for a run, the options of SLURM_ARGS.
r4["kind"] = "run"
script = launch.job_script("ws-x", ["/b/wetshear-dem", "run", "--out", "/r/x.h5"], r4, "/r/x.h5.slurm.log", "/src",
                           "long", "proj1", "--qos=big --constraint skylake")
for want in ("#SBATCH --cpus-per-task=1", "#SBATCH --time=0-04:00:00", "#SBATCH --requeue",
             f"#SBATCH --signal=TERM@{launch.SIGNAL_MARGIN_S}", "#SBATCH --partition=long", "#SBATCH --account=proj1",
             "#SBATCH --qos=big", "#SBATCH --constraint skylake", "srun --ntasks=1 --cpus-per-task=1 /b/wetshear-dem run",
             "if [ $rc -eq 75 ] && [ \"${SLURM_RESTART_COUNT:-0}\" -lt 5 ]", "scontrol requeue"):
    check(want in script, f"job script has {want!r}")
fill["kind"] = "fill"
fs = launch.job_script("ws-p", ["/b/wetshear-dem", "fill"], fill, "/r/p.log", "/src")
check("--requeue" not in fs and "scontrol requeue" not in fs, "a fill job has no checkpoint and does not requeue")

# A shear-box run (wetshear-dem plan of box-tiny: 200 particles, no walls): the box's measured cost
# per particle-step (docs/shear-box.md), a job without packing that checkpoints and requeues like a run.
box_doc = open(os.path.join(src, "docs", "shear-box.md")).read()
cost = re.search(r"([0-9.]+e-[0-9]+) s per\s+particle-step", box_doc)
check(cost is not None and abs(1 / float(cost.group(1)) - launch.BOX_RATE_ONE_THREAD) < 1e-6 * launch.BOX_RATE_ONE_THREAD,
      f"the box's one-thread rate {launch.BOX_RATE_ONE_THREAD:.4g} is docs/shear-box.md's ({cost and cost.group(1)})")
box = {"scene": "shear-box", "free": 200, "wall": 0, "particles_from": "box.n_particles", "steps": 10**6,
       "fill_free": 0, "fill_steps_max": 0, "threads": 1, "checkpoint_interval_s": 600}
rb = launch.request(box, "box", 1.5, None, 2)
check(abs(rb["compute_s"] - 200 * 10**6 * 3.4e-7) < 1e-6, f"box run: 200 x 1e6 particle-steps at 3.4e-7 s each "
      f"({rb['compute_s']:.0f} s)")
rb["kind"] = "box"
bs = launch.job_script("ws-b", ["/b/wetshear-dem", "run", "--out", "/r/b.h5"], rb, "/r/b.log", "/src")
check("--requeue" in bs and "scontrol requeue" in bs and "--packing" not in bs,
      "a box job requeues from its checkpoint and has no packing")
finish("slurm launcher")
