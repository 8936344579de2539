"""Triangulated hand joints against ground truth: median/mean/p95 error per side, coverage,
and the issue's bar (median < 5 mm). Exit 1 when the bar is missed."""
import sys

import numpy as np

seq = sys.argv[1].rstrip("/")
gt = np.load(seq + "/ground_truth/hand_joints_3d.npy")
ok_all = True
for name in ["mp_joints_3d_raw", "mp_joints_3d_interpolated"]:
    got = np.load(seq + "/processed/hand_detection/" + name + ".npy")
    for side, label in enumerate(["right", "left"]):
        truth = gt[side, ..., 0] != -1
        both = truth & (got[side, ..., 0] != -1)
        if not truth.any():
            continue
        e = np.linalg.norm(got[side][both] - gt[side][both], axis=-1) * 1000
        print("%-27s %-5s median %.2f mm  mean %.2f  p95 %.2f  coverage %.1f%%"
              % (name, label, np.median(e), e.mean(), np.percentile(e, 95), 100 * both.sum() / truth.sum()))
        if name.endswith("interpolated"):
            ok_all &= bool(np.median(e) < 5.0)
print("bar (interpolated joints median < 5 mm):", "met" if ok_all else "MISSED")
sys.exit(0 if ok_all else 1)
