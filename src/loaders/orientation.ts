/**
 * Axis-code / orientation arithmetic of nibabel.orientations (io_orientation, aff2axcodes,
 * axcodes2ornt, ornt_transform, inv_ornt_aff), re-derived for the TRK voxmm -> RAS+ mm affine.
 * Matrices are row-major: a 4x4 affine is 16 numbers, element (r, c) at r * 4 + c.
 */

/** Machine epsilon of float64, the `eps` nibabel's rank threshold is built from. */
const FLOAT64_EPS = 2 ** -52;
/** numpy.allclose(col, 0) default absolute tolerance: a column this small has no direction. */
const ALLCLOSE_ZERO_ATOL = 1e-8;
/** One-sided Jacobi stops after this many sweeps; 3x3 converges in well under 10. */
const MAX_JACOBI_SWEEPS = 60;
/** Label pairs (negative end, positive end) of the RAS+ output axes, as nibabel's default. */
const RAS_LABELS: ReadonlyArray<readonly [string, string]> = [
  ['L', 'R'],
  ['P', 'A'],
  ['I', 'S'],
];

/** One input axis: the output axis it maps to and +1 / -1 for the direction. */
export interface AxisOrientation {
  axis: number;
  flip: 1 | -1;
}

/** Orientation of each input axis, or null for an axis with no direction (nibabel's NaN row). */
export type Orientation = Array<AxisOrientation | null>;

/** Orthogonal polar factor of a 3x3 row-major matrix restricted to its numerical rank (nibabel's P[:, keep] @ Qs[keep]). */
function polarFactor3(a: Float64Array): Float64Array {
  // One-sided Jacobi SVD: rotate column pairs of W = A V until they are orthogonal. It gives
  // small singular values to absolute accuracy eps * |A|, like LAPACK, so the rank test agrees.
  const w = Float64Array.from(a);
  const v = new Float64Array([1, 0, 0, 0, 1, 0, 0, 0, 1]);
  for (let sweep = 0; sweep < MAX_JACOBI_SWEEPS; sweep++) {
    let rotated = false;
    for (let p = 0; p < 2; p++) {
      for (let q = p + 1; q < 3; q++) {
        let alpha = 0;
        let beta = 0;
        let gamma = 0;
        for (let r = 0; r < 3; r++) {
          const wp = w[r * 3 + p]!;
          const wq = w[r * 3 + q]!;
          alpha += wp * wp;
          beta += wq * wq;
          gamma += wp * wq;
        }
        if (gamma === 0 || Math.abs(gamma) <= FLOAT64_EPS * Math.sqrt(alpha * beta)) continue;
        rotated = true;
        const zeta = (beta - alpha) / (2 * gamma);
        const t = (zeta >= 0 ? 1 : -1) / (Math.abs(zeta) + Math.sqrt(1 + zeta * zeta));
        const c = 1 / Math.sqrt(1 + t * t);
        const s = c * t;
        for (let r = 0; r < 3; r++) {
          const wp = w[r * 3 + p]!;
          const wq = w[r * 3 + q]!;
          w[r * 3 + p] = c * wp - s * wq;
          w[r * 3 + q] = s * wp + c * wq;
          const vp = v[r * 3 + p]!;
          const vq = v[r * 3 + q]!;
          v[r * 3 + p] = c * vp - s * vq;
          v[r * 3 + q] = s * vp + c * vq;
        }
      }
    }
    if (!rotated) break;
  }
  const sigma = [0, 1, 2].map((k) => Math.hypot(w[k]!, w[3 + k]!, w[6 + k]!));
  // nibabel's default tolerance: S.max() * max(shape) * eps.
  const tol = Math.max(...sigma) * 3 * FLOAT64_EPS;
  const out = new Float64Array(9);
  for (let k = 0; k < 3; k++) {
    if (!(sigma[k]! > tol)) continue;
    for (let r = 0; r < 3; r++) {
      const u = w[r * 3 + k]! / sigma[k]!;
      for (let c = 0; c < 3; c++) out[r * 3 + c] = out[r * 3 + c]! + u * v[c * 3 + k]!;
    }
  }
  return out;
}

