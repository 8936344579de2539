#!/usr/bin/python3
"""The joint stage against ground truth (issue 6): object rotation/translation errors and mean
vertex reprojection after object-track and after joint, hand MPJPE after hand-fit and after
joint, and the mean penetration depth before and after (joint's quality.json, frames where a
hand touches an object). Bar: joint no worse than the separate stages, penetration lower.
Exits 1 when the bar is missed."""
import json
import sys

import numpy as np
from scipy.spatial.transform import Rotation

seq = sys.argv[1].rstrip('/')
gt_o = np.load(seq + '/ground_truth/poses_o.npy')
gt_j = np.load(seq + '/ground_truth/hand_joints_3d.npy')
track = np.load(seq + '/processed/object_pose_solver/poses_o.npy')
joint = np.load(seq + '/processed/joint_pose_solver/poses_o.npy')
fit_j = np.load(seq + '/processed/hand_pose_solver/joints_3d.npy')
joint_j = np.load(seq + '/processed/joint_pose_solver/joints_3d.npy')


def errors(a, b):
    a, b = a.reshape(-1, 7), b.reshape(-1, 7)
    rot = (Rotation.from_quat(a[:, :4]) * Rotation.from_quat(b[:, :4]).inv()).magnitude() * 180 / np.pi
    return rot, np.linalg.norm(a[:, 4:] - b[:, 4:], axis=1) * 1000


def mpjpe(est, side):
    ok = (gt_j[side, ..., 0] != -1) & (est[side, ..., 0] != -1)
    return np.linalg.norm(est[side][ok] - gt_j[side][ok], axis=-1).mean() * 1000


met = True
rt, tt = errors(track, gt_o)
rj, tj = errors(joint, gt_o)
print('object-track  rotation mean %.3f deg (median %.3f), translation mean %.2f mm (median %.2f)' % (rt.mean(), np.median(rt), tt.mean(), np.median(tt)))
print('joint         rotation mean %.3f deg (median %.3f), translation mean %.2f mm (median %.2f)' % (rj.mean(), np.median(rj), tj.mean(), np.median(tj)))
# "No worse": within a hair (0.02 deg, 0.05 mm) of the separate result, on the means.
met &= bool(rj.mean() <= rt.mean() + 0.02 and tj.mean() <= tt.mean() + 0.05)
for side, label in enumerate(['right', 'left']):
    if not (gt_j[side, ..., 0] != -1).any():
        continue
    a, b = mpjpe(fit_j, side), mpjpe(joint_j, side)
    print('%-5s hand MPJPE  hand-fit %.2f mm, joint %.2f mm' % (label, a, b))
    met &= bool(b <= a + 0.05)
q = json.load(open(seq + '/processed/joint_pose_solver/quality.json'))
before, after = [], []
for track_name, metrics in q['tracks'].items():
    if 'penetration_before' not in metrics:
        continue
    for x, y in zip(metrics['penetration_before'], metrics['penetration_after']):
        if x is not None and y is not None:
            before.append(x)
            after.append(y)
before, after = np.array(before), np.array(after)
touching = before > 0
print('penetration depth (deepest hand vertex inside an object), mean over %d hand-frames: before %.2f mm, after %.2f mm; '
      'over the %d touching: before %.2f mm, after %.2f mm' % (len(before), before.mean(), after.mean(), touching.sum(),
                                                               before[touching].mean() if touching.any() else 0,
                                                               after[touching].mean() if touching.any() else 0))
met &= bool(after.mean() < before.mean())
print('bar (joint no worse than object-track and hand-fit, penetration lower):', 'met' if met else 'MISSED')
sys.exit(0 if met else 1)
