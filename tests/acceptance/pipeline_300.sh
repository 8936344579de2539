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
# Issue 7's figures: the paper's table per stage against the ground truth, the 3D measures,
# the self-consistency report and the HTML report.
"$hocap" eval "$seq" --report "$work/pipe300-report" || status=1
"$hocap" eval "$seq" --json > "$work/pipe300-eval.json" || status=1
/usr/bin/python3 - "$work/pipe300-eval.json" <<'PY' || status=1
import json, sys
j = json.load(open(sys.argv[1]))
paper = {'object': 3.42, 'left': 4.58, 'right': 3.82}
ok = True
for t in ('object', 'left', 'right'):
    m = [j['stages'][s][t]['mean_px'] for s in ('initial', 'sdf', 'joint')]
    good = m[0] > m[1] > m[2] and m[2] < paper[t]
    ok &= good
    print('%-6s initial %.2f  sdf %.2f  joint %.2f px (paper %.2f): %s' % (t, m[0], m[1], m[2], paper[t], 'ok' if good else 'FAILED'))
sys.exit(0 if ok else 1)
PY
exit $status
