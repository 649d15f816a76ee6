#!/bin/bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The fill-protocol experiment of docs/reference-study.md ("The packing", issue 28): settled
# packings of the full cell (scene `reference`) from the default fill and from one knob changed
# at a time -- the settling drag, the kinetic-energy threshold, the settling step, the wall
# build -- three seeds each. Only fills (about a CPU minute each); resumable (finished packings
# are kept).
#   pipelines/study/packing.sh BIN_DIR OUT_DIR     then protocol.py packing on OUT_DIR's packings
set -euo pipefail
# shellcheck source=lib.sh
source "$(dirname "$0")/lib.sh"
study_setup reference "$@"
declare -A VARIANT=([default]="" [drag5]="--set fill.drag=5" [drag80]="--set fill.drag=80"
                    [ke1e-6]="--set fill.ke_threshold=1e-6" [dt0.01]="--set fill.dt_over_tcol=0.01"
                    [shells]="--set fill.walls=shells")
for s in 1 2 3; do
  for v in default drag5 drag80 ke1e-6 dt0.01 shells; do
    P=pack_${v}_s$s.h5
    # shellcheck disable=SC2086
    [ -f "$P" ] || "$B" fill --config "$C" --set run.seed=$s ${VARIANT[$v]} --out "$P" > "$P.log" 2>&1
    echo "$v seed $s: $(tail -1 "$P.log")"
  done
done
