#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The speed/accuracy study (pipelines/accuracy/study.toml) as a makefile.

`study.py generate STUDY.toml --bin DIR --out results/accuracy` writes OUT/study.mk (one
packing per cell geometry, one DEM run per knob value, one re-averaging per analysis-knob
value, a calibration of each) and OUT/manifest.json (what each point is, which point is
each knob's reference). `study.py timed --cpu FILE -- CMD...` runs CMD and writes the CPU
seconds it used (the cost of a coarse-graining pass). pipelines/accuracy/analyse.py turns
the calibrations into the table and the plot.
"""
import argparse
import json
import math
import os
import resource
import subprocess
import sys
import tomllib

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from sweep import fail, write_if_changed  # noqa: E402  (one implementation for both generators)

DEM_KNOBS = {"time.dt_over_tcol", "drive.f_rot", "geometry.phi_deg", "geometry.scale", "run.seed"}
TAGS = {"time.dt_over_tcol": "dt", "drive.f_rot": "frot", "geometry.phi_deg": "phi", "geometry.scale": "scale",
        "run.seed": "seed"}
SET_KEYS = ("time.dt_over_tcol", "geometry.scale", "geometry.phi_deg", "run.seed")  # f_rot: run_sets()


def fmt(x):
    return f"{x:g}"


def scene_value(scene, key, default=None):
    """The value of a dotted key in the scene file, else `default` (an error if None)."""
    node = scene
    for part in key.split("."):
        if not isinstance(node, dict) or part not in node:
            if default is not None:
                return default
            fail(f"the base scene does not set {key}")
        node = node[part]
    return node


def run_sets(study, f_rot, extra, turns=None, steady_turns=None):
    """--set list of one DEM run: the study's model, times in turns at f_rot, the knob's keys."""
    sets = list(study.get("sets", []))
    def s(x):  # 12 significant digits: 0.05, not 0.049999999999999996
        return f"{x:.12g}"
    sets += [f"drive.f_rot={s(f_rot)}",
             f"time.t_end={s((turns or study['turns']) / f_rot)}",
             f"cg.t_start={s((steady_turns or study['steady_turns']) / f_rot)}",
             f"cg.interval={s(study['cg_interval_turns'] / f_rot)}",
             f"output.ts_interval={s(study['ts_interval_turns'] / f_rot)}"]
    sets += [f"{k}={s(v)}" for k, v in extra.items()]  # run.seed: an integer, printed as one
    return sets


def generate(a):
    try:
        with open(a.study, "rb") as f:
            study = tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as e:
        fail(f"{a.study}: {e}")
    for key in ("turns", "steady_turns", "cg_interval_turns", "ts_interval_turns", "knob"):
        if key not in study:
            fail(f"{a.study}: missing key {key}")
    scene = study.get("scene", "quick")  # a preset name, or a path to a scene file
    scene_path = scene if scene.endswith(".toml") else f"pipelines/scenes/{scene}.toml"
    try:
        with open(scene_path, "rb") as f:
            scene = tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as e:
        fail(f"{a.study}: scene {scene_path}: {e}")
    f0 = float(scene_value(scene, "drive.f_rot"))
    # Base values: the scene's, or a knob's `base` where the scene leaves the key at its default.
    knob_base = {kn.get("key"): kn["base"] for kn in study["knob"] if "base" in kn}
    base = {k: float(scene_value(scene, k, knob_base.get(k, math.nan))) for k in DEM_KNOBS}
    for kn in study["knob"]:
        if kn.get("kind", "dem") == "dem" and not math.isfinite(base.get(kn.get("key"), 0.0)):
            fail(f"{a.study}: knob {kn.get('name')!r}: the scene does not set {kn.get('key')}; give `base`")
    base_window = [study["steady_turns"] / f0, study["turns"] / f0]
    base_width = float(scene_value(scene, "cg.width", 1.0))
    long_turns = study.get("long", {}).get("turns", 1.0)

    runs = {}  # name -> {"sets", "packing", "cost_estimate"}
    packings = {}  # name -> sets

    in_scene = {k for k in DEM_KNOBS if math.isfinite(float(scene_value(scene, k, math.nan)))}

    def add_run(name, values, extra_sets=(), turns=None, steady_turns=None):
        # a key the scene leaves at its default is set only where a knob moves it
        extra = {k: values[k] for k in SET_KEYS
                 if math.isfinite(values[k]) and (k in in_scene or values[k] != base[k])}
        scale = values["geometry.scale"] if math.isfinite(values["geometry.scale"]) else 1.0  # schema defaults
        phi = values["geometry.phi_deg"] if math.isfinite(values["geometry.phi_deg"]) else 30.0
        pname = f"s{fmt(scale)}_p{fmt(phi)}" + (f"_seed{fmt(extra['run.seed'])}" if "run.seed" in extra else "")
        packings[pname] = [f"{k}={fmt(v)}" if k == "run.seed" else f"{k}={v!r}" for k, v in extra.items()
                           if k.startswith("geometry.") or k == "run.seed"]
        sets = run_sets(study, values["drive.f_rot"], extra, turns, steady_turns) + list(extra_sets)
        for other, r in runs.items():
            if r["sets"] == sets:
                return other
        t_end = (turns or study["turns"]) / values["drive.f_rot"]
        runs[name] = {"sets": sets, "packing": pname,
                      # particles ~ scale^3 phi, steps ~ t_end / dt: for scheduling only
                      "cost_estimate": scale ** 3 * phi * t_end / values["time.dt_over_tcol"]}
        return name

    base_name = add_run("base", base)
    points = []
    post = {}  # name -> {"width", "window"}
    long_name = None
    for k, knob in enumerate(study["knob"]):
        name, kind = knob.get("name", f"knob {k + 1}"), knob.get("kind", "dem")
        values, ref = knob.get("values", []), knob.get("reference")
        if not values or ref not in values:
            fail(f"{a.study}: knob {name!r}: needs values and a reference among them (reference = {ref!r})")
        for v in values:
            if kind == "dem":
                key = knob.get("key")
                if key not in DEM_KNOBS:
                    fail(f"{a.study}: knob {name!r}: key = {key!r}; allowed {sorted(DEM_KNOBS)}")
                vals = dict(base)
                fixed = knob.get("fixed", {})  # other knobs held away from base for this curve
                unknown = set(fixed) - DEM_KNOBS
                if unknown:
                    fail(f"{a.study}: knob {name!r}: fixed keys {sorted(unknown)}; allowed {sorted(DEM_KNOBS)}")
                vals.update({k: float(x) for k, x in fixed.items()})
                vals[key] = float(v)
                tag = "".join(f"{TAGS[k]}{fmt(x)}_" for k, x in sorted(fixed.items()))
                run = add_run(f"{tag}{TAGS[key]}{fmt(v)}", vals)
                points.append({"knob": name, "key": key, "unit": knob.get("unit", ""), "value": v,
                               "reference": v == ref, "base": float(v) == base[key] and not fixed, "kind": "dem",
                               "fixed": fixed,
                               "run": run, "file": f"runs/{run}.h5", "calib": f"runs/{run}.calib.json"})
            elif kind in ("window", "cg_width"):
                if long_name is None:  # snapshots from the earliest window start on
                    starts = [w[0] for kn in study["knob"] if kn.get("kind") == "window" for w in kn.get("values", [])]
                    first = min(starts + [base_window[0]]) * f0
                    long_name = add_run("long", base, ["output.keep_snapshots=true"], long_turns, first)
                if kind == "window":
                    if not (isinstance(v, list) and len(v) == 2 and v[1] > v[0]):
                        fail(f"{a.study}: knob {name!r}: value {v!r}: expected [t0, t1] with t1 > t0")
                    window, width = [float(v[0]), float(v[1])], base_width
                    is_base = window == base_window
                else:
                    window = [float(x) for x in knob.get("window", base_window)]
                    width = float(v)
                    is_base = width == base_width and window == base_window
                pname = f"w{fmt(width)}_t{fmt(window[0])}-{fmt(window[1])}"
                post[pname] = {"width": width, "window": window}
                points.append({"knob": name, "key": kind, "unit": knob.get("unit", ""), "value": v,
                               "reference": v == ref, "base": is_base, "kind": kind, "run": long_name,
                               "window": window, "width": width,
                               "file": f"post/{pname}.h5", "calib": f"post/{pname}.calib.json",
                               "cpu_file": f"post/{pname}.cpu"})
            else:
                fail(f"{a.study}: knob {name!r}: kind = {kind!r}; allowed dem, window, cg_width")

    cal_args = " ".join(study.get("calibrate", {}).get("args", []))
    out = a.out
    for d in ("packings", "runs", "post"):
        os.makedirs(f"{out}/{d}", exist_ok=True)
    mk = [f"# Generated by pipelines/accuracy/study.py from {a.study}: do not edit.",
          f"BIN := {a.bin}", f"OUT := {out}", f"SCENE := {scene_path}", "PY := /usr/bin/python3",
          "# one thread per run: the cost of a point is its CPU time, and make -j runs points side by side",
          "export OMP_NUM_THREADS := 1", ".DELETE_ON_ERROR:", ".PHONY: all packings", ""]
    for pname, sets in packings.items():
        write_if_changed(f"{out}/packings/{pname}.args", " ".join(f"--set {s}" for s in sets) + "\n")
        mk += [f"$(OUT)/packings/{pname}.h5: $(SCENE) $(OUT)/packings/{pname}.args",
               f"\t$(BIN)/wetshear-dem fill --config $(SCENE) $$(cat $(OUT)/packings/{pname}.args) --out $@", ""]
    for name, r in runs.items():
        b = f"$(OUT)/runs/{name}"
        write_if_changed(f"{out}/runs/{name}.args", " ".join(f"--set {s}" for s in r["sets"]) + "\n")
        mk += [f"{b}.h5: $(OUT)/packings/{r['packing']}.h5 $(SCENE) {b}.args",
               f"\t$(BIN)/wetshear-dem run --config $(SCENE) --packing $(OUT)/packings/{r['packing']}.h5 "
               f"$$(cat {b}.args) --out $@",
               f"{b}.calib.json: {b}.h5", f"\t$(BIN)/wetshear-calibrate run $< --out $@ {cal_args}".rstrip(),
               # E52: the cohesion from the torque through the band model, beside E8's c*
               f"{b}.ct.json: {b}.calib.json", "\t$(BIN)/wetshear-continuum invert $< --out $@", ""]
    for pname, p in post.items():
        b = f"$(OUT)/post/{pname}"
        mk += [f"{b}.h5: $(OUT)/runs/{long_name}.h5",
               f"\t$(PY) pipelines/accuracy/study.py timed --cpu {b}.cpu -- $(BIN)/wetshear-dem cg $< "
               f"--width {p['width']!r} --window {p['window'][0]!r},{p['window'][1]!r} --out $@",
               f"{b}.calib.json: {b}.h5", f"\t$(BIN)/wetshear-calibrate run $< --out $@ {cal_args}".rstrip(),
               f"{b}.ct.json: {b}.calib.json", "\t$(BIN)/wetshear-continuum invert $< --out $@", ""]
    known = {k: (v if math.isfinite(v) else None) for k, v in base.items()}  # None: the scene's default
    manifest = {"study": a.study, "scene": scene_path, "base": {"run": base_name, **known, "window": base_window,
                                                                "cg_width": base_width},
                "long_run": long_name, "long_turns": long_turns, "turns": study["turns"],
                "steady_turns": study["steady_turns"], "accurate": study.get("accurate"), "points": points}
    write_if_changed(f"{out}/manifest.json", json.dumps(manifest, indent=1) + "\n")
    # Longest runs first, so that make -j keeps every core busy to the end.
    order = sorted(runs, key=lambda n: -runs[n]["cost_estimate"])
    calibs = [f"$(OUT)/runs/{n}.ct.json" for n in order] + [f"$(OUT)/post/{p}.ct.json" for p in post]
    # `make packings` first: then `make -j all` starts the runs in the order listed here.
    mk += ["packings: " + " ".join(f"$(OUT)/packings/{p}.h5" for p in packings), ""]
    mk += ["$(OUT)/report.md: pipelines/accuracy/analyse.py $(OUT)/manifest.json " + " ".join(calibs),
           "\t$(PY) pipelines/accuracy/analyse.py $(OUT)", "", "all: $(OUT)/report.md", ""]
    write_if_changed(f"{out}/study.mk", "\n".join(mk))
    print(f"accuracy: {len(runs)} DEM runs, {len(post)} re-averagings, {len(packings)} packings -> {out}/study.mk",
          file=sys.stderr)


def timed(a):
    """Run a command; write the CPU seconds (user + system) of it and its children."""
    if not a.cmd or a.cmd[0] != "--" or len(a.cmd) < 2:
        fail("timed: expected -- CMD ...")
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    rc = subprocess.run(a.cmd[1:]).returncode
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if rc != 0:
        sys.exit(rc)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    write_if_changed(a.cpu, f"{cpu:.3f}\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="command", required=True)
    g = sub.add_parser("generate", help="write OUT/study.mk and OUT/manifest.json")
    g.add_argument("study", help="pipelines/accuracy/study.toml")
    g.add_argument("--bin", required=True, help="directory of the wetshear programs")
    g.add_argument("--out", required=True, help="results/accuracy")
    t = sub.add_parser("timed", help="run a command and record its CPU time")
    t.add_argument("--cpu", required=True, help="file to write the CPU seconds to")
    t.add_argument("cmd", nargs=argparse.REMAINDER)
    a = ap.parse_args()
    generate(a) if a.command == "generate" else timed(a)


if __name__ == "__main__":
    main()
