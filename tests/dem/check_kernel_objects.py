#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""ctest kernel_objects: the lane kernels' objects (dem/contact/kernel_*.cpp, each compiled
for its instruction set) define no function but ws::dem::simd::evaluate_block on their own
lane count: an inline function of the portable code emitted there with AVX instructions
could be the copy the linker keeps, and would then fault on a CPU without them. And no
fused multiply-add instruction appears (bitwise equality with the scalar path).
Usage: check_kernel_objects.py OBJECT..."""
import re
import subprocess
import sys

LANES = {"sse2": 2, "avx2": 4, "avx512": 8}
FMA = re.compile(r"\bv?f(n)?m(add|sub)[0-9]{3}")


def problems(path: str) -> list[str]:
    isa = re.search(r"kernel_(sse2|avx2|avx512)\.cpp\.o$", path)
    if not isa:
        return [f"{path}: not a lane kernel object (kernel_<isa>.cpp.o)"]
    n = LANES[isa.group(1)]
    out = []
    nm = subprocess.run(["nm", "-C", "--defined-only", path], check=True, capture_output=True, text=True).stdout
    undefined = subprocess.run(["nm", "--undefined-only", path], check=True, capture_output=True, text=True).stdout
    # An AddressSanitizer build (WETSHEAR_SANITIZE) adds its module constructor and destructor to
    # every object (GCC: _sub_I_00099_1, _sub_D_00099_0, calls into the ASan runtime and nothing
    # else); they are allowed where the object is instrumented, and nowhere else: a static
    # initialiser compiled for the kernel's instruction set would run on every CPU at start-up.
    asan = re.search(r"\b__asan_init\b", undefined) is not None
    functions = 0
    for line in nm.splitlines():
        parts = line.split(" ", 2)
        if len(parts) < 3 or parts[1] not in "TtWwiu":
            continue
        name = parts[2]
        if asan and re.fullmatch(r"_sub_[ID]_00099_\d+", name):
            continue
        if re.match(rf"(unsigned long )?ws::dem::simd::evaluate_block<ws::dem::Contact<[\w:]+>, {n}, "
                    rf"\(ws::dem::simd::Output\)[01]>\(", name):
            functions += 1
        else:
            out.append(f"{path}: defines {name} (only evaluate_block<Law, {n}, O> may be compiled there)")
    if functions != 6:
        out.append(f"{path}: {functions} evaluate_block<Law, {n}, O> instantiations, expected 6 "
                   "(dry, liquid, linear; each for both outputs)")
    dis = subprocess.run(["objdump", "-d", "--no-show-raw-insn", path], check=True, capture_output=True,
                         text=True).stdout
    fused = [line.strip() for line in dis.splitlines() if FMA.search(line.split("\t")[-1] if "\t" in line else "")]
    if fused:
        out.append(f"{path}: {len(fused)} fused multiply-add instructions, e.g. {fused[0]}")
    return out


def main() -> int:
    if len(sys.argv) < 2:
        print(__doc__)
        return 2
    found = [p for path in sys.argv[1:] for p in problems(path)]
    for p in found:
        print(p)
    print(f"{len(sys.argv) - 1} kernel objects, {len(found)} problems")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
