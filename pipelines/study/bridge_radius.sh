#!/bin/bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The bridge-radius experiment of docs/reference-study.md ("The radius in the bridge force",
# issue 28): the study sweep's liquid runs at 0.020 N/m again with `liquid.radius = reduced`
# (E5r: E5 with r / 2 = r_i r_j / (r_i + r_j) in the prefactor and in Sbar, the convention of the
# reference study's code of its time), on the study sweep's packing, each calibrated (E8) and
# inverted (c_T, E52) as the sweep does. Resumable (finished files are kept); the volumes run
# largest effect first.
#   pipelines/study/bridge_radius.sh BIN_DIR OUT_DIR [PACKING]
#     PACKING: the study sweep's results/study/packing.h5 (else a fill of the same scene: the same
#     bed, the fill is deterministic)
set -euo pipefail
# shellcheck source=lib.sh
source "$(dirname "$0")/lib.sh"
PACK=${3:+$(realpath "$3")}
study_setup reference "${@:1:2}"
BIN=$(dirname "$B")
if [ -z "$PACK" ]; then
  PACK=$PWD/packing.h5
  [ -f "$PACK" ] || "$B" fill --config "$C" --out "$PACK" > packing.log 2>&1
fi
for v in 75 200 0 20 140 8; do
  R=reduced_g0.02_v$v
  [ -f "$R.h5" ] || "$B" run --config "$C" --packing "$PACK" --set contact.model=liquid --set liquid.gamma=0.02 \
    --set liquid.vb_nl=$v --set liquid.radius=reduced --out "$R.h5" > "$R.log" 2>&1
  [ -f "$R.calib.json" ] || "$BIN/wetshear-calibrate" run "$R.h5" --out "$R.calib.json" > /dev/null
  [ -f "$R.ct.json" ] || "$BIN/wetshear-continuum" invert "$R.calib.json" --out "$R.ct.json" > /dev/null
  echo "$R: $(tail -1 "$R.log")"
done
