#!/usr/bin/env bash
# The Panda ball-in-socket worked example (docs/worked-example-panda-sockets.md): calibrate two
# real Franka Emika Panda arms from sockets alone (no instrument), trained on one tool position
# and tested on the others; figures of the consistency before and after, calibrated URDF with
# the ball link.
#   bash data/examples/panda_sockets/calibrate.sh [OUTPUT_FOLDER] [KINCAL]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="${1:-panda-sockets-calibration}"
kincal="${2:-$here/../../../build/apps/kincal/kincal}"
mkdir -p "$out"
run() {  # robot, training tool position
  "$kincal" calibrate \
    --model "$here/panda.urdf" --urdf-tip ball_link \
    --sockets "$here/$1" --socket-distance 50mm \
    --train "$2" --outliers 3 \
    -o "$out/$1-calibrated.yaml" --json "$out/$1-report.json" \
    --export-urdf "$out/$1-calibrated.urdf" --figure "$out/$1-consistency" \
    | tee "$out/$1-summary.txt"
}
run panda_1 front
run panda_2 front_center
