# SPDX-License-Identifier: GPL-3.0-or-later
"""The content checksum of the JSON documents the programs write (docs/reliability.md).

A document's second line is `  "checksum": "sha256:HEX",`, HEX being the lower-case SHA-256
of the file's bytes without that line; the first line is `{`. The checksum covers the bytes,
not a re-serialisation, so a writer may format the rest as it likes (the C++ programs write
nlohmann's dump(2), Python json.dumps(indent=2)) and a reader needs no canonical form of
numbers or key order: it removes the second line and hashes the rest. The same rule as
common/files.cpp (json_text, read_json); a Python script whose JSON a program reads writes
it with json_text() or write_json() here.
"""
import hashlib
import json
import os
import re

_LINE = re.compile(r'  "checksum": "sha256:([0-9a-f]{64})",\n')


def seal(text):
    """`text` (a JSON object of at least one member, starting with "{\\n") with its checksum line."""
    if not text.startswith("{\n") or text[2:].lstrip().startswith("}"):
        raise ValueError("a sealed document is a non-empty JSON object whose text starts with '{\\n'")
    digest = hashlib.sha256(text.encode("utf-8")).hexdigest()
    return '{\n  "checksum": "sha256:' + digest + '",\n' + text[2:]


def json_text(doc):
    """`doc` (a dict) as the programs write a document: indented, a final newline, the checksum
    (a "checksum" member of `doc`, as read back, is made anew). NaN and inf are refused: the
    programs' JSON reader does not take them."""
    content = {k: v for k, v in doc.items() if k != "checksum"}
    return seal(json.dumps(content, indent=2, allow_nan=False) + "\n")


def write_json(path, doc):
    """json_text(doc) to `path`, atomically (a temporary beside it, then renamed)."""
    tmp = f"{path}.partial-{os.getpid()}"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(json_text(doc))
    os.replace(tmp, path)


def problem(text):
    """None if `text` (a whole file) carries the checksum of its content, else why not."""
    m = _LINE.match(text, 2) if text.startswith("{\n") else None
    if m is None:
        return "no checksum on the second line"
    body = "{\n" + text[m.end():]
    if hashlib.sha256(body.encode("utf-8")).hexdigest() != m.group(1):
        return "the content changed since it was written (its checksum does not match)"
    return None
