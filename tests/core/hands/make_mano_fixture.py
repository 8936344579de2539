# Writes stand-in MANO model files in the layout of the real ones (MANO itself is licensed and
# never shipped), plus what an independent numpy forward pass makes of them.
#
#   make_mano_fixture.py OUT_DIR
#
# The pickles are written the way Python 2 wrote MANO_RIGHT.pkl: protocol 2, str as
# SHORT_BINSTRING/BINSTRING, numpy arrays through numpy.core.multiarray._reconstruct, the
# J_regressor as a scipy.sparse csc_matrix and some arrays inside chumpy.ch.Ch objects (a stub
# module with chumpy's __getstate__: the instance __dict__ without _parents and _cache).
import os
import pickle
import struct
import sys

import numpy as np
import scipy.sparse

out = sys.argv[1]
mods = os.path.join(out, 'pymods')
os.makedirs(os.path.join(mods, 'chumpy'), exist_ok=True)
with open(os.path.join(mods, 'chumpy', '__init__.py'), 'w') as f:
    f.write('')
with open(os.path.join(mods, 'chumpy', 'ch.py'), 'w') as f:
    f.write('''import numpy as np
class Ch(object):
    def __init__(self, x):
        self.x = np.asarray(x, np.float64)
        self._dirty_vars = set(['x'])
        self._itr = None
        self._depends_on_deps = {}
        self._make_dense = False
        self._make_sparse = False
        self._parents = {}
        self._cache = {'r': None}
    def __getstate__(self):
        d = dict(self.__dict__)
        del d['_parents']
        del d['_cache']
        return d
''')
sys.path.insert(0, mods)
from chumpy.ch import Ch  # noqa: E402


class Py2Pickler(pickle._Pickler):
    """Python 2's cPickle at protocol 2: its str (our bytes and ASCII text) is a BINSTRING."""
    dispatch = pickle._Pickler.dispatch.copy()

    def _binstring(self, raw, obj):
        if len(raw) < 256:
            self.write(pickle.SHORT_BINSTRING + bytes([len(raw)]) + raw)
        else:
            self.write(pickle.BINSTRING + struct.pack('<i', len(raw)) + raw)
        self.memoize(obj)

    def save_py2_bytes(self, obj):
        self._binstring(obj, obj)

    def save_py2_str(self, obj):
        if obj.isascii():
            self._binstring(obj.encode('ascii'), obj)
        else:
            pickle._Pickler.save_str(self, obj)  # Python 2 unicode: BINUNICODE

    dispatch[bytes] = save_py2_bytes
    dispatch[str] = save_py2_str


def dump_py2(path, obj):
    with open(path, 'wb') as f:
        Py2Pickler(f, protocol=2).dump(obj)


rng = np.random.default_rng(20240611)
NV, NJ = 778, 16
parents = np.array([-1, 0, 1, 2, 0, 4, 5, 0, 7, 8, 0, 10, 11, 0, 13, 14])

# A random hand: a wrist and five three-joint fingers fanning out from it (metres).
J = np.zeros((NJ, 3))
J[0] = rng.normal(0, 0.02, 3)
for finger in range(5):
    d = np.array([np.cos(0.35 * finger - 0.7), np.sin(0.35 * finger - 0.7), 0.1 * rng.normal()])
    d /= np.linalg.norm(d)
    for k in range(3):
        j = 1 + 3 * finger + k
        J[j] = J[parents[j]] + (0.07 if k == 0 else 0.03) * d + rng.normal(0, 0.004, 3)

home = np.arange(NV) % NJ
v_template = J[home] + rng.normal(0, 0.008, (NV, 3))
weights = np.zeros((NV, NJ))
for v in range(NV):
    h = home[v]
    if h == 0 or v % 5 == 0:
        weights[v, h] = 1.0
    else:
        w = rng.uniform(0.5, 1.0)
        weights[v, h] = w
        weights[v, parents[h]] = 1.0 - w

# Joint regressor: a few of each joint's own vertices, weights summing to one.
jreg = np.zeros((NJ, NV))
for j in range(NJ):
    vs = rng.choice(np.flatnonzero(home == j), 6, replace=False)
    w = rng.uniform(0.2, 1.0, 6)
    jreg[j, vs] = w / w.sum()

shapedirs = rng.normal(0, 0.002, (NV, 3, 10))
# Pose blend shapes act only where a joint skins the vertex, as MANO's are local.
posedirs = rng.normal(0, 0.004, (NV, 3, 135))
for j in range(1, NJ):
    posedirs[weights[:, j] == 0, :, 9 * (j - 1):9 * j] = 0
hands_components = np.linalg.qr(rng.normal(size=(45, 45)))[0].T.copy()
hands_mean = rng.normal(0, 0.2, 45)
faces = rng.integers(0, NV, (1538, 3)).astype(np.uint32)
kintree = np.stack([np.where(parents < 0, 4294967295, parents), np.arange(NJ)]).astype(np.int64)


