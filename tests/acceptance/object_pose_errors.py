#!/usr/bin/python3
"""Per-object rotation and translation errors of a synthetic sequence against its ground truth:
median, p90 and max for object-init, object-track and the joint stage (where each has run).
Frames where ground truth has no pose (-1) or a stage has none are left out.
  object_pose_errors.py SEQ [--bar MEDIAN_DEG:MEDIAN_MM:P90_DEG:MAX_DEG]
With --bar, exits 1 when object-track misses it for any object (a value of 0 skips that part),
or when the joint stage is worse than object-track (median rotation or translation)."""
import sys

import numpy as np
from scipy.spatial.transform import Rotation

seq = sys.argv[1].rstrip('/')
bar = None
if '--bar' in sys.argv:
    bar = [float(x) for x in sys.argv[sys.argv.index('--bar') + 1].split(':')]
gt = np.load(seq + '/ground_truth/poses_o.npy')
stages = [('object-init', 'fd_pose_solver/fd_poses_merged_raw.npy'),
          ('object-track', 'object_pose_solver/poses_o.npy'),
          ('joint', 'joint_pose_solver/poses_o.npy')]


def errors(est, truth):
    ok = np.all(truth != -1, axis=1) & np.all(est != -1, axis=1)
    rot = (Rotation.from_quat(est[ok, :4]) * Rotation.from_quat(truth[ok, :4]).inv()).magnitude() * 180 / np.pi
    return rot, np.linalg.norm(est[ok, 4:] - truth[ok, 4:], axis=1) * 1000


def stats(v):
    return np.median(v), np.percentile(v, 90), np.max(v)


results = {}
print('%-13s %-6s %24s   %24s' % ('stage', 'object', 'rotation deg (med p90 max)', 'translation mm (med p90 max)'))
for name, rel in stages:
    try:
        est = np.load(seq + '/processed/' + rel)
    except FileNotFoundError:
        continue
    for k in range(gt.shape[0]):
        r, t = errors(est[k], gt[k])
        if len(r) == 0:
            continue
        results[(name, k)] = (stats(r), stats(t))
        (rm, rp, rx), (tm, tp, tx) = results[(name, k)]
        print('%-13s %-6d %7.3f %7.3f %8.2f   %7.2f %7.2f %8.2f' % (name, k, rm, rp, rx, tm, tp, tx))

if bar:
    ok = True
    for k in range(gt.shape[0]):
        if ('object-track', k) not in results:
            print('object %d: no object-track result' % k)
            ok = False
            continue
        (rm, rp, rx), (tm, _, _) = results[('object-track', k)]
        for value, limit, what in ((rm, bar[0], 'median deg'), (tm, bar[1], 'median mm'), (rp, bar[2], 'p90 deg'), (rx, bar[3], 'max deg')):
            if limit > 0 and value > limit:
                print('object %d: object-track %s %.3f above %.3f' % (k, what, value, limit))
                ok = False
        if ('joint', k) in results:
            (jm, _, _), (jt, _, _) = results[('joint', k)]
            # "No worse": within a hundredth of a degree and of a millimetre (float32 files).
            if jm > rm + 0.01 or jt > tm + 0.01:
                print('object %d: joint (%.3f deg, %.2f mm) worse than object-track (%.3f deg, %.2f mm)' % (k, jm, jt, rm, tm))
                ok = False
    print('bar:', 'met' if ok else 'MISSED')
    sys.exit(0 if ok else 1)
