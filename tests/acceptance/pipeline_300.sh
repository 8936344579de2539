#!/usr/bin/env bash
# Issue 6's figures on 300 frames: a synthetic recording (realistic noise, 2 objects, both
# hands, seed 7), `hocap run --stages all` on 2 threads (its time table is the 5-minute bar),
# then the joint stage, the HoloLens poses and the label files against ground truth.
# Run: bash packaging/run-tests.sh -L acceptance (or this script).
set -euo pipefail
hocap=${1:?usage: pipeline_300.sh HOCAP_BINARY [WORKDIR]}
work=${2:-$(mktemp -d)}
rm -rf "$work/pipe300"
"$hocap" synth --out "$work/pipe300" --frames 300 --objects 2 --hands both --seed 7
seq=$(ls -d "$work"/pipe300/subject_1/*/ | head -n 1)
"$hocap" run "$seq" --stages all --threads 2
here=$(dirname "$0")
status=0
/usr/bin/python3 "$here/evaluate_joint.py" "$seq" || status=1
/usr/bin/python3 "$here/evaluate_hololens.py" "$seq" || status=1
/usr/bin/python3 "$here/evaluate_labels.py" "$seq" || status=1
exit $status
