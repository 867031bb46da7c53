// The draft's segment budget: fitted to DRAFT_TARGET_MS from the last draft's time, as if a draft's
// time were proportional to its segments, at most halved or doubled at a time, within its bounds.
import assert from 'node:assert/strict';
import { test } from 'node:test';
import { DRAFT_TARGET_MS, DraftPolicy, MAX_DRAFT_SEGMENTS, MIN_DRAFT_SEGMENTS, nextDraftSegments } from '../../../src/element/drafts.js';
import { PICTURE_HOLD_MAX_MS } from '../../../src/parse/stream-tracts.js';
import { setClockForTesting } from '../../../src/test-hooks.js';
import { DRAFT_SEGMENT_BUDGET } from '../../../src/tracts/fibre-geometry.js';

test('a slow draft whose budget cut tracts scales the budget by the target over its time', () => {
  assert.equal(nextDraftSegments(50_000, 50_000, true, 1.25 * DRAFT_TARGET_MS), 40_000);
  // At most halved, never below the floor.
  assert.equal(nextDraftSegments(50_000, 50_000, true, 10 * DRAFT_TARGET_MS), 25_000);
  assert.equal(nextDraftSegments(12_000, 12_000, true, 10 * DRAFT_TARGET_MS), MIN_DRAFT_SEGMENTS);
});

test('a quick draft grows the budget only when the budget left tracts out', () => {
  assert.equal(nextDraftSegments(50_000, 49_000, true, 0.8 * DRAFT_TARGET_MS), 62_500);
  // At most doubled, never above the ceiling.
  assert.equal(nextDraftSegments(50_000, 49_000, true, 1), 100_000);
  assert.equal(nextDraftSegments(MAX_DRAFT_SEGMENTS, MAX_DRAFT_SEGMENTS, true, 1), MAX_DRAFT_SEGMENTS);
  // Every tract fitted: a larger budget would draw nothing more.
  assert.equal(nextDraftSegments(50_000, 20_000, false, 1), 50_000);
});

test('a slow draft that drew every tract scales what it drew', () => {
  assert.equal(nextDraftSegments(50_000, 20_000, false, 2 * DRAFT_TARGET_MS), MIN_DRAFT_SEGMENTS);
  assert.equal(nextDraftSegments(200_000, 40_000, false, 2 * DRAFT_TARGET_MS), 20_000);
});

test('a draft without tracts, or without a time, changes nothing', () => {
  assert.equal(nextDraftSegments(50_000, 0, false, 10 * DRAFT_TARGET_MS), 50_000);
  assert.equal(nextDraftSegments(50_000, 50_000, true, 0), 50_000);
  assert.equal(nextDraftSegments(50_000, 50_000, true, Number.NaN), 50_000);
});

test('DraftPolicy: the first draft gets DRAFT_SEGMENT_BUDGET; steady times converge to the budget that meets the target', () => {
  const policy = new DraftPolicy();
  assert.equal(policy.segments, DRAFT_SEGMENT_BUDGET);
  // A machine where a draft costs 30 ms plus 2 µs a segment: the budget that takes 80 ms is 25 000.
  for (let i = 0; i < 40; i++) policy.drawn(30 + 0.002 * policy.segments, policy.segments, true);
  assert.ok(Math.abs(policy.segments - 25_000) < 250, `${policy.segments} segments`);
});

test('a preview makes the next frame, and only it, a draft at interaction-scale; interaction-scale 1 draws it in full', () => {
  const policy = new DraftPolicy();
  assert.deepEqual(policy.nextFrame(0.5), { scale: 1, quality: 'full' });
  policy.preview();
  assert.deepEqual(policy.nextFrame(0.5), { scale: 0.5, quality: 'preview' });
  assert.deepEqual(policy.nextFrame(0.5), { scale: 1, quality: 'full' });
  assert.equal(policy.refineDelayMs(), 0);
  policy.preview();
  assert.deepEqual(policy.nextFrame(0.1), { scale: 0.25, quality: 'preview' }, 'at least MIN_INTERACTION_SCALE');
  policy.preview();
  assert.deepEqual(policy.nextFrame(1), { scale: 1, quality: 'full' });
  assert.deepEqual(policy.nextFrame(0.5), { scale: 1, quality: 'full' }, 'a preview drawn in full is not drafted later');
});

test('while the user interacts a frame is an interactive draft, a preview asked for then too', () => {
  const policy = new DraftPolicy();
  policy.interacted();
  policy.preview();
  assert.deepEqual(policy.nextFrame(0.5), { scale: 0.5, quality: 'interactive' });
  assert.ok(policy.refineDelayMs() > 0);
});

test('a preview not drawn within PICTURE_HOLD_MAX_MS (a viewer off screen) is dropped', () => {
  let now = 1000;
  setClockForTesting(() => now);
  try {
    const policy = new DraftPolicy();
    policy.preview();
    now += PICTURE_HOLD_MAX_MS - 1;
    assert.deepEqual(policy.nextFrame(0.5), { scale: 0.5, quality: 'preview' });
    policy.preview();
    now += PICTURE_HOLD_MAX_MS;
    assert.deepEqual(policy.nextFrame(0.5), { scale: 1, quality: 'full' });
  } finally {
    setClockForTesting(null);
  }
});
