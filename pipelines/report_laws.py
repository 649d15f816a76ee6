# SPDX-License-Identifier: GPL-3.0-or-later
"""The curves pipelines/report.py draws for the fitted laws (docs/physics.md §7): one function
per kind of law, with the parameters picked by name, not by position (laws.json sorts its
keys). tests/pipelines/report_curves.py compares them with the laws numerically."""
import math

import numpy as np

# (slope, intercept) of the straight-line laws: E13, E18, the energy scaling line, c_vs_E.
LINE_PARAMETERS = (("l", "t"), ("g", "h"), ("u", "v"), ("q", "r"))


def value(law, name):
    return float(law["parameters"][name]["value"])


def line_parameters(law):
    p = law["parameters"]
    for slope, intercept in LINE_PARAMETERS:
        if slope in p and intercept in p:
            return slope, intercept
    raise KeyError(f"no (slope, intercept) pair among {sorted(p)}")


def power_parameters(law):
    """(exponent, prefactor) of y = prefactor x^exponent: E11 c* = b gamma*^alpha (b = exp(k))."""
    p = law["parameters"]
    exponent = next(n for n in ("alpha", "beta") if n in p)
    if "b" in p:
        return value(law, exponent), value(law, "b")
    if "A" in p:
        return value(law, exponent), value(law, "A")
    return value(law, exponent), math.exp(value(law, "k"))


def curve(law, kind, xs):
    """y of the fitted law `law` (a laws.json object) at xs; kind: prop, line or power."""
    xs = np.asarray(xs, float)
    if kind == "prop":
        (name,) = law["parameters"].keys()
        return value(law, name) * xs
    if kind == "line":
        slope, intercept = line_parameters(law)
        return value(law, slope) * xs + value(law, intercept)
    if kind == "power":
        exponent, prefactor = power_parameters(law)
        return prefactor * xs ** exponent
    raise ValueError(f"unknown kind of law '{kind}'")
