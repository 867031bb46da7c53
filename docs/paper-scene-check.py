#!/usr/bin/env python3
"""Check the transforms that put the paper data set's tracts and network into
the world space of its T1 (see docs/paper-scene.md).

Reads only /work/shared/data/paper/.  Needs numpy, nibabel and scipy
(`pip install numpy nibabel scipy`).  Runs in about two minutes and prints:

  1. the geometry facts (T1 affine, c_ras, the j-flip of the PNG volume);
  2. table T: every candidate tract transform, scored against the T1;
  3. table N: candidate node transforms;
  4. the world-orientation test (is the T1 mirrored? in which axis?);
  5. what T1-TO-b0.mat is (its rotation compared with the viewer's registration);
  6. the chosen matrices (and the JSON of demo/paper-scene.json with --json).

"Our world" is nibabel's img.affine of orig_T1_256.nii.gz, which is what the
viewer's NIfTI loader uses.
"""
import itertools
import json
import sys

import numpy as np
import nibabel as nib
from scipy import ndimage as ndi
from scipy.optimize import minimize
from scipy.spatial import cKDTree
from scipy.spatial.transform import Rotation

D = '/work/shared/data/paper/'
np.set_printoptions(precision=6, suppress=True, linewidth=120)


def h(x):
    return np.c_[x, np.ones(len(x))]


def app(T, x):
    """apply a 4x4 to an (n,3) array"""
    return h(x) @ T.T[:, :3]


def flipmat(n, axes, scale=(1, 1, 1)):
    """voxel index -> scaled voxel coords with axis flips x' = (n-1-i)*s (FSL style)."""
    F = np.diag(list(scale) + [1.0])
    for a in axes:
        F[a, a] = -scale[a]
        F[a, 3] = (n[a] - 1) * scale[a]
    return F


# ============================================================== inputs
img = nib.load(D + 'orig_T1_256.nii.gz')
A = img.affine.astype(float)                      # PNG voxel -> our world
vol = np.asarray(img.dataobj).astype(np.float32)
shape = np.array(vol.shape)
Ainv = np.linalg.inv(A)

trk = nib.streamlines.load(D + 'streamline.trk')
V = trk.header['voxel_to_rasmm'].astype(float)    # b0 voxel centre (CRS) -> TRK RAS
Vinv = np.linalg.inv(V)
dimb = np.array(trk.header['dimensions']); vsb = np.array(trk.header['voxel_sizes'])
sl = trk.streamlines
pts = sl.get_data().astype(float)                 # RAS+ mm exactly as nibabel gives them
off, ln = sl._offsets, sl._lengths
ends = np.concatenate([pts[off], pts[off + ln - 1]])
inner = pts[np.concatenate([np.arange(o + 1, o + l - 1) for o, l in zip(off, ln) if l > 2])]

M = np.loadtxt(D + 'surf/T1-TO-b0.mat')
Minv = np.linalg.inv(M)

nodes = json.load(open(D + 'connectome/nodes.json'))
keys = sorted(nodes, key=int)
P = np.array([[float(nodes[k]['pial_' + a]) for a in 'xyz'] for k in keys])
hemi = np.array([nodes[k]['dn_hemisphere'] for k in keys])
cort = np.array([nodes[k]['dn_region'] == 'cortical' for k in keys])

# ============================================================== fixed geometry
TKR = np.array([[-1, 0, 0, 128], [0, 0, 1, -128], [0, -1, 0, 128], [0, 0, 0, 1]], float)
TKR2SCANNER = A @ np.linalg.inv(TKR)              # FreeSurfer tkr RAS -> scanner RAS (= + c_ras)
c_ras = TKR2SCANNER[:3, 3]
Fj = flipmat(shape, [1]); Fi = flipmat(shape, [0])
ZFLIP = A @ Fj @ np.linalg.inv(A)                 # scanner RAS -> our world if the PNG rows are upside down
XFLIP = A @ Fi @ np.linalg.inv(A)
LPS = np.diag([-1.0, -1.0, 1.0, 1.0])
# Hard-coded in the original viewer (danginsburg/webgl-brain-viewer, brain_viewer/brain_viewer.html):
#   "mri_info dti_b0.nii --vox2ras-tkr"
TKR_B0_VIEWER = np.array([[-2, 0, 0, 110], [0, 0, 2, -79], [0, -2, 0, 110], [0, 0, 0, 1]], float)
#   "bbregister --s <subject> --mov dti_b0.nii --init-fsl --reg bbregister.dat --bold"  (anat tkr -> b0 tkr)
RBB = np.array([[9.994560e-01, -2.959258e-02, -1.456270e-02, -2.266882e+00],
                [1.266916e-02, -6.318483e-02, 9.979210e-01, -2.148178e+01],
                [3.045095e-02, 9.975628e-01, 6.277557e-02, 4.659803e-01],
                [0, 0, 0, 1]])
