// 4x4 matrices for the CPU reference: column-major arrays of 16 float64 numbers (the OpenGL layout:
// element (row r, column c) at c * 4 + r), written here so that the reference shares no arithmetic
// with the GPU code's gl-matrix calls.

export type M4 = number[];
export type V3 = [number, number, number];

export function identity(): M4 {
  return [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
}

/** a · b */
export function multiply(a: M4, b: M4): M4 {
  const out = new Array<number>(16).fill(0);
  for (let c = 0; c < 4; c++) {
    for (let r = 0; r < 4; r++) {
      let sum = 0;
      for (let k = 0; k < 4; k++) sum += a[k * 4 + r]! * b[c * 4 + k]!;
      out[c * 4 + r] = sum;
    }
  }
  return out;
}

/** Inverse by Gauss-Jordan elimination with partial pivoting. */
export function invert(m: M4): M4 {
  const a = [0, 1, 2, 3].map((r) => [0, 1, 2, 3].map((c) => m[c * 4 + r]!).concat([0, 1, 2, 3].map((c) => (c === r ? 1 : 0))));
  for (let col = 0; col < 4; col++) {
    let pivot = col;
    for (let r = col + 1; r < 4; r++) if (Math.abs(a[r]![col]!) > Math.abs(a[pivot]![col]!)) pivot = r;
    [a[col], a[pivot]] = [a[pivot]!, a[col]!];
    const p = a[col]![col]!;
    if (p === 0) throw new RangeError('singular matrix');
    for (let c = 0; c < 8; c++) a[col]![c]! /= p;
    for (let r = 0; r < 4; r++) {
      if (r === col) continue;
      const f = a[r]![col]!;
      for (let c = 0; c < 8; c++) a[r]![c]! -= f * a[col]![c]!;
    }
  }
  const out = new Array<number>(16);
  for (let r = 0; r < 4; r++) for (let c = 0; c < 4; c++) out[c * 4 + r] = a[r]![c + 4]!;
  return out;
}

/** m · (x, y, z, 1), homogeneous. */
export function transform(m: M4, x: number, y: number, z: number): [number, number, number, number] {
  return [
    m[0]! * x + m[4]! * y + m[8]! * z + m[12]!,
    m[1]! * x + m[5]! * y + m[9]! * z + m[13]!,
    m[2]! * x + m[6]! * y + m[10]! * z + m[14]!,
    m[3]! * x + m[7]! * y + m[11]! * z + m[15]!,
  ];
}

/** m · (x, y, z, 1) divided by w. */
export function transformPoint(m: M4, x: number, y: number, z: number): V3 {
  const p = transform(m, x, y, z);
  return [p[0] / p[3], p[1] / p[3], p[2] / p[3]];
}

/** The linear part of m applied to a direction. */
export function transformDirection(m: M4, x: number, y: number, z: number): V3 {
  return [m[0]! * x + m[4]! * y + m[8]! * z, m[1]! * x + m[5]! * y + m[9]! * z, m[2]! * x + m[6]! * y + m[10]! * z];
}

/** The inverse transpose of m's linear part applied to a normal (not normalised). */
export function transformNormal(m: M4, x: number, y: number, z: number): V3 {
  const inv = invert(m);
  // (M^-1)^T n: row r of the result is column r of M^-1 dotted with n.
  return [
    inv[0]! * x + inv[1]! * y + inv[2]! * z,
    inv[4]! * x + inv[5]! * y + inv[6]! * z,
    inv[8]! * x + inv[9]! * y + inv[10]! * z,
  ];
}

/** A column-major matrix from 16 row-major numbers (the loaders' affines, the *-transform attributes). */
export function fromRowMajor(values: ArrayLike<number>): M4 {
  const m = new Array<number>(16);
  for (let r = 0; r < 4; r++) for (let c = 0; c < 4; c++) m[c * 4 + r] = values[r * 4 + c]!;
  return m;
}

export function translation(x: number, y: number, z: number): M4 {
  return [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, x, y, z, 1];
}

export function scaling(x: number, y: number, z: number): M4 {
  return [x, 0, 0, 0, 0, y, 0, 0, 0, 0, z, 0, 0, 0, 0, 1];
}

export const sub = (a: ArrayLike<number>, b: ArrayLike<number>): V3 => [a[0]! - b[0]!, a[1]! - b[1]!, a[2]! - b[2]!];
export const dot = (a: ArrayLike<number>, b: ArrayLike<number>): number => a[0]! * b[0]! + a[1]! * b[1]! + a[2]! * b[2]!;
export const cross = (a: ArrayLike<number>, b: ArrayLike<number>): V3 => [
  a[1]! * b[2]! - a[2]! * b[1]!,
  a[2]! * b[0]! - a[0]! * b[2]!,
  a[0]! * b[1]! - a[1]! * b[0]!,
];
export const length = (a: ArrayLike<number>): number => Math.sqrt(dot(a, a));
export function normalize(a: ArrayLike<number>): V3 {
  const l = length(a) || 1;
  return [a[0]! / l, a[1]! / l, a[2]! / l];
}

/**
 * The view matrix of an eye at `eye` looking at `target` with `up` (gluLookAt): camera space has the
 * eye at the origin, looking down -z, +y up.
 */
export function lookAt(eye: V3, target: V3, up: V3): M4 {
  const back = normalize(sub(eye, target)); // camera +z
  const right = normalize(cross(up, back)); // camera +x
  const trueUp = cross(back, right); // camera +y
  return [
    right[0], trueUp[0], back[0], 0,
    right[1], trueUp[1], back[1], 0,
    right[2], trueUp[2], back[2], 0,
    -dot(right, eye), -dot(trueUp, eye), -dot(back, eye), 1,
  ];
}

/** gluPerspective: vertical field of view `fovY` (radians), aspect width / height, near and far distances. */
export function perspective(fovY: number, aspect: number, near: number, far: number): M4 {
  const f = 1 / Math.tan(fovY / 2);
  return [
    f / aspect, 0, 0, 0,
    0, f, 0, 0,
    0, 0, (far + near) / (near - far), -1,
    0, 0, (2 * far * near) / (near - far), 0,
  ];
}
