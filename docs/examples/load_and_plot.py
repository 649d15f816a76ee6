#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Worked example (docs/loading-data.md): tau*(P*) in the shear band of one run, and the friction
mu of every run against V_b with the macroscopic law. Usage: load_and_plot.py RESULTS OUT.png"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

try:  # installed (make install) or on PYTHONPATH (docs/loading-data.md)
    import wetshear_io as wio
except ImportError:  # run from a source tree as it is: pipelines/ beside this folder
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "pipelines"))
    import wetshear_io as wio

results, png = sys.argv[1], sys.argv[2]
# --- the ten lines
runs, laws = wio.load_runs(results), wio.load_laws(f"{results}/laws.json")  # runs.csv, laws.json as tables
ds = wio.open_run(f"{results}/runs/{runs.index[-1]}.h5")                     # one run: fields on (r, z)
stress = ds.attrs["parameters/f_g"] / ds.attrs["parameters/d_p"] ** 2        # f_g/d_p^2 [Pa] (physics.md §2)
band = ds.gammadot > 0.5 * ds.gammadot.max()                                 # the shear band's nodes
fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
a.plot((ds.P / stress).where(band).values.ravel(), (ds.tau / stress).where(band).values.ravel(), ".")
a.set(xlabel="P*", ylabel="τ*", title=f"{runs.index[-1]}: shear band")
b.errorbar(runs.vb_nl, runs.mu, yerr=runs.mu_stderr, fmt="o", label="runs")
b.axhline(laws.query("section == 'macroscopic'").value.iloc[0], color="r", label="macroscopic μ (E8)")
b.set(xlabel="V_b [nl]", ylabel="μ", title="friction across runs"), b.legend(), fig.savefig(png)
