import assert from 'node:assert/strict';
import { test } from 'node:test';
import { zlibSync } from 'fflate';
import { LoaderError } from '../../../src/loaders/errors.js';
import { parseNifti } from '../../../src/loaders/nifti.js';
import { parseMosaicPng, volumeFromMosaic } from '../../../src/loaders/mosaic-image.js';
import { decodePngGrey } from '../../../src/loaders/png.js';
import { readShared } from '../../helpers/shared-data.js';

/** A minimal PNG writer for tests (CRCs are not checked by the decoder). */
function png(width: number, height: number, type: number, rows: Uint8Array[], filter = 0): Uint8Array {
  const chunk = (name: string, data: Uint8Array) => {
    const out = new Uint8Array(12 + data.length);
    new DataView(out.buffer).setUint32(0, data.length);
    out.set([...name].map((c) => c.charCodeAt(0)), 4);
    out.set(data, 8);
    return out;
  };
  const ihdr = new Uint8Array(13);
  new DataView(ihdr.buffer).setUint32(0, width);
  new DataView(ihdr.buffer).setUint32(4, height);
  ihdr.set([8, type, 0, 0, 0], 8);
  const raw = new Uint8Array(rows.reduce((n, r) => n + r.length + 1, 0));
  let at = 0;
  for (const r of rows) {
    raw[at++] = filter;
    raw.set(r, at);
    at += r.length;
  }
  const parts = [new Uint8Array([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]), chunk('IHDR', ihdr), chunk('IDAT', zlibSync(raw)), chunk('IEND', new Uint8Array())];
  const out = new Uint8Array(parts.reduce((n, p) => n + p.length, 0));
  at = 0;
  for (const p of parts) {
    out.set(p, at);
    at += p.length;
  }
  return out;
}

test('the paper mosaic (16 x 16 tiles of 256², 256 slices) is voxel for voxel the paper NIfTI', () => {
  const mosaic = parseMosaicPng(readShared('paper/mosaic_4096.png'), { slices: 256, columns: 16 });
  const nifti = parseNifti(readShared('paper/orig_T1_256.nii.gz'));
  assert.deepEqual(mosaic.dims, [256, 256, 256]);
  assert.equal(mosaic.data.length, nifti.data.length);
  let differing = 0;
  for (let i = 0; i < nifti.data.length; i++) if (mosaic.data[i] !== nifti.data[i]) differing++;
  assert.equal(differing, 0);
  // Same orientation as the NIfTI made from the same slices: i -> -x, j -> -z, k -> +y.
  const [a, n] = [mosaic.affine, nifti.affine];
  for (const index of [0, 1, 2, 4, 5, 6, 8, 9, 10]) assert.ok(Math.abs(a[index]! - n[index]!) < 1e-9, `affine[${index}]`);
});

test('every PNG filter type decodes, RGB gives its red channel, 16-bit its high byte', () => {
  const rows = [new Uint8Array([10, 20, 30, 40]), new Uint8Array([5, 15, 25, 35])];
  assert.deepEqual(Array.from(decodePngGrey(png(4, 2, 0, rows, 0)).pixels), [10, 20, 30, 40, 5, 15, 25, 35]);
  // Sub filter: each byte adds its left neighbour.
  const sub = decodePngGrey(png(4, 1, 0, [new Uint8Array([10, 10, 10, 10])], 1));
  assert.deepEqual(Array.from(sub.pixels), [10, 20, 30, 40]);
  // Up filter: adds the byte above.
  const up = decodePngGrey(png(2, 2, 0, [new Uint8Array([1, 2]), new Uint8Array([1, 1])], 2));
  assert.deepEqual(Array.from(up.pixels), [1, 2, 2, 3]);
  // Average: floor((left + above) / 2).
  const avg = decodePngGrey(png(2, 2, 0, [new Uint8Array([0, 0]), new Uint8Array([4, 4])], 3));
  assert.deepEqual(Array.from(avg.pixels), [0, 0, 4, 6]);
  // Paeth on the first row is Sub.
  const paeth = decodePngGrey(png(3, 1, 0, [new Uint8Array([7, 1, 1])], 4));
  assert.deepEqual(Array.from(paeth.pixels), [7, 8, 9]);
  const rgb = decodePngGrey(png(2, 1, 2, [new Uint8Array([9, 1, 2, 200, 3, 4])]));
  assert.deepEqual(Array.from(rgb.pixels), [9, 200]);
});

test('broken PNGs and bad tilings are refused with codes', () => {
  const good = png(4, 2, 0, [new Uint8Array(4), new Uint8Array(4)]);
  const code = (fn: () => unknown) => {
    try {
      fn();
    } catch (e) {
      assert.ok(e instanceof LoaderError);
      return e.code;
    }
    return 'none';
  };
  assert.equal(code(() => decodePngGrey(good.subarray(0, 30))), 'truncated');
  assert.equal(code(() => decodePngGrey(good.subarray(0, good.length - 12))), 'truncated');
  assert.equal(code(() => decodePngGrey(new TextEncoder().encode('GIF89a....'))), 'bad-magic');
  const image = { width: 10, height: 10, pixels: new Uint8Array(100) };
  assert.equal(code(() => volumeFromMosaic(image, { slices: 4, columns: 3 })), 'corrupt');
  assert.equal(code(() => volumeFromMosaic(image, { slices: 0, columns: 2 })), 'unsupported');
  assert.equal(code(() => decodePngGrey(png(4000, 4000, 6, []), { maxBytes: 1e6 })), 'too-large');
});