TKR_B0_LPS = np.array([[-2, 0, 0, 110], [0, -2, 0, 110], [0, 0, 2, -79], [0, 0, 0, 1]], float)
SH = np.eye(4); SH[:3, 3] = 0.5                   # TrackVis CRS -> the viewer's "CRS" (= voxmm / voxel size)

# ============================================================== masks (in PNG voxel space)
sm = ndi.gaussian_filter(vol, 1.0)


def ball(r):
    g = np.mgrid[-r:r + 1, -r:r + 1, -r:r + 1]
    return (g ** 2).sum(0) <= r * r


def largest(m):
    lab, _ = ndi.label(m)
    sz = np.bincount(lab.ravel()); sz[0] = 0
    return lab == sz.argmax()


head = ndi.binary_fill_holes(largest(sm > 20))
brain = ndi.binary_fill_holes(ndi.binary_dilation(largest(ndi.binary_erosion(sm > 70, ball(6))), ball(7)) & (sm > 35))
vals = sm[brain & (sm > 60)]
hist, edges = np.histogram(vals, 256, (0, 256)); cen = (edges[1:] + edges[:-1]) / 2
w0 = np.cumsum(hist); w1 = w0[-1] - w0; m0 = np.cumsum(hist * cen)
with np.errstate(all='ignore'):
    t_wm = cen[np.nanargmax(w0 * w1 * (m0 / w0 - (m0[-1] - m0) / w1) ** 2)]   # Otsu GM/WM
wm = brain & (sm >= t_wm)
gm = brain & (sm > 60) & (sm < t_wm)
dist_out = ndi.distance_transform_edt(~brain)
wmf = ndi.gaussian_filter(wm.astype(np.float32), 1.5)
bw = app(A, np.argwhere(brain)); brain_lo, brain_hi, brain_c = bw.min(0), bw.max(0), bw.mean(0)


def sample(mask, world):
    ijk = np.rint(app(Ainv, world)).astype(int)
    ok = np.all((ijk >= 0) & (ijk < shape), 1)
    out = np.zeros(len(world), bool); out[ok] = mask[tuple(ijk[ok].T)]
    return out


def sample_f(arr, world):
    return ndi.map_coordinates(arr, app(Ainv, world).T, order=1, mode='constant', cval=0.0)


NET = ZFLIP @ TKR2SCANNER                          # chosen node transform (justified by table N)
node_w = app(NET, P[cort])


def score_tracts(T):
    w, e, i = app(T, pts), app(T, ends), app(T, inner)
    d, _ = cKDTree(e).query(node_w)
    return dict(head=sample(head, w).mean(), brain=sample(brain, w).mean(), wm_in=sample(wm, i).mean(),
                end_tis=(sample(gm, e) | sample(wm, e)).mean(), end_gm=sample(gm, e).mean(),
                I_in=sample_f(sm, i).mean(), node_end=np.median(d), lo=w.min(0), hi=w.max(0))


def score_nodes(T):
    w = app(T, P[cort])
    side = np.mean(np.where(hemi[cort] == 'left', w[:, 0] < 0, w[:, 0] > 0))
    d = ndi.map_coordinates(dist_out, app(Ainv, w).T, order=1, mode='nearest')
    return dict(brain=sample(brain, w).mean(), near=np.mean(d <= 3.0), tissue=(sample(gm, w) | sample(wm, w)).mean(),
                I=sample_f(sm, w).mean(), side=side, dmax=d.max())


# rigid refinement (about the brain centroid), maximising WM overlap of inner tract points
rng = np.random.default_rng(0)
sub = inner[rng.choice(len(inner), 40000, replace=False)]


def rigid(p):
    R = Rotation.from_euler('xyz', p[:3]).as_matrix()
    T = np.eye(4); T[:3, :3] = R; T[:3, 3] = brain_c - R @ brain_c + p[3:]
    return T


def wm_overlap(T):
    return sample_f(wmf, app(T, sub)).mean()


