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

# Run as pipelines/accuracy/study.py, it has pipelines/accuracy/ first on sys.path, not pipelines/.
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


def read_toml(path, what):
    """A TOML file, or the error `what: reason` (what: the study, or the study and its scene)."""
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except (OSError, tomllib.TOMLDecodeError) as e:
        fail(f"{what}: {e}")


class Plan:
    """The study's DEM runs (one per distinct --set list), their packings and the re-averagings of
    the long run, with the base settings they start from."""

    def __init__(self, study_path, study, scene):
        self.study_path, self.study = study_path, study
        self.f0 = float(scene_value(scene, "drive.f_rot"))
        # Base values: the scene's, or a knob's `base` where the scene leaves the key at its default.
        knob_base = {kn.get("key"): kn["base"] for kn in study["knob"] if "base" in kn}
        self.base = {k: float(scene_value(scene, k, knob_base.get(k, math.nan))) for k in DEM_KNOBS}
        for kn in study["knob"]:
            if kn.get("kind", "dem") == "dem" and not math.isfinite(self.base.get(kn.get("key"), 0.0)):
                fail(f"{study_path}: knob {kn.get('name')!r}: the scene does not set {kn.get('key')}; give `base`")
        self.base_window = [study["steady_turns"] / self.f0, study["turns"] / self.f0]
        self.base_width = float(scene_value(scene, "cg.width", 1.0))
        self.long_turns = study.get("long", {}).get("turns", 1.0)
        self.runs = {}  # name -> {"sets", "packing", "cost_estimate"}
        self.packings = {}  # name -> sets
        self.post = {}  # name -> {"width", "window"}
        self.long_name = None
        self.in_scene = {k for k in DEM_KNOBS if math.isfinite(float(scene_value(scene, k, math.nan)))}

    def add_run(self, name, values, extra_sets=(), turns=None, steady_turns=None):
        """The run of these values (an earlier one with the same --set list, else a new one named `name`)."""
        # a key the scene leaves at its default is set only where a knob moves it
        extra = {k: values[k] for k in SET_KEYS
                 if math.isfinite(values[k]) and (k in self.in_scene or values[k] != self.base[k])}
        scale = values["geometry.scale"] if math.isfinite(values["geometry.scale"]) else 1.0  # schema defaults
        phi = values["geometry.phi_deg"] if math.isfinite(values["geometry.phi_deg"]) else 30.0
        pname = f"s{fmt(scale)}_p{fmt(phi)}" + (f"_seed{fmt(extra['run.seed'])}" if "run.seed" in extra else "")
        self.packings[pname] = [f"{k}={fmt(v)}" if k == "run.seed" else f"{k}={v!r}" for k, v in extra.items()
                                if k.startswith("geometry.") or k == "run.seed"]
        sets = run_sets(self.study, values["drive.f_rot"], extra, turns, steady_turns) + list(extra_sets)
        for other, r in self.runs.items():
            if r["sets"] == sets:
                return other
        t_end = (turns or self.study["turns"]) / values["drive.f_rot"]
        self.runs[name] = {"sets": sets, "packing": pname,
                           # particles ~ scale^3 phi, steps ~ t_end / dt: for scheduling only
                           "cost_estimate": scale ** 3 * phi * t_end / values["time.dt_over_tcol"]}
        return name

    def dem_point(self, knob, name, v, ref):
        """The point of a DEM knob's value v: a run with the knob's key at v (and its `fixed` keys)."""
        key = knob.get("key")
        if key not in DEM_KNOBS:
            fail(f"{self.study_path}: knob {name!r}: key = {key!r}; allowed {sorted(DEM_KNOBS)}")
        vals = dict(self.base)
        fixed = knob.get("fixed", {})  # other knobs held away from base for this curve
        unknown = set(fixed) - DEM_KNOBS
        if unknown:
            fail(f"{self.study_path}: knob {name!r}: fixed keys {sorted(unknown)}; allowed {sorted(DEM_KNOBS)}")
        vals.update({k: float(x) for k, x in fixed.items()})
        vals[key] = float(v)
        tag = "".join(f"{TAGS[k]}{fmt(x)}_" for k, x in sorted(fixed.items()))
        run = self.add_run(f"{tag}{TAGS[key]}{fmt(v)}", vals)
        return {"knob": name, "key": key, "unit": knob.get("unit", ""), "value": v,
                "reference": v == ref, "base": float(v) == self.base[key] and not fixed, "kind": "dem",
                "fixed": fixed,
                "run": run, "file": f"runs/{run}.h5", "calib": f"runs/{run}.calib.json"}

    def post_point(self, knob, name, kind, v, ref):
        """The point of an analysis knob's value v (kind window or cg_width): a re-averaging of the long run."""
        if self.long_name is None:  # snapshots from the earliest window start on
            starts = [w[0] for kn in self.study["knob"] if kn.get("kind") == "window" for w in kn.get("values", [])]
            first = min(starts + [self.base_window[0]]) * self.f0
            self.long_name = self.add_run("long", self.base, ["output.keep_snapshots=true"], self.long_turns, first)
        if kind == "window":
            if not (isinstance(v, list) and len(v) == 2 and v[1] > v[0]):
                fail(f"{self.study_path}: knob {name!r}: value {v!r}: expected [t0, t1] with t1 > t0")
            window, width = [float(v[0]), float(v[1])], self.base_width
            is_base = window == self.base_window
        else:
            window = [float(x) for x in knob.get("window", self.base_window)]
            width = float(v)
            is_base = width == self.base_width and window == self.base_window
        pname = f"w{fmt(width)}_t{fmt(window[0])}-{fmt(window[1])}"
        self.post[pname] = {"width": width, "window": window}
        return {"knob": name, "key": kind, "unit": knob.get("unit", ""), "value": v,
                "reference": v == ref, "base": is_base, "kind": kind, "run": self.long_name,
                "window": window, "width": width,
                "file": f"post/{pname}.h5", "calib": f"post/{pname}.calib.json",
                "cpu_file": f"post/{pname}.cpu"}

    def points(self):
        """Every knob's points, in the study's order."""
        points = []
        for k, knob in enumerate(self.study["knob"]):
            name, kind = knob.get("name", f"knob {k + 1}"), knob.get("kind", "dem")
            values, ref = knob.get("values", []), knob.get("reference")
            if not values or ref not in values:
                fail(f"{self.study_path}: knob {name!r}: needs values and a reference among them (reference = {ref!r})")
            for v in values:
                if kind == "dem":
                    points.append(self.dem_point(knob, name, v, ref))
                elif kind in ("window", "cg_width"):
                    points.append(self.post_point(knob, name, kind, v, ref))
                else:
                    fail(f"{self.study_path}: knob {name!r}: kind = {kind!r}; allowed dem, window, cg_width")
        return points


