#!/usr/bin/env bash
# Object pose figures on 300 frames, against ground truth (realistic noise):
# - issue 4: seed 7, two objects, both hands, the object stages (evaluate_object_poses.py);
# - issue 26: seed 11, two objects, right hand: the plain recording through every stage
#   (object-track median <= 0.15 deg and 0.35 mm, p90 <= 0.5 deg; the joint stage no worse),
#   and the four hard cases of `hocap synth --hard-case` through the object stages (no frame
#   above 5 deg, median <= 0.5 deg). object_pose_errors.py prints median, p90 and max per object.
# Run: bash packaging/run-tests.sh -L acceptance   (or this script with the hocap binary)
# HOCAP_SYNTH=BINARY writes the recordings with another hocap (an older one without
# --hard-case can then be measured on the same recordings).
set -euo pipefail
hocap=${1:?usage: object_poses_300.sh HOCAP_BINARY [WORKDIR]}
work=${2:-$(mktemp -d)}
synth=${HOCAP_SYNTH:-$hocap}
here=$(dirname "$0")
status=0
rm -rf "$work/acc300"
"$synth" synth --out "$work/acc300" --frames 300 --objects 2 --hands both --seed 7
seq=$(ls -d "$work"/acc300/subject_1/*/ | head -n 1)
"$hocap" run "$seq" --stages segment,object-init,object-track
/usr/bin/python3 "$here/evaluate_object_poses.py" "$seq" || status=1
for c in none fast-turn thin occluded leave-view; do
  d="$work/acc300_$c"
  rm -rf "$d"
  "$synth" synth --out "$d" --frames 300 --objects 2 --hands right --seed 11 --hard-case "$c"
  seq=$(ls -d "$d"/subject_1/*/ | head -n 1)
  if [ "$c" = none ]; then
    "$hocap" run "$seq" --stages all
    bar=0.15:0.35:0.5:0
  else
    "$hocap" run "$seq" --stages object-init,object-track
    bar=0.5:0:0:5
  fi
  echo "== issue 26, $c (300 frames)"
  /usr/bin/python3 "$here/object_pose_errors.py" "$seq" --bar "$bar" || status=1
done
exit $status
