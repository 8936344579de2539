#!/usr/bin/python3
"""Object pose figures of a synthetic sequence against its ground truth: rotation and
translation errors (medians), the share of frames where object-track beats object-init, and
the mean reprojection error of the mesh vertices in the RealSense views (the paper's measure;
its jointly refined figure for objects is 3.42 px). Exits 1 when the issue's bar is missed."""
import sys

import numpy as np
import yaml
from scipy.spatial.transform import Rotation

seq = sys.argv[1].rstrip('/')
root = seq + '/../..'
meta = yaml.safe_load(open(seq + '/meta.yaml'))
gt = np.load(seq + '/ground_truth/poses_o.npy')
init = np.load(seq + '/processed/fd_pose_solver/fd_poses_merged_raw.npy')
track = np.load(seq + '/processed/object_pose_solver/poses_o.npy')


def errors(a, b):
    a, b = a.reshape(-1, 7), b.reshape(-1, 7)
    rot = (Rotation.from_quat(a[:, :4]) * Rotation.from_quat(b[:, :4]).inv()).magnitude() * 180 / np.pi
    return rot, np.linalg.norm(a[:, 4:] - b[:, 4:], axis=1) * 1000


ex = yaml.safe_load(open(root + '/calibration/extrinsics/' + meta['extrinsics']))['extrinsics']
mat = lambda v: np.vstack([np.array(v, np.float64).reshape(3, 4), [0, 0, 0, 1]])
tag1_inv = np.linalg.inv(mat(ex['tag_1']))
cams = []
for s in meta['realsense']['serials']:
    c = yaml.safe_load(open(root + '/calibration/intrinsics/%s.yaml' % s))['color']
    K = np.array([[c['fx'], 0, c['ppx']], [0, c['fy'], c['ppy']], [0, 0, 1]])
    cams.append((K @ np.linalg.inv(tag1_inv @ mat(ex[s]))[:3], c['width'], c['height']))


def reprojection(est):
    total, n = 0.0, 0
    for k, obj in enumerate(meta['object_ids']):
        v = np.array([[float(x) for x in l.split()[1:4]] for l in open(root + '/models/%s/cleaned_mesh_10000.obj' % obj) if l.startswith('v ')])[::10]
        for f in range(meta['num_frames']):
            wa = Rotation.from_quat(est[k, f, :4]).apply(v) + est[k, f, 4:]
            wb = Rotation.from_quat(gt[k, f, :4]).apply(v) + gt[k, f, 4:]
            for P, w, h in cams:
                pa = (P @ np.c_[wa, np.ones(len(v))].T).T
                pb = (P @ np.c_[wb, np.ones(len(v))].T).T
                ok = pb[:, 2] > 0.05
                ua, ub = pa[ok, :2] / pa[ok, 2:], pb[ok, :2] / pb[ok, 2:]
                inside = (ub[:, 0] >= 0) & (ub[:, 0] < w) & (ub[:, 1] >= 0) & (ub[:, 1] < h)
                total += np.linalg.norm(ua[inside] - ub[inside], axis=1).sum()
                n += inside.sum()
    return total / max(n, 1)


ri, ti = errors(init, gt)
rt, tt = errors(track, gt)
better = np.mean((rt < ri) & (tt < ti))
better_either = np.mean(tt + 10 * rt < ti + 10 * ri)
pi, pt = reprojection(init), reprojection(track)
print('frames x objects      %d' % len(rt))
print('object-init   rotation median %.3f deg, translation median %.2f mm, reprojection %.2f px' % (np.median(ri), np.median(ti), pi))
print('object-track  rotation median %.3f deg, translation median %.2f mm, reprojection %.2f px' % (np.median(rt), np.median(tt), pt))
print('object-track better than init: %.1f%% of frames (both errors lower), %.1f%% (combined error, 1 deg = 10 mm)' % (100 * better, 100 * better_either))
ok = np.median(rt) < 1.0 and np.median(tt) < 2.0 and better_either > 0.9 and pt < 3.42 and pt < pi
print('bar (rot < 1 deg, trans < 2 mm, > 90% better, < 3.42 px and below init):', 'met' if ok else 'MISSED')
sys.exit(0 if ok else 1)
