# SPDX-License-Identifier: GPL-3.0-or-later
"""Faults the reliability tests inject (tests/fuzz/fuzz.py, regressions.py, hang_regressions.py):
damage to an HDF5 file's metadata, and a SIGTERM that lands in a run's time loop; and the
undamaged inputs they start from.

Where to damage an HDF5 file's metadata: the structures the library reads before any dataset.

The global heap collections ("GCOL", format version 1) hold the variable-length strings; they
carry no checksum: an object header zeroed inside one (index 0, size 0) made libhdf5 1.10
loop for ever on reading any string of the collection, and a high bit flipped in an object's
size (its header's last byte) made it copy past the collection, SIGSEGV (docs/reliability.md). The other
structures are found by their signatures: object headers and their continuation chunks,
fractal heaps (dense attributes and links), v2 B-trees, fixed and extensible arrays (chunk
indexes), and 1.8's symbol tables, local heaps and v1 B-trees. File offsets and lengths are
8 bytes (the library's default, the programs' files).
"""
import os
import re
import signal
import subprocess
import struct
import time

# An AddressSanitizer build (tests/fuzz/CMakeLists.txt sets WETSHEAR_SANITIZED=1 for the fuzz and
# regression tests): the cases an instrumented binary cannot run are skipped there, in the release
# build they run (ASan starts under no `ulimit -v`, and stops libhdf5's own overruns before they fault).
SANITIZED = os.environ.get("WETSHEAR_SANITIZED") == "1"

SIGNATURES = (b"GCOL", b"OHDR", b"OCHK", b"FRHP", b"FHDB", b"FHIB", b"BTHD", b"BTIN", b"BTLF", b"FAHD", b"FADB",
              b"EAHD", b"EAIB", b"EADB", b"EASB", b"TREE", b"HEAP", b"SNOD")


def global_heap_objects(data):
    """The offsets of the object headers (16 bytes each) of every global heap collection in `data`,
    in the order the library walks them (the free-space object, index 0, last)."""
    out = []
    for m in re.finditer(b"GCOL", data):
        start = m.start()
        if start + 16 > len(data) or data[start + 4] != 1:
            continue
        end = min(start + struct.unpack_from("<Q", data, start + 8)[0], len(data))
        p = start + 16
        while p + 16 <= end:
            index, = struct.unpack_from("<H", data, p)
            size, = struct.unpack_from("<Q", data, p + 8)
            out.append(p)
            if index == 0:
                break
            p += 16 + (size + 7) // 8 * 8
    return out


def metadata_offsets(data):
    """The offsets of the signatures of SIGNATURES in `data` (the start of each structure)."""
    return sorted(m.start() for sig in SIGNATURES for m in re.finditer(re.escape(sig), data))


def flip(data, offset, bit):
    """`data` (bytes) with bit `bit` of the byte at `offset` flipped."""
    out = bytearray(data)
    out[offset] ^= 1 << bit
    return bytes(out)


def zero(data, offset, length):
    """`data` (bytes) with `length` bytes from `offset` zeroed."""
    out = bytearray(data)
    out[offset:offset + length] = bytes(len(out[offset:offset + length]))
    return bytes(out)


def catching(p, sig=signal.SIGTERM, timeout=30):
    """Wait until the process `p` has its handler for `sig` (SigCgt of /proc/PID/status). The
    programs install theirs first thing in main; before main runs (the dynamic loader, static
    initialisers: tens of ms on a loaded machine) a signal has its default action, which no
    program can change, so a test of the handling starts its clock here."""
    t_end = time.time() + timeout
    while time.time() < t_end and p.poll() is None:
        try:
            with open(f"/proc/{p.pid}/status") as f:
                caught = next(int(line.split()[1], 16) for line in f if line.startswith("SigCgt:"))
        except (OSError, StopIteration):
            caught = 0
        if caught & (1 << (sig - 1)):
            return
        time.sleep(0.001)


def stop_in_loop(argv, checkpoint, delay, timeout=60):
    """Start the run `argv`, SIGTERM it `delay` s later and return (exit status, stderr). A signal
    that lands before the run computes ends it with 75 and no `checkpoint` (docs/reliability.md):
    then again with twice the delay, up to four times, since the callers test what follows a
    checkpoint. A run that outlives `timeout` after the signal is killed (subprocess.TimeoutExpired)."""
    for attempt in range(4):
        p = subprocess.Popen(argv, stderr=subprocess.PIPE)
        catching(p)
        time.sleep(delay * 2 ** attempt)
        p.send_signal(signal.SIGTERM)
        try:
            _, err = p.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()
            raise
        err = err.decode(errors="replace")
        if not (p.returncode == 75 and "before any compute" in err and not os.path.exists(checkpoint)):
            break
    return p.returncode, err


def base_inputs(dem, scene, folder):
    """The undamaged inputs in `folder`: a packing of `scene` and a short run from it with kept
    snapshots (0.3 s; fields from 0.1 s). Returns (packing, run file)."""
    packing, run = f"{folder}/packing.h5", f"{folder}/run.h5"
    subprocess.run([dem, "fill", "--config", scene, "--out", packing, "--quiet"], check=True)
    subprocess.run([dem, "run", "--config", scene, "--packing", packing, "--out", run, "--quiet",
                    "--set", "output.keep_snapshots=true", "--set", "time.t_end=0.3", "--set", "cg.t_start=0.1",
                    "--set", "cg.interval=0.05"], check=True)
    return packing, run
