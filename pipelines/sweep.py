#!/usr/bin/python3
"""Turn a sweep (pipelines/sweeps/NAME.toml) into a makefile with one target per run.

The generated results/NAME/sweep.mk holds explicit rules: the shared settled packing, each
DEM run, its calibration, the laws across runs, a continuum prediction per run, the
force-overlap loops and the report. Every run's parameters live in its own .args file,
rewritten only when they change, so make redoes a run exactly when its inputs changed.
"""
import argparse
import itertools
import json
import os
import subprocess
import sys
import tomllib


def fail(msg):
    print(f"sweep: {msg}", file=sys.stderr)
    sys.exit(2)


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
    out = subprocess.run([f"{bin_dir}/wetshear-calibrate", "equivalence", "--gamma", repr(gamma),
                          "--vb-nl", ",".join(repr(v) for v in vbs)],
                         check=True, capture_output=True, text=True).stdout
    lines = out.strip().splitlines()
    head = lines[0].split(",")
    table = {}
    for line in lines[1:]:
        row = dict(zip(head, line.split(",")))
        table[float(row["vb_nl"])] = {"equal-distance": row["kc_equal_distance"],
                                      "equal-energy": row["kc_equal_energy"]}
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
    gammas, vbs = g.get("gamma", []), g.get("vb_nl", [])
    if not gammas or not vbs:
        fail(f"group {k + 1}: {model} needs non-empty gamma and vb_nl lists")
    for gamma, vb in itertools.product(gammas, vbs):
        if gamma < 0 or vb < 0:
            fail(f"group {k + 1}: gamma = {gamma}, vb_nl = {vb}: must be >= 0")
    if model == "liquid":
        for gamma, vb in itertools.product(gammas, vbs):
            runs.append({"name": f"liquid_g{fmt(gamma)}_v{fmt(vb)}", "model": "liquid", "gamma": gamma,
                         "vb_nl": vb,
                         "sets": ["contact.model=liquid", f"liquid.gamma={gamma!r}", f"liquid.vb_nl={vb!r}"]})
        return
    kinds = g.get("equivalence", ["equal-distance", "equal-energy"])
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


def expand(sweep, bin_dir):
    runs = []
    allowed = {"model", "gamma", "vb_nl", "equivalence", "set", "tag"}
    for k, g in enumerate(sweep.get("group", [])):
        unknown = set(g) - allowed
        if unknown:
            fail(f"group {k + 1}: unknown key(s) {sorted(unknown)}; allowed {sorted(allowed)}")
        # `set`: extra scene keys for every run of the group (KEY=VALUE, as --set); `tag`: a
        # suffix of the run names, so that groups differing only in `set` do not collide.
        extra, tag = g.get("set", []), g.get("tag", "")
        if not isinstance(extra, list) or not all(isinstance(e, str) and "=" in e for e in extra):
            fail(f"group {k + 1}: set = {extra!r}; expected a list of \"key=value\" strings")
        if extra and not tag:
            fail(f"group {k + 1}: a group with `set` needs a `tag` (a suffix that keeps its run names apart)")
        if tag and not tag.replace("-", "").isalnum():
            fail(f"group {k + 1}: tag = {tag!r}; letters, digits and '-' only")
        first = len(runs)
        expand_group(k, g, runs, bin_dir)
        for r in runs[first:]:
            if tag:
                r["name"] += f"_{tag}"
            r["sets"] += extra
            if extra:
                r["set"] = extra
    names = [r["name"] for r in runs]
    dup = {n for n in names if names.count(n) > 1}
    if dup:
        fail(f"runs listed twice: {sorted(dup)}")
    if not runs:
        fail("the sweep lists no runs ([[group]] tables)")
    return runs


def dem_recipes(launcher, name):
    """The recipes of the packing and of a run (base: its path stem): local processes, or Slurm jobs
    through pipelines/slurm/launch.py (docs/cluster.md), with the same files as result."""
    if launcher == "local":
        return ("\t$(BIN)/wetshear-dem fill --config $(SCENE) --out $@",
                lambda base: f"\t$(BIN)/wetshear-dem run --config $(SCENE) --packing $(OUT)/packing.h5 "
                             f"$$(cat {base}.args) --out $@")
    launch = "\t$(SLURM_LAUNCH) --scene $(SCENE) --out $@"
    return (f"{launch} --kind fill --name ws-{name}-packing",
            lambda base: f"{launch} --kind run --name ws-{name}-$(basename $(notdir $@)) "
                         f"--packing $(OUT)/packing.h5 --args {base}.args")


