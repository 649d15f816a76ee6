#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Tests of scripts/check_citations.py and scripts/check_layers.py on files made up here:
a made-up equation or section number fails, look-alikes (1e-5, 0xE5, flake8 codes) do not,
a reference outside the repository fails, and a stage including another stage fails."""
import atexit
import contextlib
import importlib.util
import io
import shutil
import sys
import tempfile
from pathlib import Path

from checks import check, finish

ROOT = Path(sys.argv[1]).resolve() if len(sys.argv) > 1 else Path(__file__).resolve().parents[2]


def load(name):
    spec = importlib.util.spec_from_file_location(name, ROOT / "scripts" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


citations = load("check_citations")
layers = load("check_layers")
tmp = Path(tempfile.mkdtemp(prefix="ws-checks-"))
atexit.register(shutil.rmtree, tmp, True)


def run_citations(text, name="cited.md", physics=None):
    f = tmp / name
    f.write_text(text, encoding="utf-8")
    out = io.StringIO()
    args = ["--root", str(ROOT), str(f)] + (["--physics", str(physics)] if physics else [])
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(io.StringIO()):
        rc = citations.main(args)
    return rc, out.getvalue()


# Made-up numbers are assembled from these, so that this file itself passes the check.
E, S = "E", "§"

# The repository's own tree passes (the ctest "citations" runs the same over git ls-files).
rc, out = run_citations("E1 to E18 (docs/physics.md), E52, §4.1, §7.2 and §11.\n")
check(rc == 0, f"defined equations and sections pass (rc {rc}: {out.strip()})")

rc, out = run_citations(f"line one\nthe torque E9 and the made-up {E}999 (docs/physics.md)\n")
check(rc == 1 and f"cited.md:2: {E}999 not defined" in out, f"a made-up equation fails with file:line ({out.strip()})")

# the first equation past the last one physics.md defines, and a range from E17 to beyond it
last = max(int(m) for m in __import__("re").findall(r"\*\*\(E(\d+)\)\*\*", (ROOT / "docs/physics.md").read_text()))
rc, out = run_citations(f"laws E17–{E}{last + 7}\n")
check(rc == 1 and f"{E}{last + 1}," in out and f"{E}{last + 7}" in out and "E17," not in out and f"E{last}," not in out,
      f"a range reaching past the last equation fails ({out.strip()})")

rc, out = run_citations(f"E7-{E}3\n")
check(rc == 1 and "ascending" in out, "a descending range fails")

lookalikes = ("tolerance 1e-5, 1E-5, 2.5E3, 0xE5, x.E5, v+E5, E5a, E5_b, DE5, CE15\n"
              "import x  # noqa: E402\nnoqa absent but fine: e5 lower case\n")
rc, out = run_citations(lookalikes)
check(rc == 0, f"numbers, hex, words and linter codes are not citations ({out.strip()})")

rc, out = run_citations(f"torque_{E}99 in a JSON key\n")
check(rc == 1 and f"{E}99" in out, "a citation after an underscore is checked")

rc, out = run_citations(f"see docs/physics.md {S}12\n")
check(rc == 1 and f"{S}12 not defined" in out, f"a made-up section fails ({out.strip()})")

rc, out = run_citations(f"per physics.md, the band of {S}4.4 and §3–4\n")
check(rc == 1 and f"{S}4.4" in out and "§3 " not in out, f"a bare made-up subsection fails in a file citing physics.md ({out.strip()})")

rc, out = run_citations(f"a file of its own: {S}12 of the manual\n")
check(rc == 0, "a bare section sign in a file that does not cite physics.md is not checked")

rc, out = run_citations("the " + "SP" + "EC says so\n")
check(rc == 1 and "outside the repository" in out, "a reference to the external specification fails")

rc, out = run_citations("read ../" + "sha" + "red/notes.md\n")
check(rc == 1 and "outside the repository" in out, "a reference to the shared folder fails")

# Definitions come from the physics page: drop one and its citation fails.
page = (ROOT / "docs" / "physics.md").read_text(encoding="utf-8")
short = tmp / "physics.md"
short.write_text(page.replace("**(E5)**", "(E5)"), encoding="utf-8")
rc, out = run_citations("Willett: E5\nE3-E7\n", physics=short)
check(rc == 1 and ":1: E5 not defined" in out and ":2: E5 not defined" in out, f"an equation removed from physics.md fails ({out.strip()})")
short.write_text(page + "\n**(E5)** again\n", encoding="utf-8")
rc, out = run_citations("E1\n", physics=short)
check(rc == 1 and "defined twice" in out, "an equation defined twice fails")

# Outside a git checkout every file is read (build*/ and results/ skipped).
plain = tmp / "plain"
(plain / "docs").mkdir(parents=True)
(plain / "build").mkdir()
(plain / "docs" / "a.md").write_text(f"cites {E}77\n", encoding="utf-8")
(plain / "build" / "b.md").write_text(f"cites {E}78\n", encoding="utf-8")
out = io.StringIO()
with contextlib.redirect_stdout(out), contextlib.redirect_stderr(io.StringIO()):
    rc = citations.main(["--root", str(plain), "--physics", str(ROOT / "docs" / "physics.md")])
check(rc == 1 and f"docs/a.md:1: {E}77" in out.getvalue() and f"{E}78" not in out.getvalue(),
      f"outside git the tree is walked, build folders skipped ({out.getvalue().strip()})")

# Layers: a stage including another stage, or linking it, fails.
lay = tmp / "layers"
(lay / "calibrate").mkdir(parents=True)
(lay / "continuum").mkdir()
(lay / "common").mkdir()
(lay / "calibrate" / "a.cpp").write_text('#include "common/physics/bridge.hpp"\n#include "dem/contact/adhesion.hpp"\n')
(lay / "continuum" / "b.hpp").write_text('#include "calibrate/laws.hpp"\n')
(lay / "continuum" / "CMakeLists.txt").write_text("# not dem/ in a comment\ntarget_link_libraries(x ws_dem)\n")
(lay / "common" / "c.hpp").write_text('#include <dem/vec3.hpp>\n')
files = [Path("calibrate/a.cpp"), Path("continuum/b.hpp"), Path("continuum/CMakeLists.txt"), Path("common/c.hpp")]
problems = layers.check(lay, files)
check(any(p.startswith("calibrate/a.cpp:2:") for p in problems), "calibrate/ including dem/ fails")
check(not any(p.startswith("calibrate/a.cpp:1:") for p in problems), "calibrate/ including common/ passes")
check(any(p.startswith("continuum/b.hpp:1:") for p in problems), "continuum/ including calibrate/ fails")
check(any(p.startswith("continuum/CMakeLists.txt:2:") for p in problems)
      and not any(p.startswith("continuum/CMakeLists.txt:1:") for p in problems), "continuum/ linking ws_dem fails, a comment does not")
check(any(p.startswith("common/c.hpp:1:") for p in problems), "common/ including dem/ fails")
check(len(problems) == 4, f"exactly the four violations ({problems})")

finish("test_checks")
