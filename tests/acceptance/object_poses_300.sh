#!/usr/bin/env bash
# Issue 4's acceptance figures on 300 frames: a synthetic recording (realistic noise, 2
# objects, both hands, seed 7), the object stages, and the figures against ground truth.
# Run: bash packaging/run-tests.sh -L acceptance   (or this script with the hocap binary)
set -euo pipefail
hocap=${1:?usage: object_poses_300.sh HOCAP_BINARY [WORKDIR]}
work=${2:-$(mktemp -d)}
rm -rf "$work/acc300"
"$hocap" synth --out "$work/acc300" --frames 300 --objects 2 --hands both --seed 7
seq=$(ls -d "$work"/acc300/subject_1/*/ | head -n 1)
"$hocap" run "$seq" --stages segment,object-init,object-track
/usr/bin/python3 "$(dirname "$0")/evaluate_object_poses.py" "$seq"
