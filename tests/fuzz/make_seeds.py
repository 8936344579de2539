#!/usr/bin/env python3
"""Writes the valid seed inputs of every fuzz harness into tests/fuzz/corpus/<harness>/.

The seeds are small, well-formed files of each format, written by independent writers (numpy,
pickle, PIL, tarfile, hand-laid FlatBuffers), so that a campaign starts from inputs that reach
deep into each reader. Run with Debian's python3 (numpy, PIL): /usr/bin/python3 make_seeds.py.
The crafted hostile inputs that once broke a reader sit beside them and are never regenerated.
"""
import io
import json
import os
import pickle
import struct
import sys
import tarfile
import zipfile

import numpy as np
from PIL import Image

HERE = os.path.dirname(os.path.abspath(__file__))
CORPUS = os.path.join(HERE, "corpus")


def put(harness, name, data):
    folder = os.path.join(CORPUS, harness)
    os.makedirs(folder, exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(folder, name), "wb") as f:
        f.write(data)


def npy_bytes(array):
    buf = io.BytesIO()
    np.save(buf, array, allow_pickle=False)
    return buf.getvalue()


def npz_bytes(arrays, compressed=True):
    buf = io.BytesIO()
    (np.savez_compressed if compressed else np.savez)(buf, **arrays)
    return buf.getvalue()


def seeds_npy():
    put("npy", "poses_o.npy", npy_bytes(np.arange(2 * 3 * 7, dtype=np.float32).reshape(2, 3, 7)))
    put("npy", "scalar_f8.npy", npy_bytes(np.float64(1.5)))
    put("npy", "names_u.npy", npy_bytes(np.array(["G01_1", "G02_4"])))
    put("npy", "fortran_i8.npy", npy_bytes(np.asfortranarray(np.arange(6, dtype=np.int64).reshape(2, 3))))
    put("npy", "mask_u1.npy", npy_bytes(np.zeros((4, 5), dtype=np.uint8)))
    put("npy", "half.npy", npy_bytes(np.array([0.5, -2.0], dtype=np.float16)))
    put("npy", "bool.npy", npy_bytes(np.array([True, False])))
    put("npy", "empty.npy", npy_bytes(np.zeros((0, 7), dtype=np.float32)))


def label_arrays(h=4, w=6, names=("G01_1",)):
    n = len(names)
    return {
        "cam_K": np.eye(3, dtype=np.float32),
        "obj_poses": np.tile(np.eye(4, dtype=np.float32), (n, 1, 1)),
        "hand_joints_3d": -np.ones((2, 21, 3), dtype=np.float32),
        "hand_joints_2d": -np.ones((2, 21, 2), dtype=np.int64),
        "seg_mask": np.zeros((h, w), dtype=np.uint8),
        "obj_class_inds": np.arange(n, dtype=np.int64),
        "obj_class_names": np.array(list(names)),
    }


def seeds_npz():
    put("label_npz", "label_small.npz", npz_bytes(label_arrays()))
    put("label_npz", "label_two_objects_stored.npz", npz_bytes(label_arrays(names=("G01_1", "G02_4")), compressed=False))
    put("npz", "two_members.npz", npz_bytes({"a": np.arange(3, dtype=np.float32), "b": np.array(["x"])}))
    put("npz", "stored.npz", npz_bytes({"a": np.zeros((2, 2), dtype=np.uint16)}, compressed=False))


def seeds_pickle():
    # A MANO-shaped dict of small arrays; the real model's sizes are not needed to reach the code.
    model = {
        "v_template": np.zeros((4, 3)),
        "f": np.array([[0, 1, 2], [1, 2, 3]], dtype=np.uint32),
        "weights": np.full((4, 16), 1.0 / 16),
        "kintree_table": np.array([[4294967295] + list(range(15)), list(range(16))], dtype=np.int64),
        "shapedirs": np.zeros((4, 3, 10)),
        "posedirs": np.zeros((4, 3, 135)),
        "hands_components": np.eye(45),
        "hands_mean": np.zeros(45),
        "bs_style": "lbs",
        "bs_type": "lrotmin",
    }
    put("pickle", "mano_like_p2.pickle", pickle.dumps(model, protocol=2))
    put("pickle", "mano_like_p4.pickle", pickle.dumps(model, protocol=4))
    put("pickle", "list_tuple_p0.pickle", pickle.dumps([1, (2.5, "x"), {"k": None}, b"raw", True], protocol=0))
    put("mano", "mano_like_p2.pickle", pickle.dumps(model, protocol=2))
    put("mano", "mano_like_p5.pickle", pickle.dumps(model, protocol=5))


