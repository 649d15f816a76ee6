#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""The box-against-ring comparison (pipelines/box_ring.py, issue 31; part of `make test`).

On the smoke sweeps' results (the ring's `tiny` and the box's `box-tiny`, which share the points
liquid_g0.02_v0 and liquid_g0.02_v14): the tables of the page are filled, the JSON is sealed, the
continuum predictions ran. Then known answers, from box documents made from the ring's own
figures: a box with the ring run's mu raised by 0.02 and its c_T moved along E58's first order
predicts the ring's measured torque; the ring's mu with c_T + 0.1 raises the torque by 0.1
f_g/d_p^2 over E52's dc/dT (sign and factor).

Usage: box_ring_check.py SOURCE_DIR BIN_DIR RING_RESULTS BOX_RESULTS SCRATCH"""
import json
import os
import subprocess
import sys

import json_checksum
from checks import check, finish, fresh

src, bindir, ring, box, scratch = sys.argv[1:6]
fresh(scratch)
POINTS = ("liquid_g0.02_v0", "liquid_g0.02_v14")
MARKERS = ("box-ring-points", "box-ring-torque", "box-ring-laws")


def compare(box_dir, out, tag="", markers=MARKERS):
    pg = os.path.join(out + ".md")
    with open(pg, "w") as f:
        f.write("# page\n" + "".join(f"<!-- {m}{tag} -->\nold\n<!-- /{m}{tag} -->\n" for m in markers))
    r = subprocess.run(["/usr/bin/python3", "pipelines/box_ring.py", "--box", box_dir, "--ring", ring, "--bin", bindir,
                        "--scene", "pipelines/scenes/tiny.toml", "--out", out, "--page", pg, f"--tag={tag}"],
                       cwd=src, capture_output=True, text=True)
    check(r.returncode == 0, f"box_ring.py on {box_dir} (tag {tag!r}): " + r.stderr[-1500:])
    with open(os.path.join(out, f"box-vs-ring{tag}.json")) as f:
        text = f.read()
    check(json_checksum.problem(text) is None, "box-vs-ring.json carries its checksum")
    return json.loads(text), open(pg).read()


# The real comparison of the two smoke sweeps.
doc, page_text = compare(box, os.path.join(scratch, "real"))
names = [p["name"] for p in doc["points"]]
check(names == list(POINTS), f"the two shared points, in the box sweep's order: {names}")
check("old" not in page_text and page_text.count("| liquid, 0.02 N/m, 14 nl |") == 2,
      "the page's tables replaced, each point one row in the points and the torque tables")
check(os.path.getsize(os.path.join(scratch, "real", "box_vs_ring.png")) > 10000, "the figure is written")
for p in doc["points"]:
    pred = p["predict"]
    check(set(pred) == {"box", "ring_yield", "ring_torque"} and all("status" in q for q in pred.values()),
          f"{p['name']}: a prediction from each of the three laws, or why not ({pred})")
    check(p["ring"]["torque_net_N_m"] > 0 and p["box"]["mu"] > 0, f"{p['name']}: torque and mu read")

# A second set of points on the same page: the tag names its markers and files; the laws' table
# is optional there.
_, tagged = compare(box, os.path.join(scratch, "tagged"), "-ref", MARKERS[:2])
check(os.path.isfile(os.path.join(scratch, "tagged", "box_vs_ring-ref.png")) and "old" not in tagged
      and "<!-- box-ring-torque-ref -->" in tagged, "--tag: its markers filled, its figure named, no laws markers needed")

# Known answers: box documents with the ring's own figures.
syn = os.path.join(scratch, "synthetic")
os.makedirs(os.path.join(syn, "runs"))
man = json.load(open(os.path.join(box, "manifest.json")))
man["runs"] = [r for r in man["runs"] if r["name"] in POINTS]
json.dump(man, open(os.path.join(syn, "manifest.json"), "w"))
moves = {"liquid_g0.02_v0": (0.02, 0.0), "liquid_g0.02_v14": (0.0, 0.1)}
truth = {}
for name in POINTS:
    calib = json.load(open(os.path.join(ring, "runs", name + ".calib.json")))
    tc = json.load(open(os.path.join(ring, "runs", name + ".ct.json")))["torque_cohesion"]
    d = json.load(open(os.path.join(box, "runs", name + ".box.json")))
    stress = calib["scales"]["stress_Pa"]
    mu_r = calib["yield"]["mu"]["value"]
    dmu, dc = moves[name]
    mu = mu_r + dmu
    c = tc["c_T_star"]["value"] + tc["sensitivity"]["dc_dmu_Pa"] / stress * dmu + dc
    d["yield"]["mu"] = {"value": mu, "stderr": 0.001}
    d["yield"]["c_star"] = {"value": c, "stderr": 0.01}
    json_checksum.write_json(os.path.join(syn, "runs", name + ".box.json"), d)
    truth[name] = dc * stress / tc["sensitivity"]["dc_dT_Pa_per_N_m"]
doc, _ = compare(syn, os.path.join(scratch, "synthetic-out"))
got = {p["name"]: p for p in doc["points"]}
v0, v14 = got["liquid_g0.02_v0"], got["liquid_g0.02_v14"]
check(abs(v0["torque_box_point_rel"]) < 1e-10 and abs(v0["c_sigmas_torque"]) < 1e-8,
      f"mu + 0.02 with c_T moved by E58 predicts the ring run's torque again: {v0['torque_box_point_rel']:.3g}")
dT = v14["torque_box_point_N_m"] - v14["ring"]["torque_net_N_m"]
check(dT > 0 and abs(dT - truth["liquid_g0.02_v14"]) < 1e-10 * abs(dT),
      f"c* + 0.1 raises the torque by 0.1 f_g/d_p^2 / (dc/dT): {dT:.6g} against {truth['liquid_g0.02_v14']:.6g} N m")
check(v14["c_sigmas_torque"] > 0 and abs(v14["c_sigmas_torque"] - 0.1 / ((0.01 ** 2 + v14["ring"]["c_T_star_se"] ** 2) ** 0.5)) < 1e-9,
      f"the cohesion's difference in combined errors: {v14['c_sigmas_torque']:.4f}")
check(doc["laws"] == [] and "no laws yet" in open(os.path.join(scratch, "synthetic-out.md")).read(),
      "a box sweep without laws.json: the laws table says what is missing")
finish("box_ring_check")
