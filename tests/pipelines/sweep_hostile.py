#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""A sweep file cannot run commands (issue 32 item 1, docs/reliability.md "Sweep files").

  sweep_hostile.py SRC_DIR BIN_DIR SCRATCH_DIR

A corpus of hostile sweep files: shell and make payloads (`$(shell ...)`, `;`, backticks,
`$$(...)`, quotes, a newline and tab, a trailing backslash, `#`) in every value that
pipelines/sweep.py reads (a shear-box sweep's pressures among them), and scene names that leave
pipelines/scenes/. Each payload would
create a canary file. For each sweep file pipelines/sweep.py either refuses it (exit 2, a
`sweep:` message, no traceback) or writes a makefile that, under `make -n` (what `make
pipeline DRY=1` runs) and under a real make with stand-in programs (BIN=fake: they log
their arguments and create their output), leaves the canary absent. Values that are
accepted (a scene.name with blanks and quotes) must reach the program as one argument,
unchanged.
"""
import json
import os
import shutil
import subprocess
import sys

src, bindir, scratch = (os.path.abspath(a) for a in sys.argv[1:4])
shutil.rmtree(scratch, ignore_errors=True)
os.makedirs(scratch)
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


# Stand-in programs: log argv (one JSON line), create the file after --out; `contact` prints a line.
fake = f"{scratch}/fakebin"
os.makedirs(fake)
LOG = f"{scratch}/argv.jsonl"
for prog in ("dem", "calibrate", "continuum"):
    with open(f"{fake}/wetshear-{prog}", "w") as f:
        f.write(f"""#!/usr/bin/python3
import json, sys
with open({LOG!r}, "a") as f:
    f.write(json.dumps(sys.argv) + "\\n")
if "--out" in sys.argv:
    open(sys.argv[sys.argv.index("--out") + 1], "w").write("{{}}\\n")
if len(sys.argv) > 1 and sys.argv[1] == "contact":
    print("x")
""")
    os.chmod(f"{fake}/wetshear-{prog}", 0o755)

CANARY = f"{scratch}/CANARY"
PAYLOADS = [f"$(shell touch {CANARY})", f"; touch {CANARY}", f"`touch {CANARY}`", f"$$(touch {CANARY})",
            f"$(touch {CANARY})", f"'; touch {CANARY}; '", f"\"; touch {CANARY}; \"", f"x\n\ttouch {CANARY}",
            f"x \\\n\ttouch {CANARY}", f"x # $(shell touch {CANARY})", f"a b && touch {CANARY}",
            f"|touch {CANARY}", f"\\$(shell touch {CANARY})", f"$${{shell touch {CANARY}}}"]


def toml_str(s):
    return json.dumps(s)


def sweep_text(scene="\"tiny\"", cal_args='["--p-min", "0"]', basis="\"torque\"", group=None, loops=None,
               laws=None, top=""):
    group = group or 'model = "liquid"\ngamma = [0.02]\nvb_nl = [14]'
    text = f"scene = {scene}\n{top}[calibrate]\nargs = {cal_args}\nlaws_basis = {basis}\n[[group]]\n{group}\n"
    if loops:
        text += f"[contact_loops]\n{loops}\n"
    if laws:
        text += f"[laws]\n{laws}\n"
    return text


corpus = []  # (name, text, values that must arrive intact as one argument, or None)
for i, p in enumerate(PAYLOADS):
    q = toml_str(p)
    corpus += [
        (f"calibrate-args-{i}", sweep_text(cal_args=f"[{q}]"), None),
        (f"calibrate-value-{i}", sweep_text(cal_args=f'["--p-min", {q}]'), None),
        (f"scene-{i}", sweep_text(scene=q), None),
        (f"basis-{i}", sweep_text(basis=q), None),
        (f"set-value-{i}", sweep_text(group=f'model = "liquid"\ngamma = [0.02]\nvb_nl = [14]\n'
                                            f'set = [{toml_str("scene.name=" + p)}]\ntag = "t"'),
         "scene.name=" + p),
        (f"set-key-{i}", sweep_text(group=f'model = "liquid"\ngamma = [0.02]\nvb_nl = [14]\n'
                                          f'set = [{toml_str(p + "=1")}]\ntag = "t"'), None),
        (f"sweep-set-value-{i}", sweep_text(top=f'set = [{toml_str("scene.name=" + p)}]\n'), "scene.name=" + p),
        (f"sweep-set-key-{i}", sweep_text(top=f'set = [{toml_str(p + "=1")}]\n'), None),
        (f"tag-{i}", sweep_text(group=f'model = "liquid"\ngamma = [0.02]\nvb_nl = [14]\ntag = {q}'), None),
        (f"gamma-{i}", sweep_text(group=f'model = "liquid"\ngamma = [{q}]\nvb_nl = [14]'), None),
        (f"vb-{i}", sweep_text(group=f'model = "liquid"\ngamma = [0.02]\nvb_nl = [{q}]'), None),
        (f"seeds-{i}", sweep_text(group=f'model = "liquid"\ngamma = [0.02]\nvb_nl = [14]\nseeds = [{q}]'), None),
        (f"model-{i}", sweep_text(group=f'model = {q}\ngamma = [0.02]\nvb_nl = [14]'), None),
        (f"equivalence-{i}", sweep_text(group=f'model = "linear"\ngamma = [0.02]\nvb_nl = [14]\n'
                                              f'equivalence = [{q}]'), None),
        (f"loops-gamma-{i}", sweep_text(loops=f"gamma = {q}\nvb_nl = [14]"), None),
        (f"loops-vb-{i}", sweep_text(loops=f"gamma = 0.02\nvb_nl = [{q}]"), None),
        (f"laws-{i}", sweep_text(laws=f"cohesion = {{ runs = [{q}] }}"), None),
        # A shear-box sweep (issue 31): its pressures, and a set value reaching every box run intact.
        (f"box-pressures-{i}", sweep_text(scene='"box-tiny"', cal_args="[]", basis='"yield"',
                                          top=f"pressures = [5, {q}]\n"), None),
        (f"box-set-value-{i}", sweep_text(scene='"box-tiny"', cal_args="[]", basis='"yield"', top="pressures = [5, 10]\n",
                                          group=f'model = "liquid"\ngamma = [0.02]\nvb_nl = [14]\n'
                                                f'set = [{toml_str("scene.name=" + p)}]\ntag = "t"'),
         "scene.name=" + p),
    ]
corpus += [
    ("scene-up", sweep_text(scene='"../sweeps/tiny"'), None),
    ("scene-abs", sweep_text(scene=toml_str(os.path.join(src, "pipelines", "scenes", "tiny"))), None),
    ("scene-number", sweep_text(scene="3"), None),
    ("gamma-string", sweep_text(group='model = "liquid"\ngamma = ["0.02"]\nvb_nl = [14]'), None),
    ("gamma-bool", sweep_text(group='model = "liquid"\ngamma = [true]\nvb_nl = [14]'), None),
    ("gamma-inf", sweep_text(group='model = "liquid"\ngamma = [inf]\nvb_nl = [14]'), None),
    ("gamma-scalar", sweep_text(group='model = "liquid"\ngamma = 0.02\nvb_nl = [14]'), None),
    ("groups-not-tables", "scene = \"tiny\"\ngroup = [1, 2]\n", None),
    ("calibrate-not-table", "scene = \"tiny\"\ncalibrate = 3\n[[group]]\nmodel = \"dry\"\n", None),
    ("set-blank", sweep_text(group='model = "liquid"\ngamma = [0.02]\nvb_nl = [14]\n'
                                   'set = ["scene.name=a b  \'c\' \\"d\\" *"]\ntag = "t"'), "scene.name=a b  'c' \"d\" *"),
]

refused = accepted = 0
for name, text, intact in corpus:
    d = f"{scratch}/{name}"
    os.makedirs(d)
    sweep = f"{d}/sweep.toml"
    with open(sweep, "w") as f:
        f.write(text)
    out = f"{d}/results"
    g = subprocess.run(["/usr/bin/python3", "pipelines/sweep.py", sweep, "--bin", bindir, "--out", out], cwd=src,
                       capture_output=True, text=True)
    if os.path.exists(CANARY):
        check(False, f"{name}: sweep.py itself created the canary")
        os.remove(CANARY)
        continue
    if g.returncode != 0:
        refused += 1
        check(g.returncode == 2 and g.stderr.startswith("sweep: ") and "Traceback" not in g.stderr,
              f"{name}: refused with exit 2 and a sweep: message (rc {g.returncode}: {g.stderr.strip()[:160]!r})")
        continue
    accepted += 1
    mk = f"{out}/sweep.mk"
    dry = subprocess.run(["make", "--no-print-directory", "-n", "-f", mk, "all"], cwd=src, capture_output=True,
                         text=True)
    check(dry.returncode == 0 and not os.path.exists(CANARY),
          f"{name}: make -n (DRY=1) runs nothing (rc {dry.returncode}, canary {os.path.exists(CANARY)}) "
          f"{dry.stderr[-200:]}")
    if os.path.exists(LOG):
        os.remove(LOG)
    real = subprocess.run(["make", "--no-print-directory", "-f", mk, "all", f"BIN={fake}", "PY=true"], cwd=src,
                          capture_output=True, text=True)
    check(real.returncode == 0 and not os.path.exists(CANARY),
          f"{name}: a run (stand-in programs) runs only the programs (rc {real.returncode}, canary "
          f"{os.path.exists(CANARY)}) {real.stderr[-300:]}")
    if os.path.exists(CANARY):
        os.remove(CANARY)
    if intact is not None:
        argvs = [json.loads(line) for line in open(LOG)] if os.path.exists(LOG) else []
        runs = [a for a in argvs if a[0].endswith("wetshear-dem") and a[1] == "run"]
        check(runs != [] and all(any(a[k] == "--set" and a[k + 1] == intact for k in range(len(a) - 1))
                                 for a in runs),
              f"{name}: the set value reaches wetshear-dem run as one argument, unchanged ({len(runs)} runs)")

# A relative sweep path that leads out of the repository is refused; the same file by an
# absolute path (the user's explicit choice) is read.
rel = os.path.relpath(f"{scratch}/set-blank/sweep.toml", src)
if rel.startswith(".."):
    g = subprocess.run(["/usr/bin/python3", "pipelines/sweep.py", rel, "--bin", bindir, "--out", f"{scratch}/rel"],
                       cwd=src, capture_output=True, text=True)
    check(g.returncode == 2 and "outside the repository" in g.stderr, f"relative sweep path {rel}: exit 2 ({g.stderr[:160]!r})")
g = subprocess.run(["/usr/bin/python3", "pipelines/sweep.py", "pipelines/sweeps/../../../../../../../etc/passwd",
                    "--bin", bindir, "--out", f"{scratch}/up"], cwd=src, capture_output=True, text=True)
check(g.returncode == 2 and "outside the repository" in g.stderr, f"pipelines/sweeps/../..: exit 2 ({g.stderr[:160]!r})")
# --scene on the command line may name a scene anywhere.
shutil.copy(os.path.join(src, "pipelines", "scenes", "tiny.toml"), f"{scratch}/elsewhere.toml")
g = subprocess.run(["/usr/bin/python3", "pipelines/sweep.py", f"{scratch}/set-blank/sweep.toml", "--scene",
                    f"{scratch}/elsewhere.toml", "--bin", bindir, "--out", f"{scratch}/explicit"], cwd=src,
                   capture_output=True, text=True)
check(g.returncode == 0 and f"SCENE := {scratch}/elsewhere.toml" in open(f"{scratch}/explicit/sweep.mk").read(),
      f"--scene PATH given on the command line is used ({g.stderr[-160:]!r})")

# The sweep's own `set` reaches every run, before a group's own (which therefore wins), and leaves
# the run names alone.
d = f"{scratch}/sweep-set-order"
os.makedirs(d)
with open(f"{d}/sweep.toml", "w") as f:
    f.write(sweep_text(top='set = ["time.dt_over_tcol=0.03"]\n') +
            '[[group]]\nmodel = "liquid"\ngamma = [0.02]\nvb_nl = [20]\nset = ["time.dt_over_tcol=0.04"]\ntag = "t"\n')
g = subprocess.run(["/usr/bin/python3", "pipelines/sweep.py", f"{d}/sweep.toml", "--bin", bindir, "--out", f"{d}/results"],
                   cwd=src, capture_output=True, text=True)
if os.path.exists(LOG):
    os.remove(LOG)
real = subprocess.run(["make", "--no-print-directory", "-f", f"{d}/results/sweep.mk", "all", f"BIN={fake}", "PY=true"],
                      cwd=src, capture_output=True, text=True)
dem_runs = {a[a.index("--out") + 1].rsplit("/", 1)[-1]: [a[k + 1] for k in range(len(a) - 1) if a[k] == "--set"]
            for a in (json.loads(line) for line in open(LOG)) if a[0].endswith("wetshear-dem") and a[1] == "run"} \
    if g.returncode == 0 and os.path.exists(LOG) else {}
dts = {n: [v for v in sets if v.startswith("time.dt_over_tcol=")] for n, sets in dem_runs.items()}
check(dts == {"liquid_g0.02_v14.h5": ["time.dt_over_tcol=0.03"],
              "liquid_g0.02_v20_t.h5": ["time.dt_over_tcol=0.03", "time.dt_over_tcol=0.04"]},
      f"the sweep's set reaches every run, before the group's own, names unchanged ({dts}, rc {g.returncode} "
      f"{g.stderr[-160:]!r})")

print(f"{len(corpus)} hostile sweep files: {refused} refused, {accepted} accepted and run without the canary")
check(refused > 0 and accepted > 0, "the corpus has both refused and accepted files")
if failures:
    print(f"\n{len(failures)} FAILED")
    sys.exit(1)