def seeds_json():
    put("json_constraints", "held.json", json.dumps({
        "objects": {"G01_1": [{"frame": 3, "world_from_object": [0, 0, 0, 1, 0.1, 0.2, 0.3]}]},
        "hands": {"right": [{"frame": 2, "joint": 8, "world": [0.1, 0.2, 0.3]}]},
        "swap_hands": [[4, 9]]}))
    put("json_constraints", "empty.json", "{}")
    put("json_prompts", "two_clicks.json", json.dumps({
        "objects": {"G01_1": [{"serial": "037522251142", "frame": 0, "points": [[320, 240, 1], [300, 200, 0]]}]},
        "absent": {"G01_1": [[10, 20]]}}))
    put("json_labels", "labels.json", json.dumps({
        "images": [{"serial": "037522251142", "frame": 0,
                    "objects": {"G01_1": [[10, 20], None]},
                    "hands": {"right": [[5, 6]] * 21}}],
        "object_keypoints": {"G01_1": [[0, 0, 0], [0.01, 0, 0]]}}))
    put("json_session", "state.json", json.dumps({"frame": 12, "layers": {"masks": True}, "selected": "G01_1"}))
    put("json_history", "history.json", json.dumps({
        "position": 1, "next_id": 2,
        "edits": [{"id": 1, "description": "prompt", "files": [
            {"path": "processed/studio/prompts.json", "before": False, "after": True}]}]}))
    put("json_worker", "ready.json", json.dumps({"id": 0, "ok": True, "ready": True, "protocol": 1,
                                                  "kind": "hand_landmarker", "name": "w", "version": "1"}))
    put("json_worker", "pose.json", json.dumps({"id": 1, "ok": True, "pose": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.5], [0, 0, 0, 1]]}))
    put("json_worker", "hands.json", json.dumps({"id": 1, "ok": True, "hands": [
        {"side": "right", "score": 0.9, "landmarks": [[float(i), float(i)] for i in range(21)]}]}))
    put("json_worker", "error.json", json.dumps({"id": 1, "ok": False, "error": "no model"}))


def seeds_yaml():
    put("yaml_meta", "meta.yaml", (
        "num_frames: 30\nobject_ids: [G01_1, G02_4]\nmano_sides: [right]\ntask_id: 1\n"
        "subject_id: subject_1\nrealsense:\n  serials: ['037522251142', '043422252387']\n"
        "  width: 640\n  height: 480\nhololens:\n  serial: hololens_kv5h72\n  pv_width: 1280\n"
        "  pv_height: 720\nextrinsics: extrinsics_20231014.yaml\n"))
    put("yaml_intrinsics", "intrinsics.yaml", (
        "serial: '037522251142'\ncolor:\n  width: 640\n  height: 480\n  fx: 607.3\n  fy: 607.1\n"
        "  ppx: 321.2\n  ppy: 243.9\ndepth:\n  width: 640\n  height: 480\n  fx: 390.1\n  fy: 390.1\n"
        "  ppx: 320.0\n  ppy: 240.0\n"))
    put("yaml_extrinsics", "extrinsics.yaml", (
        "rs_master: '037522251142'\nextrinsics:\n"
        "  '037522251142': [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0]\n"
        "  tag_0: [1, 0, 0, 0.1, 0, 1, 0, 0.2, 0, 0, 1, 0.3]\n"))
    put("yaml_extrinsics", "betas.yaml", "betas: [0.1, -0.2, 0.3, 0, 0, 0, 0, 0, 0, 0]\n")


def image_bytes(img, fmt, **kw):
    buf = io.BytesIO()
    img.save(buf, fmt, **kw)
    return buf.getvalue()


def seeds_images():
    rgb = Image.fromarray((np.arange(16 * 12 * 3) % 251).astype(np.uint8).reshape(12, 16, 3))
    put("image", "color.jpg", b"\x00" + image_bytes(rgb, "JPEG", quality=80))
    depth = Image.fromarray((np.arange(16 * 12) * 37 % 4000).astype(np.uint16).reshape(12, 16))
    put("image", "depth.png", b"\x01" + image_bytes(depth, "PNG"))
    mask = Image.fromarray((np.arange(16 * 12) % 3).astype(np.uint8).reshape(12, 16))
    put("image", "mask.png", b"\x02" + image_bytes(mask, "PNG"))
    # bag_image: flags, encoding index, width low, (height hi << 4 | width hi), height low, step/16.
    w, h = 16, 12
    put("bag_image", "bgr8.bin", bytes([0, 1, w, 0, h, 3]) + bytes(range(256))[: 48] * h)
    put("bag_image", "16uc1.bin", bytes([0, 6, w, 0, h, 2]) + struct.pack("<%dH" % (w * h), *range(w * h)))
    put("bag_image", "jpeg.bin", bytes([1, 0, 0, 0, 0, 0]) + image_bytes(rgb, "JPEG"))
    put("bag_image", "compressed_depth.bin", bytes([1, 3, 0, 0, 0, 0]) + bytes(12) + image_bytes(depth, "PNG"))


