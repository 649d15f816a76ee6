# SPDX-License-Identifier: GPL-3.0-or-later
"""Per-run numbers the study reports beside its fits (issue 28), read from a run file with h5py,
and the run's digest: everything the sweep's pages need from a run file, in a small JSON.

- window_counts(f, t0, t1): the mean number of touching contacts and of liquid bridges (the study's
  C_L) over the averaging window, from /timeseries, with the means per free particle;
- height_profile(f, d_p): the bed's free-surface height against r at the end of the run (/final):
  the free particles in bins of 2 d_p in r and 8 sectors in phi, the top of each cell
  max(z + radius), averaged over the sectors that hold particles. A hump over the shear band
  shows as h(r) rising above the profile's ends;
- coordination(particles, wedge_deg): the touching contacts of a static state (a packing's
  /particles, a run's /final): per free particle the number of particles it overlaps (free or
  wall, across the wedge's periodic faces), its mean Z, the fractions with none and with one
  (rattlers), and the contacts counted once per pair per free particle (the time series'
  n_contacts / n_free: Z/2 plus half the wall contacts);
- digest(run, calib, packing): the run's digest (RUN.digest.json, schema wetshear/run-digest/1):
  the scene keys it ran with and its packing (for pipelines/share.py's kept runs), its cost and
  writer, the counts over the fields' window and over the calibration's steady state, the height
  profile, the coordination of the final state, and the torque time series in block means for the report's figure. The report,
  runs.csv and the reference-study page read the digest, not the run file, so that a sweep's
  kept runs (docs/run-file.md, "Kept runs") serve them without their HDF5.

    run_stats.py digest RUN.h5 --calib RUN.calib.json [--packing P.h5] --out RUN.digest.json
"""
import argparse
import json
import math
import os
import sys

import h5py
import numpy as np

from wetshear_io import run_cost

DIGEST_SCHEMA = "wetshear/run-digest/1"
SERIES_BLOCKS = 400  # the torque series' block means: enough for the figure, 20-30 KB of JSON
WRITER_KEYS = ("wetshear_version", "git", "git_hash")


def window_counts(f, t0, t1):
    ts = f["timeseries"]
    t = ts["t"][:]
    sel = (t >= t0) & (t <= t1)
    if not sel.any():
        raise ValueError(f"no time-series row in the window [{t0:g}, {t1:g}] s")
    n_free = int(f["parameters"].attrs["n_free"])
    contacts = float(np.mean(ts["n_contacts"][:][sel]))
    bridges = float(np.mean(ts["n_bridges"][:][sel])) if "n_bridges" in ts else 0.0
    return {"window_s": [float(t0), float(t1)], "n_rows": int(sel.sum()), "n_free": n_free,
            "contacts_mean": contacts, "bridges_mean": bridges,
            "contacts_per_free_particle": contacts / n_free, "bridges_per_free_particle": bridges / n_free}


def height_profile(f, d_p, sectors=8):
    fin = f["final"]
    kind = fin["kind"][:]
    pos = fin["pos"][:][kind == 0]
    rad = fin["radius"][:][kind == 0]
    r = np.hypot(pos[:, 0], pos[:, 1])
    phi = np.arctan2(pos[:, 1], pos[:, 0])
    top = pos[:, 2] + rad
    width = 2.0 * d_p
    r0, r1 = float(r.min()), float(r.max())
    n_r = max(1, int(math.ceil((r1 - r0) / width)))
    ir = np.minimum(((r - r0) / width).astype(int), n_r - 1)
    p0, p1 = float(phi.min()), float(phi.max())
    iphi = np.minimum(((phi - p0) / max(p1 - p0, 1e-12) * sectors).astype(int), sectors - 1)
    prof_r, prof_h, prof_n = [], [], []
    for i in range(n_r):
        tops = [float(top[(ir == i) & (iphi == k)].max()) for k in range(sectors) if ((ir == i) & (iphi == k)).any()]
        if tops:
            prof_r.append(r0 + (i + 0.5) * width)
            prof_h.append(float(np.mean(tops)))
            prof_n.append(len(tops))
    return {"r_m": prof_r, "h_m": prof_h, "n_sectors": prof_n, "t_s": float(fin.attrs["t"]),
            "definition": f"free-surface height: max(z + radius) per cell of 2 d_p in r and 1/{sectors} of the "
                          "wedge in phi, averaged over the cells of each r bin, at the end of the run (/final)"}


