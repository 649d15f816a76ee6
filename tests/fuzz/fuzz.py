#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Fuzz suite of the three stage programs (docs/reliability.md).

Drives the real binaries with hostile input and faults and classifies every invocation:

  config    one schema key per case set to a boundary or hostile value (fill or run)
  garbage   whole-file garbage as a scene file, packing, run file, laws or calibration JSON
  h5        truncated, bit-flipped and zeroed HDF5 inputs (packing, run file with snapshots), zeroed
            blocks aimed at the metadata (global heap objects, object headers, heaps, B-trees)
  json      mutated JSON documents (calibrate laws, continuum predict)
  same-out  --out naming one of the inputs (same path, ./path, symlink, hard link)
  stdout    standard output on /dev/full
  disk-full outputs on a small tmpfs holding an earlier result (root only, else skipped)
  writers   two commands on one --out at the same time
  kill      SIGKILL at a random moment or SIGTERM in the first 0.2 s, then resume: bitwise the uninterrupted run
  sweep     a sweep file with a shell/make payload in one value: refused, or make -n leaves the canary absent
  sidecar   an input named as a file written beside the output (OUT.ckpt, .xmf, _vtu/, --select, LAWS.h5)
  partial   a later argument fails or stdout is full (xdmf --revolve, invert, calibrate run): nothing new
  lammps    bench --bed with a LAMMPS data file holding non-finite, absurd or missing values
  select    calibrate laws --select with a hostile [laws] table
  resources run or fill past --memory or --disk: refused before any compute
  lock-race three writers, one delayed between its open and its flock: never two successes at once
  resume    SIGTERM, then a resume with a changed output key or another packing: refused, checkpoint kept
  edited    a program's JSON document edited after it was written (a digit, its checksum, re-formatted,
            no checksum): refused naming the file and --accept-edited-json; with it, one warning line

Outcomes: exit 0 / 2 / 1 / 3, signal, timeout, NaN in an output, a complete-marked output
after a failure, and "unexpected" (an exit code the class does not allow, an input changed,
a result changed silently by a corrupted input, a raw library message, files left behind).
The suite fails unless signal, timeout, NaN, false completion and unexpected are all 0.

  fuzz.py --bin BUILD/bin --work DIR [--cases N] [--seed S] [--jobs 2]