def seeds_archives_meshes():
    off = "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 2 3\n"
    buf = io.BytesIO()
    with tarfile.open(fileobj=buf, mode="w:gz", format=tarfile.USTAR_FORMAT) as tar:
        data = off.encode()
        info = tarfile.TarInfo("data/bunny00.off")
        info.size = len(data)
        tar.addfile(info, io.BytesIO(data))
    put("tar_gz", "one_member.tar.gz", buf.getvalue())
    obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvn 0 0 1\nvt 0 0\nf 1/1/1 2/1/1 3/1/1\nf 1 3 4\n"
    ply = ("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
           "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    stl = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n"
    put("mesh", "tri.obj", b"\x00" + obj.encode())
    put("mesh", "tri.ply", b"\x01" + ply.encode())
    put("mesh", "tet.off", b"\x02" + off.encode())
    put("mesh", "tri.stl", b"\x03" + stl.encode())


class FlatBuilder:
    """Lays out FlatBuffers tables front to back: each table's vtable right before it, children
    after their parent (uoffsets point forward), as the reader resolves them."""

    def __init__(self):
        self.buf = bytearray(b"\0\0\0\0TFL3")

    def table(self, fields):
        """fields: list of (slot, kind, value); kind in i8, i32, f32, table, tables, ints, bytes, str."""
        slots = max((s for s, _, _ in fields), default=-1) + 1
        inline = []
        for slot, kind, value in sorted(fields):
            size = {"i8": 1, "i32": 4, "f32": 4}.get(kind, 4)
            inline.append((slot, kind, value, size))
        vt_size = 4 + 2 * slots
        table_size = 4 + sum(s for *_, s in inline)
        vt_pos = len(self.buf)
        self.buf += b"\0" * vt_size
        pos = len(self.buf)
        self.buf += b"\0" * table_size
        struct.pack_into("<HH", self.buf, vt_pos, vt_size, table_size)
        struct.pack_into("<i", self.buf, pos, pos - vt_pos)
        at = pos + 4
        later = []
        for slot, kind, value, size in inline:
            struct.pack_into("<H", self.buf, vt_pos + 4 + 2 * slot, at - pos)
            if kind == "i8":
                struct.pack_into("<b", self.buf, at, value)
            elif kind == "i32":
                struct.pack_into("<i", self.buf, at, value)
            elif kind == "f32":
                struct.pack_into("<f", self.buf, at, value)
            else:
                later.append((at, kind, value))
            at += size
        for field_at, kind, value in later:
            target = self.child(kind, value)
            struct.pack_into("<I", self.buf, field_at, target - field_at)
        return pos

    def child(self, kind, value):
        if kind == "table":
            return self.table(value)
        if kind == "ints":
            pos = len(self.buf)
            self.buf += struct.pack("<I%di" % len(value), len(value), *value)
            return pos
        if kind in ("bytes", "str"):
            data = value.encode() if kind == "str" else value
            pos = len(self.buf)
            self.buf += struct.pack("<I", len(data)) + data + (b"\0" if kind == "str" else b"")
            return pos
        if kind == "tables":
            pos = len(self.buf)
            self.buf += struct.pack("<I", len(value)) + b"\0" * (4 * len(value))
            for i, fields in enumerate(value):
                target = self.table(fields)
                slot = pos + 4 + 4 * i
                struct.pack_into("<I", self.buf, slot, target - slot)
            return pos
        raise ValueError(kind)

    def finish(self, root_fields):
        root = self.table(root_fields)
        struct.pack_into("<I", self.buf, 0, root)
        return bytes(self.buf)


def seeds_tflite():
    # One ADD of a constant (float32 buffer 1) and a float16 constant behind DEQUANTIZE.
    weights = struct.pack("<2f", 0.5, -1.0)
    half = np.array([0.25, 2.0], dtype=np.float16).tobytes()
    tensors = [
        [(0, "ints", [1, 2]), (1, "i8", 0), (2, "i32", 0), (3, "str", "input")],
        [(0, "ints", [1, 2]), (1, "i8", 0), (2, "i32", 1), (3, "str", "weights")],
        [(0, "ints", [1, 2]), (1, "i8", 1), (2, "i32", 2), (3, "str", "half")],
        [(0, "ints", [1, 2]), (1, "i8", 0), (2, "i32", 0), (3, "str", "dequantized")],
        [(0, "ints", [1, 2]), (1, "i8", 0), (2, "i32", 0), (3, "str", "output")],
    ]
    operators = [
        [(0, "i32", 1), (1, "ints", [2]), (2, "ints", [3])],
        [(0, "i32", 0), (1, "ints", [0, 1]), (2, "ints", [4]), (3, "i8", 11),
         (4, "table", [(0, "i8", 0)])],
    ]
    model = FlatBuilder().finish([
        (0, "i32", 3),
        (1, "tables", [[(0, "i8", 0), (3, "i32", 0)], [(0, "i8", 6), (3, "i32", 6)]]),
        (2, "tables", [[(0, "tables", tensors), (1, "ints", [0]), (2, "ints", [4]), (3, "tables", operators)]]),
        (4, "tables", [[], [(0, "bytes", weights)], [(0, "bytes", half)]]),
    ])
    put("tflite", "add_dequantize.tflite-model", model)


def main():
    for make in (seeds_npy, seeds_npz, seeds_pickle, seeds_json, seeds_yaml, seeds_images,
                 seeds_archives_meshes, seeds_tflite):
        make()
    print("seeds written to", CORPUS)


if __name__ == "__main__":
    sys.exit(main())