def coordination(particles, wedge_deg):
    from scipy.spatial import cKDTree
    pos, rad, kind = particles["pos"][:], particles["radius"][:], particles["kind"][:]
    free = kind == 0
    n = len(rad)
    # the periodic images: every particle rotated by +-the wedge about the z axis
    w = math.radians(wedge_deg)
    imgs = [pos]
    for a in (w, -w):
        c, s = math.cos(a), math.sin(a)
        imgs.append(np.column_stack([c * pos[:, 0] - s * pos[:, 1], s * pos[:, 0] + c * pos[:, 1], pos[:, 2]]))
    allpos, allrad = np.vstack(imgs), np.tile(rad, 3)
    tree = cKDTree(allpos)
    z = np.zeros(n, dtype=int)
    wall_contacts = 0
    for i in np.flatnonzero(free):
        near = tree.query_ball_point(pos[i], rad[i] + 2.0 * rad.max())
        near = [j for j in near if j % n != i]
        d = np.linalg.norm(allpos[near] - pos[i], axis=1)
        touching = [j % n for j, dj in zip(near, d) if dj < rad[i] + allrad[j]]
        z[i] = len(touching)
        wall_contacts += sum(1 for j in touching if kind[j] != 0)
    zf = z[free]
    n_free = int(free.sum())
    pairs = (int(zf.sum()) - wall_contacts) / 2 + wall_contacts
    return {"n_free": n_free, "Z_mean": float(zf.mean()), "Z_stdev": float(zf.std()),
            "fraction_Z0": float(np.mean(zf == 0)), "fraction_Z1": float(np.mean(zf == 1)),
            "wall_contacts": int(wall_contacts), "contacts_per_free_particle": pairs / n_free,
            "definition": "Z: the particles a free particle overlaps (free or wall, periodic images included); "
                          "contacts per free particle: touching pairs counted once, over the free particles"}


def value(v):
    """An HDF5 attribute as plain Python (bytes as text, numpy scalars as numbers)."""
    if isinstance(v, bytes):
        return v.decode()
    return v.item() if hasattr(v, "item") else v


def run_keys(f):
    """The scene keys a run file ran with (/parameters) and its packing's SHA-256 (docs/run-file.md)."""
    return {k: value(v) for k, v in sorted(f["parameters"].attrs.items())}, value(f.attrs.get("packing_sha256", ""))


def block_means(x, blocks):
    """x in `blocks` consecutive blocks of (nearly) equal length, each replaced by its mean, to 7
    significant digits (a figure's resolution; the means and errors are the calibration's)."""
    x = np.asarray(x, dtype=float)
    means = x if len(x) <= blocks else np.array([b.mean() for b in np.array_split(x, blocks)])
    return [float(f"{m:.7g}") for m in means]


def digest(run_path, calib, packing_path=None):
    with h5py.File(run_path, "r") as f:
        if int(value(f.attrs.get("wetshear_complete", 0))) != 1:
            raise ValueError(f"{run_path}: not a complete run file (wetshear_complete != 1)")
        keys, sha = run_keys(f)
        ts = f["timeseries"]
        t = ts["t"][:]
        fa = f["fields"].attrs
        t_steady = float(calib["torque"]["t_steady_s"])
        out = {
            "schema": DIGEST_SCHEMA, "run": os.path.basename(run_path),
            "keys": keys, "packing_sha256": sha,
            "writer": {k: value(f.attrs[k]) for k in WRITER_KEYS if k in f.attrs},
            "cost": run_cost(f, None),
            "n_free": int(f["parameters"].attrs["n_free"]), "d_p_m": float(f["parameters"].attrs["d_p"]),
            "fields_window_s": [float(fa["t_start"]), float(fa["t_end"])],
            "counts_window": window_counts(f, float(fa["t_start"]), float(fa["t_end"])),
            "counts_steady": window_counts(f, t_steady, float(t[-1])),
            "height_profile": height_profile(f, float(f["parameters"].attrs["d_p"])),
            "coordination_final": coordination(f["final"], float(f["parameters"].attrs["geometry.phi_deg"])),
            "timeseries": {"definition": f"block means of the run's /timeseries in at most {SERIES_BLOCKS} blocks",
                           "units": {"t": "s", "rotation_angle": "rad", "torque_net": "N m"},
                           **{k: block_means(ts[k][:], SERIES_BLOCKS) for k in ("t", "rotation_angle", "torque_net")}},
        }
    if packing_path:
        with h5py.File(packing_path, "r") as p:
            out["packing_keys"] = value(p.attrs.get("packing_keys", ""))
    return out


def write_json_atomic(path, doc):
    tmp = f"{path}.partial-{os.getpid()}"
    with open(tmp, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    os.replace(tmp, path)


def main(argv=None):
    ap = argparse.ArgumentParser(description="A run's digest (RUN.digest.json): what the sweep's pages read of a run file.")
    sub = ap.add_subparsers(dest="cmd", required=True)
    d = sub.add_parser("digest")
    d.add_argument("run", help="RUN.h5, a complete run file")
    d.add_argument("--calib", required=True, help="RUN.calib.json (its steady-state start)")
    d.add_argument("--packing", help="the packing the run started from (its packing_keys go into the digest)")
    d.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    try:
        doc = digest(a.run, json.load(open(a.calib)), a.packing)
    except (OSError, KeyError, ValueError) as e:
        print(f"run_stats: digest: {e}", file=sys.stderr)
        return 1
    write_json_atomic(a.out, doc)
    return 0


if __name__ == "__main__":
    sys.exit(main())
