# SPDX-License-Identifier: GPL-3.0-or-later
"""Per-run numbers the study reports beside its fits (issue 28), read from a run file with h5py.

- window_counts(f, t0, t1): the mean number of touching contacts and of liquid bridges (the study's
  C_L) over the averaging window, from /timeseries, with the means per free particle;
- height_profile(f, d_p): the bed's free-surface height against r at the end of the run (/final):
  the free particles in bins of 2 d_p in r and 8 sectors in phi, the top of each cell
  max(z + radius), averaged over the sectors that hold particles. A hump over the shear band
  shows as h(r) rising above the profile's ends.
"""
import math

import numpy as np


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
