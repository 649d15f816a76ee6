#!/bin/bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The paper wedge's throughput on the default vector level against the scalar reference path,
# alternated within each round (docs/performance.md, issue 29; docs/bench/amd/wedge.md):
#   pipelines/bench/wedge-levels.sh BIN_DIR PACKING.h5 [ROUNDS] > runs.txt
# One line per run: round, model, threads, level, and the bench's last line (particle-steps/s).
set -euo pipefail
[ $# -ge 2 ] || { echo "usage: $0 BIN_DIR PACKING.h5 [ROUNDS]" >&2; exit 2; }
B=$1/wetshear-dem P=$2 N=${3:-3}
[ -x "$B" ] || { echo "$0: $B: not an executable" >&2; exit 2; }
[ -f "$P" ] || { echo "$0: $P: no such packing" >&2; exit 2; }
for r in $(seq "$N"); do
  for m in liquid dry; do
    for t in 1 2; do
      for s in avx2 scalar; do
        echo "$r $m $t $s $("$B" bench --preset paper --packing "$P" --model $m --threads $t --simd $s 2>&1 | tail -1)"
      done
    done
  done
done
