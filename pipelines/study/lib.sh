# SPDX-License-Identifier: GPL-3.0-or-later
# Sourced by the study's experiment scripts (walls.sh, packing.sh): `study_setup SCENE "$@"` checks
# the two arguments BIN_DIR OUT_DIR, sets B (wetshear-dem) and C (the scene preset SCENE of
# pipelines/scenes/), and enters OUT_DIR (made if missing).
study_setup() {
  local scene=$1; shift
  [ $# -eq 2 ] || { echo "usage: $0 BIN_DIR OUT_DIR" >&2; exit 2; }
  B=$(realpath "$1")/wetshear-dem
  C=$(realpath "$(dirname "${BASH_SOURCE[0]}")/../scenes/$scene.toml")
  [ -x "$B" ] || { echo "$0: $B: not an executable" >&2; exit 2; }
  mkdir -p "$2" && cd "$2"
}
