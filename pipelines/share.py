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
"""
import argparse
import glob
import os
import shutil
import subprocess
import sys

import h5py

import sweep

IGNORED = {"run.threads", "output.checkpoint_interval", "output.keep_snapshots", "output.snapshot_contacts",
           "output.snapshot_interval", "scene.name"}
PACKING_KIND = "wetshear settled packing"


def fail(msg):
    print(f"share: {msg}", file=sys.stderr)
    sys.exit(2)


def value(v):
    """An HDF5 attribute as plain Python (bytes as text, numpy scalars as numbers)."""
    if isinstance(v, bytes):
        return v.decode()
    return v.item() if hasattr(v, "item") else v


def same_run(f, want):
    if "parameters" not in f or value(f.attrs.get("packing_sha256", "")) != want["packing_sha256"]:
        return False
    attrs = f["parameters"].attrs
    for k, v in want["keys"].items():
        if k in IGNORED:
            continue
        if k not in attrs or value(attrs[k]) != v:
            return False
    return True


def same_packing(f, want):
    return value(f.attrs.get("kind", "")) == PACKING_KIND and value(f.attrs.get("packing_keys", "")) == want["packing_keys"]


def candidates(dirs, out):
    for d in dirs:
        for path in sorted(glob.glob(os.path.join(d, "*.h5")) + glob.glob(os.path.join(d, "runs", "*.h5"))):
            if os.path.abspath(path) != os.path.abspath(out):
                yield path


def place(src, out):
    tmp = f"{out}.partial-{os.getpid()}"
    try:
        os.link(src, tmp)
    except OSError:
        shutil.copyfile(src, tmp)
    os.replace(tmp, out)


def main():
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
