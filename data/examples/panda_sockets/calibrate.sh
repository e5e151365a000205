#!/usr/bin/env bash
# The Panda ball-in-socket worked example (docs/worked-example-panda-sockets.md): calibrate two
# real Franka Emika Panda arms from sockets alone (no instrument).
#   1. trained on one tool position and tested on the others, the geometry alone: figures of
#      the consistency before and after, the calibrated URDF with the ball link;
#   2. the same with the joints' compliance under gravity (--joint-compliance, the link masses
#      of panda_inertial.urdf);
#   3. trained on every tool position and cross-validated by tool position (each left out in
#      turn), without and with the compliance;
#   4. the protocol of the published MUKCa figures: panda_2 trained on front_center and tested
#      on its other tool positions but high, by kincal and, through the library, with MUKCa's
#      own unknowns and ridge (examples/cpp/mukca_protocol).
#   bash data/examples/panda_sockets/calibrate.sh [OUTPUT_FOLDER] [KINCAL]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="${1:-panda-sockets-calibration}"
kincal="${2:-$here/../../../build/apps/kincal/kincal}"
mkdir -p "$out"
run() {  # robot, name of the run, options...
  local robot="$1" name="$2"
  shift 2
  "$kincal" calibrate \
    --model "$here/panda_inertial.urdf" --urdf-tip ball_link \
    --sockets "$here/$robot" --socket-distance 50mm --outliers 3 "$@" \
    -o "$out/$name-calibrated.yaml" --json "$out/$name-report.json" \
    | tee "$out/$name-summary.txt"
}
for arm in "panda_1 front" "panda_2 front_center"; do
  set -- $arm
  run "$1" "$1" --train "$2" --export-urdf "$out/$1-calibrated.urdf" --figure "$out/$1-consistency"
  run "$1" "$1-compliance" --train "$2" --joint-compliance
  run "$1" "$1-all" --cross-validate positions
  run "$1" "$1-all-compliance" --cross-validate positions --joint-compliance
done
seven=back_left,back_right,front_left,front_right,mid-high,mid_left,mid_right
run panda_2 panda_2-published --train front_center --test "$seven"
run panda_2 panda_2-published-compliance --train front_center --test "$seven" --joint-compliance
protocol="$(dirname "$kincal")/../../examples/mukca_protocol"
if [ -x "$protocol" ]; then
  "$protocol" "$here/panda_2" "$here/panda.urdf" front_center ${seven//,/ } \
    | tee "$out/panda_2-mukca-protocol.txt"
  "$protocol" "$here/panda_1" "$here/panda.urdf" front | tee "$out/panda_1-mukca-protocol.txt"
fi