"""
import argparse
import concurrent.futures as cf
import hashlib
import json
import math
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import time
import tomllib

import h5py
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "pipelines"))
import json_checksum  # noqa: E402  (the content checksum of the programs' JSON, issue 32 item 9)
import faults  # noqa: E402  (tests/fuzz: damaged HDF5 metadata, a SIGTERM in the time loop)

TINY = os.path.join(ROOT, "pipelines", "scenes", "tiny.toml")
DATA = os.path.join(ROOT, "tests", "continuum", "data")
TIMEOUT = 60.0  # s per invocation; a case that needs more is a hang

# A short run from the base packing: what a `run` case costs at most with the other keys at tiny's values.
SHORT_RUN = ["time.t_end=0.02", "cg.t_start=0", "cg.interval=0.01"]
SHORT_FILL = ["fill.t_max=0.08"]
# Keys whose in-range values scale the compute: (smallest, largest) value tried, beyond
# which a value is valid but too costly for a fuzz case (it is not a fault to take long).
COSTLY = {
    "particles.d_mean": (1.6e-3, 1.0), "particles.size_ratio": (1.0, 3.0), "particles.density": (500, 1e5),
    "contact.k": (0, 600), "geometry.R_o": (0, 0.05), "geometry.H": (0, 0.014), "geometry.phi_deg": (0, 45),
    "geometry.scale": (0, 1.25), "geometry.R_s": (0, 1e9), "time.t_end": (0, 0.05),
    "time.dt_over_tcol": (0.01, 1), "fill.dt_over_tcol": (0.01, 1), "fill.t_max": (0, 0.15),
    "output.ts_interval": (5e-4, 1e9), "output.snapshot_interval": (5e-3, 1e9), "cg.interval": (2e-3, 1e9),
    "cg.spacing": (0.3, 1e9), "cg.width": (0, 2.5), "liquid.vb_nl": (0, 200), "neighbours.skin": (0.02, 1e9),
    "run.threads": (1, 2), "fill.ke_threshold": (1e-6, 1e99), "linear.fmax": (0, 0.05),
    "cg.t_start": (0, 1e9), "output.checkpoint_interval": (1e-3, 1e9), "linear.kc": (0.05, math.inf),
}
PACKING_PREFIXES = ("geometry.", "particles.", "fill.", "scene.type")
PACKING_KEYS = {"contact.k", "contact.gamma0", "contact.kt_over_k", "contact.gammat_over_gamma0", "contact.mu_p",
                "run.seed", "neighbours.skin"}
RAW_MESSAGES = ("[json.exception", "HDF5-DIAG", "terminate called", "std::bad_", "Segmentation", "Assertion",
                "Traceback (most recent call last)")
SWEEP_PAYLOADS = ["$(shell touch {c})", "; touch {c}", "`touch {c}`", "$$(touch {c})", "$(touch {c})",
                  "'; touch {c}; '", "\"; touch {c}; \"", "x\n\ttouch {c}", "x \\\n\ttouch {c}", "a b && touch {c}",
                  "|touch {c}", "${{shell touch {c}}}", "../../../../tmp/x", "0.02", "", "-1", "inf"]

OUTCOMES = ["exit 0", "exit 2", "exit 1", "exit 3", "signal", "timeout", "NaN in output",
            "complete after failure", "unexpected"]


def wait_all(*procs):
    """The exit statuses of `procs`; if one outlives TIMEOUT, all still running are killed and
    subprocess.TimeoutExpired is raised (the case is a timeout, like a hang in run_case)."""
    try:
        return [p.wait(TIMEOUT) for p in procs]
    except subprocess.TimeoutExpired:
        for p in procs:
            if p.poll() is None:
                p.kill()
                p.wait()
        raise


def sha(path):
    if not os.path.exists(path):
        return None
    if os.path.isdir(path):
        return "dir"
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


# --------------------------------------------------------------------------- outputs

def h5_complete(path):
    try:
        with h5py.File(path, "r") as f:
            return int(f.attrs.get("wetshear_complete", 0)) == 1
    except Exception:
        return False


def h5_datasets(path):
    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                out[name] = obj[()]
        f.visititems(visit)
    return out


def non_finite(node):
    if isinstance(node, float):
        return not math.isfinite(node)
    if isinstance(node, dict):
        return any(non_finite(v) for v in node.values())
    if isinstance(node, list):
        return any(non_finite(v) for v in node)
    return False


def has_nan(path):
    """NaN in a float dataset of an HDF5 output, a NaN/Infinity in a JSON one, a nan cell of a CSV one."""
    if path.endswith(".h5"):
        if os.path.basename(path).startswith(("laws", "out.h5")) and os.path.exists(path[:-3] + ".json"):
            return False  # LAWS.h5 marks a law that was not fitted with NaN (docs/calibration-output.md)
        for v in h5_datasets(path).values():
            a = np.asarray(v)
            if a.dtype.kind == "f" and np.isnan(a).any():
                return True
        return False
    with open(path, errors="replace") as f:
        text = f.read()
    if path.endswith(".json"):
        try:
            return non_finite(json.loads(text))
        except ValueError:
            return False  # reported as an unreadable output elsewhere
    return any(c.strip().lower() in ("nan", "-nan", "inf", "-inf") for line in text.splitlines()
               for c in line.split(","))


def strip_strings(doc):
    if isinstance(doc, dict):
        return {k: strip_strings(v) for k, v in doc.items() if k not in ("version", "inputs", "wall_time")}
    if isinstance(doc, list):
        return [strip_strings(v) for v in doc]
    return None if isinstance(doc, str) else doc


def same_result(path, reference):
    """The output equals the reference output (datasets bitwise; JSON numbers)."""
    if path.endswith(".h5"):
        a, b = h5_datasets(path), h5_datasets(reference)
        return a.keys() == b.keys() and all(np.array_equal(a[k], b[k], equal_nan=True) for k in a)
    with open(path) as f, open(reference) as g:
        return strip_strings(json.load(f)) == strip_strings(json.load(g))


# --------------------------------------------------------------------------- cases

class Case:
    def __init__(self, cls, argv, outputs=(), allowed=(0, 2), inputs=(), reference=None, stdout=None,
                 keep=(), note="", absent=(), env=None, check=None):
        self.cls, self.argv, self.outputs, self.allowed = cls, argv, list(outputs), set(allowed)
        self.inputs, self.reference, self.stdout, self.keep, self.note = list(inputs), reference, stdout, keep, note
        self.absent, self.env = list(absent), env  # files that must not appear (canaries); extra environment
        self.check = check  # check(rc, stderr): None, or what is wrong with the messages


def run_case(case, workdir):
    """Run one case; return (outcome, flags, detail)."""
    before = {p: sha(p) for p in case.inputs}
    earlier = {p: sha(p) for p in case.outputs}
    stdout = open(case.stdout, "w") if case.stdout else subprocess.DEVNULL
    try:
        t0 = time.time()
        p = subprocess.run(case.argv, cwd=workdir, stdout=stdout, stderr=subprocess.PIPE, timeout=TIMEOUT,
                           env=dict(os.environ, **case.env) if case.env else None)
        rc, err = p.returncode, p.stderr.decode(errors="replace")
        elapsed = time.time() - t0
    except subprocess.TimeoutExpired as e:
        return "timeout", [], f"timeout after {TIMEOUT} s: {case.argv}"
    finally:
        if case.stdout:
            stdout.close()
    flags = []
    if rc < 0:
        return "signal", flags, f"signal {-rc}: {case.argv}\n{err[-800:]}"
    outcome = {0: "exit 0", 1: "exit 1", 2: "exit 2", 3: "exit 3"}.get(rc, "unexpected")
    detail = f"rc {rc} ({elapsed:.2f} s): {' '.join(case.argv)[:400]}\n{err[-600:]}"
    if rc not in case.allowed:
        flags.append("unexpected")
    for pth in case.absent:
        if os.path.exists(pth):
            flags.append("unexpected")
            detail += f"\nappeared: {pth}"
    if case.stdout and case.stdout != "/dev/full" and rc == 0 and os.path.exists(case.stdout):
        with open(case.stdout, errors="replace") as f:
            if re.search(r"\b-?(nan|inf)\b", f.read()):
                flags.append("NaN in output")
    if any(m in err for m in RAW_MESSAGES):
        flags.append("unexpected")
    if case.check and (wrong := case.check(rc, err)):
        flags.append("unexpected")
        detail += f"\n{wrong}"
    for pth, h in before.items():
        if sha(pth) != h:
            flags.append("unexpected")
            detail += f"\ninput changed: {pth}"
    for out in case.outputs:
        if rc == 0:
            if not os.path.exists(out):
                flags.append("unexpected")
                detail += f"\nmissing output {out}"
                continue
            if out.endswith(".h5") and not h5_complete(out):
                flags.append("unexpected")
            if has_nan(out):
                flags.append("NaN in output")
        elif sha(out) != earlier[out]:  # a failed command leaves the earlier file (or none)
            if out.endswith(".h5") and h5_complete(out):
                flags.append("complete after failure")
            else:
                flags.append("unexpected")
            detail += f"\noutput changed after failure: {out}"
    if rc == 0 and case.reference:
        out, ref = case.reference
        if os.path.exists(out) and not same_result(out, ref):
            flags.append("unexpected")
            detail += f"\nresult differs from the undamaged input's ({out} vs {ref})"
    for dirpath, dirs, files in os.walk(workdir):
        for n in files + dirs:
            if ".partial-" in n or n.endswith(".lock") or n.endswith(".previous-" + str(os.getpid())):
                flags.append("unexpected")
                detail += f"\nleft behind: {os.path.join(dirpath, n)}"
    return outcome, sorted(set(flags)), detail


def parse_schema(bin_dir):
    text = subprocess.run([f"{bin_dir}/wetshear-dem", "schema", "--markdown"], capture_output=True, text=True,
                          check=True).stdout
    keys = []
    for line in text.splitlines():
        m = re.match(r"\| `([a-z_.A-Z]+)` \| (\w+) \| [^|]* \| `([^`]*)` \| ([^|]*) \|", line)
        if m:
            keys.append({"name": m.group(1), "type": m.group(2), "default": m.group(3), "allowed": m.group(4).strip()})
    return keys


def bounds(allowed):
    m = re.match(r"([\[(])([-0-9.e+inf]+), ([-0-9.e+inf]+)([\])])", allowed)
    if not m:
        return None
    return float(m.group(2)), float(m.group(3))


HOSTILE_TEXT = ["nan", "-nan", "inf", "-inf", "1e309", "-1e309", "5e-324", "-0", "0x10", "1e", "", " ", "abc",
                "true", "[1, 2]", "{a=1}", "\"3\"", "1,5", "1_000", "+", "٣", "1e-400", "9" * 400]


def key_value(rng, key):
    """A boundary or hostile value for one key, as --set text."""
    t, allowed = key["type"], key["allowed"]
    if rng.random() < 0.25:
        return rng.choice(HOSTILE_TEXT)
    if t in ("real", "integer"):
        b = bounds(allowed)
        lo, hi = b if b else (-1e300, 1e300)
        cands = [lo, hi, -1.0, 0.0, 1.0, 1e308, -1e308, 5e-324, 2.0 ** 63, 2.0 ** 64, 4294967296.0]
        if math.isfinite(lo):
            cands += [lo - abs(lo) * 1e-9 - 1e-300, np.nextafter(lo, math.inf), lo * (1 + 1e-12)]
        if math.isfinite(hi):
            cands += [hi + abs(hi) * 1e-9 + 1e-300, np.nextafter(hi, -math.inf)]
        if math.isfinite(lo) and math.isfinite(hi) and lo < hi:
            a, c = max(lo, 1e-12 if lo >= 0 else lo), hi
            cands += [math.exp(rng.uniform(math.log(a), math.log(c))) if a > 0 else rng.uniform(lo, hi)] * 4
        x = float(rng.choice(cands))
        if t == "integer":
            return str(int(x)) if math.isfinite(x) and abs(x) < 1e30 else repr(x)
        return repr(x)
    if t == "choice":
        opts = [c.strip().strip("`") for c in allowed.split(",")]
        return rng.choice(opts + ["", "Liquid", "liquid ", "none", "x" * 100])
    if t == "boolean":
        return rng.choice(["true", "false", "yes", "1", "0", "TRUE"])
    return rng.choice(["x" * rng.choice([1, 100, 2000, 70000]), "ünïcødé", "a\"b", "line\nbreak", ""])


def too_costly(name, text):
    """A valid value of a key that scales the compute beyond a fuzz case's budget."""
    if name not in COSTLY:
        return False
    text = text.strip('"')  # a quoted number is read as the number too
    try:
        x = float(text.strip('"'))  # a quoted number is read as the number
    except ValueError:
        try:
            x = float(int(text.replace("_", ""), 0))  # TOML integers: 0x10, 1_000
        except ValueError:
            return False
    lo, hi = COSTLY[name]
    return math.isfinite(x) and x > 0 and not (lo <= x <= hi)


