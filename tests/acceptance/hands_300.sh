#!/usr/bin/env bash
# Issue 5's hand figures on 300 frames: a synthetic recording (realistic noise, 2 objects,
# both hands, seed 7), hand-detect (import), hand-triangulate and hand-fit, then the
# triangulated and fitted joints against ground truth. Run: bash packaging/run-tests.sh -L acceptance (or this script).
set -euo pipefail
hocap=${1:?usage: hands_300.sh HOCAP_BINARY [WORKDIR]}
work=${2:-$(mktemp -d)}
if [ ! -d "$work/acc300" ]; then
  "$hocap" synth --out "$work/acc300" --frames 300 --objects 2 --hands both --seed 7
fi
seq=$(ls -d "$work"/acc300/subject_1/*/ | head -n 1)
"$hocap" run "$seq" --stages segment,hand-detect,hand-triangulate,hand-fit
status=0
/usr/bin/python3 "$(dirname "$0")/evaluate_hand_joints.py" "$seq" || status=1
/usr/bin/python3 "$(dirname "$0")/evaluate_hand_fit.py" "$seq" || status=1
exit $status
