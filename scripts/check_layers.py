#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Check that each stage depends on common/ and on nothing of the other stages.

Rules (ARCHITECTURE.md, "Where things live"):
- common/ includes nothing from dem/, calibrate/ or continuum/;
- calibrate/ includes nothing from dem/ or continuum/;
- continuum/ includes nothing from dem/ or calibrate/;
- the CMakeLists.txt of calibrate/ and continuum/ name neither ws_dem nor a dem/ source.
dem/ may include common/ only (besides itself).

Prints one "file:line: message" per violation and exits 1 if there is any.
Usage: check_layers.py [--root DIR]   (the files `git ls-files` lists under DIR, or all outside git)
"""
import argparse
import re
import sys
from pathlib import Path

from check_citations import repository_files  # one file list for both checks

STAGES = ("common", "dem", "calibrate", "continuum")
ALLOWED = {
    "common": {"common"},
    "dem": {"common", "dem"},
    "calibrate": {"common", "calibrate"},
    "continuum": {"common", "continuum"},
}
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"](?:\.\./)*([A-Za-z_]+)/')
CMAKE_DEM = re.compile(r"\bws_dem\b|/dem/|\bws_cg\b")


def check(root, files):
    problems = []
    for rel in files:
        stage = rel.parts[0] if len(rel.parts) > 1 else None
        if stage not in ALLOWED:
            continue
        path = root / rel
        try:
            lines = path.read_text(encoding="utf-8").splitlines()
        except (UnicodeDecodeError, FileNotFoundError):
            continue
        if rel.suffix in {".cpp", ".hpp", ".h", ".in"}:
            for n, line in enumerate(lines, 1):
                m = INCLUDE.match(line)
                if m and m.group(1) in STAGES and m.group(1) not in ALLOWED[stage]:
                    problems.append(f"{rel}:{n}: {stage}/ must not include {m.group(1)}/: {line.strip()}")
        if rel.name == "CMakeLists.txt" and stage in {"calibrate", "continuum"}:
            for n, line in enumerate(lines, 1):
                code = line.split("#", 1)[0]
                if CMAKE_DEM.search(code):
                    problems.append(f"{rel}:{n}: {stage}/ must not build or link dem/: {line.strip()}")
    return problems


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--root", type=Path, default=Path(__file__).resolve().parent.parent)
    args = ap.parse_args(argv)
    root = args.root.resolve()
    files = repository_files(root)
    problems = check(root, files)
    for p in problems:
        print(p)
    if problems:
        print(f"check_layers: {len(problems)} violation(s)", file=sys.stderr)
        return 1
    print(f"check_layers: {len(files)} files, every stage depends on common/ only")
    return 0


if __name__ == "__main__":
    sys.exit(main())