def toml_text(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    return json.dumps(value)


class Suite:
    def __init__(self, args):
        self.bin = os.path.abspath(args.bin)
        self.work = os.path.abspath(args.work)
        self.rng = random.Random(args.seed)
        self.n = 0
        shutil.rmtree(self.work, ignore_errors=True)
        os.makedirs(self.work)
        self.base = os.path.join(self.work, "base")
        os.makedirs(self.base)

    def exe(self, name):
        return f"{self.bin}/wetshear-{name}"

    def setup(self):
        """The undamaged inputs and the outputs the damaged ones are compared with."""
        b = self.base
        dem = self.exe("dem")
        self.packing, self.runfile = faults.base_inputs(dem, TINY, b)
        self.calib = f"{b}/run.calib.json"
        subprocess.run([self.exe("calibrate"), "run", self.runfile, "--out", self.calib, "--p-min", "0"], check=True,
                       stdout=subprocess.DEVNULL)
        self.laws = f"{b}/laws.json"
        subprocess.run([self.exe("calibrate"), "laws", self.calib, "--out", self.laws, "--allow-partial"], check=True)
        # references for the damaged-input cases
        self.ref = {}
        for name, argv, out in self.reference_commands(b):
            subprocess.run(argv, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            self.ref[name] = out
        self.keys = parse_schema(self.bin)

    def reference_commands(self, d, packing=None, runfile=None, suffix="ref"):
        packing, runfile = packing or self.packing, runfile or self.runfile
        dem = self.exe("dem")
        return [
            ("run", [dem, "run", "--config", TINY, "--packing", packing, "--out", f"{d}/run-{suffix}.h5", "--quiet"]
             + sum((["--set", s] for s in SHORT_RUN), []), f"{d}/run-{suffix}.h5"),
            ("cg", [dem, "cg", runfile, "--window", "0.1,0.3", "--out", f"{d}/cg-{suffix}.h5"], f"{d}/cg-{suffix}.h5"),
            ("calib", [self.exe("calibrate"), "run", runfile, "--p-min", "0", "--out", f"{d}/calib-{suffix}.json"],
             f"{d}/calib-{suffix}.json"),
            ("density", [self.exe("continuum"), "predict", "--laws", f"{DATA}/laws.json", "--config", TINY,
                         "--density-from", runfile, "--out", f"{d}/pred-{suffix}.json"], f"{d}/pred-{suffix}.json"),
        ]

    # ------------------------------------------------------------------ generators
    def case_config(self, d):
        key = self.rng.choice(self.keys)
        name = key["name"]
        for _ in range(50):
            text = key_value(self.rng, key)
            if not too_costly(name, text):
                break
        else:
            text = key["default"]
        fill = name.startswith(PACKING_PREFIXES) or name in PACKING_KEYS
        dem = self.exe("dem")
        out = f"{d}/out.h5"
        base = SHORT_FILL if fill else SHORT_RUN
        sets = [s for s in base if not s.startswith(name + "=")] + [f"{name}={text}"]
        if name != "run.threads":
            sets.append("run.threads=1")
        cmd = [dem, "fill" if fill else "run", "--config", TINY, "--out", out, "--quiet"]
        if not fill:
            cmd += ["--packing", self.packing]
        if self.rng.random() < 0.3 and "\n" not in text and "\x00" not in text:  # the value in a scene file
            section, k = name.split(".", 1)
            with open(TINY, "rb") as f:
                scene = tomllib.load(f)
            lines = []
            for sec, kv in scene.items():
                if sec == section:
                    kv = {a: b for a, b in kv.items() if a != k}
                lines.append(f"[{sec}]")
                lines += [f"{a} = {toml_text(b)}" for a, b in kv.items()]
                if sec == section:
                    lines.append(f"{k} = {text if key['type'] in ('real', 'integer', 'boolean') else json.dumps(text)}")
            if section not in scene:
                lines += [f"[{section}]", f"{k} = {text if key['type'] in ('real', 'integer', 'boolean') else json.dumps(text)}"]
            toml = f"{d}/scene.toml"
            with open(toml, "w") as f:
                f.write("\n".join(lines) + "\n")
            cmd[cmd.index(TINY)] = toml
            sets = [s for s in sets if not s.startswith(name + "=")]
        for s in sets:
            cmd += ["--set", s]
        return Case("config", cmd, [out], (0, 2, 3), inputs=[self.packing], note=f"{name}={text!r}")

    def garbage_bytes(self):
        r = self.rng.random()
        n = self.rng.choice([0, 1, 7, 100, 4096, 70000])
        if r < 0.3:
            return bytes(self.rng.getrandbits(8) for _ in range(n))
        if r < 0.5:
            return b"\x89HDF\r\n\x1a\n" + bytes(self.rng.getrandbits(8) for _ in range(n))
        if r < 0.75:
            with open(TINY, "rb") as f:
                t = f.read()
            cut = self.rng.randrange(len(t))
            return t[:cut] + bytes(self.rng.getrandbits(8) for _ in range(self.rng.randrange(20))) + t[cut:]
        words = [b"[", b"]", b"=", b"\"", b"{", b"}", b"true", b"1e400", b"\n", b"geometry", b".", b"k", b"'''"]
        return b"".join(self.rng.choice(words) for _ in range(n // 10 + 1))

    def case_garbage(self, d):
        junk = f"{d}/junk"
        with open(junk, "wb") as f:
            f.write(self.garbage_bytes())
        dem, cal, con = self.exe("dem"), self.exe("calibrate"), self.exe("continuum")
        out = f"{d}/out"
        choices = [
            ([dem, "fill", "--config", junk, "--out", out + ".h5", "--quiet"] + sum((["--set", s] for s in SHORT_FILL), []), out + ".h5"),
            ([dem, "run", "--config", TINY, "--packing", junk, "--out", out + ".h5", "--quiet"] + sum((["--set", s] for s in SHORT_RUN), []), out + ".h5"),
            ([dem, "cg", junk, "--window", "0,1", "--out", out + ".h5"], out + ".h5"),
            ([cal, "run", junk, "--out", out + ".json"], out + ".json"),
            ([cal, "laws", junk, "--out", out + ".json"], out + ".json"),
            ([con, "predict", "--laws", junk, "--config", TINY, "--out", out + ".json"], out + ".json"),
            ([con, "predict", "--laws", f"{DATA}/laws.json", "--config", junk, "--out", out + ".json"], out + ".json"),
            ([con, "predict", "--laws", f"{DATA}/laws.json", "--config", TINY, "--runs", junk, "--out", out + ".json"], out + ".json"),
            ([con, "predict", "--laws", f"{DATA}/laws.json", "--config", TINY, "--density-from", junk, "--out", out + ".json"], out + ".json"),
        ]
        argv, o = self.rng.choice(choices)
        return Case("garbage", argv, [o], (0, 2), inputs=[junk])

    def case_h5(self, d):
        which = self.rng.choice(["run", "cg", "calib", "density"])
        src = self.packing if which == "run" else self.runfile
        data = bytearray(open(src, "rb").read())
        r = self.rng.random()
        heap = faults.global_heap_objects(bytes(data))
        if r < 0.2:
            data = data[: self.rng.randrange(len(data))]
            how = "truncated"
        elif r < 0.65:
            for _ in range(self.rng.choice([1, 1, 2, 8])):
                i = self.rng.randrange(len(data))
                data[i] ^= 1 << self.rng.randrange(8)
            how = "bit flip"
        elif r < 0.8:
            i = self.rng.randrange(len(data))
            data[i:i + 64] = bytes(len(data[i:i + 64]))
            how = "zeroed block"
        else:  # aimed at the metadata: an object header of a global heap collection, or a structure
            r = self.rng.random()
            if heap and r < 0.35:
                i, n = self.rng.choice(heap), self.rng.choice([16, 64])
                data, how = faults.zero(bytes(data), i, n), f"zeroed global heap object at {i} ({n} bytes)"
            elif heap and r < 0.5:  # a high bit of the object's size (the header's last byte)
                i, bit = self.rng.choice(heap) + 15, self.rng.randrange(8)
                data, how = faults.flip(bytes(data), i, bit), f"global heap object size: bit {bit} of byte {i} flipped"
            else:
                i = self.rng.choice(faults.metadata_offsets(bytes(data))) + self.rng.randrange(64)
                data, how = faults.zero(bytes(data), i, 64), f"zeroed metadata at {i} (64 bytes)"
            data = bytearray(data)
        bad = f"{d}/{os.path.basename(src)}"
        with open(bad, "wb") as f:
            f.write(data)
        cmds = {n: (argv, out) for n, argv, out in self.reference_commands(
            d, packing=bad if which == "run" else None, runfile=bad if which != "run" else None, suffix="out")}
        argv, out = cmds[which]
        return Case("h5", argv, [out], (0, 2), inputs=[bad], reference=(out, self.ref[which]), note=how)

    def mutate_json(self, doc):
        paths = []

        def walk(node, path):
            paths.append(path)
            if isinstance(node, dict):
                for k, v in node.items():
                    walk(v, path + [k])
            elif isinstance(node, list):
                for i, v in enumerate(node):
                    walk(v, path + [i])
        walk(doc, [])
        for _ in range(self.rng.choice([1, 1, 2, 4])):
            path = self.rng.choice(paths)
            if not path:
                continue
            parent = doc
            try:
                for p in path[:-1]:
                    parent = parent[p]
                last = path[-1]
                if self.rng.random() < 0.3 and isinstance(parent, dict):
                    del parent[last]
                else:
                    parent[last] = self.rng.choice([None, "x", [], {}, -1, 0, 1e308, -1e308, True, [None], {"a": 1},
                                                    "NaN", 2 ** 70, 1e-320])
            except (KeyError, IndexError, TypeError):
                pass
        return doc

    def case_json(self, d):
        which = self.rng.choice(["laws", "predict", "runs"])
        src = {"laws": self.calib, "predict": f"{DATA}/laws.json", "runs": f"{DATA}/run.calib.json"}[which]
        with open(src) as f:
            doc = json.load(f)
        bad = f"{d}/{os.path.basename(src)}"
        content = {k: v for k, v in self.mutate_json(doc).items() if k != "checksum"}
        text = json.dumps(content, indent=1) + "\n"
        if content:  # with a valid checksum: a wrong document as a writer made it (edits: class "edited")
            text = json_checksum.seal(text)
        if self.rng.random() < 0.15:
            text = text[: self.rng.randrange(len(text) + 1)]
        with open(bad, "w") as f:
            f.write(text)
        out = f"{d}/out.json"
        if which == "laws":
            argv = [self.exe("calibrate"), "laws", bad, "--out", out, "--allow-partial"]
            outs = [out, f"{d}/out.h5"]
        elif which == "predict":
            argv = [self.exe("continuum"), "predict", "--laws", bad, "--config", TINY, "--out", out]
            outs = [out]
        else:
            argv = [self.exe("continuum"), "predict", "--laws", f"{DATA}/laws.json", "--config", TINY, "--runs", bad,
                    "--out", out]
            outs = [out]
        return Case("json", argv, outs, (0, 2), inputs=[bad])

    def case_same_out(self, d):
        dem, cal, con = self.exe("dem"), self.exe("calibrate"), self.exe("continuum")
        kind = self.rng.choice(["run", "fill", "cg", "calib", "laws", "predict", "predict-csv"])
        src = {"run": self.packing, "fill": TINY, "cg": self.runfile, "calib": self.runfile, "laws": self.calib,
               "predict": f"{DATA}/laws.json", "predict-csv": f"{DATA}/laws.json"}[kind]
        local = f"{d}/{os.path.basename(src)}" if kind != "predict-csv" else f"{d}/x.band.csv"
        shutil.copy(src, local)
        spelling = self.rng.choice(["same", "dot"] if kind == "predict-csv" else ["same", "dot", "symlink", "hardlink"])
        out = local
        if spelling == "dot":
            out = os.path.join(d, ".", os.path.basename(local))
        elif spelling == "symlink":
            out = f"{d}/alias"
            os.symlink(local, out)
        elif spelling == "hardlink":
            out = f"{d}/alias"
            os.link(local, out)
        argv = {
            "run": [dem, "run", "--config", TINY, "--packing", local, "--out", out, "--quiet"],
            "fill": [dem, "fill", "--config", local, "--out", out, "--quiet"],
            "cg": [dem, "cg", local, "--window", "0.1,0.3", "--out", out],
            "calib": [cal, "run", local, "--out", out],
            "laws": [cal, "laws", local, "--out", out],
            "predict": [con, "predict", "--laws", local, "--config", TINY, "--out", out],
            "predict-csv": [con, "predict", "--laws", f"{DATA}/laws.json", "--config", TINY, "--runs", local,
                            "--csv", out[: -len(".band.csv")] if out.endswith(".band.csv") else out],
        }[kind]
        return Case("same-out", argv, [], (2,), inputs=[local], note=f"{kind} {spelling}")

    def case_stdout(self, d):
        dem, cal, con = self.exe("dem"), self.exe("calibrate"), self.exe("continuum")
        argv = self.rng.choice([
            [dem, "schema"], [dem, "schema", "--markdown"], [dem, "contact", "--rows", "200"],
            [dem, "contact", "--model", "linear", "--rows", "200"],
            [cal, "equivalence", "--gamma", "0.02", "--vb-nl", "1,14,100"],
            [con, "geometry-factor", "--R_o", "0.1", "--R_i", "0.01", "--R_s", "0.08", "--H", "0.04"],
            [con, "predict", "--laws", f"{DATA}/laws.json", "--config", TINY],
            [cal, "run", self.runfile, "--p-min", "0", "--out", f"{d}/c.json"],
        ])
        return Case("stdout", argv, [], (1,), stdout="/dev/full")

    # ------------------------------------------------------------------ issue 32's classes
    def case_sweep(self, d):
        """A sweep file with a shell/make payload in one value: refused (2), or its makefile under
        make -n (what DRY=1 runs) leaves the canary absent."""
        canary = f"{d}/CANARY"
        p = self.rng.choice(SWEEP_PAYLOADS).format(c=canary)
        q = json.dumps(p)
        group = 'model = "liquid"\ngamma = [0.02]\nvb_nl = [14]'
        where = self.rng.choice(["scene", "args", "value", "basis", "set", "setkey", "tag", "gamma", "vb", "seeds",
                                 "model", "equivalence", "loops"])
        scene, args, basis, loops = '"tiny"', '["--p-min", "0"]', '"torque"', ""
        if where == "scene":
            scene = q
        elif where == "args":
            args = f"[{q}]"
        elif where == "value":
            args = f'["--p-min", {q}]'
        elif where == "basis":
            basis = q
        elif where == "set":
            group += f'\nset = [{json.dumps("scene.name=" + p)}]\ntag = "t"'
        elif where == "setkey":
            group += f'\nset = [{json.dumps(p + "=1")}]\ntag = "t"'
        elif where == "tag":
            group += f"\ntag = {q}"
        elif where == "gamma":
            group = f'model = "liquid"\ngamma = [{q}]\nvb_nl = [14]'
        elif where == "vb":
            group = f'model = "liquid"\ngamma = [0.02]\nvb_nl = [{q}]'
        elif where == "seeds":
            group += f"\nseeds = [{q}]"
        elif where == "model":
            group = f'model = {q}\ngamma = [0.02]\nvb_nl = [14]'
        elif where == "equivalence":
            group = f'model = "linear"\ngamma = [0.02]\nvb_nl = [14]\nequivalence = [{q}]'
        else:
            loops = f"[contact_loops]\ngamma = {q}\nvb_nl = [14]\n"
        sweep = f"{d}/sweep.toml"
        with open(sweep, "w") as f:
            f.write(f"scene = {scene}\n[calibrate]\nargs = {args}\nlaws_basis = {basis}\n[[group]]\n{group}\n{loops}")
        out = f"{d}/results"
        script = (f"cd {ROOT} && /usr/bin/python3 pipelines/sweep.py {sweep} --bin {self.bin} --out {out} "
                  f"2>{d}/sweep.err || {{ rc=$?; cat {d}/sweep.err >&2; exit $rc; }}; "
                  f"make --no-print-directory -n -f {out}/sweep.mk all >/dev/null")
        return Case("sweep", ["bash", "-c", script], [], (0, 2), inputs=[sweep], absent=[canary], note=where)

    def case_sidecar(self, d):
        """An input named as a file the command writes beside its output (under an alias)."""
        dem, cal, con = self.exe("dem"), self.exe("calibrate"), self.exe("continuum")
        kind = self.rng.choice(["ckpt", "xmf", "pvd", "vtu", "snapshots", "config-xmf", "cg-xmf", "select", "laws-h5"])
        src = {"config-xmf": TINY, "cg-xmf": self.runfile, "select": os.path.join(ROOT, "pipelines", "sweeps",
                                                                                   "tiny.toml"),
               "laws-h5": self.calib}.get(kind, self.packing)
        name = {"ckpt": "R.h5.ckpt", "xmf": "R.h5.xmf", "pvd": "R.h5.pvd", "vtu": "R.h5_vtu/p.h5",
                "snapshots": "R.h5_snapshots/p.h5", "config-xmf": "R.h5.xmf", "cg-xmf": "R.h5.xmf",
                "select": "S.toml", "laws-h5": "L.h5"}[kind]
        local = f"{d}/{name}"
        os.makedirs(os.path.dirname(local), exist_ok=True)
        shutil.copy(src, local)
        given = local
        alias = self.rng.choice(["same", "dot", "symlink", "hardlink"])
        if alias == "dot":
            given = os.path.join(os.path.dirname(local), ".", os.path.basename(local))
        elif alias in ("symlink", "hardlink"):
            given = f"{d}/alias"
            (os.symlink if alias == "symlink" else os.link)(local, given)
        out = f"{d}/R.h5"
        argv = {"config-xmf": [dem, "run", "--config", given, "--packing", self.packing, "--out", out, "--quiet"],
                "cg-xmf": [dem, "cg", given, "--window", "0.1,0.3", "--out", out],
                "select": [cal, "laws", self.calib, "--select", given, "--out", local, "--allow-partial"],
                "laws-h5": [cal, "laws", given, "--out", f"{d}/L.json", "--allow-partial"]}.get(
            kind, [dem, "run", "--config", TINY, "--packing", given, "--out", out, "--quiet", "--no-resume"])
        if kind == "laws-h5":  # the input is LAWS.h5 of the output L.json
            return Case("sidecar", argv, [f"{d}/L.json"], (2,), inputs=[local], note=f"{kind} {alias}")
        return Case("sidecar", argv, [out], (2,), inputs=[local], note=f"{kind} {alias}")

    def case_partial(self, d):
        """A later argument fails (or standard output is full): nothing new may be left."""
        dem, cal, con = self.exe("dem"), self.exe("calibrate"), self.exe("continuum")
        kind = self.rng.choice(["revolve", "invert-dir", "calib-damaged", "stdout-calib", "stdout-invert",
                                "stdout-predict"])
        if kind == "revolve":
            run = f"{d}/R.h5"
            shutil.copy(self.runfile, run)
            n = self.rng.choice(["1", "-1", "721", "2147483648", "-2147483649", "x", "1e3"])
            return Case("partial", [dem, "xdmf", run, "--revolve", n], [run + ".xmf", run + ".revolved.vts"],
                        (2,), inputs=[run], note=kind + " " + n)
        a, b = f"{d}/a.calib.json", f"{d}/b.calib.json"
        shutil.copy(self.calib, a)
        if kind == "invert-dir":
            shutil.copy(self.calib, b)
            os.makedirs(f"{d}/b.ct.json")
            return Case("partial", [con, "invert", a, b], [f"{d}/a.ct.json"], (2,), inputs=[a, b], note=kind)
        if kind == "calib-damaged":
            ra, rb = f"{d}/a.h5", f"{d}/b.h5"
            shutil.copy(self.runfile, ra)
            data = open(self.runfile, "rb").read()
            with open(rb, "wb") as f:
                f.write(data[: self.rng.randrange(len(data) // 4, len(data) - 1)])
            return Case("partial", [cal, "run", ra, rb, "--p-min", "0"], [f"{d}/a.calib.json", f"{d}/b.calib.json"],
                        (2,), inputs=[ra, rb], note=kind)
        if kind == "stdout-calib":
            ra = f"{d}/a.h5"
            shutil.copy(self.runfile, ra)
            return Case("partial", [cal, "run", ra, "--p-min", "0"], [f"{d}/a.calib.json"], (1,), inputs=[ra],
                        stdout="/dev/full", note=kind)
        if kind == "stdout-invert":
            return Case("partial", [con, "invert", a], [f"{d}/a.ct.json"], (1,), inputs=[a], stdout="/dev/full",
                        note=kind)
        return Case("partial", [con, "predict", "--laws", f"{DATA}/laws.json", "--config", TINY, "--csv", f"{d}/P"],
                    [f"{d}/P.band.csv"], (1,), stdout="/dev/full", note=kind)

    def case_lammps(self, d):
        """bench --bed with a mutated LAMMPS data file: exit 2, or 0 with finite numbers."""
        lines = ["bed", "", "12 atoms", "1 atom types", "", "-0.01 0.01 xlo xhi", "-0.01 0.01 ylo yhi",
                 "0 0.05 zlo zhi", "", "Atoms # sphere", ""]
        for i in range(12):
            x, y, z = -0.004 + 0.004 * (i % 3), -0.004 + 0.004 * ((i // 3) % 3), 0.0015 + 0.0025 * (i // 9)
            lines.append(f"{i + 1} 1 0.002 2000 {x:.4f} {y:.4f} {z:.4f} 0 0 0")
        lines += ["", "Velocities", ""] + [f"{i + 1} 0 0 0 0 0 0" for i in range(12)]
        hostile = ["inf", "-inf", "nan", "NaN", "1e300", "-1e300", "1e309", "0", "-1", "5e-324", "1e20",
                   "100000000000000000000", "18446744073709551617", "x", ""]
        for _ in range(self.rng.choice([1, 1, 2])):
            k = self.rng.randrange(len(lines))
            words = lines[k].split()
            if not words:
                continue
            if self.rng.random() < 0.2 and len(words) > 1:
                del words[self.rng.randrange(1, len(words))]  # a column short
            else:
                words[self.rng.randrange(len(words))] = self.rng.choice(hostile)
            lines[k] = " ".join(words)
        bed = f"{d}/bed.data"
        with open(bed, "w") as f:
            f.write("\n".join(lines) + "\n")
        argv = [self.exe("dem"), "bench", "--preset", "tiny", "--model", "dry", "--bed", bed, "--steps", "50"]
        return Case("lammps", argv, [], (0, 2), inputs=[bed], stdout=f"{d}/bench.out")

    def case_select(self, d):
        """calibrate laws --select with a hostile [laws] table."""
        laws = self.rng.choice(["laws = 3", "laws = []", 'laws = "all"', "[laws]\nmu = 3", "[laws.mu]\nmodels = []",
                                '[laws.mu]\nmodels = ["wet"]', "[laws.mu]\nmodels = [3]", '[laws.E10]\nmodels = "liquid"',
                                "[laws.E10]\ngamma = [1, 0]", "[laws.E10]\ngamma = [\"a\", 1]", "[laws.E99]\nvb_nl = [0, 1]",
                                "[laws.E10]\nvb_nl_values = []", "[laws.E10]\ngamma = [nan, 1]", "[laws.c0]\nvb = 1",
                                '[laws.mu]\nmodels = ["liquid", "linear:equal-energy"]', "[laws.E10]\nvb_nl = [0, inf]"])
        sel = f"{d}/select.toml"
        with open(sel, "w") as f:
            f.write(laws + "\n")
        out = f"{d}/laws.json"
        return Case("select", [self.exe("calibrate"), "laws", self.calib, "--select", sel, "--out", out,
                               "--allow-partial"], [out, f"{d}/laws.h5"], (0, 2), inputs=[sel], note=laws)

    def case_resources(self, d):
        """A run or fill whose estimate exceeds --memory or --disk: exit 2 before any compute."""
        dem = self.exe("dem")
        which = self.rng.choice(["memory", "disk", "bad"])
        out = f"{d}/o.h5"
        if which == "memory":
            extra = ["--memory", repr(self.rng.choice([1e-6, 1e-3, 0.01, 0.05]))]
        elif which == "disk":
            extra = ["--disk", repr(self.rng.choice([1e-12, 1e-6, 1e-4])), "--set", "output.keep_snapshots=true"]
        else:
            extra = [self.rng.choice(["--memory", "--disk"]), self.rng.choice(["0", "-1", "nan", "inf", "x", "1e400"])]
        big = self.rng.random() < 0.5
        argv = ([dem, "fill", "--config", os.path.join(ROOT, "pipelines", "scenes", "paper.toml"), "--out", out,
                 "--quiet", "--set", "particles.d_mean=0.5e-3"] if big and which == "memory" else
                [dem, "run", "--config", TINY, "--packing", self.packing, "--out", out, "--quiet"]) + extra
        return Case("resources", argv, [out], (2,), note=which)

    def case_lock_race(self, d):
        """Three runs on one --out, the first delayed between its open and its flock while the second
        completes and the third starts: the delayed one and the third are not both successful."""
        dem = self.exe("dem")
        out = f"{d}/race.h5"
        base = [dem, "run", "--config", TINY, "--packing", self.packing, "--out", out, "--quiet", "--no-resume"]
        short = sum((["--set", x] for x in SHORT_RUN), [])
        late = subprocess.Popen(base + short, stderr=subprocess.PIPE,
                                env=dict(os.environ, WETSHEAR_TEST_LOCK_DELAY_MS=str(self.rng.choice([1500, 2500]))))
        time.sleep(0.3)
        first = subprocess.run(base + short, stderr=subprocess.PIPE, timeout=TIMEOUT)
        # the third holds the lock until the delayed one has finished (then SIGTERM: exit 75)
        third = subprocess.Popen(base + ["--set", "time.t_end=5"], stderr=subprocess.PIPE)
        rl, = wait_all(late)
        third.send_signal(signal.SIGTERM)
        rt, = wait_all(third)
        ok = first.returncode == 0 and rl == 2 and rt == 75
        outcome = "exit 2" if ok else ("signal" if min(rl, rt) < 0 else "unexpected")
        return outcome, [] if ok else ["unexpected"], f"lock race: rc {first.returncode} {rl} {rt}"

    def case_resume(self, d):
        """SIGTERM, then a resume with a changed output key or another packing: exit 2, checkpoint kept."""
        dem = self.exe("dem")
        out = f"{d}/r.h5"
        argv = [dem, "run", "--config", TINY, "--packing", self.packing, "--out", out, "--quiet",
                "--set", "time.t_end=1.0"]
        rc0, _ = faults.stop_in_loop(argv, out + ".ckpt", self.rng.uniform(0.3, 0.8), TIMEOUT)
        if rc0 != 75 or not os.path.exists(out + ".ckpt"):
            return "unexpected", ["unexpected"], f"resume: SIGTERM gave rc {rc0} without a checkpoint"
        ck = sha(out + ".ckpt")
        change = self.rng.choice(["output.ts_interval=0.05", "output.keep_snapshots=true", "output.snapshot_interval=0.1",
                                  "output.snapshot_contacts=true", "scene.name=x", "run.deterministic=false",
                                  "contact.mu_p=0.3", "packing"])
        if change == "packing":
            other = f"{d}/other.h5"
            shutil.copy(self.packing, other)
            with h5py.File(other, "a") as f:
                f.attrs["note"] = "other bytes"
            q = subprocess.run([other if a == self.packing else a for a in argv], stderr=subprocess.PIPE, timeout=TIMEOUT)
            word = "packing_sha256"
        else:
            q = subprocess.run(argv + ["--set", change], stderr=subprocess.PIPE, timeout=TIMEOUT)
            word = change.split("=")[0]
        err = q.stderr.decode(errors="replace")
        ok = q.returncode == 2 and word in err and sha(out + ".ckpt") == ck and not os.path.exists(out)
        return ("exit 2" if ok else "unexpected"), [] if ok else ["unexpected"], f"resume with {change}: rc {q.returncode} {err[-300:]}"

    def case_edited(self, d):
        """Issue 32 item 9: a program's JSON document changed after it was written. Refused with
        exit 2 naming the file and --accept-edited-json, or with that flag read with one warning."""
        con, cal = self.exe("continuum"), self.exe("calibrate")
        which = self.rng.choice(["laws", "invert", "predict", "runs"])
        src = f"{DATA}/laws.json" if which == "predict" else self.calib
        with open(src) as f:
            original = f.read()
        line_end = original.index("\n", 2) + 1  # the checksum line is original[2:line_end]
        how = self.rng.choice(["digit", "hex", "no checksum", "re-formatted", "blank", "crlf", "member", "moved",
                               "none"])
        text = original
        if how == "digit":
            at = [i for i, ch in enumerate(original) if ch.isdigit() and i >= line_end]
            i = self.rng.choice(at)
            text = original[:i] + self.rng.choice([c for c in "123456789" if c != original[i]]) + original[i + 1:]
        elif how == "hex":
            i = self.rng.randrange(line_end - 67, line_end - 3)
            text = original[:i] + self.rng.choice([c for c in "0123456789abcdefABCDEF" if c != original[i]]) \
                + original[i + 1:]
        elif how == "no checksum":
            text = original[:2] + original[line_end:]
        elif how == "re-formatted":
            text = json.dumps(json.loads(original), indent=self.rng.choice([None, 1, 2, 4]),
                              sort_keys=self.rng.random() < 0.5) + "\n"
        elif how == "blank":
            i = self.rng.choice([i for i, ch in enumerate(original) if ch == "\n"])
            text = original[:i] + self.rng.choice([" ", "\n", "\t"]) + original[i:]
        elif how == "crlf":
            text = original.replace("\n", "\r\n")
        elif how == "member":
            text = original[:line_end] + '  "comment": "edited by hand",\n' + original[line_end:]
        elif how == "moved":
            text = original[:2] + original[line_end:].rstrip().rstrip("}").rstrip() + ",\n" \
                + original[2:line_end - 2] + "\n}\n"
        bad = f"{d}/{os.path.basename(src)}"
        with open(bad, "w", newline="") as f:
            f.write(text)
        accept = self.rng.random() < 0.5
        out = f"{d}/out.json"
        argv, outs = {
            "laws": ([cal, "laws", bad, "--out", out, "--allow-partial"], [out, f"{d}/out.h5"]),
            "invert": ([con, "invert", bad, "--out", out], [out]),
            "predict": ([con, "predict", "--laws", bad, "--config", TINY, "--out", out], [out]),
            "runs": ([con, "predict", "--laws", f"{DATA}/laws.json", "--config", TINY, "--runs", bad, "--out", out],
                     [out]),
        }[which]
        changed = text != original

        def check(rc, err):
            flag = "--accept-edited-json"
            named = [x for x in err.splitlines() if bad in x and flag in x]
            if not changed:
                return f"the intact file was reported: {named}" if named else None
            if not accept:
                if rc == 2 and (named or f"{bad}: not valid JSON" in err):
                    return None
                return f"an edited file not refused with exit 2 naming it and {flag}"
            warnings = [x for x in named if x.startswith(f"{os.path.basename(argv[0])}: warning: {bad}: ")]
            if len(warnings) != 1 or "refused" in err:
                return f"with {flag}: not exactly one warning line for the file ({len(warnings)})"
            return None
        allowed = (0,) if not changed else (0, 2) if accept else (2,)
        return Case("edited", argv + (["--accept-edited-json"] if accept else []), outs, allowed, inputs=[bad],
                    check=check, note=f"{which} {how}{' accepted' if accept else ''}")

    # ------------------------------------------------------------------ special classes (serial)
    def case_disk_full(self, d, mount):
        """An earlier result on a tmpfs with little room; the command must fail cleanly and keep it."""
        dem, cal, con = self.exe("dem"), self.exe("calibrate"), self.exe("continuum")
        kind = self.rng.choice(["fill", "run", "cg", "calib", "laws", "predict"])
        out = {"fill": "p.h5", "run": "r.h5", "cg": "c.h5", "calib": "c.json", "laws": "laws.json",
               "predict": "pred.json"}[kind]
        out = f"{mount}/{out}"
        for f in os.listdir(mount):
            os.remove(os.path.join(mount, f))
        with open(out, "w") as f:
            f.write("earlier result\n")
        if kind == "laws":
            with open(out[:-5] + ".h5", "w") as f:
                f.write("earlier result\n")
        st = os.statvfs(mount)
        free = st.f_bavail * st.f_frsize
        pad = max(0, free - self.rng.choice([0, 4096, 16384, 40960, 65536]))
        with open(f"{mount}/pad", "wb") as f:
            f.write(b"\0" * pad)
        argv = {
            # --disk: past the estimate (which refuses with exit 2 what cannot fit), to the write itself
            "fill": [dem, "fill", "--config", TINY, "--out", out, "--quiet", "--disk", "1000"]
            + sum((["--set", s] for s in SHORT_FILL), []),
            "run": [dem, "run", "--config", TINY, "--packing", self.packing, "--out", out, "--quiet", "--disk", "1000"]
            + sum((["--set", s] for s in SHORT_RUN), []),
            "cg": [dem, "cg", self.runfile, "--window", "0.1,0.3", "--out", out],
            "calib": [cal, "run", self.runfile, "--p-min", "0", "--out", out],
            "laws": [cal, "laws", self.calib, "--out", out, "--allow-partial"],
            "predict": [con, "predict", "--laws", f"{DATA}/laws.json", "--config", TINY, "--out", out],
        }[kind]
        outs = [out] + ([out[:-5] + ".h5"] if kind == "laws" else [])
        return Case("disk-full", argv, outs, (0, 1), note=kind)

    def case_writers(self, d):
        dem = self.exe("dem")
        out = f"{d}/same.h5"
        argv = [dem, "run", "--config", TINY, "--packing", self.packing, "--out", out, "--quiet",
                "--set", "time.t_end=0.1", "--set", "cg.t_start=0"]
        a = subprocess.Popen(argv, stderr=subprocess.PIPE)
        b = subprocess.Popen(argv, stderr=subprocess.PIPE)
        ra, rb = wait_all(a, b)
        ea, eb = a.stderr.read().decode(), b.stderr.read().decode()
        ok = sorted([ra, rb]) == [0, 2] and h5_complete(out)
        outcome = "exit 2" if ok else ("signal" if min(ra, rb) < 0 else "unexpected")
        return outcome, [] if ok else ["unexpected"], f"two writers: rc {ra} {rb}\n{ea[-300:]}\n{eb[-300:]}"

    def case_kill(self, d):
        dem = self.exe("dem")
        out = f"{d}/k.h5"
        argv = [dem, "run", "--config", TINY, "--packing", self.packing, "--out", out, "--quiet",
                "--checkpoint-steps", "150", "--set", "time.t_end=0.1", "--set", "cg.t_start=0.02",
                "--set", "cg.interval=0.01"]
        ref = f"{self.base}/kill-ref.h5"
        if not os.path.exists(ref):
            subprocess.run(argv[:argv.index("--out") + 1] + [ref] + argv[argv.index("--out") + 2:], check=True)
        # SIGKILL at any moment, or SIGTERM (the handlers are installed first thing: from the
        # start of main on, a SIGTERM gives exit 75, with a checkpoint once the run computes,
        # issue 32 item 6; the clock starts when they are, faults.catching)
        sig = self.rng.choice([signal.SIGKILL, signal.SIGTERM])
        p = subprocess.Popen(argv, stderr=subprocess.DEVNULL)
        if sig == signal.SIGTERM:
            faults.catching(p)
        time.sleep(self.rng.uniform(0.02, 0.6) if sig == signal.SIGKILL else self.rng.uniform(0, 0.2))
        p.send_signal(sig)
        rc0, = wait_all(p)
        q = subprocess.run(argv, stderr=subprocess.PIPE, timeout=TIMEOUT)
        flags = []
        detail = f"{signal.Signals(sig).name} (rc {rc0}) then resume rc {q.returncode}: {q.stderr.decode()[-300:]}"
        if sig == signal.SIGTERM and rc0 not in (75, 0):
            flags.append("unexpected")
        if q.returncode != 0 or not same_result(out, ref):
            flags.append("unexpected")
        left = [n for n in os.listdir(d) if n not in ("k.h5", "k.h5.xmf")]  # the run file and its ParaView sidecar
        if left:
            flags.append("unexpected")
            detail += f"\nleft behind: {left}"
        return ("exit 0" if q.returncode == 0 else "unexpected"), flags, detail


WEIGHTS = [("config", 0.36), ("garbage", 0.10), ("h5", 0.14), ("json", 0.13), ("same-out", 0.04),
           ("stdout", 0.03), ("sweep", 0.04), ("sidecar", 0.04), ("partial", 0.04), ("lammps", 0.04),
           ("select", 0.02), ("resources", 0.02), ("edited", 0.04)]  # the share of each class among the parallel cases


class Tally:
    """The outcomes per class and the details of every failure."""

    def __init__(self):
        self.table = {}
        self.failures = []

    def record(self, cls, outcome, flags, detail):
        row = self.table.setdefault(cls, {o: 0 for o in OUTCOMES} | {"cases": 0})
        row["cases"] += 1
        row[outcome] += 1
        for f in flags:
            if f != outcome:
                row[f] += 1
        if outcome in ("signal", "timeout", "unexpected") or flags:
            self.failures.append(f"[{cls}] {detail}")

    def print_table(self, seed, t_start):
        """The table of outcomes and the first 30 failures; the number of bad cases."""
        table = self.table
        total = {o: sum(r[o] for r in table.values()) for o in OUTCOMES}
        total["cases"] = sum(r["cases"] for r in table.values())
        cols = ["cases"] + OUTCOMES
        print(f"\nfuzz: seed {seed}, {total['cases']} cases in {time.time() - t_start:.0f} s\n")
        print("| class | " + " | ".join(cols) + " |")
        print("| --- |" + " ---: |" * len(cols))
        for cls in sorted(table):
            print(f"| {cls} | " + " | ".join(str(table[cls][c]) for c in cols) + " |")
        print("| **all** | " + " | ".join(f"**{total[c]}**" for c in cols) + " |")
        bad = sum(total[o] for o in ("signal", "timeout", "NaN in output", "complete after failure", "unexpected"))
        for f in self.failures[:30]:
            print("\n" + f)
        return bad


def run_parallel(s, n, jobs, tally):
    """n cases of the classes of WEIGHTS, drawn in order, run `jobs` at a time."""
    cases = []
    for i in range(n):
        r, acc = s.rng.random(), 0.0
        for cls, w in WEIGHTS:
            acc += w / sum(x for _, x in WEIGHTS)
            if r <= acc:
                break
        d = f"{s.work}/c{i:05d}"
        os.makedirs(d)
        cases.append((d, getattr(s, "case_" + cls.replace("-", "_"))(d)))

    def go(item):
        d, case = item
        outcome, flags, detail = run_case(case, d)
        if not flags and outcome not in ("signal", "timeout"):
            shutil.rmtree(d, ignore_errors=True)
        return case, outcome, flags, detail + ("\n" + case.note if case.note else "")

    with cf.ThreadPoolExecutor(jobs) as ex:
        for case, outcome, flags, detail in ex.map(go, cases):
            tally.record(case.cls, outcome, flags, detail)


def run_serial(s, n_serial, tally):
    """The cases that must run alone: writers, lock races, resumes, kills."""
    for cls, prefix in (("writers", "w"), ("lock-race", "lock-race"), ("resume", "resume"), ("kill", "k")):
        for i in range(n_serial[cls]):
            d = f"{s.work}/{prefix}{i:04d}"
            os.makedirs(d)
            try:
                outcome, flags, detail = getattr(s, "case_" + cls.replace("-", "_"))(d)
            except subprocess.TimeoutExpired as e:  # a process that did not end: killed (wait_all)
                outcome, flags, detail = "timeout", [], f"timeout after {TIMEOUT} s: {e.cmd}"
            tally.record(cls, outcome, flags, detail)
            if not flags and outcome != "timeout":
                shutil.rmtree(d, ignore_errors=True)


def run_disk_full(s, mount, n, tally):
    """Outputs on the small tmpfs at `mount`, unmounted afterwards."""
    try:
        for i in range(n):
            case = s.case_disk_full(mount, mount)
            outcome, flags, detail = run_case(case, mount)
            tally.record("disk-full", outcome, flags, detail + "\n" + case.note)
    finally:
        subprocess.run(["umount", mount], check=False)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--cases", type=int, default=5000)
    ap.add_argument("--seed", type=int, default=20261215)
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    t_start = time.time()
    s = Suite(args)
    s.setup()
    mount = f"{s.work}/tmpfs"
    os.makedirs(mount)
    root = os.geteuid() == 0 and subprocess.run(["mount", "-t", "tmpfs", "-o", "size=400k", "tmpfs", mount],
                                                stderr=subprocess.DEVNULL).returncode == 0
    n_serial = {"disk-full": max(3, args.cases // 50) if root else 0, "writers": max(1, args.cases // 500),
                "kill": max(1, args.cases // 500), "lock-race": max(1, args.cases // 1000),
                "resume": max(1, args.cases // 500)}
    tally = Tally()
    run_parallel(s, args.cases - sum(n_serial.values()), args.jobs, tally)
    run_serial(s, n_serial, tally)
    if root:
        run_disk_full(s, mount, n_serial["disk-full"], tally)
    else:
        print("disk-full: skipped (cannot mount a small tmpfs: needs root and the right to mount)")
    bad = tally.print_table(args.seed, t_start)
    print(f"\n{'FAIL' if bad else 'ok'}: {bad} cases with a signal, timeout, NaN, false completion or unexpected outcome")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
