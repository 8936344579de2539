#!/usr/bin/python3
"""HoloLens PV poses (issue 6): refined (holo_pose_solver/poses_pv.npy) against raw
(holo_pv_poses_raw.npy), both against ground truth: median rotation and translation errors, and
the mean pixel distance in the PV view between the objects' mesh vertices projected with the
refined pose and with the true one (ground-truth object poses). Bar: refined closer than raw on
both medians, objects within 5 px on average. Exits 1 when the bar is missed."""
import sys

import numpy as np
import yaml
from scipy.spatial.transform import Rotation

seq = sys.argv[1].rstrip('/')
root = seq + '/../..'
meta = yaml.safe_load(open(seq + '/meta.yaml'))
serial = meta['hololens']['serial']
c = yaml.safe_load(open(root + '/calibration/intrinsics/%s.yaml' % serial))['color']
K = np.array([[c['fx'], 0, c['ppx']], [0, c['fy'], c['ppy']], [0, 0, 1]])


def load(path):
    a = np.load(path)
    return a.reshape(-1, 7) if a.shape[-1] == 7 else np.array([np.r_[Rotation.from_matrix(m[:3, :3]).as_quat(), m[:3, 3]] for m in a])


gt, raw, ref = load(seq + '/ground_truth/poses_pv.npy'), load(seq + '/holo_pv_poses_raw.npy'), load(seq + '/processed/holo_pose_solver/poses_pv.npy')


def errors(a):
    rot = (Rotation.from_quat(a[:, :4]) * Rotation.from_quat(gt[:, :4]).inv()).magnitude() * 180 / np.pi
    return rot, np.linalg.norm(a[:, 4:] - gt[:, 4:], axis=1) * 1000


objects = np.load(seq + '/ground_truth/poses_o.npy')
verts = [np.array([[float(x) for x in l.split()[1:4]] for l in open(root + '/models/%s/cleaned_mesh_10000.obj' % o) if l.startswith('v ')])[::20]
         for o in meta['object_ids']]


def pixels(pv, world):
    cam = Rotation.from_quat(pv[:4]).inv().apply(world - pv[4:])
    ok = cam[:, 2] > 0.05
    return (cam[:, :2] / cam[:, 2:] * [K[0, 0], K[1, 1]] + [K[0, 2], K[1, 2]]), ok


def object_px(est):
    total, n = 0.0, 0
    for f in range(len(gt)):
        for k, v in enumerate(verts):
            world = Rotation.from_quat(objects[k, f, :4]).apply(v) + objects[k, f, 4:]
            a, oka = pixels(est[f], world)
            b, okb = pixels(gt[f], world)
            inside = oka & okb & (b[:, 0] >= 0) & (b[:, 0] < c['width']) & (b[:, 1] >= 0) & (b[:, 1] < c['height'])
            total += np.linalg.norm(a[inside] - b[inside], axis=1).sum()
            n += inside.sum()
    return total / max(n, 1)


rr, tr = errors(raw)
rf, tf = errors(ref)
pr, pf = object_px(raw), object_px(ref)
print('raw      PV rotation median %.3f deg, translation median %.2f mm, objects %.2f px' % (np.median(rr), np.median(tr), pr))
print('refined  PV rotation median %.3f deg, translation median %.2f mm, objects %.2f px' % (np.median(rf), np.median(tf), pf))
met = bool(np.median(rf) < np.median(rr) and np.median(tf) < np.median(tr) and pf < 5.0)
print('bar (refined closer than raw on both medians, objects < 5 px):', 'met' if met else 'MISSED')
sys.exit(0 if met else 1)
