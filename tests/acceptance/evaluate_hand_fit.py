"""MANO fit (hand-fit) against ground truth: MPJPE of the fitted joints after pass (a)
(joints_3d_kpt.npy) and pass (b) (joints_3d.npy), and their mean 2D reprojection error against
the ground-truth joints projected into every RealSense view. Bar of issue 5: MPJPE < 8 mm,
reprojection below the paper's 3.82 px (right) and 4.58 px (left), lower after (b) than (a).
Exit 1 when the bar is missed."""
import glob
import os
import sys

import numpy as np
import yaml

seq = sys.argv[1].rstrip("/")
root = os.path.dirname(os.path.dirname(seq))
meta = yaml.safe_load(open(seq + "/meta.yaml"))
extr = yaml.safe_load(open(root + "/calibration/extrinsics/" + meta["extrinsics"]))["extrinsics"]


def rigid(values):
    m = np.eye(4)
    m[:3, :] = np.array(values, dtype=float).reshape(3, 4)
    return m


tag = rigid(extr["tag_1"])
cams = []
for serial in meta["realsense"]["serials"]:
    intr = yaml.safe_load(open(root + "/calibration/intrinsics/%s.yaml" % serial))["color"]
    K = np.array([[intr["fx"], 0, intr["ppx"]], [0, intr["fy"], intr["ppy"]], [0, 0, 1]])
    cam_from_world = np.linalg.inv(np.linalg.inv(tag) @ rigid(extr[serial]))
    cams.append((K, cam_from_world, intr["width"], intr["height"]))


def project(points, cam):
    K, T, w, h = cam
    pc = points @ T[:3, :3].T + T[:3, 3]
    uv = pc[..., :2] / pc[..., 2:3] * [K[0, 0], K[1, 1]] + [K[0, 2], K[1, 2]]
    ok = (pc[..., 2] > 0.1) & (uv[..., 0] >= 0) & (uv[..., 0] < w) & (uv[..., 1] >= 0) & (uv[..., 1] < h)
    return uv, ok


gt = np.load(seq + "/ground_truth/hand_joints_3d.npy")
paper = {"right": 3.82, "left": 4.58}
met = True
for side, label in enumerate(["right", "left"]):
    if not (gt[side, ..., 0] != -1).any():
        continue
    px = {}
    for name in ["joints_3d_kpt", "joints_3d"]:
        got = np.load(seq + "/processed/hand_pose_solver/%s.npy" % name)[side]
        both = (gt[side, ..., 0] != -1) & (got[..., 0] != -1)
        mpjpe = np.linalg.norm(got[both] - gt[side][both], axis=-1).mean() * 1000
        errors = []
        for cam in cams:
            a, oka = project(gt[side], cam)
            b, okb = project(got, cam)
            sel = both & oka & okb
            errors.append(np.linalg.norm(a[sel] - b[sel], axis=-1))
        e = np.concatenate(errors)
        px[name] = e.mean()
        print("%-14s %-5s MPJPE %.2f mm  reprojection %.2f px (std %.2f), %d frames" % (name, label, mpjpe, e.mean(), e.std(), both.any(-1).sum()))
        if name == "joints_3d":
            met &= bool(mpjpe < 8.0 and e.mean() < paper[label])
    met &= bool(px["joints_3d"] < px["joints_3d_kpt"])
print("bar (MPJPE < 8 mm, reprojection < paper's 3.82/4.58 px, pass (b) below pass (a)):", "met" if met else "MISSED")
sys.exit(0 if met else 1)