def refine(T, rot=True):
    f = (lambda p: -wm_overlap(rigid(p) @ T)) if rot else (lambda t: -wm_overlap(rigid(np.r_[0, 0, 0, t]) @ T))
    r = minimize(f, np.zeros(6 if rot else 3), method='Powell', options=dict(xtol=1e-3, ftol=1e-6, maxiter=6000))
    p = r.x if rot else np.r_[0, 0, 0, r.x]
    return p, rigid(p) @ T


# ============================================================== 1. geometry facts
print('# 1. geometry')
print('T1 affine (our world), det %.1f:\n' % np.linalg.det(A[:3, :3]), A)
print('axcodes of the affine:', nib.aff2axcodes(A), '  c_ras implied (A inv(TKR)):', c_ras.round(3))
# where is the neck?  The head mask is cut off abruptly where the neck leaves the scanned field of
# view (large cross-section) and tapers to nothing at the vertex.
area = head.sum(axis=(0, 2))
js = np.nonzero(area)[0]
a_lo, a_hi = area[js[0] + 3], area[js[-1] - 3]
print('head mask spans j = %d..%d; cross-section 3 voxels inside each end: %d (low j) vs %d (high j) voxels'
      % (js[0], js[-1], a_lo, a_hi))
neck_low = a_lo > a_hi
print('-> the neck is at %s j, the vertex at %s j; the affine says +j points to %s, so the PNG volume is %s'
      % ('LOW' if neck_low else 'HIGH', 'HIGH' if neck_low else 'LOW', nib.aff2axcodes(A)[1],
         'UPSIDE DOWN relative to its affine' if neck_low == (nib.aff2axcodes(A)[1] == 'I') else 'consistent with it'))
print('ZFLIP = A Fj inv(A):\n', ZFLIP)
print('masks: head %.0f cm3, crude brain %.0f cm3, GM/WM Otsu threshold %.1f' % (head.sum() / 1e3, brain.sum() / 1e3, t_wm))
print('brain-mask bbox (our world)', brain_lo.round(1), brain_hi.round(1))

# ============================================================== 2. tract candidates
names = 'ijk'
lab = lambda ax: ''.join(names[a] for a in ax) or '-'
cands = [('identity', np.eye(4))]
for Xn, X in [('inv(M)', Minv), ('M', M)]:
    for fb in [c for r in range(4) for c in itertools.combinations(range(3), r)]:
        for ft in [(), (0,)]:
            cands.append((f'FLIRT {Xn}, conformed T1 flips {lab(ft)}, b0 flips {lab(fb)}',
                          A @ np.linalg.inv(flipmat(shape, ft)) @ X @ flipmat(dimb, fb, vsb) @ Vinv))
Mt = M.copy(); Mt[:3, :3] = M[:3, :3].T
cands.append(('FLIRT inv(M^T rot), conformed T1, b0 flips i', A @ np.linalg.inv(Mt) @ flipmat(dimb, (0,), vsb) @ Vinv))


def A_nat(n):
    """a T1 stored LPS-ordered (i->L, j->P, k->S), 1 mm, centred on c_ras (FreeSurfer centre n/2)"""
    R = np.diag([-1.0, -1.0, 1.0]); T = np.eye(4); T[:3, :3] = R; T[:3, 3] = c_ras - R @ (np.array(n) / 2.0)
    return T


def flirt_native(n):
    An = A_nat(n)                                     # det > 0 -> FSL flips x
    return An @ np.linalg.inv(flipmat(n, (0,))) @ Minv @ flipmat(dimb, (0,), vsb) @ Vinv


for n in [(256, 256, 256), (176, 256, 256)]:
    cands.append((f'FLIRT inv(M), T1 LPS-ordered {n[0]}x{n[1]}x{n[2]}, FSL x-flip both', flirt_native(n)))
for Xn, X in [('M', M), ('inv(M)', Minv), ('LPS M LPS', LPS @ M @ LPS), ('LPS inv(M) LPS', LPS @ Minv @ LPS)]:
    cands.append((f'world RAS->RAS {Xn}', X))
for Tn, Tb in [('viewer tkr', TKR_B0_VIEWER), ('LPS tkr', TKR_B0_LPS)]:
    for Xn, X in [('inv(M)', Minv), ('M', M)]:
        cands.append((f'tkregister {Xn}, b0 {Tn}', TKR2SCANNER @ X @ Tb @ Vinv))
