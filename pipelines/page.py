# SPDX-License-Identifier: GPL-3.0-or-later
"""Generated tables inside hand-written pages: the lines between `<!-- TAG -->` and `<!-- /TAG -->`
are replaced, the prose around them is kept (docs/reference-study.md)."""
import os


def fill_markers(path, tables, optional=()):
    """Replace each tag's block in the page at path by its lines (written atomically). A tag in
    `optional` is skipped where the page has no markers for it; any other missing marker raises."""
    with open(path) as f:
        text = f.read()
    for tag, lines in tables.items():
        a, b = f"<!-- {tag} -->", f"<!-- /{tag} -->"
        if a not in text or b not in text:
            if tag in optional:
                continue
            raise ValueError(f"{path}: markers {a} ... {b} missing")
        text = text[:text.index(a) + len(a)] + "\n" + "\n".join(lines) + "\n" + text[text.index(b):]
    tmp = f"{path}.partial-{os.getpid()}"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)
