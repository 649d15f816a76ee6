#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Where the band model's torque differs from a run's (issue 28, docs/reference-study.md "The band
model against the DEM torque"): the model's torque at the run's own mu and c = 0 set against the
torque the run's own stress field carries across the run's own band, height by height.

    band_torque.py RUN.h5 RUN.ct.json [RUN2.h5 RUN2.ct.json ...] [--z-cut 2] [--json OUT.json] [--out OUT.md]
    band_torque.py --increment DRY.h5 DRY.ct.json WET.h5 WET.ct.json [DRY2 ... WET2 ...] [--z-cut 2]

Per run, all on the net footing of E9/E50 (twice the torque across one surface, the full ring):

- T_model: the band model (E47-E50) at the run's mu (E8), c = 0, the hydrostatic pressure (E46):
  `wetshear-continuum invert`'s `torque_dry_prediction_N_m`;
- T_surface: the same stress law, mu P_hyd(z), integrated by E47 on the DEM band's surface r_B(z)
  instead of the minimising one: the band's centre (E39) at each fitted height, joined linearly to
  the split (R_s at z = 0) below the lowest and held above the highest. The model's surface
  minimises E47, so T_surface / T_model >= 1 for any other surface (the "shape" ratio);
- above z_cut (--z-cut, in d_p; default 2: the coarse-graining kernel's reach at the floor): the
  torque the run's coarse-grained stress carries across r_B,
  2 * 2 pi int r_B^2 (sigma_rphi - r_B' sigma_phiz) dz, against T_surface's part above z_cut;
- below z_cut, where the kernel is cut off by the floor (the coarse-grained density there is
  reported against the bulk density, rho_b), the field cannot measure the traction; the torque
  the bottom layer carries is the rest of the measured one, T_DEM (E9) minus the traction above,
  against T_surface's part below z_cut.

With --increment the runs come as (reference, run) couples (a dry run and a wet run of the same
packing): the run's extra torque T_DEM - T_DEM,ref is split the same way into the traction's increment
above z_cut and the rest below it, beside the share of it that a cohesion uniform along the run's band
would put below z_cut.

Also per run, above z_cut: the mean coarse-grained pressure against P_hyd, and the stress ratio
(traction over P) against E8's mu in height bins. The field is interpolated bilinearly on the
(r, z) grid.
"""
import argparse
import json
import math
import os
import sys

import h5py
import numpy as np
from scipy.interpolate import RegularGridInterpolator

import page

def surface(calib, r_s, z):
    """The DEM band's centre r_B(z) on the heights z: the erf centres (E39) of the fitted heights,
    R_s at z = 0, linear between, constant above the highest."""
    pts = sorted((h["z_m"], h["erf"]["centre_m"]["value"]) for h in calib["band"]["heights"]
                 if h.get("erf", {}).get("fitted"))
    if not pts:
        raise ValueError("no fitted band height")
    zs = [0.0] + [p[0] for p in pts]
    rs = [r_s] + [p[1] for p in pts]
    return np.interp(z, zs, rs), len(pts), pts[0][0]


def analyse(run, ct_path, z_cut_dp=2.0, n=801):
    ct = json.load(open(ct_path))
    geo, tc = ct["geometry"], ct["torque_cohesion"]
    mu, h_bed = ct["yield"]["mu"]["value"], geo["H_bed_m"]
    rho_b = tc["inputs"]["rho_bulk_kg_m3"]
    with h5py.File(run, "r") as f:
        g, d_p = float(f["parameters"].attrs["g"]), float(f["parameters"].attrs["d_p"])
        fl = f["fields"]
        r, zg = fl["r"][:], fl["z"][:]
        grid = {k: fl[k][:] for k in ("P", "stress_rphi", "stress_phiz", "density")}
    z = np.linspace(0.0, h_bed, n)
    rb, n_heights, z_low = surface(ct, geo["R_s_m"], z)
    drb = np.gradient(rb, z)
    pts = np.column_stack([np.clip(rb, r[0], r[-1]), np.clip(z, zg[0], zg[-1])])
    at = {k: RegularGridInterpolator((r, zg), v, bounds_error=False, fill_value=None)(pts) for k, v in grid.items()}
    p_hyd = rho_b * g * (h_bed - z)  # E46
    z_cut = z_cut_dp * d_p
    up, low = z >= z_cut, z < z_cut

    def net(integrand, where):  # twice the torque across one surface of revolution, the full ring (E50)
        return 2 * 2 * math.pi * float(np.trapz(np.where(where, integrand, 0.0), z))

    law = mu * p_hyd * rb ** 2 * np.sqrt(1 + drb ** 2)  # E47's integrand on r_B
    area = rb ** 2 * np.sqrt(1 + drb ** 2)  # a uniform cohesion's integrand on r_B (E47 with mu = 0)
    # the traction's phi component on r = r_B(z) (normal (1, -r_B') / sqrt(1 + r_B'^2)) times the lever
    # arm and the area: r^2 (sigma_rphi - r_B' sigma_phiz) dphi dz; its sign is the field's convention,
    # the magnitude is the torque the rotating side transmits
    traction = rb ** 2 * (at["stress_rphi"] - drb * at["stress_phiz"])
    t_model = tc["torque_dry_prediction_N_m"]
    s_up, s_low = net(law, up), net(law, low)
    tr_up = abs(net(traction, up))
    t_dem = ct["torque"]["mean_N_m"]
    bins = []
    edges = [z_cut] + [e for e in (2 * z_cut, 4 * z_cut, 8 * z_cut) if e < 0.8 * h_bed] + [0.8 * h_bed, h_bed]
    for a, b in zip(edges[:-1], edges[1:]):
        sel = (z >= a) & (z < b)
        t_phi = np.abs(traction[sel]) / (rb[sel] ** 2 * np.sqrt(1 + drb[sel] ** 2))
        bins.append({"z_m": [a, b], "P_over_P_hyd": float(np.mean(at["P"][sel] / p_hyd[sel])),
                     "stress_ratio_over_mu": float(np.mean(t_phi / (mu * at["P"][sel]))),
                     "traction_over_law": float(np.trapz(np.abs(traction[sel]), z[sel]) / np.trapz(law[sel], z[sel]))})
    return {"run": os.path.basename(run), "mu": mu, "H_bed_m": h_bed, "z_cut_m": z_cut,
            "n_band_heights": n_heights, "lowest_band_height_m": z_low,
            "bottom_density_over_rho_b": float(np.mean(at["density"][low]) / rho_b),
            "T_model_N_m": t_model, "T_surface_N_m": s_up + s_low, "T_surface_above_N_m": s_up,
            "T_surface_below_N_m": s_low, "T_traction_above_N_m": tr_up, "T_bottom_N_m": t_dem - tr_up,
            "T_DEM_N_m": t_dem, "T_DEM_stderr_N_m": ct["torque"]["stderr_N_m"],
            "uniform_share_below": net(area, low) / net(area, z >= 0),
            "ratios": {"shape": (s_up + s_low) / t_model, "above": tr_up / s_up, "bottom": (t_dem - tr_up) / s_low,
                       "bottom_share": s_low / (s_up + s_low), "total": t_dem / t_model,
                       "first_bin": bins[0]["traction_over_law"]},
            "bins_above": bins,
            "profile": {"z_m": z[::8].tolist(), "law_N": (4 * math.pi * law[::8]).tolist(),
                        "traction_N": (4 * math.pi * np.abs(traction[::8])).tolist(),
                        "density_over_rho_b": (at["density"][::8] / rho_b).tolist()}}


def plot(rows, path):
    """Torque per unit height along the band (net footing): the law mu P_hyd on r_B against the
    traction the field carries, and the field's density against rho_b, with z_cut marked."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.8), sharey=True, gridspec_kw={"width_ratios": [3, 1]})
    for k, x in enumerate(rows):
        p, c = x["profile"], f"C{k}"
        zmm = 1e3 * np.asarray(p["z_m"])
        ax.plot(p["traction_N"], zmm, color=c, lw=1.2, label=f"{x['run']}: traction of the field")
        ax.plot(p["law_N"], zmm, color=c, lw=1, ls="--", label=f"{x['run']}: μ P_hyd (μ = {x['mu']:.4f})")
        bx.plot(p["density_over_rho_b"], zmm, color=c, lw=1)
    zc = 1e3 * rows[0]["z_cut_m"]
    for a_ in (ax, bx):
        a_.axhline(zc, color="grey", lw=0.8, ls=":")
    ax.text(ax.get_xlim()[0] + 0.02 * np.diff(ax.get_xlim())[0], zc, "z_cut: below, the kernel reaches past the floor",
            ha="left", va="bottom",
            fontsize=8, color="grey")
    ax.set(xlabel="dT_net/dz [N]  (2 × 2π r_B² × traction or law)", ylabel="height z [mm]",
           title="Torque carried across the DEM band, per unit height")
    bx.set(xlabel="ρ_CG / ρ_b on the band", title="field density")
    ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


COLUMNS = (("shape", "shape: T_surface / T_model"), ("first_bin", "z_cut to 2 z_cut: traction / law"),
           ("above", "above z_cut: traction / law"),
           ("bottom", "below z_cut: (T_DEM − traction above) / law"), ("bottom_share", "law's share below z_cut"),
           ("total", "T_DEM / T_model"))


def mean_row(rows, values, digits):
    """The table's last row: over the runs, each column's mean and the standard error of that mean
    (`values(x)`: a row's column values in order), or None for fewer than two runs."""
    if len(rows) < 2:
        return None
    v = np.array([values(x) for x in rows])
    cells = [f"{m:.{digits}f} ± {s:.{digits}f}" for m, s in zip(v.mean(axis=0), v.std(axis=0, ddof=1) / math.sqrt(len(v)))]
    return f"| mean of {len(rows)} (± its standard error) | | | | | " + " | ".join(cells) + " |"


def table(rows, mean=True):
    md = ["| run | mu | T_model [N m] | T_DEM [N m] | ρ/ρ_b below z_cut | " + " | ".join(c for _, c in COLUMNS) + " |",
          "| --- | --- | --- | --- | --- |" + " --- |" * len(COLUMNS)]
    for x in rows:
        md.append(f"| {x['run']} | {x['mu']:.4f} | {x['T_model_N_m']:.4g} | {x['T_DEM_N_m']:.4g} ± "
                  f"{x['T_DEM_stderr_N_m']:.2g} | {x['bottom_density_over_rho_b']:.3f} | " +
                  " | ".join(f"{x['ratios'][k]:.4f}" for k, _ in COLUMNS) + " |")
    last = mean_row(rows, lambda x: [x["ratios"][k] for k, _ in COLUMNS], 4) if mean else None
    return "\n".join(md + ([last] if last else [])) + "\n"


def increment(ref, run):
    """Where a cohesive run's extra torque crosses the band: the run's measured torque T_DEM (E9) less
    its reference's (the dry run of the same packing), split as above into the field's traction above
    z_cut and the rest below it, set beside the share a cohesion uniform along the run's band would
    put below z_cut (E47 with mu P replaced by c) and the reference's own share below z_cut."""
    d_t = run["T_DEM_N_m"] - ref["T_DEM_N_m"]
    if not d_t > 0:
        raise ValueError(f"{run['run']}: no torque increment over {ref['run']} ({d_t:.4g} N m)")
    d_up = run["T_traction_above_N_m"] - ref["T_traction_above_N_m"]
    return {"run": run["run"], "reference": ref["run"], "z_cut_m": run["z_cut_m"], "dT_N_m": d_t,
            "dT_stderr_N_m": math.hypot(run["T_DEM_stderr_N_m"], ref["T_DEM_stderr_N_m"]),
            "dT_above_N_m": d_up, "dT_below_N_m": d_t - d_up, "share_below": (d_t - d_up) / d_t,
            "uniform_share_below": run["uniform_share_below"],
            "reference_share_below": ref["T_bottom_N_m"] / ref["T_DEM_N_m"]}


INCREMENT_COLUMNS = (("share_below", "share of ΔT below z_cut"),
                     ("uniform_share_below", "a uniform cohesion's share below z_cut"),
                     ("reference_share_below", "the reference torque's share below z_cut"))


def increment_table(rows, mean=True):
    md = ["| run | reference | ΔT [N m] | ΔT above z_cut (traction) [N m] | ΔT below z_cut [N m] | "
          + " | ".join(c for _, c in INCREMENT_COLUMNS) + " |",
          "| --- | --- | --- | --- | --- |" + " --- |" * len(INCREMENT_COLUMNS)]
    for x in rows:
        md.append(f"| {x['run']} | {x['reference']} | {x['dT_N_m']:.4f} ± {x['dT_stderr_N_m']:.4f} | "
                  f"{x['dT_above_N_m']:.4f} | {x['dT_below_N_m']:.4f} | "
                  + " | ".join(f"{x[k]:.3f}" for k, _ in INCREMENT_COLUMNS) + " |")
    last = mean_row(rows, lambda x: [x[k] for k, _ in INCREMENT_COLUMNS], 3) if mean else None
    return "\n".join(md + ([last] if last else [])) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("pairs", nargs="+", help="RUN.h5 RUN.ct.json, one pair per run")
    ap.add_argument("--z-cut", type=float, default=2.0, help="the height [d_p] below which the field is not used")
    ap.add_argument("--no-mean", action="store_true", help="no mean row (rows that are not replicas, e.g. widths)")
    ap.add_argument("--json", help="write the rows as JSON")
    ap.add_argument("--out", help="write the table (Markdown) here")
    ap.add_argument("--plot", help="write the torque-per-height figure (PNG) here")
    ap.add_argument("--page", help="also put the table between the page's <!-- MARKER --> markers")
    ap.add_argument("--marker", default="band-torque", help="the page's markers (default band-torque)")
    ap.add_argument("--increment", action="store_true",
                    help="the runs come as (reference, run) couples, e.g. the dry run and a wet run of one packing: "
                         "tabulate where the run's torque increment over its reference crosses the band")
    a = ap.parse_args()
    if a.plot and a.increment:
        sys.exit("band_torque: --plot draws single runs, not --increment couples")
    if len(a.pairs) % (4 if a.increment else 2):
        sys.exit("band_torque: give RUN.h5 RUN.ct.json pairs" + (", two per (reference, run) couple" if a.increment else ""))
    rows = []
    for run, ct in zip(a.pairs[::2], a.pairs[1::2]):
        try:
            rows.append(analyse(run, ct, a.z_cut))
        except (OSError, KeyError, ValueError) as e:
            sys.exit(f"band_torque: {run}: {e}")
    if a.increment:
        try:
            rows = [increment(ref, run) for ref, run in zip(rows[::2], rows[1::2])]
        except ValueError as e:
            sys.exit(f"band_torque: {e}")
        md = increment_table(rows, not a.no_mean)
    else:
        md = table(rows, not a.no_mean)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1)
    if a.out:
        with open(a.out, "w") as f:
            f.write(md)
    if a.plot:
        plot(rows, a.plot)
    if a.page:
        page.fill_markers(a.page, {a.marker: md.rstrip("\n").split("\n")})
    print(md, end="")


if __name__ == "__main__":
    main()