SLURM_MK = [
    "# Slurm launcher (docs/cluster.md): make's variables, overridable on its command line.",
    "SLURM_ARGS ?=", "SLURM_PARTITION ?=", "SLURM_ACCOUNT ?=", "SLURM_SAFETY ?= 1.5", "SLURM_TIME_LIMIT ?=",
    "SLURM_RATE ?=",
    "SLURM_LAUNCH := $(PY) pipelines/slurm/launch.py job --bin $(BIN) --partition '$(SLURM_PARTITION)' "
    "--account '$(SLURM_ACCOUNT)' --sbatch-args '$(SLURM_ARGS)' --safety $(SLURM_SAFETY) "
    "--time-limit '$(SLURM_TIME_LIMIT)' $(if $(SLURM_RATE),--rate $(SLURM_RATE))", ""]


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("sweep", help="pipelines/sweeps/NAME.toml")
    ap.add_argument("--bin", required=True, help="directory of the wetshear programs")
    ap.add_argument("--out", required=True, help="results/NAME")
    ap.add_argument("--launcher", choices=("local", "slurm"), default="local",
                    help="how DEM runs and the fill start: local processes or Slurm jobs (docs/cluster.md)")
    a = ap.parse_args()
    try:
        with open(a.sweep, "rb") as f:
            sweep = tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as e:
        fail(f"{a.sweep}: {e}")
    unknown = set(sweep) - {"scene", "calibrate", "group", "contact_loops", "laws"}
    if unknown:
        fail(f"{a.sweep}: unknown key(s) {sorted(unknown)}")
    scene = f"pipelines/scenes/{sweep.get('scene', 'quick')}.toml"
    if not os.path.exists(scene):
        fail(f"{a.sweep}: scene = {sweep.get('scene')!r}: no file {scene}")
    runs = expand(sweep, a.bin)
    out = a.out
    os.makedirs(f"{out}/runs", exist_ok=True)
    os.makedirs(f"{out}/contact", exist_ok=True)
    os.makedirs(f"{out}/report", exist_ok=True)
    cal = sweep.get("calibrate", {})
    unknown = set(cal) - {"args", "laws_basis"}
    if unknown:
        fail(f"{a.sweep}: [calibrate]: unknown key(s) {sorted(unknown)}; allowed args, laws_basis")
    cal_args = " ".join(cal.get("args", []))
    # The cohesion the laws are fitted on (wetshear-calibrate laws --basis): laws.json on this
    # basis, laws-OTHER.json on the other one, for the report's side-by-side plots.
    basis = cal.get("laws_basis", "torque")
    if basis not in ("yield", "torque"):
        fail(f"{a.sweep}: [calibrate] laws_basis = {basis!r}; allowed yield, torque")
    other = "yield" if basis == "torque" else "torque"
    loops = sweep.get("contact_loops", {"gamma": 0.02, "vb_nl": [14]})

    mk = [f"# Generated by pipelines/sweep.py from {a.sweep}: do not edit.",
          f"BIN := {a.bin}", f"OUT := {out}", f"SCENE := {scene}", "PY := /usr/bin/python3",
          ".DELETE_ON_ERROR:", ".PHONY: all", ""]
    fill_recipe, run_recipe = dem_recipes(a.launcher, os.path.basename(os.path.normpath(out)))
    if a.launcher == "slurm":
        mk += SLURM_MK
    write_if_changed(f"{out}/packing.args", "\n")
    mk += ["$(OUT)/packing.h5: $(SCENE) $(OUT)/packing.args", fill_recipe]
    runs_h5, calibs, preds = [], [], []
    for r in runs:
        base = f"$(OUT)/runs/{r['name']}"
        write_if_changed(f"{out}/runs/{r['name']}.args", " ".join(f"--set {s}" for s in r["sets"]) + "\n")
        mk += ["", f"{base}.h5: $(OUT)/packing.h5 $(SCENE) {base}.args",
               run_recipe(base),
               f"{base}.calib.json: {base}.h5",
               f"\t$(BIN)/wetshear-calibrate run {base}.h5 --out $@ {cal_args}",
               # E52: the cohesion from the torque through the band model, beside c* and c_eq
               f"{base}.ct.json: {base}.calib.json",
               f"\t$(BIN)/wetshear-continuum invert {base}.calib.json --out $@",
               f"{base}.pred.json: {base}.ct.json $(OUT)/laws.json $(SCENE)",
               f"\t$(BIN)/wetshear-continuum predict --laws $(OUT)/laws.json --config $(SCENE) "
               f"--vb-nl {r['vb_nl']!r} --gamma {r['gamma']!r} --runs {base}.ct.json --out $@ --csv {base}"]
        runs_h5.append(f"{base}.h5")
        calibs.append(f"{base}.ct.json")
        preds.append(f"{base}.pred.json")
    # The sweep file's [laws] table says which runs feed each law (wetshear-calibrate laws --select).
    mk += ["", f"$(OUT)/laws.json: {a.sweep} " + " ".join(calibs),
           f"\t$(BIN)/wetshear-calibrate laws {' '.join(calibs)} --select {a.sweep} --basis {basis} --out $@",
           f"$(OUT)/laws-{other}.json: {a.sweep} " + " ".join(calibs),
           f"\t$(BIN)/wetshear-calibrate laws {' '.join(calibs)} --select {a.sweep} --basis {other} "
           f"--allow-partial --out $@"]
    loop_files = []
    lg = loops.get("gamma", 0.02)
    table = equivalence_kc(a.bin, lg, [v for v in loops.get("vb_nl", [14]) if v > 0] or [14])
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
    manifest = {"sweep": a.sweep, "scene": scene, "runs": runs, "contact_gamma": lg, "laws_basis": basis,
                "laws_other": f"laws-{other}.json",
                "contact_vb_nl": loops.get("vb_nl", [14])}
    write_if_changed(f"{out}/manifest.json", json.dumps(manifest, indent=1) + "\n")
    mk += ["", f"$(OUT)/report/report.md: pipelines/report.py $(OUT)/manifest.json $(OUT)/laws.json $(OUT)/laws-{other}.json " +
           " ".join(preds + loop_files),
           "\t$(PY) pipelines/report.py $(OUT)",
           "", "all: $(OUT)/report/report.md", ""]
    write_if_changed(f"{out}/sweep.mk", "\n".join(mk))
    print(f"sweep: {len(runs)} DEM runs from {a.sweep} on {scene} -> {out}/sweep.mk", file=sys.stderr)


if __name__ == "__main__":
    main()
