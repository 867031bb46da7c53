// <bvv-volume> attributes (src/volume/overlay-style.ts): each parsed alone, bad values refused with
// the previous value kept; the default range; the colour rule at a value (threshold, both maps,
// nothing between); the colour grid's size (overlayGridDims).
import assert from 'node:assert/strict';
import { describe, test } from 'node:test';
import { colormapTexel } from '../../../src/colour/colormaps.js';
import { DEFAULT_OVERLAY_STYLE, MAX_OVERLAY_GRID_VOXELS, applyOverlayAttributes, overlayGridDims, overlayRange, overlayValueColour } from '../../../src/volume/overlay-style.js';

describe('overlay attributes', () => {
  test('good values parse; the defaults are hot, no negative map, threshold 0, opacity 1, frame 0', () => {
    assert.equal(DEFAULT_OVERLAY_STYLE.colormap, 'hot');
    const { style, problems } = applyOverlayAttributes(DEFAULT_OVERLAY_STYLE, {
      colormap: 'viridis',
      'negative-colormap': 'cool',
      range: '3.1 8',
      threshold: '3.1',
      opacity: 0.4,
      frame: 2,
      labels: '53 17 17',
      hidden: true,
    });
    assert.deepEqual(problems, []);
    assert.deepEqual(style, { colormap: 'viridis', negativeColormap: 'cool', range: [3.1, 8], threshold: 3.1, opacity: 0.4, frame: 2, labels: [17, 53], hidden: true });
  });

  test('bad values are refused one by one, naming the attribute, and keep the previous value', () => {
    const start = applyOverlayAttributes(DEFAULT_OVERLAY_STYLE, { threshold: '2', range: '2 6', frame: 1 }).style;
    const { style, problems } = applyOverlayAttributes(start, {
      colormap: 'rainbow',
      'negative-colormap': 'nope',
      range: '6 2',
      threshold: '-1',
      opacity: 1.5,
      frame: 1.5,
      labels: '17 x',
    });
    assert.deepEqual(problems.map((p) => p.attribute), ['colormap', 'negative-colormap', 'range', 'threshold', 'opacity', 'frame', 'labels']);
    assert.deepEqual(style, start);
    assert.deepEqual(applyOverlayAttributes(start, { range: 'NaN 3' }).style.range, [2, 6]);
    // Emptying an attribute returns to its default.
    const cleared = applyOverlayAttributes(start, { range: '', threshold: '', 'negative-colormap': '', labels: '' }).style;
    assert.deepEqual([cleared.range, cleared.threshold, cleared.negativeColormap, cleared.labels], [null, 0, null, null]);
  });
});

describe('the colour rule', () => {
  const style = applyOverlayAttributes(DEFAULT_OVERLAY_STYLE, { 'negative-colormap': 'cool', threshold: '3' }).style;

  test('the default range runs from the threshold to the largest magnitude', () => {
    assert.deepEqual(overlayRange(style, 8), [3, 8]);
    assert.deepEqual(overlayRange(style, 2), [3, 3]);
    assert.deepEqual(overlayRange({ ...style, range: [1, 4] }, 8), [1, 4]);
  });

  test('at or above the threshold through colormap, at or below minus it through negative-colormap, nothing between', () => {
    const range: [number, number] = [3, 8];
    const rgb = (name: 'hot' | 'cool', t: number) => colormapTexel(name, t).map((c) => c / 255);
    assert.deepEqual(overlayValueColour(style, range, 8), rgb('hot', 1));
    assert.deepEqual(overlayValueColour(style, range, 5.5), rgb('hot', 0.5));
    assert.deepEqual(overlayValueColour(style, range, 3), rgb('hot', 0));
    assert.deepEqual(overlayValueColour(style, range, -5.5), rgb('cool', 0.5));
    assert.equal(overlayValueColour(style, range, 2.99), null);
    assert.equal(overlayValueColour(style, range, -2.99), null);
    assert.equal(overlayValueColour(style, range, 0), null);
    assert.equal(overlayValueColour(style, range, NaN), null);
    // Without a negative map, negative values draw nothing; past hi the map's end colour.
    assert.equal(overlayValueColour({ ...style, negativeColormap: null }, range, -6), null);
    assert.deepEqual(overlayValueColour(style, range, 100), rgb('hot', 1));
  });
});

describe('the colour grid', () => {
  test("the base's voxels, or as many as the finest overlay's voxels need along each edge", () => {
    assert.deepEqual(overlayGridDims([16, 16, 12], [48, 48, 36], [{ voxelMm: 4 }]), [16, 16, 12]);
    assert.deepEqual(overlayGridDims([16, 16, 12], [48, 48, 36], [{ voxelMm: 4 }, { voxelMm: 2 }]), [24, 24, 18]);
    assert.deepEqual(overlayGridDims([16, 16, 16], [64, 64, 64], [{ voxelMm: 2.5 }]), [26, 26, 26]);
  });

  test('no larger than MAX_OVERLAY_GRID_VOXELS', () => {
    const dims = overlayGridDims([256, 256, 256], [256, 256, 256], [{ voxelMm: 0.5 }]);
    assert.ok(dims[0] * dims[1] * dims[2] <= MAX_OVERLAY_GRID_VOXELS, dims.join('x'));
    assert.ok(dims[0] >= 255, dims.join('x'));
  });
});