VIEW_SH = TKR2SCANNER @ np.linalg.inv(RBB) @ TKR_B0_VIEWER @ SH @ Vinv
VIEW = TKR2SCANNER @ np.linalg.inv(RBB) @ TKR_B0_VIEWER @ Vinv
cands.append(("viewer's bbregister chain, CRS = voxmm/vs (as the viewer)", VIEW_SH))
cands.append(("viewer's bbregister chain, CRS = voxmm/vs - 1/2 (TrackVis)", VIEW))


def table_T(world, title):
    rows = []
    for n, T in cands:
        rows.append((n, world @ T, score_tracts(world @ T)))
    rows.sort(key=lambda r: -(r[2]['brain'] + r[2]['wm_in']))
    print(f'\n# 2. table T: tracts, {title}')
    print(f"{'candidate':64s} {'head':>5s} {'brain':>5s} {'WMin':>5s} {'EndT':>5s} {'EndGM':>5s} {'Iin':>5s} {'nodeE':>5s}")
    for n, _, s in rows:
        print(f"{n:64s} {s['head']:5.3f} {s['brain']:5.3f} {s['wm_in']:5.3f} {s['end_tis']:5.3f} {s['end_gm']:5.3f} "
              f"{s['I_in']:5.0f} {s['node_end']:5.1f}")
    return rows


rows = table_T(ZFLIP, 'world = ZFLIP . scanner  (the T1 as loaded)')
table_T(np.eye(4), 'world = scanner  (no flip: would be right only if the PNG volume were not upside down)')

# ============================================================== 3. node candidates
ncands = [('tkr as is', np.eye(4)), ('tkr + c_ras', TKR2SCANNER), ('tkr - c_ras', np.linalg.inv(TKR2SCANNER)),
          ('LPS(tkr) + c_ras', TKR2SCANNER @ LPS), ('x-mirrored tkr + c_ras', TKR2SCANNER @ np.diag([-1.0, 1, 1, 1]))]
for title, world in [('world = ZFLIP . scanner (T1 as loaded)', ZFLIP), ('world = scanner (no flip)', np.eye(4))]:
    print(f'\n# 3. table N: 68 cortical nodes, {title}')
    print(f"{'candidate':26s} {'brain':>5s} {'<=3mm':>5s} {'tissue':>6s} {'meanI':>5s} {'side':>5s} {'dmax':>5s}")
    for n, T in ncands:
        s = score_nodes(world @ T)
        print(f"{n:26s} {s['brain']:5.3f} {s['near']:5.3f} {s['tissue']:6.3f} {s['I']:5.0f} {s['side']:5.2f} {s['dmax']:5.1f}")
kd_end = cKDTree(app(ZFLIP @ VIEW, ends))
print('\nmedian distance (mm) from the 68 cortical nodes to the nearest end point of the chosen tracts:')
for n, T in ncands + [('tkr + c_ras, no ZFLIP', TKR2SCANNER)]:
    W = (T if n.endswith('no ZFLIP') else ZFLIP @ T)
    print(f"  {n:26s} {np.median(kd_end.query(app(W, P[cort]))[0]):5.1f}")
sub_pos = P[~cort]
print('the %d non-cortical nodes share %d distinct position(s): %s' % ((~cort).sum(), len(np.unique(sub_pos, axis=0)),
                                                                        np.unique(sub_pos, axis=0).round(2).tolist()))

# ============================================================== 4. world orientation test
print('\n# 4. is the T1 mirrored, and in which axis?  viewer chain (TrackVis CRS) under 4 world maps, '
      'then the best rigid refinement of each')
print(f"{'world map':14s} {'WMovl':>6s} {'refined':>7s} {'rot(deg)':>22s} {'trans(mm)':>22s} {'nodes in brain':>14s}")
for n, Wm in [('ZFLIP', ZFLIP), ('ZFLIP.XFLIP', ZFLIP @ XFLIP), ('none', np.eye(4)), ('XFLIP', XFLIP)]:
    p, _ = refine(Wm @ VIEW)
    print(f"{n:14s} {wm_overlap(Wm @ VIEW):6.3f} {wm_overlap(rigid(p) @ Wm @ VIEW):7.3f} {str(np.degrees(p[:3]).round(2)):>22s} "
          f"{str(p[3:].round(2)):>22s} {score_nodes(Wm @ TKR2SCANNER)['brain']:14.3f}")

# ============================================================== 5. what T1-TO-b0.mat is
print('\n# 5. T1-TO-b0.mat')
print('M =\n', M, '\ndet %.6f, orthonormality error %.1e, rotation %.2f deg'
      % (np.linalg.det(M[:3, :3]), np.abs(M[:3, :3].T @ M[:3, :3] - np.eye(3)).max(),
         np.degrees(Rotation.from_matrix(M[:3, :3]).magnitude())))
