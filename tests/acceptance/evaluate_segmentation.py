#!/usr/bin/python3
"""Built-in segmentation against the ground truth: IoU per object, view and frame of
processed/segmentation/studio masks with ground_truth/masks (object values 1..K), over every
case where either shows the object. Prints the median (the issue's bar: >= 0.85), mean and
quartiles, per object too. Usage: evaluate_segmentation.py SEQ [--min-px N] [--frames A:B] [--bar X]
[--source studio|sam2] (sam2: a segmenter worker's masks) [--min-mean X] (also a bar on the mean)"""
import json, os, sys

import numpy as np
from PIL import Image

seq = sys.argv[1]
min_px = int(sys.argv[sys.argv.index('--min-px') + 1]) if '--min-px' in sys.argv else 1
frames = [int(x) for x in sys.argv[sys.argv.index('--frames') + 1].split(':')] if '--frames' in sys.argv else [0, 10 ** 9]
bar = float(sys.argv[sys.argv.index('--bar') + 1]) if '--bar' in sys.argv else 0.85
meta_objects = json.load(open(os.path.join(seq, 'processed/studio/prompts.json')))['objects']
source = sys.argv[sys.argv.index('--source') + 1] if '--source' in sys.argv else 'studio'
studio = os.path.join(seq, 'processed/segmentation', source)
serials = sorted(d for d in os.listdir(studio) if os.path.isdir(os.path.join(studio, d)))
K = len(meta_objects)
ious = {k: [] for k in range(1, K + 1)}
for s in serials:
    for name in sorted(os.listdir(os.path.join(studio, s, 'mask'))):
        if not frames[0] <= int(name[5:11]) < frames[1]:
            continue
        pred = np.array(Image.open(os.path.join(studio, s, 'mask', name)))
        gt = np.array(Image.open(os.path.join(seq, 'ground_truth/masks', s, name)))
        for k in range(1, K + 1):
            t, p = gt == k, pred == k
            if t.sum() < min_px and p.sum() < min_px:
                continue
            ious[k].append(float((t & p).sum()) / float((t | p).sum()))
allv = np.array([v for vs in ious.values() for v in vs])
q = np.percentile(allv, [25, 50, 75])
print('segmentation IoU over %d object-view-frames: median %.3f, mean %.3f, quartiles %.3f / %.3f' % (len(allv), q[1], allv.mean(), q[0], q[2]))
for k, vs in ious.items():
    print('  object %d: median %.3f over %d' % (k, np.median(vs), len(vs)))
ok = q[1] >= bar
print('bar (median IoU >= %.2f):' % bar, 'met' if ok else 'MISSED')
if '--min-mean' in sys.argv:
    min_mean = float(sys.argv[sys.argv.index('--min-mean') + 1])
    print('bar (mean IoU >= %.2f):' % min_mean, 'met' if allv.mean() >= min_mean else 'MISSED')
    ok = ok and allv.mean() >= min_mean
sys.exit(0 if ok else 1)
