#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Turn a sweep (pipelines/sweeps/NAME.toml) into a makefile with one target per run.

The generated results/NAME/sweep.mk holds explicit rules: the shared settled packing, each
DEM run, its calibration, the laws across runs, a continuum prediction per run, the
force-overlap loops and the report. Every run's parameters live in its own .args file,
rewritten only when they change, so make redoes a run exactly when its inputs changed.

On a shear-box scene (`[scene] type = "shear-box"`, docs/shear-box.md) a point of the grid is
one box run per prescribed pressure (the sweep's `pressures`, P* in f_g/d_p^2) and their E8 fit
(`wetshear-calibrate box`, runs/NAME.box.json); no fill, no packing, no continuum prediction.

A ring sweep with a `keep` folder (the sweep file's `keep`, or --keep) copies each finished run's
calibration and digest there (pipelines/share.py keep), and restores from it the runs whose run
file is not here: a kept run that is the same run (share.kept_run) is neither run nor calibrated
again. A sweep longer than one machine's stay goes on where the committed kept runs stopped.
"""
import argparse
import copy
import itertools
import json
import math
import os
import re
import shlex
import subprocess
import sys
import tomllib

from slurm.launch import rate

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# A sweep file is data from anyone: every value that reaches the generated makefile is checked
# against a strict pattern and quoted for the shell and for make (docs/reliability.md, "Sweep
# files"). Paths in targets, prerequisites and make variables: no blank, quote, '$', '#', ':',
# '%', '\\', glob or control character.
PATH_RE = re.compile(r"[A-Za-z0-9_./+@-]+")
NAME_RE = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_-]*")          # a scene preset, a tag
OPTION_RE = re.compile(r"--?[A-Za-z][A-Za-z0-9-]*")          # an option word of wetshear-calibrate run
WORD_RE = re.compile(r"[A-Za-z0-9_.,+-]+")                   # an option's value: a number or a plain word
SET_KEY_RE = re.compile(r"[a-z_]+(\.[A-Za-z_0-9]+)+")       # a scene key (--set KEY=VALUE)


def fail(msg):
    print(f"sweep: {msg}", file=sys.stderr)
    sys.exit(2)


def make_word(word):
    """One argument for a recipe line: quoted for the shell, make's '$' escaped. Control
    characters (a newline ends the recipe line) never get here: the patterns refuse them."""
    if any(ord(c) < 32 or ord(c) == 127 for c in word):
        raise ValueError(f"control character in {word!r}")
    return shlex.quote(word).replace("$", "$$")


def make_args(words):
    return " ".join(make_word(w) for w in words)


def check_path(what, path):
    """A path that may appear in a target, a prerequisite or a make variable."""
    if not isinstance(path, str) or not PATH_RE.fullmatch(path):
        fail(f"{what} = {path!r}: a path of letters, digits and _ . / + @ - only (no blank, quote, $, #, :, %)")
    return path


def inside_repository(path):
    real = os.path.realpath(path)
    return real == ROOT or real.startswith(ROOT + os.sep)


def number(where, x, lo=None):
    """A finite number (TOML integer or float, not a boolean or a string), at least lo."""
    if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x) or abs(x) > 1e300:
        fail(f"{where} = {x!r}: expected a finite number")
    if lo is not None and x < lo:
        fail(f"{where} = {x!r}: must be >= {lo}")
    return x


def numbers(where, xs, lo=None):
    if not isinstance(xs, list):
        fail(f"{where} = {xs!r}: expected a list of numbers")
    return [number(f"{where}[{i}]", x, lo) for i, x in enumerate(xs)]


def write_if_changed(path, text):
    """Write atomically, and only when the content differs (keeps make's timestamps)."""
    try:
        with open(path) as f:
            if f.read() == text:
                return
    except FileNotFoundError:
        pass
    tmp = f"{path}.partial-{os.getpid()}"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def fmt(x):
    return f"{x:g}"


def equivalence_kc(bin_dir, gamma, vbs):
    """k_c for equal distance and equal energy from wetshear-calibrate (docs/physics.md §5.4)."""
    cmd = [f"{bin_dir}/wetshear-calibrate", "equivalence", "--gamma", repr(gamma), "--vb-nl", ",".join(repr(v) for v in vbs)]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        fail(f"{' '.join(cmd)}: {r.stderr.strip()}")
    lines = r.stdout.strip().splitlines()
    head = lines[0].split(",")
    table = {}
    for line in lines[1:]:
        row = dict(zip(head, line.split(",")))
        kc = {"equal-distance": row["kc_equal_distance"], "equal-energy": row["kc_equal_energy"]}
        for v in kc.values():  # they go into recipes: numbers only
            if not re.fullmatch(r"[0-9.eE+-]+|inf", v):
                fail(f"{' '.join(cmd)}: k_c = {v!r} is not a number")
        table[float(row["vb_nl"])] = kc
    return table


def expand_group(k, g, runs, bin_dir):
    """Append the runs of group k (0-based) to runs."""
    model = g.get("model")
    if model not in ("dry", "liquid", "linear"):
        fail(f"group {k + 1}: model = {model!r}; allowed dry, liquid, linear")
    if model == "dry":
        runs.append({"name": "dry", "model": "dry", "gamma": 0.0, "vb_nl": 0.0,
                     "sets": ["contact.model=dry", "liquid.gamma=0"]})
        return
    gammas = numbers(f"group {k + 1}: gamma", g.get("gamma", []), 0)
    vbs = numbers(f"group {k + 1}: vb_nl", g.get("vb_nl", []), 0)
    if not gammas or not vbs:
        fail(f"group {k + 1}: {model} needs non-empty gamma and vb_nl lists")
    if model == "liquid":
        for gamma, vb in itertools.product(gammas, vbs):
            runs.append({"name": f"liquid_g{fmt(gamma)}_v{fmt(vb)}", "model": "liquid", "gamma": gamma,
                         "vb_nl": vb,
                         "sets": ["contact.model=liquid", f"liquid.gamma={gamma!r}", f"liquid.vb_nl={vb!r}"]})
        return
    kinds = g.get("equivalence", ["equal-distance", "equal-energy"])
    if not isinstance(kinds, list):
        fail(f"group {k + 1}: equivalence = {kinds!r}; expected a list of equal-distance, equal-energy")
    for kind in kinds:
        if kind not in ("equal-distance", "equal-energy"):
            fail(f"group {k + 1}: equivalence {kind!r}; allowed equal-distance, equal-energy")
    for gamma in gammas:
        table = equivalence_kc(bin_dir, gamma, vbs)
        for vb, kind in itertools.product(vbs, kinds):
            kc = table[float(vb)][kind]
            short = "ed" if kind == "equal-distance" else "ee"
            runs.append({"name": f"linear-{short}_g{fmt(gamma)}_v{fmt(vb)}", "model": "linear",
                         "gamma": gamma, "vb_nl": vb, "equivalence": kind, "kc_N_m": kc,
                         "sets": ["contact.model=linear", f"liquid.gamma={gamma!r}", f"liquid.vb_nl={vb!r}",
                                  f"linear.kc={kc}", "linear.fmax=auto", f"linear.equivalence={kind}"]})


def checked_sets(where, extra):
    """A `set` list (scene keys as --set KEY=VALUE): refused unless every entry is a scene key and a
    value without control characters (docs/reliability.md, "Sweep files")."""
    if not isinstance(extra, list) or not all(isinstance(e, str) and "=" in e for e in extra):
        fail(f"{where}: set = {extra!r}; expected a list of \"key=value\" strings")
    for e in extra:
        key, value = e.split("=", 1)
        if not SET_KEY_RE.fullmatch(key) or any(ord(c) < 32 or ord(c) == 127 for c in value) or len(e) > 4096:
            fail(f"{where}: set entry {e!r}: expected KEY=VALUE with KEY a scene key (section.key) and "
                 f"VALUE without control characters, at most 4096 characters in all")
    return extra


def expand(sweep, bin_dir, scene_seed, box=False):
    runs = []
    # The sweep's own `set`: scene keys for every run (before each group's own, which may override
    # them), e.g. a time step of the whole sweep; run names are unchanged (no tag: every run has it).
    every = checked_sets("the sweep", sweep.get("set", []))
    allowed = {"model", "gamma", "vb_nl", "equivalence", "set", "tag", "seeds"}
    groups = sweep.get("group", [])
    if not isinstance(groups, list) or not all(isinstance(g, dict) for g in groups):
        fail(f"group = {groups!r}: expected [[group]] tables")
    for k, g in enumerate(groups):
        unknown = set(g) - allowed
        if unknown:
            fail(f"group {k + 1}: unknown key(s) {sorted(unknown)}; allowed {sorted(allowed)}")
        # `set`: extra scene keys for every run of the group (KEY=VALUE, as --set); `tag`: a
        # suffix of the run names, so that groups differing only in `set` do not collide.
        extra, tag = checked_sets(f"group {k + 1}", g.get("set", [])), g.get("tag", "")
        if extra and not tag:
            fail(f"group {k + 1}: a group with `set` needs a `tag` (a suffix that keeps its run names apart)")
        if not isinstance(tag, str) or (tag and not re.fullmatch(r"[A-Za-z0-9-]{1,64}", tag)):
            fail(f"group {k + 1}: tag = {tag!r}; ASCII letters, digits and '-' only (at most 64)")
        # `seeds`: replicas, each run of the group once per seed (run.seed), each seed from its own
        # settled packing (packing_sSEED.h5); the scene's own seed uses the shared packing.h5 and
        # keeps the plain run name. Replicas measure the packing-to-packing spread.
        seeds = g.get("seeds", [None])
        if not isinstance(seeds, list) or not seeds or not all(
                s is None or (isinstance(s, int) and not isinstance(s, bool) and 0 <= s <= 4294967295) for s in seeds):
            fail(f"group {k + 1}: seeds = {seeds!r}; expected a non-empty list of integers in [0, 4294967295]")
        if len(set(seeds)) != len(seeds):
            fail(f"group {k + 1}: seeds = {seeds!r} lists a seed twice")
        first = len(runs)
        expand_group(k, g, runs, bin_dir)
        group_runs = runs[first:]
        del runs[first:]
        for seed in seeds:
            for base in group_runs:
                r = copy.deepcopy(base)
                if tag:
                    r["name"] += f"_{tag}"
                r["sets"] += every + extra
                if every or extra:
                    r["set"] = every + extra
                if seed is not None and seed != scene_seed:
                    r["name"] += f"_s{seed}"
                    r["sets"].append(f"run.seed={seed}")
                    r["seed"], r["packing"] = seed, f"packing_s{seed}"
                else:
                    r["seed"], r["packing"] = scene_seed, "packing"
                if box:  # the box's start is its own (run.seed): no packing
                    del r["packing"]
                runs.append(r)
    names = [r["name"] for r in runs]
    dup = {n for n in names if names.count(n) > 1}
    if dup:
        fail(f"runs listed twice: {sorted(dup)}")
    if not runs:
        fail("the sweep lists no runs ([[group]] tables)")
    return runs


def dem_recipes(launcher, name, share):
    """The recipes of a packing (its stem: packing or packing_sSEED) and of a run (base: its path
    stem; pack: its packing's stem; args: its --set options): local processes, or Slurm jobs
    through pipelines/slurm/launch.py (docs/cluster.md), with the same files as result. The
    local recipe carries the options quoted (a value with a blank stays one argument); the
    .args file, a prerequisite, holds the same words shell-quoted for the launcher. With folders
    to share from, each first asks pipelines/share.py for an identical existing file."""
    def shared(kind, pack, args):
        if not share:
            return "\t"
        packing = f"--packing $(OUT)/{pack}.h5 " if pack else ""
        return (f"\t$(PY) pipelines/share.py {kind} --bin $(BIN) --from {make_args(share)} --config $(SCENE) {packing}"
                f"{make_args(args + ['--out'])} $@ || ")
    if launcher == "local":
        return (lambda stem, args: f"{shared('fill', None, args)}$(BIN)/wetshear-dem fill --config $(SCENE) "
                                   f"{make_args(args + ['--out'])} $@",
                lambda base, pack, args: f"{shared('run', pack, args)}$(BIN)/wetshear-dem run --config $(SCENE) "
                                         f"{f'--packing $(OUT)/{pack}.h5 ' if pack else ''}"
                                         f"{make_args(args + ['--out'])} $@")
    launch = "$(SLURM_LAUNCH) --scene $(SCENE) --out $@"
    # A shear-box run (pack None) is a job of its own kind: no packing, the box's start and cost.
    return (lambda stem, args: f"{shared('fill', None, args)}{launch} --kind fill --name ws-{name}-{stem} "
                               f"--args $(OUT)/{stem}.args",
            lambda base, pack, args: f"{shared('run', pack, args)}{launch} --kind {'run' if pack else 'box'} --name "
                                     f"ws-{name}-$(basename $(notdir $@)) "
                                     f"{f'--packing $(OUT)/{pack}.h5 ' if pack else ''}--args {base}.args")


def plan(bin_dir, scene, sets, extra=()):
    """`wetshear-dem plan`: particles and steps of a run or fill of the scene (counts estimated;
    extra: more options, e.g. --packing P --keys for pipelines/share.py)."""
    cmd = [f"{bin_dir}/wetshear-dem", "plan", "--config", scene, *extra]
    for x in sets:
        cmd += ["--set", x]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        fail(f"{' '.join(cmd)}: {r.stderr.strip()}")
    return json.loads(r.stdout)


def scene_facts(scene):
    """The scene's run.seed (the schema's default 1 when the scene leaves it out, common/scene_schema.cpp)
    and its scene.type (default split-bottom)."""
    try:
        with open(scene, "rb") as f:
            text = tomllib.load(f)
        seed = text.get("run", {}).get("seed", 1)
        kind = text.get("scene", {}).get("type", "split-bottom")
    except (OSError, tomllib.TOMLDecodeError, AttributeError) as e:
        fail(f"{scene}: {e}")
    if isinstance(seed, bool) or not isinstance(seed, int):
        fail(f"{scene}: run.seed = {seed!r}: expected an integer")
    if kind not in ("split-bottom", "shear-box"):
        fail(f"{scene}: scene.type = {kind!r}: a sweep runs the split-bottom cell or the shear box")
    return seed, kind


def estimate(bin_dir, scene, runs, packings):
    """The sweep's DEM cost before anything runs: particles x steps from `wetshear-dem plan` at the
    one-thread rate measured in docs/performance.md (pipelines/slurm/launch.py); fills at their cap."""
    p = plan(bin_dir, scene, runs[0]["sets"])
    run_s = (p["free"] + p["wall"]) * p["steps"] / rate(1)
    fill_s = (p["fill_free"] + p["wall"]) * p["fill_steps_max"] / rate(1)
    total = len(runs) * run_s
    return (f"estimate: {len(runs)} runs x {run_s:.0f} CPU s ({p['free'] + p['wall']} particles, {p['steps']} steps"
            f" at {rate(1):.3g} particle-steps/s) = {total / 3600:.2f} CPU h, plus {len(packings)} fill(s) of at most"
            f" {fill_s:.0f} CPU s each (settling usually stops at a fraction of fill.t_max)")


def measured_here(out, runs):
    """What the runs of this sweep already in OUT/runs cost (their digests' cpu_time), as a clause for
    the estimate's line, or "": the estimate's rate is one machine's and one scene's."""
    cpu = []
    for r in runs:
        try:
            with open(f"{out}/runs/{r['name']}.digest.json") as f:
                cpu.append(float(json.load(f)["cost"]["cpu_time"]))
        except (OSError, ValueError, KeyError, TypeError):
            continue
    if not cpu:
        return ""
    return (f"; {len(cpu)} of these runs are in {out}/runs already (make computes again only those whose inputs "
            f"changed): they took {sum(cpu) / len(cpu):.0f} CPU s each on average ({min(cpu):.0f}-{max(cpu):.0f})")


def box_estimate(bin_dir, scene, box_runs):
    """The box sweep's DEM cost: particles x steps of every box run from `wetshear-dem plan` (the steps
    depend on the pressure through the rate of E57) at the box's one-thread cost measured in
    docs/shear-box.md (pipelines/slurm/launch.py's rate(box=True)); the calibrations are seconds."""
    cpu, particles, steps = 0.0, set(), []
    for b in box_runs:
        p = plan(bin_dir, scene, b["sets"])
        cpu += p["free"] * p["steps"] / rate(1, box=True)
        particles.add(p["free"])
        steps.append(p["steps"])
    n = "/".join(str(x) for x in sorted(particles))
    return (f"estimate: {len(box_runs)} box runs, {n} particles, {min(steps)} to {max(steps)} steps, at the box's "
            f"measured {1 / rate(1, box=True):.2g} CPU s per particle-step (docs/shear-box.md; liquid, one thread: "
            f"the dry box costs less) = {cpu:.0f} CPU s ({cpu / 3600:.2f} CPU h, {cpu / 3600 / 2:.2f} h on 2 cores); no fill")


SLURM_MK = [
    "# Slurm launcher (docs/cluster.md): make's variables, overridable on its command line.",
    "SLURM_ARGS ?=", "SLURM_PARTITION ?=", "SLURM_ACCOUNT ?=", "SLURM_SAFETY ?= 1.5", "SLURM_TIME_LIMIT ?=",
    "SLURM_RATE ?=",
    "SLURM_LAUNCH := $(PY) pipelines/slurm/launch.py job --bin $(BIN) --partition '$(SLURM_PARTITION)' "
    "--account '$(SLURM_ACCOUNT)' --sbatch-args '$(SLURM_ARGS)' --safety $(SLURM_SAFETY) "
    "--time-limit '$(SLURM_TIME_LIMIT)' $(if $(SLURM_RATE),--rate $(SLURM_RATE))", ""]


def parse_args():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("sweep", help="pipelines/sweeps/NAME.toml (a relative path must lie inside the repository)")
    ap.add_argument("--bin", required=True, help="directory of the wetshear programs")
    ap.add_argument("--out", required=True, help="results/NAME")
    ap.add_argument("--scene", help="the scene file, instead of the sweep's `scene` preset (any path)")
    ap.add_argument("--share", nargs="*", default=[],
                    help="results folders whose identical runs and packings are used instead of computing them "
                         "(pipelines/share.py), beside the sweep's own `share` list")
    ap.add_argument("--keep", help="the folder of kept runs (calibration and digest per run), instead of the sweep's "
                                   "`keep`; an empty value keeps nothing")
    ap.add_argument("--jobs", type=int, help="the runs make runs at once (its -j): with a keep folder, each "
                                               "finished run is calibrated and kept before the next one starts")
    ap.add_argument("--launcher", choices=("local", "slurm"), default="local",
                    help="how DEM runs and the fill start: local processes or Slurm jobs (docs/cluster.md)")
    a = ap.parse_args()
    check_path("the sweep file", a.sweep)
    check_path("--bin", a.bin)
    check_path("--out", a.out)
    if a.jobs is not None and a.jobs < 1:
        fail(f"--jobs {a.jobs}: the runs make runs at once, at least 1")
    # A path written on the command line as absolute is the user's explicit choice; a relative
    # one (as `make pipeline SWEEP=NAME` gives) must not lead out of the repository.
    if not os.path.isabs(a.sweep) and not inside_repository(a.sweep):
        fail(f"{a.sweep}: resolves to {os.path.realpath(a.sweep)}, outside the repository {ROOT}; "
             f"give an absolute path to use a sweep file from elsewhere")
    return a


def read_sweep(path):
    try:
        with open(path, "rb") as f:
            sweep = tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as e:
        fail(f"{path}: {e}")
    unknown = set(sweep) - {"scene", "set", "calibrate", "group", "contact_loops", "laws", "share", "pressures",
                         "keep"}
    if unknown:
        fail(f"{path}: unknown key(s) {sorted(unknown)}")
    return sweep


def scene_of(a, sweep):
    """The scene file: --scene, else the sweep's preset of pipelines/scenes/."""
    if a.scene:
        scene = check_path("--scene", a.scene)
    else:
        # The sweep names a preset of pipelines/scenes/; the name cannot climb out of it, nor a
        # symbolic link there lead out of the repository.
        preset = sweep.get("scene", "quick")
        if not isinstance(preset, str) or not NAME_RE.fullmatch(preset):
            fail(f"{a.sweep}: scene = {preset!r}: the name of a preset in pipelines/scenes/ (letters, digits, _ "
                 f"and -); a scene file elsewhere is given with --scene on the command line")
        scene = f"pipelines/scenes/{preset}.toml"
        if not os.path.exists(scene):
            fail(f"{a.sweep}: scene = {preset!r}: no file {scene}")
        if not inside_repository(scene):
            fail(f"{a.sweep}: scene = {preset!r}: {scene} resolves to {os.path.realpath(scene)}, outside the "
                 f"repository; a scene file elsewhere is given with --scene on the command line")
    if not os.path.isfile(scene):
        fail(f"{a.sweep}: scene {scene}: no such file")
    return scene


def calibrate_settings(path, sweep, box=False):
    """The sweep's [calibrate] table: wetshear-calibrate run's arguments (quoted) and the laws' basis.
    A box sweep has neither: `wetshear-calibrate box` takes no options, and its laws are on the yield
    basis (a box has no torque: the torque basis is not defined for it)."""
    cal = sweep.get("calibrate", {})
    if not isinstance(cal, dict):
        fail(f"{path}: calibrate = {cal!r}: expected a table [calibrate]")
    unknown = set(cal) - {"args", "laws_basis"}
    if unknown:
        fail(f"{path}: [calibrate]: unknown key(s) {sorted(unknown)}; allowed args, laws_basis")
    cal_words = cal.get("args", [])
    if not isinstance(cal_words, list) or not all(
            isinstance(w, str) and (OPTION_RE.fullmatch(w) or WORD_RE.fullmatch(w)) for w in cal_words):
        fail(f"{path}: [calibrate] args = {cal_words!r}: expected a list of option words (--name) and their "
             f"values (numbers or words of letters, digits and _ . , + -)")
    # The cohesion the laws are fitted on (wetshear-calibrate laws --basis): laws.json on this
    # basis, laws-OTHER.json on the other one, for the report's side-by-side plots.
    basis = cal.get("laws_basis", "yield" if box else "torque")
    if basis not in ("yield", "torque"):
        fail(f"{path}: [calibrate] laws_basis = {basis!r}; allowed yield, torque")
    if box and cal_words:
        fail(f"{path}: [calibrate] args = {cal_words!r}: options of `wetshear-calibrate run` (the ring's band and "
             f"window); a shear-box scene's points are fitted by `wetshear-calibrate box`, which takes none")
    if box and basis != "yield":
        fail(f"{path}: [calibrate] laws_basis = {basis!r}: a shear box has no torque, so the torque basis (c_T*, E52) "
             f"is not defined for box runs; allowed yield (the default for a shear-box scene)")
    return make_args(cal_words), basis


def box_pressures(path, sweep, scene, box):
    """The sweep's `pressures` (P* in f_g/d_p^2, one box run each per point): required for a shear-box
    scene, refused for the ring's (whose pressure is the bed's weight)."""
    if not box:
        if "pressures" in sweep:
            fail(f"{path}: pressures = {sweep['pressures']!r}: prescribed pressures are for a shear-box scene "
                 f"([scene] type = \"shear-box\"); {scene} is a split-bottom cell, whose pressure is its bed's weight")
        return None
    if "pressures" not in sweep:
        fail(f"{path}: the scene {scene} is a shear box: the sweep needs `pressures`, the prescribed P* of its box "
             f"runs in f_g/d_p^2 (e.g. pressures = [4, 7, 10, 14, 19], docs/shear-box.md)")
    ps = sweep["pressures"]
    if not isinstance(ps, list) or not 2 <= len(ps) <= 64:
        fail(f"{path}: pressures = {ps!r}: expected a list of 2 to 64 numbers (E8 is a line through them)")
    ps = numbers("pressures", ps)
    for i, x in enumerate(ps):
        if not x > 0:
            fail(f"pressures[{i}] = {x!r}: must be > 0 (a pressure P* in f_g/d_p^2)")
    if len({fmt(x) for x in ps}) != len(ps):
        fail(f"{path}: pressures = {ps!r} lists a pressure twice (run names NAME_pP use {{P:g}})")
    return ps


def contact_loops(path, sweep):
    loops = sweep.get("contact_loops", {"gamma": 0.02, "vb_nl": [14]})
    if not isinstance(loops, dict) or set(loops) - {"gamma", "vb_nl"}:
        fail(f"{path}: contact_loops = {loops!r}: expected a table with gamma and vb_nl")
    number("contact_loops.gamma", loops.get("gamma", 0.02), 0)
    numbers("contact_loops.vb_nl", loops.get("vb_nl", [14]), 0)
    return loops


def share_folders(a, sweep):
    """Folders to share identical runs and packings from: the sweep's `share` names other sweeps
    (results/NAME beside this one); --share adds folders given on the command line."""
    names = sweep.get("share", [])
    if not isinstance(names, list) or not all(isinstance(n, str) and NAME_RE.fullmatch(n) for n in names):
        fail(f"{a.sweep}: share = {names!r}: a list of sweep names (letters, digits, _ and -), whose results "
             f"folders beside this one's are shared from")
    share = [os.path.join(os.path.dirname(os.path.normpath(a.out)), n) for n in names]
    share += [check_path("--share", d) for d in a.share]
    return [d for d in share if os.path.normpath(d) != os.path.normpath(a.out)]


def keep_folder(a, sweep):
    """The kept runs' folder: --keep, else the sweep's `keep` (a folder inside the repository, given
    from its root); None: nothing kept."""
    if a.keep is not None:
        return check_path("--keep", a.keep) if a.keep else None
    keep = sweep.get("keep")
    if keep is None:
        return None
    if not isinstance(keep, str) or not PATH_RE.fullmatch(keep) or os.path.isabs(keep) or \
            not inside_repository(os.path.join(ROOT, keep)):
        fail(f"{a.sweep}: keep = {keep!r}: a folder inside the repository, given from its root (letters, digits, "
             f"and _ . / + @ -)")
    return os.path.relpath(os.path.join(ROOT, keep))


def calibration_changed(version):
    """Whether the calibration a kept run holds could differ from this checkout's: its version names
    the commit it was built from ("wetshear-calibrate X (git HASH[-dirty])"), and git compares that
    commit's calibrate/ and common/ with this working tree. True where they differ or where it
    cannot tell (no commit in the version, not a git checkout, an unknown commit); uncommitted
    changes of the build that made it ("-dirty") are not visible."""
    m = re.search(r"\(git ([0-9a-f]{7,40})(?:-dirty)?\)", version)
    if not m:
        return True
    r = subprocess.run(["git", "-C", ROOT, "diff", "--quiet", m.group(1), "--", "calibrate", "common"],
                       capture_output=True)
    return r.returncode != 0


def restore_kept(a, out, scene, runs, keep):
    """Mark (r["kept"]) and restore the runs the keep folder holds and this machine does not: the
    kept calibration and digest are copied into runs/ when the kept digest is this run
    (share.kept_run: the same scene keys, the same packing)."""
    import share  # pipelines/share.py imports this module
    n, stale = 0, []
    for r in runs:
        stem, kept = f"{out}/runs/{r['name']}", f"{keep}/{r['name']}"
        if os.path.exists(f"{stem}.h5") or not all(os.path.exists(f"{kept}.{e}") for e in share.KEPT):
            continue
        pack = f"{out}/{r['packing']}.h5"
        want = plan(a.bin, scene, r["sets"], ["--keys"] + (["--packing", pack] if os.path.exists(pack) else []))
        try:
            digest = json.load(open(f"{kept}.digest.json"))
        except (OSError, ValueError) as e:
            fail(f"{kept}.digest.json: {e}")
        if not share.kept_run(digest, want):
            print(f"sweep: {kept}.digest.json is another run than {r['name']} (a scene key or the packing differs): "
                  f"computed again", file=sys.stderr)
            continue
        for e in share.KEPT:
            if not os.path.exists(f"{stem}.{e}") or open(f"{stem}.{e}", "rb").read() != open(f"{kept}.{e}", "rb").read():
                share.place(f"{kept}.{e}", f"{stem}.{e}", link=False)
        r["kept"] = True
        n += 1
        if calibration_changed(json.load(open(f"{stem}.calib.json")).get("version", "")):
            stale.append(r["name"])
    if stale:  # the calibration cannot be redone without the run file: say so, keep it
        print(f"sweep: warning: {len(stale)} kept run(s) were calibrated by a program whose calibrate/ or common/ "
              f"sources differ from this checkout's, or cannot be told apart from it: {', '.join(stale[:5])}"
              f"{' ...' if len(stale) > 5 else ''}; their calibration is used as kept (remove the kept files to "
              f"compute the runs again)", file=sys.stderr)
    if n:
        print(f"sweep: {n} of {len(runs)} runs restored from {keep} (their calibration and digest; the run files are "
              f"not on this machine)", file=sys.stderr)
    return n


def packing_rules(out, runs, fill_recipe):
    """The fills' rules (and their .args files); the packings as (stem, seed), the shared one first."""
    mk = []
    packings = sorted({(r["packing"], r["seed"]) for r in runs}, key=lambda p: (p[0] != "packing", p[1]))
    for stem, seed in packings:
        args = [] if stem == "packing" else ["--set", f"run.seed={seed}"]
        write_if_changed(f"{out}/{stem}.args", shlex.join(args) + "\n")
        mk += [f"$(OUT)/{stem}.h5: $(SCENE) $(OUT)/{stem}.args", fill_recipe(stem, args)]
    return mk, packings


def box_rules(out, points, pressures, run_recipe):
    """Each point's box runs, one per pressure (runs/NAME_pP.h5, --set box.pressure=P, its .args file), and
    their E8 fit (runs/NAME.box.json); the points carry their box runs for the manifest."""
    mk, fits = [], []
    for r in points:
        r["pressures"], r["box_runs"] = pressures, []
        h5s = []
        for pressure in pressures:
            name = f"{r['name']}_p{fmt(pressure)}"
            base = f"$(OUT)/runs/{name}"
            args = [w for x in r["sets"] + [f"box.pressure={pressure!r}"] for w in ("--set", x)]
            write_if_changed(f"{out}/runs/{name}.args", shlex.join(args) + "\n")
            mk += ["", f"{base}.h5: $(SCENE) {base}.args", run_recipe(base, None, args),
                   "\t-@$(PY) pipelines/sweep_progress.py $(OUT)"]
            h5s.append(f"{base}.h5")
            r["box_runs"].append({"name": name, "pressure": pressure, "sets": r["sets"] + [f"box.pressure={pressure!r}"]})
        fit = f"$(OUT)/runs/{r['name']}.box.json"
        mk += [f"{fit}: {' '.join(h5s)}", f"\t$(BIN)/wetshear-calibrate box {' '.join(h5s)} --out $@"]
        fits.append(fit)
    names = [b["name"] for r in points for b in r["box_runs"]] + [r["name"] for r in points]
    dup = {n for n in names if names.count(n) > 1}
    if dup:
        fail(f"box runs named twice: {sorted(dup)} (a point's name with _pP is another point's)")
    return mk, fits


def run_rules(out, runs, run_recipe, cal_args, keep=None, jobs=None):
    """Each run's rules (and its .args file): the DEM run, its calibration and digest (and their copy
    into the keep folder), E52 and the prediction; a kept run (restored) has E52 and the prediction
    only. With a keep folder and `jobs` (make's -j), each run waits (order-only) for the copy of the
    run `jobs` places before it, so that a finished run is calibrated and kept before the next run
    starts (make would otherwise start every run before the first calibration). Returns the rules,
    the E52 documents, the predictions, the digests and the kept copies."""
    mk, calibs, preds, digests, kept = [], [], [], [], []
    for r in runs:
        base = f"$(OUT)/runs/{r['name']}"
        args = [w for s in r["sets"] for w in ("--set", s)]
        write_if_changed(f"{out}/runs/{r['name']}.args", shlex.join(args) + "\n")
        if not r.get("kept"):
            after = f" | {kept[-jobs]}" if keep and jobs and len(kept) >= jobs else ""
            mk += ["", f"{base}.h5: $(OUT)/{r['packing']}.h5 $(SCENE) {base}.args{after}",
                   run_recipe(base, r["packing"], args),
                   "\t-@$(PY) pipelines/sweep_progress.py $(OUT)",  # runs done of N, CPU time, ETA
                   f"{base}.calib.json: {base}.h5",
                   f"\t$(BIN)/wetshear-calibrate run {base}.h5 --out $@ {cal_args}",
                   f"{base}.digest.json: {base}.h5 {base}.calib.json",
                   f"\t$(PY) pipelines/run_stats.py digest {base}.h5 --calib {base}.calib.json "
                   f"--packing $(OUT)/{r['packing']}.h5 --out $@"]
            if keep:
                mk += [f"$(KEEP)/{r['name']}.digest.json: {base}.digest.json",
                       f"\t$(PY) pipelines/share.py keep {base} --to $(KEEP)"]
                kept.append(f"$(KEEP)/{r['name']}.digest.json")
        mk += [    # E52: the cohesion from the torque through the band model, beside c* and c_eq
               f"{base}.ct.json: {base}.calib.json",
               f"\t$(BIN)/wetshear-continuum invert {base}.calib.json --out $@",
               f"{base}.pred.json: {base}.ct.json $(OUT)/laws.json $(SCENE)",
               f"\t$(BIN)/wetshear-continuum predict --laws $(OUT)/laws.json --config $(SCENE) "
               f"--vb-nl {r['vb_nl']!r} --gamma {r['gamma']!r} --runs {base}.ct.json --out $@ --csv {base}"]
        calibs.append(f"{base}.ct.json")
        preds.append(f"{base}.pred.json")
        digests.append(f"{base}.digest.json")
    return mk, calibs, preds, digests, kept


def contact_rules(bin_dir, loops):
    """The force-overlap loops: the liquid bridge at each V_b and its two linear equivalents."""
    mk, loop_files = [], []
    lg = loops.get("gamma", 0.02)
    table = equivalence_kc(bin_dir, lg, [v for v in loops.get("vb_nl", [14]) if v > 0] or [14])
    for vb in loops.get("vb_nl", [14]):
        f = f"$(OUT)/contact/liquid_v{fmt(vb)}.csv"
        mk += ["", f"{f}:", f"\t$(BIN)/wetshear-dem contact --model liquid --gamma {lg!r} --vb-nl {vb!r} "
                            f"> $@.partial 2> $@.energy && mv $@.partial $@"]
        loop_files.append(f)
        if vb > 0:
            for kind, tag in (("equal-distance", "ed"), ("equal-energy", "ee")):
                f = f"$(OUT)/contact/linear-{tag}_v{fmt(vb)}.csv"
                mk += [f"{f}:", f"\t$(BIN)/wetshear-dem contact --model linear --gamma {lg!r} --vb-nl {vb!r} "
                                f"--kc {table[float(vb)][kind]} > $@.partial 2> $@.energy && mv $@.partial $@"]
                loop_files.append(f)
    return mk, loop_files


def makefile_head(a, out, scene, what="", keep=None):
    """The generated makefile's variables (and the Slurm launcher's)."""
    return ([f"# Generated by pipelines/sweep.py from {a.sweep}{what}: do not edit.",
             f"BIN := {a.bin}", f"OUT := {out}", f"SCENE := {scene}", "PY := /usr/bin/python3"] +
            ([f"KEEP := {keep}"] if keep else []) + [
             ".DELETE_ON_ERROR:", ".PHONY: all", ""] + (SLURM_MK if a.launcher == "slurm" else []))


def makefile_tail(report_inputs, csv_inputs, more=()):
    """The report and runs.csv beside laws.json (one row per run, pipelines/wetshear_io.py), and `all`
    (with `more`: the kept runs' copies)."""
    return ["", "$(OUT)/report/report.md: pipelines/report.py $(OUT)/manifest.json " + " ".join(report_inputs),
            "\t$(PY) pipelines/report.py $(OUT)",
            "", "$(OUT)/runs.csv: pipelines/wetshear_io.py $(OUT)/manifest.json " + " ".join(csv_inputs),
            "\t$(PY) pipelines/wetshear_io.py runs-csv $(OUT)",
            "", " ".join(["all: $(OUT)/report/report.md $(OUT)/runs.csv", *more]), ""]


def box_main(a, sweep, scene, scene_seed, out):
    """A sweep on a shear-box scene: per point one box run per pressure and their E8 fit; the laws on the
    yield basis from the points' box documents; the report and runs.csv (no fill, no packing, no
    continuum prediction: the continuum model is the ring's)."""
    pressures = box_pressures(a.sweep, sweep, scene, True)
    points = expand(sweep, a.bin, scene_seed, box=True)
    calibrate_settings(a.sweep, sweep, box=True)
    if sweep.get("share") or a.share:
        fail(f"{a.sweep}: share: sharing identical runs (pipelines/share.py) compares the ring's packings; a "
             f"shear-box sweep has none, so it shares nothing")
    if keep_folder(a, sweep):
        fail(f"{a.sweep}: keep: kept runs are a ring sweep's (a calibration and a digest per run); a shear-box "
             f"sweep keeps nothing")
    loops = contact_loops(a.sweep, sweep)
    for d in ("runs", "contact", "report"):
        os.makedirs(f"{out}/{d}", exist_ok=True)
    mk = makefile_head(a, out, scene, " (a shear-box sweep)")
    _, run_recipe = dem_recipes(a.launcher, os.path.basename(os.path.normpath(out)), [])
    lines, fits = box_rules(out, points, pressures, run_recipe)
    mk += lines
    mk += ["", f"$(OUT)/laws.json: {a.sweep} " + " ".join(fits),
           f"\t$(BIN)/wetshear-calibrate laws {' '.join(fits)} --select {a.sweep} --basis yield --out $@"]
    lines, loop_files = contact_rules(a.bin, loops)
    mk += lines
    manifest = {"sweep": a.sweep, "scene": scene, "instrument": "shear-box", "pressures": pressures, "runs": points,
                "contact_gamma": loops.get("gamma", 0.02), "laws_basis": "yield", "contact_vb_nl": loops.get("vb_nl", [14])}
    write_if_changed(f"{out}/manifest.json", json.dumps(manifest, indent=1) + "\n")
    mk += makefile_tail(["$(OUT)/laws.json"] + fits + loop_files, fits)
    write_if_changed(f"{out}/sweep.mk", "\n".join(mk))
    box_runs = [b for r in points for b in r["box_runs"]]
    print(f"sweep: {len(points)} points x {len(pressures)} pressures = {len(box_runs)} shear-box runs of {a.sweep} "
          f"on {scene} -> {out}/sweep.mk", file=sys.stderr)
    print(box_estimate(a.bin, scene, box_runs), file=sys.stderr)


def main():
    a = parse_args()
    sweep = read_sweep(a.sweep)
    scene = scene_of(a, sweep)
    scene_seed, kind = scene_facts(scene)
    out = a.out
    if kind == "shear-box":
        return box_main(a, sweep, scene, scene_seed, out)
    box_pressures(a.sweep, sweep, scene, False)
    runs = expand(sweep, a.bin, scene_seed)
    cal_args, basis = calibrate_settings(a.sweep, sweep)
    loops = contact_loops(a.sweep, sweep)
    os.makedirs(f"{out}/runs", exist_ok=True)
    os.makedirs(f"{out}/contact", exist_ok=True)
    os.makedirs(f"{out}/report", exist_ok=True)
    other = "yield" if basis == "torque" else "torque"

    keep = keep_folder(a, sweep)
    restored = restore_kept(a, out, scene, runs, keep) if keep else 0
    mk = makefile_head(a, out, scene, keep=keep)
    fill_recipe, run_recipe = dem_recipes(a.launcher, os.path.basename(os.path.normpath(out)), share_folders(a, sweep))
    lines, packings = packing_rules(out, runs, fill_recipe)
    mk += lines
    lines, calibs, preds, digests, kept = run_rules(out, runs, run_recipe, cal_args, keep, a.jobs)
    mk += lines
    # The sweep file's [laws] table says which runs feed each law (wetshear-calibrate laws --select).
    mk += ["", f"$(OUT)/laws.json: {a.sweep} " + " ".join(calibs),
           f"\t$(BIN)/wetshear-calibrate laws {' '.join(calibs)} --select {a.sweep} --basis {basis} --out $@",
           f"$(OUT)/laws-{other}.json: {a.sweep} " + " ".join(calibs),
           f"\t$(BIN)/wetshear-calibrate laws {' '.join(calibs)} --select {a.sweep} --basis {other} "
           f"--allow-partial --out $@"]
    lines, loop_files = contact_rules(a.bin, loops)
    mk += lines
    manifest = {"sweep": a.sweep, "scene": scene, "runs": runs, "contact_gamma": loops.get("gamma", 0.02),
                "laws_basis": basis, "laws_other": f"laws-{other}.json", "contact_vb_nl": loops.get("vb_nl", [14])}
    write_if_changed(f"{out}/manifest.json", json.dumps(manifest, indent=1) + "\n")
    mk += makefile_tail(["$(OUT)/laws.json", f"$(OUT)/laws-{other}.json"] + preds + digests + loop_files,
                        preds + digests, kept)
    write_if_changed(f"{out}/sweep.mk", "\n".join(mk))
    print(f"sweep: {len(runs)} DEM runs from {len(packings)} packing(s) of {a.sweep} on {scene} -> {out}/sweep.mk",
          file=sys.stderr)
    todo = [r for r in runs if not r.get("kept")]
    if todo:
        print(estimate(a.bin, scene, todo, {r["packing"] for r in todo}) +
              (f" ({restored} kept runs restored, not counted)" if restored else "") + measured_here(out, todo),
              file=sys.stderr)


if __name__ == "__main__":
    main()