print('det(RBB) = %.4f (the viewer\'s bbregister matrix is improper: FreeSurfer read dti_b0.nii as LIA, TrackVis says LPS)'
      % np.linalg.det(RBB[:3, :3]))
Fb = flipmat(dimb, (0,), vsb)


def m_pred(n, T=VIEW):
    An = A_nat(n)
    return Fb @ Vinv @ np.linalg.inv(T) @ An @ np.linalg.inv(flipmat(n, (0,)))


print('FLIRT matrix the viewer registration predicts for "-in T1(LPS-ordered) -ref b0(LPS)", both FSL x-flipped, '
      'T1 256^3:\n', m_pred((256, 256, 256)))
dR = Rotation.from_matrix(M[:3, :3] @ m_pred((256, 256, 256))[:3, :3].T)
print('rotation M vs prediction: %.2f deg (rotvec %s deg); largest element difference %.4f'
      % (np.degrees(dR.magnitude()), np.degrees(dR.as_rotvec()).round(2),
         np.abs(M[:3, :3] - m_pred((256, 256, 256))[:3, :3]).max()))
mp = m_pred((256, 256, 256))
for n_, X in [('M vs predicted T1->b0', mp), ('M vs predicted b0->T1 (inverse)', np.linalg.inv(mp))]:
    print('%-34s rotation difference %.2f deg' % (n_, np.degrees(Rotation.from_matrix(M[:3, :3] @ X[:3, :3].T).magnitude())))
from scipy.optimize import least_squares
nfit = least_squares(lambda n: m_pred(n)[:3, 3] - M[:3, 3], x0=[256, 256, 256]).x
print('native LPS 1-mm T1 grid that reproduces the translation of M:', nfit.round(1))
for n, T in [('(fitted grid)', flirt_native(nfit))]:
    s = score_tracts(ZFLIP @ T)
    print(f"FLIRT inv(M) with T1 grid {n}: brain {s['brain']:.4f} WMin {s['wm_in']:.4f} WMovl {wm_overlap(ZFLIP @ T):.4f}")
p, Tm = refine(ZFLIP @ flirt_native(nfit), rot=False)
s = score_tracts(Tm)
print(f"M's rotation, translation refitted ({p[3:].round(2)} mm): brain {s['brain']:.4f} WMin {s['wm_in']:.4f} "
      f"WMovl {wm_overlap(Tm):.4f}   (viewer chain: WMovl {wm_overlap(ZFLIP @ VIEW):.4f})")

# ============================================================== 6. result
T_TR = ZFLIP @ VIEW
s = score_tracts(T_TR)
print('\n# 6. result')
print('tractsTransform = ZFLIP . TKR2SCANNER . inv(RBB) . TKR_B0_VIEWER . inv(V)  (row-major):\n', T_TR,
      '\ndet %.4f' % np.linalg.det(T_TR[:3, :3]))
print('networkTransform = ZFLIP . TKR2SCANNER:\n', NET)
print('without ZFLIP (if orig_T1_256.nii.gz is rebuilt with the j axis pointing superior):\n tracts\n', VIEW,
      '\n network\n', TKR2SCANNER)
print('tracts bbox', s['lo'].round(1), s['hi'].round(1), '| cortical nodes bbox', node_w.min(0).round(1),
      node_w.max(0).round(1), '| brain-mask bbox', brain_lo.round(1), brain_hi.round(1))
# the viewer's mosaic loader (mosaic_4096.png, 256 slices, 16 columns, 1 mm) uses its own centred affine
MOS = np.array([[-1, 0, 0, 127.5], [0, 0, 1, -127.5], [0, -1, 0, 127.5], [0, 0, 0, 1]], float)
print('if the T1 is shown from mosaic_4096.png instead (world = MOS . inv(A) . NIfTI world):\n tracts\n',
      MOS @ Ainv @ T_TR, '\n network\n', MOS @ Ainv @ NET)


def js(T):
    return [round(float(x), 6) + 0.0 for x in T.ravel()]


if '--json' in sys.argv:
    print(json.dumps(dict(tractsTransform=js(T_TR), networkTransform=js(NET),
                          ifT1AffineFixed=dict(tractsTransform=js(VIEW), networkTransform=js(TKR2SCANNER)),
                          mosaicVolume=dict(tractsTransform=js(MOS @ Ainv @ T_TR), networkTransform=js(MOS @ Ainv @ NET)))))
