#!/bin/bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The time-step experiment of docs/reference-study.md ("The time step and the cohesion", issue 28):
# the study sweep's dry run and its 75 nl bridge at 0.020 N/m again at a smaller time step DT
# [t_col] (default 0.02, the study's; 0.01 for the convergence check) against the preset's
# 0.1 t_col, on the study sweep's packing, each calibrated (E8) and inverted (c_T, E52) as the
# sweep does. 0.1/DT times the steps of a sweep run (about 30 CPU min each at 0.02, 60 at 0.01);
# both run at once; resumable (checkpoints; finished files are kept). Files: dtDT_dry.*, dtDT_g0.02_v75.*
# With SEED, the replica of that seed (run.seed = SEED, on the sweep's packing_sSEED.h5), files
# dtDT_dry_sSEED.*, ...; ONLY=dry or ONLY=liquid runs one of the two.
#   pipelines/study/timestep.sh BIN_DIR OUT_DIR PACKING [DT [SEED]]     PACKING: results/study/packing.h5
set -euo pipefail
# shellcheck source=lib.sh
source "$(dirname "$0")/lib.sh"
if [ $# -lt 3 ] || [ $# -gt 5 ]; then echo "usage: $0 BIN_DIR OUT_DIR PACKING [DT [SEED]]" >&2; exit 2; fi
PACK=$(realpath "$3")
DT=${4:-0.02}
SEED=(); SUFFIX=""
[ $# -lt 5 ] || { SEED=(--set "run.seed=$5"); SUFFIX="_s$5"; }
ONLY=${ONLY:-}
case "$ONLY" in ""|dry|liquid) ;; *) echo "$0: ONLY=$ONLY: expected dry or liquid (or unset: both)" >&2; exit 2;; esac
study_setup reference "${@:1:2}"
BIN=$(dirname "$B")
one() {  # NAME, then the run's --set options
  local R=$1; shift
  [ -f "$R.h5" ] || "$B" run --config "$C" --packing "$PACK" --set "time.dt_over_tcol=$DT" "$@" "${SEED[@]}" \
    --out "$R.h5" > "$R.log" 2>&1
  [ -f "$R.calib.json" ] || "$BIN/wetshear-calibrate" run "$R.h5" --out "$R.calib.json" > /dev/null
  [ -f "$R.ct.json" ] || "$BIN/wetshear-continuum" invert "$R.calib.json" --out "$R.ct.json" > /dev/null
  echo "$R: $(tail -1 "$R.log")"
}
[ "$ONLY" = liquid ] || one "dt${DT}_dry$SUFFIX" --set contact.model=dry --set liquid.gamma=0 &
[ "$ONLY" = dry ] || one "dt${DT}_g0.02_v75$SUFFIX" --set contact.model=liquid --set liquid.gamma=0.02 --set liquid.vb_nl=75 &
wait
