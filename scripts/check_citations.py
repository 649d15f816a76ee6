#!/usr/bin/python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Check that every physics citation in the repository resolves in docs/physics.md.

Citations checked, in tracked source and doc files (.cpp .hpp .py .md .toml .mk .sh,
CMakeLists.txt, Makefile):

- equations "E5", "E14's", ranges "E3-E7" / "E3–E7" (every number of a range must exist);
- sections "physics.md §6", and bare "§4.1" in files that mention physics.md, ranges
  "§3-4" / "§5.3–5.4" (both ends must exist);
- nothing may point outside the repository: the external specification's name or the
  shared folder next to the checkout.

Definitions are read from docs/physics.md: an equation is defined by "**(E5)**", a section
by a heading "## §6." or "### §4.1.". Prints one "file:line: message" per problem and exits 1
if there is any, 0 otherwise (2 for bad usage, e.g. a physics.md without definitions).

Usage: check_citations.py [--root DIR] [--physics FILE] [FILE ...]
Without FILEs, the files `git ls-files` lists under DIR are checked (outside a git checkout:
every file but build*/, results/ and .git/).
"""
import argparse
import os
import re
import subprocess
import sys
from pathlib import Path

SUFFIXES = {".cpp", ".hpp", ".py", ".md", ".toml", ".mk", ".sh"}
NAMES = {"CMakeLists.txt", "Makefile"}

# "E" + digits as a word: not after a letter, digit, dot, '+' or '-' (1e-5, 1E5, 0xE5,
# v1.E5), not followed by a letter, digit or '_' (E5a, E5_x). A preceding '_' is allowed:
# "torque_E14", "c_eq_E16" are citations.
EQ = re.compile(r"(?<![A-Za-z0-9.+\-])E(\d+)(?![A-Za-z0-9_])(?:\s*(?:-|–|—|to)\s*E(\d+)(?![A-Za-z0-9_]))?")
SEC = re.compile(r"§\s?(\d+(?:\.\d+)*)(?:\s*(?:-|–|—)\s*§?(\d+(?:\.\d+)*))?")
# Linter codes (flake8 "# noqa: E402") are not equations.
NOQA = re.compile(r"#\s*noqa\b.*$")
# Assembled so that this file does not match itself.
OUTSIDE = re.compile(r"\b" + "SP" + r"EC\b|\.\./" + "shared" + r"\b|/work/" + "shared" + r"\b")

DEF_EQ = re.compile(r"\*\*\(E(\d+)\)\*\*")
DEF_SEC = re.compile(r"^#{1,6}\s+§(\d+(?:\.\d+)*)\.?\s")


def definitions(physics):
    text = physics.read_text(encoding="utf-8")
    eqs, secs, problems = set(), set(), []
    for n, line in enumerate(text.splitlines(), 1):
        for m in DEF_EQ.finditer(line):
            k = int(m.group(1))
            if k in eqs:
                problems.append(f"{physics}:{n}: E{k} is defined twice")
            eqs.add(k)
        m = DEF_SEC.match(line)
        if m:
            if m.group(1) in secs:
                problems.append(f"{physics}:{n}: §{m.group(1)} is defined twice")
            secs.add(m.group(1))
    return eqs, secs, problems


# Outside a git checkout (an unpacked archive), every file except these folders.
SKIP_DIRS = {".git", "results", "__pycache__"}


def repository_files(root):
    """The repository's files relative to root: `git ls-files`, or a walk outside git."""
    try:
        out = subprocess.run(["git", "-C", str(root), "ls-files", "-z"], check=True, capture_output=True).stdout
        files = [Path(n) for n in out.decode().split("\0") if n]
    except (OSError, subprocess.CalledProcessError):
        files = []
    if not files:  # not a checkout, or a folder inside another repository that does not track it
        for dirpath, dirnames, filenames in os.walk(root):
            dirnames[:] = [d for d in dirnames if d not in SKIP_DIRS and not d.startswith("build")]
            files += [Path(dirpath, f).relative_to(root) for f in filenames]
    return sorted(files)


def tracked_files(root):
    for p in repository_files(root):
        if p.suffix in SUFFIXES or p.name in NAMES:
            yield root / p


def check_file(path, shown, eqs, secs):
    try:
        text = path.read_text(encoding="utf-8")
    except (UnicodeDecodeError, FileNotFoundError):
        return []
    problems = []
    cites_physics = "physics.md" in text
    for n, raw in enumerate(text.splitlines(), 1):
        if OUTSIDE.search(raw):
            problems.append(f"{shown}:{n}: points outside the repository: {raw.strip()}")
        line = NOQA.sub("", raw)
        for m in EQ.finditer(line):
            a = int(m.group(1))
            b = int(m.group(2)) if m.group(2) else a
            if b < a:
                problems.append(f"{shown}:{n}: E{a}-E{b} is not an ascending range")
                continue
            missing = [k for k in range(a, b + 1) if k not in eqs]
            if missing:
                problems.append(f"{shown}:{n}: {', '.join(f'E{k}' for k in missing)} not defined in docs/physics.md")
        for m in SEC.finditer(line):
            before = line[max(0, m.start() - 16):m.start()]
            if not cites_physics and "physics.md" not in before:
                continue  # a section sign in a file that does not cite physics.md is its own business
            for s in filter(None, (m.group(1), m.group(2))):
                if s not in secs:
                    problems.append(f"{shown}:{n}: §{s} not defined in docs/physics.md")
    return problems


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--root", type=Path, default=Path(__file__).resolve().parent.parent)
    ap.add_argument("--physics", type=Path, default=None, help="default: ROOT/docs/physics.md")
    ap.add_argument("files", nargs="*", type=Path)
    args = ap.parse_args(argv)
    root = args.root.resolve()
    physics = args.physics or root / "docs" / "physics.md"
    if not physics.is_file():
        print(f"check_citations: {physics} does not exist", file=sys.stderr)
        return 2
    eqs, secs, problems = definitions(physics)
    if not eqs or not secs:
        print(f"check_citations: {physics} defines no equations (**(E1)**) or no sections (## §1.)", file=sys.stderr)
        return 2
    files = args.files or list(tracked_files(root))
    for f in files:
        shown = f.relative_to(root) if f.is_absolute() and f.is_relative_to(root) else f
        problems += check_file(f, shown, eqs, secs)
    for p in problems:
        print(p)
    if problems:
        print(f"check_citations: {len(problems)} problem(s) in {len(files)} files", file=sys.stderr)
        return 1
    print(f"check_citations: {len(files)} files, E1-E{max(eqs)} and {len(secs)} sections defined, all citations resolve")
    return 0


if __name__ == "__main__":
    sys.exit(main())