/** Which RAS+ output axis each voxel axis of a 4x4 affine follows, and in which direction (nibabel io_orientation). */
export function ioOrientation(affine: ArrayLike<number>): Orientation {
  const rs = new Float64Array(9);
  for (let c = 0; c < 3; c++) {
    let zoom = Math.hypot(affine[c]!, affine[4 + c]!, affine[8 + c]!);
    // A zero column stays zero (nibabel divides it by 1), so it later reads as "no direction".
    if (zoom === 0) zoom = 1;
    for (let r = 0; r < 3; r++) rs[r * 3 + c] = affine[r * 4 + c]! / zoom;
  }
  const rot = polarFactor3(rs);
  // Strongest input axes first (stable on ties), so competing axes are labelled consistently.
  const strength = [0, 1, 2].map((c) => Math.max(rot[c]! ** 2, rot[3 + c]! ** 2, rot[6 + c]! ** 2));
  const order = [0, 1, 2].sort((x, y) => strength[y]! - strength[x]! || x - y);
  const result: Orientation = [null, null, null];
  for (const c of order) {
    const col = [rot[c]!, rot[3 + c]!, rot[6 + c]!];
    if (col.every((x) => Math.abs(x) <= ALLCLOSE_ZERO_ATOL)) continue;
    let best = 0;
    for (let r = 1; r < 3; r++) if (Math.abs(col[r]!) > Math.abs(col[best]!)) best = r;
    result[c] = { axis: best, flip: col[best]! < 0 ? -1 : 1 };
    // An output axis is taken once: later input axes must pick another one.
    for (let k = 0; k < 3; k++) rot[best * 3 + k] = 0;
  }
  return result;
}

/** Axis codes such as ['L', 'P', 'S'] for an orientation; null where an axis has no direction. */
export function orntToAxcodes(ornt: Orientation): Array<string | null> {
  return ornt.map((o) => (o === null ? null : RAS_LABELS[o.axis]![o.flip === 1 ? 1 : 0]!));
}

/** nibabel aff2axcodes: the RAS+ axis codes of the voxel axes of a 4x4 row-major affine. */
export function aff2axcodes(affine: ArrayLike<number>): Array<string | null> {
  return orntToAxcodes(ioOrientation(affine));
}

/** nibabel axcodes2ornt for RAS labels; throws a plain Error naming the bad code. */
export function axcodesToOrnt(codes: string): Orientation {
  return Array.from(codes, (code) => {
    const axis = RAS_LABELS.findIndex((pair) => pair.includes(code));
    if (axis < 0) throw new Error(`axis code '${code}' is none of L, R, P, A, I, S`);
    return { axis, flip: code === RAS_LABELS[axis]![0] ? -1 : 1 } as AxisOrientation;
  });
}

/** nibabel ornt_transform: the orientation taking `start` to `end`; throws if they do not pair up. */
export function orntTransform(start: Orientation, end: Orientation): Array<AxisOrientation> {
  if (start.length !== end.length) {
    throw new Error(`orientations have ${start.length} and ${end.length} axes`);
  }
  const result: Array<AxisOrientation | undefined> = new Array(start.length);
  end.forEach((e, endIn) => {
    const startIn = start.findIndex((s) => s !== null && e !== null && s.axis === e.axis);
    if (e === null || startIn < 0) throw new Error('the two orientations do not share their output axes');
    result[startIn] = { axis: endIn, flip: start[startIn]!.flip === e.flip ? 1 : -1 };
  });
  if (result.some((r) => r === undefined)) throw new Error('an axis is used twice');
  return result as Array<AxisOrientation>;
}

/** nibabel inv_ornt_aff: 4x4 row-major affine from reoriented array indices back to indices of an array of `shape`. */
export function invOrntAff(ornt: ReadonlyArray<AxisOrientation>, shape: ArrayLike<number>): Float64Array {
  // undo_flip @ undo_reorder: row r of the permutation picks column ornt[r].axis.
  const out = new Float64Array(16);
  for (let r = 0; r < 3; r++) {
    const { axis, flip } = ornt[r]!;
    const centre = -(shape[r]! - 1) / 2;
    out[r * 4 + axis] = flip;
    out[r * 4 + 3] = flip * centre - centre;
  }
  out[15] = 1;
  return out;
}

/** Product of two 4x4 row-major matrices in float64. */
export function mul4(a: ArrayLike<number>, b: ArrayLike<number>): Float64Array {
  const out = new Float64Array(16);
  for (let r = 0; r < 4; r++) {
    for (let c = 0; c < 4; c++) {
      let s = 0;
      for (let k = 0; k < 4; k++) s += a[r * 4 + k]! * b[k * 4 + c]!;
      out[r * 4 + c] = s;
    }
  }
  return out;
}
