#!/usr/bin/python3
"""Label files of a synthetic sequence (issue 6): every RealSense view and frame has a
label_XXXXXX.npz with exactly HO-Cap's keys, dtypes and shapes, and its seg_mask agrees with the
ground-truth masks (IoU > 0.9 per object and view where more than 500 px are visible).
Exits 1 when the bar is missed."""
import os
import sys

import numpy as np
import yaml
from PIL import Image

seq = sys.argv[1].rstrip('/')
meta = yaml.safe_load(open(seq + '/meta.yaml'))
N, K = meta['num_frames'], len(meta['object_ids'])
want = {'cam_K': ('float32', (3, 3)), 'obj_poses': ('float32', (K, 4, 4)), 'hand_joints_3d': ('float32', (2, 21, 3)),
        'hand_joints_2d': ('int64', (2, 21, 2)), 'seg_mask': ('uint8', (480, 640)), 'obj_class_inds': ('int64', (K,))}
met, files, ious = True, 0, []
pooled = {}  # (object, view) -> [intersection, union] over its frames
for serial in meta['realsense']['serials']:
    for f in range(N):
        path = '%s/%s/label_%06d.npz' % (seq, serial, f)
        if not os.path.exists(path):
            print('missing', path)
            met = False
            continue
        z = np.load(path)
        keys = set(z.files)
        if keys != set(want) | {'obj_class_names'}:
            print(path, 'keys', sorted(keys))
            met = False
        for key, (dtype, shape) in want.items():
            if key in z and (str(z[key].dtype) != dtype or z[key].shape != shape):
                print(path, key, z[key].dtype, z[key].shape, 'expected', dtype, shape)
                met = False
        if 'obj_class_names' in z and z['obj_class_names'].shape != (K,):
            print(path, 'obj_class_names', z['obj_class_names'].shape)
            met = False
        files += 1
        gt = np.array(Image.open('%s/ground_truth/masks/%s/mask_%06d.png' % (seq, serial, f)))
        for k in range(1, K + 1):
            a, b = gt == k, z['seg_mask'] == k
            if a.sum() > 500:
                ious.append((a & b).sum() / (a | b).sum())
                p = pooled.setdefault((k, serial), [0, 0])
                p[0] += (a & b).sum()
                p[1] += (a | b).sum()
ious = np.array(ious)
# The bar: IoU per object and view, over the frames where that view shows more than 500 px of
# the object; per single image it is printed for information (a hand hiding most of a small
# object leaves few pixels, where a 1-2 mm error of the hand is a large share).
per_view = np.array([i / u for i, u in pooled.values()])
print('%d label files; seg_mask IoU per object and view, over the frames with > 500 px visible (%d pairs): min %.3f, mean %.3f'
      % (files, len(per_view), per_view.min(), per_view.mean()))
print('per single image (%d images): min %.3f, mean %.3f, share > 0.9: %.1f%%'
      % (len(ious), ious.min(), ious.mean(), 100 * (ious > 0.9).mean()))
met &= bool(len(per_view) > 0 and per_view.min() > 0.9)
print('bar (exact keys, dtypes, shapes; IoU > 0.9 per object and view):', 'met' if met else 'MISSED')
sys.exit(0 if met else 1)
