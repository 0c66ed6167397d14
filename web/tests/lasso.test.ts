import { describe, expect, it } from 'vitest';
import { LassoState, thinFreehand } from '../src/lasso';

describe('lasso state', () => {
  it('closes only on the first anchor with three or more anchors', () => {
    const l = new LassoState();
    l.anchors = [{ x: 0, y: 0 }, { x: 10, y: 0 }];
    expect(l.closesAt({ x: 1, y: 1 }, 2)).toBe(false);
    l.anchors.push({ x: 10, y: 10 });
    expect(l.closesAt({ x: 1, y: 1 }, 2)).toBe(true);
    expect(l.closesAt({ x: 10, y: 1 }, 2)).toBe(false);
    l.closed = true;
    expect(l.closesAt({ x: 0, y: 0 }, 2)).toBe(false);
  });
  it('finds the nearest anchor within the radius', () => {
    const l = new LassoState();
    l.anchors = [{ x: 0, y: 0 }, { x: 4, y: 0 }, { x: 5, y: 0 }];
    expect(l.anchorNear({ x: 4.8, y: 0 }, 3)).toBe(2);
    expect(l.anchorNear({ x: 20, y: 20 }, 3)).toBe(-1);
  });
  it('takes a click on the last anchor (a double-click) as no new anchor', () => {
    const l = new LassoState();
    expect(l.repeatsLast({ x: 0, y: 0 }, 1)).toBe(false);
    l.anchors = [{ x: 0, y: 0 }, { x: 10, y: 10 }];
    expect(l.repeatsLast({ x: 10, y: 11 }, 1)).toBe(true);
    expect(l.repeatsLast({ x: 11, y: 11 }, 1)).toBe(false);
    expect(l.repeatsLast({ x: 0, y: 0 }, 1)).toBe(false);  // the first anchor closes, it is not repeated
  });
  it('names the segments around an anchor, wrapping when closed', () => {
    const l = new LassoState();
    l.anchors = [{ x: 0, y: 0 }, { x: 4, y: 0 }, { x: 4, y: 4 }];
    l.segments = [[], []];
    expect(l.segmentsOf(0)).toEqual([-1, 0]);
    expect(l.segmentsOf(2)).toEqual([1, -1]);
    l.segments.push([]);
    l.closed = true;
    expect(l.segmentsOf(0)).toEqual([2, 0]);
    expect(l.segmentsOf(2)).toEqual([1, 2]);
  });
});

describe('freehand thinning', () => {
  it('keeps points at least `spacing` apart, on pixels, without closing duplicates', () => {
    const pts = [{ x: 0.2, y: 0.1 }, { x: 0.9, y: 0.5 }, { x: 2.1, y: 0 }, { x: 2.5, y: 2.5 }, { x: 0.4, y: 0.3 }];
    expect(thinFreehand(pts, 2)).toEqual([{ x: 0, y: 0 }, { x: 2, y: 0 }, { x: 2, y: 2 }]);
  });
});
