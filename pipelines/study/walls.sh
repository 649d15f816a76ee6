#!/bin/bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The wall-build experiment of docs/reference-study.md ("The wall build", issue 28): RSA walls
# against shells cut from a settled bed (fill.walls), three packings each, dry and 75 nl at
# 0.02 N/m, in the quick cell as the default sweep runs them. Resumable (finished files are kept).
#   pipelines/study/walls.sh BIN_DIR OUT_DIR     then protocol.py walls on OUT_DIR's runs
set -euo pipefail
# shellcheck source=lib.sh
source "$(dirname "$0")/lib.sh"
study_setup quick "$@"
for s in 1 2 3; do
  for w in rsa shells; do
    P=pack_${w}_s$s.h5 K="--set run.seed=$s --set fill.walls=$w"
    [ -f $P ] || "$B" fill --config "$C" $K --out $P > $P.log 2>&1
    [ -f ${w}_dry_s$s.h5 ] || "$B" run --config "$C" --packing $P $K --set contact.model=dry --set liquid.gamma=0 \
      --out ${w}_dry_s$s.h5 > ${w}_dry_s$s.log 2>&1
    [ -f ${w}_l75_s$s.h5 ] || "$B" run --config "$C" --packing $P $K --set contact.model=liquid --set liquid.gamma=0.02 \
      --set liquid.vb_nl=75 --out ${w}_l75_s$s.h5 > ${w}_l75_s$s.log 2>&1
    echo "$w seed $s: done"
  done
done
