#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Use a run or a packing that already exists instead of computing it again (issue 28: "runs
identical to the reference sweep's are shared, not repeated").

    share.py run  --bin BIN --from DIR [DIR ...] --config SCENE --packing P.h5 [--set K=V ...] --out OUT.h5
    share.py fill --bin BIN --from DIR [DIR ...] --config SCENE [--set K=V ...] --out OUT.h5

A sweep's makefile calls it before each `wetshear-dem run` / `fill` when the sweep names other
results folders to share from (`share = [...]` in the sweep file, or `make pipeline SHARE=...`).
It asks `wetshear-dem plan --keys` what this run would be (every scene key as the run file holds
it, the packing's SHA-256, the keys a fill records), and looks through the *.h5 files of each
folder (and its runs/) for a complete file that is that run:

- a run file: every scene key equal to this run's, except the keys that change neither the
  physics nor the analysed output (IGNORED: threads, checkpoints, kept snapshots, the scene's
  label), and the same packing by content (packing_sha256);
- a packing: the same `packing_keys` (the keys that define a packing, docs/run-file.md).

The first match is hard-linked to OUT (copied where the folders are on different file systems;
either way atomically) and the script exits 0 with one line naming the source; exit 1: nothing
matches (the caller then computes it); exit 2: bad arguments or `plan` failed.

Kept runs (a sweep's `keep` folder, docs/run-file.md "Kept runs"): a run's calibration and digest
(RUN.calib.json, RUN.digest.json, pipelines/run_stats.py) outlive its run file, e.g. committed
while a long sweep spans several machines. `kept_run` says whether a kept digest is the run a
sweep asks for (the same comparison as a run file's); the sweep then restores the two files and
computes neither the run nor its calibration.

    share.py keep RUN_STEM --to DIR   (RUN_STEM.calib.json and RUN_STEM.digest.json into DIR)
"""
import argparse
import glob
import os
import shutil
import subprocess
import sys

import h5py

import sweep
from run_stats import value

IGNORED = {"run.threads", "output.checkpoint_interval", "output.keep_snapshots", "output.snapshot_contacts",
           "output.snapshot_interval", "scene.name"}
PACKING_KIND = "wetshear settled packing"


def fail(msg):
    print(f"share: {msg}", file=sys.stderr)
    sys.exit(2)


def same_keys(have, want):
    """Every scene key of `want` (plan --keys) equal in `have` (a run's keys), except IGNORED."""
    return all(k in have and value(have[k]) == v for k, v in want["keys"].items() if k not in IGNORED)


def same_run(f, want):
    if "parameters" not in f or value(f.attrs.get("packing_sha256", "")) != want["packing_sha256"]:
        return False
    return same_keys(f["parameters"].attrs, want)


def kept_run(digest, want):
    """A kept run's digest is the run `want` (plan --keys of the sweep's run) describes: the same
    scene keys, and the same packing -- by content where the sweep's packing file exists (plan was
    given --packing), else by the keys that define a packing (the fill is deterministic, so equal
    keys and the same program give the same packing; the digest records both)."""
    if not same_keys(digest.get("keys", {}), want):
        return False
    if want["packing_sha256"].startswith("none"):
        return digest.get("packing_keys") == want["packing_keys"]
    return digest.get("packing_sha256") == want["packing_sha256"]


KEPT = ("calib.json", "digest.json")  # what a kept run holds, the digest last (its presence marks it complete)


def keep(stem, to):
    os.makedirs(to, exist_ok=True)
    for ext in KEPT:
        place(f"{stem}.{ext}", os.path.join(to, f"{os.path.basename(stem)}.{ext}"), link=False)


def same_packing(f, want):
    return value(f.attrs.get("kind", "")) == PACKING_KIND and value(f.attrs.get("packing_keys", "")) == want["packing_keys"]


def candidates(dirs, out):
    for d in dirs:
        for path in sorted(glob.glob(os.path.join(d, "*.h5")) + glob.glob(os.path.join(d, "runs", "*.h5"))):
            if os.path.abspath(path) != os.path.abspath(out):
                yield path


def place(src, out, link=True):
    """src at out, atomically: hard-linked, or copied (link=False, or across file systems)."""
    tmp = f"{out}.partial-{os.getpid()}"
    try:
        if not link:
            raise OSError
        os.link(src, tmp)
    except OSError:
        shutil.copyfile(src, tmp)
    os.replace(tmp, out)


def main():
    if sys.argv[1:2] == ["keep"]:
        kp = argparse.ArgumentParser(prog="share.py keep", description="a run's calibration and digest into a keep folder")
        kp.add_argument("stem", help="the run's path without extension (its .calib.json and .digest.json)")
        kp.add_argument("--to", required=True, help="the keep folder")
        k = kp.parse_args(sys.argv[2:])
        keep(k.stem, k.to)
        return 0
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("kind", choices=["run", "fill"])
    ap.add_argument("--bin", required=True)
    ap.add_argument("--from", dest="dirs", nargs="+", required=True, help="results folders to share from")
    ap.add_argument("--config", required=True)
    ap.add_argument("--packing", help="run: the packing this run starts from")
    ap.add_argument("--set", action="append", help="K=V, as for wetshear-dem")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    if a.kind == "run" and not a.packing:
        fail("run: --packing is required")
    want = sweep.plan(a.bin, a.config, a.set or [], ["--keys"] + (["--packing", a.packing] if a.packing else []))
    match = same_run if a.kind == "run" else same_packing
    for path in candidates(a.dirs, a.out):
        try:
            with h5py.File(path, "r") as f:
                ok = int(value(f.attrs.get("wetshear_complete", 0))) == 1 and match(f, want)
        except (OSError, ValueError):
            continue  # not an HDF5 file, or one being written
        if ok:
            place(path, a.out)
            if a.kind == "run":  # the ParaView sidecar, as a run writes it (not needed by the analysis)
                subprocess.run([f"{a.bin}/wetshear-dem", "xdmf", a.out, "-q"], capture_output=True)
            print(f"share: {a.out} is {path} (the same {a.kind}: not computed again)")
            return 0
    return 1


if __name__ == "__main__":
    sys.exit(main())