def study_makefile(plan, a, scene_path, cal_args):
    """study.mk's lines (and the .args files they read): packings, runs, re-averagings, the analysis."""
    out, runs, post = a.out, plan.runs, plan.post
    mk = [f"# Generated by pipelines/accuracy/study.py from {a.study}: do not edit.",
          f"BIN := {a.bin}", f"OUT := {out}", f"SCENE := {scene_path}", "PY := /usr/bin/python3",
          "# one thread per run: the cost of a point is its CPU time, and make -j runs points side by side",
          "export OMP_NUM_THREADS := 1", ".DELETE_ON_ERROR:", ".PHONY: all packings", ""]
    for pname, sets in plan.packings.items():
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
        mk += [f"{b}.h5: $(OUT)/runs/{plan.long_name}.h5",
               f"\t$(PY) pipelines/accuracy/study.py timed --cpu {b}.cpu -- $(BIN)/wetshear-dem cg $< "
               f"--width {p['width']!r} --window {p['window'][0]!r},{p['window'][1]!r} --out $@",
               f"{b}.calib.json: {b}.h5", f"\t$(BIN)/wetshear-calibrate run $< --out $@ {cal_args}".rstrip(),
               f"{b}.ct.json: {b}.calib.json", "\t$(BIN)/wetshear-continuum invert $< --out $@", ""]
    # Longest runs first, so that make -j keeps every core busy to the end.
    order = sorted(runs, key=lambda n: -runs[n]["cost_estimate"])
    calibs = [f"$(OUT)/runs/{n}.ct.json" for n in order] + [f"$(OUT)/post/{p}.ct.json" for p in post]
    # `make packings` first: then `make -j all` starts the runs in the order listed here.
    mk += ["packings: " + " ".join(f"$(OUT)/packings/{p}.h5" for p in plan.packings), ""]
    mk += ["$(OUT)/report.md: pipelines/accuracy/analyse.py $(OUT)/manifest.json " + " ".join(calibs),
           "\t$(PY) pipelines/accuracy/analyse.py $(OUT)", "", "all: $(OUT)/report.md", ""]
    return mk


def generate(a):
    study = read_toml(a.study, a.study)
    for key in ("turns", "steady_turns", "cg_interval_turns", "ts_interval_turns", "knob"):
        if key not in study:
            fail(f"{a.study}: missing key {key}")
    scene = study.get("scene", "quick")  # a preset name, or a path to a scene file
    scene_path = scene if scene.endswith(".toml") else f"pipelines/scenes/{scene}.toml"
    plan = Plan(a.study, study, read_toml(scene_path, f"{a.study}: scene {scene_path}"))
    base_name = plan.add_run("base", plan.base)
    points = plan.points()
    cal_args = " ".join(study.get("calibrate", {}).get("args", []))
    for d in ("packings", "runs", "post"):
        os.makedirs(f"{a.out}/{d}", exist_ok=True)
    mk = study_makefile(plan, a, scene_path, cal_args)
    known = {k: (v if math.isfinite(v) else None) for k, v in plan.base.items()}  # None: the scene's default
    manifest = {"study": a.study, "scene": scene_path, "base": {"run": base_name, **known, "window": plan.base_window,
                                                                "cg_width": plan.base_width},
                "long_run": plan.long_name, "long_turns": plan.long_turns, "turns": study["turns"],
                "steady_turns": study["steady_turns"], "accurate": study.get("accurate"), "points": points}
    write_if_changed(f"{a.out}/manifest.json", json.dumps(manifest, indent=1) + "\n")
    write_if_changed(f"{a.out}/study.mk", "\n".join(mk))
    print(f"accuracy: {len(plan.runs)} DEM runs, {len(plan.post)} re-averagings, {len(plan.packings)} packings "
          f"-> {a.out}/study.mk", file=sys.stderr)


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