def model(mean, **changes):
    m = {
        'v_template': Ch(v_template),
        'shapedirs': Ch(shapedirs),
        'posedirs': np.asfortranarray(posedirs),  # real files hold some Fortran-ordered arrays
        'J_regressor': scipy.sparse.csc_matrix(jreg),
        'weights': weights,
        'f': faces,
        'kintree_table': kintree,
        'hands_components': Ch(hands_components),
        'hands_mean': mean,
        'hands_coeffs': rng.normal(0, 1, (1554, 45)),
        'bs_type': 'lrotmin',
        'bs_style': 'lbs',
    }
    m.update(changes)
    return {k: v for k, v in m.items() if v is not None}


dump_py2(os.path.join(out, 'MANO_RIGHT.pkl'), model(hands_mean))
dump_py2(os.path.join(out, 'mano_flat.pkl'), model(np.zeros(45)))

# Files of the wrong layout.
bad = os.path.join(out, 'bad')
os.makedirs(bad, exist_ok=True)
m = model(hands_mean)
del m['posedirs']
dump_py2(os.path.join(bad, 'missing_posedirs.pkl'), m)
dump_py2(os.path.join(bad, 'short_shapedirs.pkl'), model(hands_mean, shapedirs=Ch(shapedirs[:, :, :9])))
dump_py2(os.path.join(bad, 'narrow_jregressor.pkl'), model(hands_mean, J_regressor=scipy.sparse.csc_matrix(jreg[:, :777])))
# 779 indptr values in the file, 2^36 x 778 doubles once dense: refused before it is allocated.
dump_py2(os.path.join(bad, 'huge_jregressor.pkl'), model(hands_mean, J_regressor=scipy.sparse.csc_matrix((2**36, 778))))
dump_py2(os.path.join(bad, 'wrong_bs_type.pkl'), model(hands_mean, bs_type='maximum'))
dump_py2(os.path.join(bad, 'a_list.pkl'), [v_template, shapedirs])
dump_py2(os.path.join(bad, 'cyclic_kintree.pkl'),
         model(hands_mean, kintree_table=np.stack([np.r_[4294967295, 2, 1, np.arange(2, 15)], np.arange(NJ)]).astype(np.int64)))
with open(os.path.join(out, 'MANO_RIGHT.pkl'), 'rb') as f:
    data = f.read()
with open(os.path.join(bad, 'truncated.pkl'), 'wb') as f:
    f.write(data[:len(data) // 2])


# The forward pass HO-Cap runs (manopth, use_pca, 45 comps, flat_hand_mean False), in numpy.
def skew(k):
    return np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])


def rodrigues(r):
    th = np.linalg.norm(r)
    if th < 1e-12:
        return np.eye(3) + skew(r)
    K = skew(r / th)
    return np.eye(3) + np.sin(th) * K + (1 - np.cos(th)) * K @ K


def forward(mean, pose, betas, side):
    full = np.concatenate([pose[:3], mean + pose[3:48] @ hands_components])
    R = np.stack([rodrigues(full[3 * i:3 * i + 3]) for i in range(NJ)])
    vs = v_template + shapedirs @ betas
    Jr = scipy.sparse.csc_matrix(jreg) @ vs
    vp = vs + posedirs @ (R[1:] - np.eye(3)).reshape(-1)
    G = np.zeros((NJ, 4, 4))
    for i in range(NJ):
        L = np.eye(4)
        L[:3, :3] = R[i]
        L[:3, 3] = Jr[i] - (Jr[parents[i]] if i else 0)
        G[i] = G[parents[i]] @ L if i else L
    jt = G[:, :3, 3].copy()
    A = G.copy()
    A[:, :3, 3] -= np.einsum('kij,kj->ki', G[:, :3, :3], Jr)
    T = np.einsum('vk,kij->vij', weights, A)
    v = np.einsum('vij,vj->vi', T[:, :3, :3], vp) + T[:, :3, 3] + pose[48:51]
    jt += pose[48:51]
    tips = v[[745, 319, 444, 556, 673] if side == 'right' else [745, 319, 445, 556, 673]]
    order = [0, 13, 14, 15, 16, 1, 2, 3, 17, 4, 5, 6, 18, 10, 11, 12, 19, 7, 8, 9, 20]
    return v, jt, np.concatenate([jt, tips])[order], Jr


pose = np.concatenate([rng.normal(0, 0.8, 3), rng.normal(0, 0.7, 45), rng.normal(0, 0.3, 3)])
betas = rng.normal(0, 1, 10)
v, jt, j21r, Jr = forward(hands_mean, pose, betas, 'right')
_, _, j21l, _ = forward(hands_mean, pose, betas, 'left')
ref = {
    'pose': pose, 'betas': betas, 'verts': v, 'joints16': jt, 'joints21_right': j21r, 'joints21_left': j21l,
    'rest_joints': Jr, 'v_template': v_template, 'shapedirs': shapedirs, 'posedirs': posedirs,
    'jreg': jreg, 'weights': weights, 'faces': faces.astype(np.int64), 'hands_mean': hands_mean,
    'hands_components': hands_components,
}
for k, a in ref.items():
    np.save(os.path.join(out, 'ref_%s.npy' % k), np.ascontiguousarray(a))
print('ok')
